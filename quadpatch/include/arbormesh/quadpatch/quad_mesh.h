#pragma once
/// @file quad_mesh.h
/// The exchange type for quad surfaces between the quad stages (joints' patches, tubes, caps,
/// the base) and the writers.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace arbormesh::quadpatch {

/// A quad surface with one integer tag per face (the piece id by convention, as
/// core::SurfaceMesh). Quads are counter-clockwise seen from outside (normals point out of the
/// solid); vertices a b c d in order around the face.
struct QuadMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 4>> quads;
  std::vector<int> face_tags;  ///< empty, or one per quad

  std::size_t num_vertices() const { return positions.size(); }
  std::size_t num_faces() const { return quads.size(); }
};

}  // namespace arbormesh::quadpatch

#include <map>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::quadpatch {

/// The scaled Jacobian of quad `face`: the smallest, over its four corners, of
/// (e1 x e2) . n / (|e1| |e2|), e1 and e2 the corner's two edges (to the next and the previous
/// vertex) and n the quad's unit normal (Newell's). 1 for a rectangle, <= 0 for a quad that is
/// inverted or not convex at some corner, -1 when it is degenerate (a zero edge or normal).
double scaled_jacobian(const QuadMesh& mesh, std::size_t face);

/// The quads split into triangles along their shorter diagonal (face tags kept), for the
/// triangle checks (self-intersection, volume) and for writers that take triangles.
core::SurfaceMesh triangulate(const QuadMesh& mesh);

/// The signed volume the quads enclose (of their triangulation; see core::enclosed_volume).
double enclosed_volume(const QuadMesh& mesh);

/// Topology and shape of a quad mesh.
struct QuadMeshCheck {
  std::size_t vertices = 0, edges = 0, faces = 0;
  std::size_t boundary_edges = 0;      ///< edges with one quad
  std::size_t boundary_loops = 0;      ///< closed chains of boundary edges
  std::size_t nonmanifold_edges = 0;   ///< edges with three or more quads
  std::size_t misoriented_edges = 0;   ///< edges two quads traverse in the same direction
  std::size_t nonmanifold_vertices = 0;  ///< vertices whose quads do not form one fan
  std::size_t unused_vertices = 0;
  std::size_t components = 0;          ///< connected components of the quads
  long euler = 0;                      ///< V - E + F (used vertices)
  /// Handles, (2 components - euler - boundary loops) / 2; meaningful for a manifold mesh.
  long genus = 0;
  double min_scaled_jacobian = 1.0;
  std::size_t below_0_3 = 0;           ///< quads with scaled Jacobian < 0.3
  std::size_t inverted = 0;            ///< quads with scaled Jacobian <= 0
  /// Interior vertices whose valence is not 4, counted by valence (boundary vertices are not
  /// counted: their regular valence depends on the boundary's corners).
  std::map<int, std::size_t> irregular_by_valence;

  /// A closed, oriented 2-manifold: no boundary, every edge in two quads traversed both ways,
  /// every vertex one fan.
  bool closed_manifold() const {
    return boundary_edges == 0 && nonmanifold_edges == 0 && misoriented_edges == 0 && nonmanifold_vertices == 0;
  }
};

/// Counts what QuadMeshCheck lists.
QuadMeshCheck check_quad_mesh(const QuadMesh& mesh);

}  // namespace arbormesh::quadpatch
