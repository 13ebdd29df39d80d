#pragma once
/// @file render.h
/// Pictures of a meshed tree drawn by arbormesh itself, without a display or OpenGL: a small
/// software rasterizer (orthographic views, a z-buffer, flat or Gouraud shading, supersampled
/// edges) of a triangle surface, and a PNG encoder (zlib). The same mesh and options give the
/// same bytes. Used by the HTML report (report_html.h) and `arbormesh mesh --preview`.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::pipeline {

struct MeshTreeResult;

/// An 8-bit colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

/// An RGB image, rows from the top, 3 bytes a pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 * width * height bytes

  Image() = default;
  Image(int w, int h, Rgb fill);
  Rgb pixel(int x, int y) const;
  void set(int x, int y, Rgb c);
};

/// The three orthographic views of a tree (z up): `front` looks along +y (x to the right),
/// `side` along -x (y to the right), `top` down along -z (x to the right, y up the picture).
enum class View { front, side, top };
/// "front", "side" or "top".
const char* view_name(View view);

enum class Shading {
  flat,     ///< one intensity per triangle, from its own normal
  gouraud,  ///< intensities at the vertices (area-weighted normals) interpolated across
};

/// Maps model points to pixels of a view: a uniform scale that fits a box in the picture,
/// centred, with a margin.
struct Projection {
  View view = View::front;
  Eigen::Vector3d right = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d toward_viewer = -Eigen::Vector3d::UnitY();
  double scale = 1.0;                             ///< pixels per model unit
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  ///< pixel of the model origin
  int width = 0, height = 0;

  /// Pixel coordinates (x to the right, y down; pixel (i, j) covers [i, i+1) x [j, j+1)).
  Eigen::Vector2d to_pixel(const Eigen::Vector3d& p) const;
  /// Larger is nearer to the viewer.
  double depth(const Eigen::Vector3d& p) const { return p.dot(toward_viewer); }
};

/// The projection of `view` that fits the box [lo, hi] into width x height pixels, leaving
/// `margin` (a fraction of the smaller side) free on every side.
/// @throws core::LogicError for a size under 1 pixel
Projection fit_view(View view, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int width, int height,
                    double margin = 0.04);

/// The size of a picture of `view` of the box [lo, hi] that is `height` pixels high (or
/// `max_width` wide, whichever is smaller), keeping the box's aspect; at least 16 x 16.
std::array<int, 2> view_size(View view, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int height,
                             int max_width);

struct RenderOptions {
  Shading shading = Shading::gouraud;
  /// Samples per pixel along each axis, averaged (anti-aliased silhouettes); 1 turns it off.
  int supersample = 3;
  Rgb background{255, 255, 255};
  /// Darken the triangles' edges (for close-ups where the elements should show).
  bool edges = false;
  double ambient = 0.3;  ///< share of the colour lit regardless of the light's direction
};

/// Draws the triangles of `mesh` (faces with colours[f] each; both sides are lit, so open
/// pieces show too) seen through `projection`, nearest surface in front. Triangles listed in
/// `faces` only, when it is not empty.
/// @throws core::LogicError when colours does not have one entry per triangle
Image render_surface(const core::SurfaceMesh& mesh, const std::vector<Rgb>& colours, const Projection& projection,
                     const RenderOptions& options = {}, const std::vector<int>& faces = {});

/// The images side by side, top-aligned, `gap` background pixels between them.
Image side_by_side(const std::vector<Image>& images, int gap, Rgb background = {255, 255, 255});

/// The image as a PNG file's bytes (8-bit RGB, no time or text chunk: the same image gives the
/// same bytes).
std::vector<std::uint8_t> encode_png(const Image& image);

/// Colours of the part kinds (core::PieceKind: trunk, branch, joint), of branch orders (order
/// 0, 1, ..., the last repeated beyond), and of a tetrahedron's smallest dihedral angle (0 to
/// 70.5 degrees, the regular tetrahedron's: dark red, red, orange, yellow, green).
Rgb part_kind_colour(int kind);
Rgb branch_order_colour(int order);
Rgb dihedral_colour(double min_dihedral_deg);
/// The same scale for any quality measure as a share of its ideal value (0 to 1).
Rgb quality_colour(double share);

/// The outer surface of a meshed tree, faces tagged with their piece: the volume mesh's
/// boundary when there is one (each face with the tetrahedron it bounds), else the assembled
/// surface.
struct TreeSurface {
  core::SurfaceMesh mesh;   ///< face_tags = piece index (MeshTreeResult::pieces)
  std::vector<int> tet;     ///< per face the tetrahedron behind it; empty without a volume mesh
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< bounding box of the faces
};
/// @throws core::InputError when the result has neither a volume mesh nor a surface
TreeSurface tree_surface(const MeshTreeResult& result);

/// The shaded front and side views of a tree coloured by part kind, side by side,
/// `height` pixels high (`arbormesh mesh --preview`).
Image render_preview(const MeshTreeResult& result, int height = 480);

}  // namespace arbormesh::pipeline
