#pragma once
/// @file skin_complex.h
/// Private to joints/: the triangulated mixed complex of a skin surface built in double
/// precision (skin_complex.cpp), and the skin's marching-tetrahedra mesh on it. The regular
/// triangulation comes from CGAL (exact predicates, inexact constructions); everything built on
/// it is plain arithmetic, so a merged joint of a thousand balls costs megabytes where CGAL's
/// Skin_surface_3, whose mixed complex carries exact-construction numbers, costs hundreds.

#include <Eigen/Core>
#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "mixed_complex.h"

namespace arbormesh::joints::detail {

/// A ball of the skin as the regular triangulation sees it: a centre and a weight (the squared
/// radius divided by the shrink factor: the balls are grown so that the skin of one ball alone
/// is its sphere).
struct GrownBall {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double weight = 0.0;
};

/// The skin's marching-tetrahedra mesh and the complex it was cut from.
struct SkinComplexMesh {
  core::SurfaceMesh mesh;  ///< closed, consistently oriented (either way), not yet canonical
  std::vector<int> face_cell;  ///< per face, the complex cell it was cut from
  MixedComplex complex;
  std::size_t regular_cells = 0;  ///< finite cells of the regular triangulation of the balls
};

/// Memory of the triangulated mixed complex while it is built, per cell: its corners' ids,
/// positions, neighbours and quadric index, and the face table that joins them.
inline constexpr double kComplexBytesPerCell = 200.0;
/// Triangulated mixed complex cells per cell of the regular triangulation (measured on the 182
/// complexes of mappleT_F_0's joints: 71 to 90, median 77; the estimate before building uses the
/// upper end).
inline constexpr double kComplexCellsPerRegularCell = 90.0;
/// CGAL's Skin_surface_3 complex against this one's, per cell (exact constructions, handles,
/// std::map keys).
inline constexpr double kCgalMemoryFactor = 8.0;

/// The bytes the complex of `regular_cells` regular cells is expected to take.
inline double estimated_complex_bytes(std::size_t regular_cells) {
  return static_cast<double>(regular_cells) * kComplexCellsPerRegularCell * kComplexBytesPerCell;
}

/// Builds the mixed complex of `balls` at shrink factor `shrink` in (0, 1) and cuts the skin
/// out of it. The mixed cell of each simplex X of the regular triangulation,
/// (1 - s) delta_X + s nu_X, is triangulated by the flags of simplices through X and the
/// staircase triangulation of the product of the two chains, at the anchors: the point of each
/// Delaunay simplex, and of each bounded Voronoi face, nearest the simplex's orthocentre (the
/// orthocentre of one of its faces, or of one of its cofaces); cells whose corners collapse
/// onto one anchor are left out. Each cell carries the quadric of its mixed cell; the surface
/// crosses a cell edge where the skin function changes sign at its ends, at the root of the
/// cell's quadric there.
///
/// `max_bytes` bounds the memory (0: no bound): the complex is estimated from the regular
/// triangulation before it is built (estimated_complex_bytes), and its cells are counted while
/// it is.
///
/// @return false when rounding broke the result (a cell not positively oriented, a face in
///         more than two cells, an open or non-finite mesh: nearly degenerate layouts); the
///         caller perturbs the balls more, or falls back to CGAL's skin
/// @throws JointWorkLimitError (skin_joint.h) past `max_bytes`, saying how far
bool build_skin_complex(const std::vector<GrownBall>& balls, double shrink, SkinComplexMesh& out,
                        double max_bytes = 0.0);

/// The finite cells of the regular triangulation of `balls` (for the estimate above).
std::size_t count_regular_cells(const std::vector<GrownBall>& balls);

}  // namespace arbormesh::joints::detail
