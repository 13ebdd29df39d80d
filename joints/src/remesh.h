#pragma once
/// @file remesh.h
/// Private to joints/: graded isotropic remeshing with fixed boundary rings.
///
/// CGAL 5.5's isotropic_remeshing only takes a uniform target length, so this is the same
/// scheme [Botsch & Kobbelt, "A remeshing approach to multiresolution modeling", SGP 2004] with
/// a size field: split edges longer than 4/3 h, collapse edges shorter than 4/5 h, flip towards
/// valence 6 (4 on the boundary), flip to improve the smallest angle, relax tangentially with
/// density weights 1/h^2 and project back onto the surface (SkinProjector). h is interpolated
/// from the reference's vertices at the projected point. Vertices marked fixed (the port rings) never
/// move and are never removed; boundary edges are never split or collapsed, so every boundary
/// loop keeps exactly its vertices.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "opening.h"
#include "mixed_complex.h"

namespace arbormesh::joints::detail {

/// Projection onto the collared skin: the exact closest point on the reference mesh (a
/// TriangleBvh, closest_point.h), with the normal of the exact skin there (the mixed cell's
/// quadric gradient), then moved by the collar of the port whose zone it lies in (collar
/// points are first pulled back through the collar, so the closest point is searched on the
/// plain skin).
class SkinProjector {
 public:
  /// All arguments must outlive the projector. `face_cell` and `face_zone` have one entry per
  /// reference face, `sizes` one per reference vertex.
  SkinProjector(const core::SurfaceMesh& reference, const MixedComplex& skin, const std::vector<int>& face_cell,
                const std::vector<int>& face_zone, const std::vector<Collar>& collars,
                const std::vector<double>& sizes);
  ~SkinProjector();
  SkinProjector(const SkinProjector&) = delete;
  SkinProjector& operator=(const SkinProjector&) = delete;

  struct Hit {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    double size = 0.0;  ///< target edge length there
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, outward (of the plain skin)
    int face = -1;  ///< reference face found: a hint for the next projection nearby
  };
  /// @param[in] hint  a reference face near x (from an earlier Hit), or -1 to search globally
  Hit project(const Eigen::Vector3d& x, int hint = -1) const;
  /// project(x[i], hints[i]) for every i, in the order of a Morton curve through the
  /// reference's bounding box: consecutive searches then mostly touch the same tree nodes,
  /// faces and cells, which are in memory already. The same results as one call each.
  std::vector<Hit> project_all(const std::vector<Eigen::Vector3d>& x, const std::vector<int>& hints) const;
  /// The point of the true surface near x: project(x), then Newton steps from there onto the
  /// exact skin (its mixed cell's quadric), moved by the collar of its zone. The remesher uses
  /// project() (see there); this is for the finished surface: its vertices and the mid-edge
  /// nodes of second-order elements. When the steps do not settle on the skin within the
  /// local target edge length of x (a point between two sheets of a quadric), returns
  /// project(x) and sets *exact to false.
  Hit project_exact(const Eigen::Vector3d& x, int hint = -1, bool* exact = nullptr) const;
  /// Hints for projecting the vertices of `mesh`: for each vertex that is the reference vertex
  /// of the same index (the same position), a reference face around it, -1 for the others.
  /// Such a vertex is its own closest point, and with the hint its search ends at once.
  std::vector<int> vertex_hints(const core::SurfaceMesh& mesh) const;
  /// Whether project(x, hint) is x itself: x is a corner of reference face `hint`, outside
  /// the collar zones (a vertex with a hint from vertex_hints, most often).
  bool is_own_projection(const Eigen::Vector3d& x, int hint) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Two neighbouring faces whose normals turn by more than this (radians: 120 degrees) are
/// folded onto each other: no smooth skin turns that sharply between two faces, and TetGen can
/// only put a flat tetrahedron into such a crease. The remesher repairs such folds on its own
/// surface (repair_folds); snapping its vertices onto the exact skin can make new ones where
/// the reference was coarse, and those vertices go back (skin_joint.cpp).
inline constexpr double kFoldTurn = 2.0 * 3.14159265358979323846 / 3.0;

struct RemeshStats {
  int splits = 0;
  int collapses = 0;
  int flips = 0;
};

/// @param[in] initial          open triangle mesh, consistently oriented, manifold
/// @param[in] fixed            one flag per `initial` vertex; boundary vertices must be fixed
/// @param[in] surface          the surface to stay on, with the size field
/// @param[in] iterations       rounds of split/collapse/flip/relax (>= 1)
/// @param[in] max_faces        face budget: splitting beyond it throws (a diverging run)
/// @param[out] origin          for each output vertex, its index in `initial` if it was fixed,
///                             else -1
/// @param[out] stats           optional counters
/// @param[in] hints            optional: for each `initial` vertex a reference face near it
///                             (SkinProjector::Hit::face) or -1; only bounds the first search
/// @throws core::MeshingError when `initial` is not a manifold triangle mesh or the face
///         budget is exceeded
core::SurfaceMesh remesh_graded(const core::SurfaceMesh& initial, const std::vector<char>& fixed,
                                const SkinProjector& surface, int iterations, std::size_t max_faces,
                                std::vector<int>* origin, RemeshStats* stats = nullptr,
                                const std::vector<int>* hints = nullptr);

}  // namespace arbormesh::joints::detail
