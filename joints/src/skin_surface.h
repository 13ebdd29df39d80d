#pragma once
/// @file skin_surface.h
/// Private to joints/: the adapter around CGAL Skin_surface_3. The only translation unit that
/// includes the skin surface headers is skin_surface.cpp (they cost about a minute to compile).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "mixed_complex.h"

namespace arbormesh::joints::detail {

/// One input ball of the skin, in the normalised frame of the joint (see skin_joint.cpp).
struct SkinBall {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< the skin of this ball alone is the sphere of this radius
};

/// Two triangulations of the same skin surface, both closed, outward oriented.
struct SkinMeshes {
  core::SurfaceMesh coarse;  ///< CGAL's marching-tetrahedra mesh (no subdivision)
  core::SurfaceMesh fine;    ///< `coarse` subdivided `subdivisions` times, vertices on the skin
  MixedComplex complex;  ///< the exact skin
  /// For every face of `fine`, a cell of `complex` next to it (a start for MixedComplex::locate).
  std::vector<int> fine_cell;
  int attempts = 0;  ///< perturbation rounds used (1 when the first one worked)
  bool by_cgal = false;  ///< built by CGAL's Skin_surface_3 (see SkinMesher)
};

/// Which code builds the triangulated mixed complex and its marching-tetrahedra mesh.
enum class SkinMesher {
  kOwn,   ///< build_skin_complex (skin_complex.h), in double precision; CGAL's for subdivisions
  kCgal,  ///< CGAL's Skin_surface_3 (exact constructions), and its subdivision
};

/// Meshes the skin surface of `balls` with shrink factor `shrink` in (0, 1).
///
/// Weights: CGAL's weighted points carry squared radii, and with grow_balls = true the skin
/// divides every weight by the shrink factor before building the mixed complex; the skin of a
/// single ball of weight w is then the sphere of radius sqrt(w). So each ball is passed with
/// weight radius^2, and the skin is exactly that ball's sphere wherever its mixed cell lies.
///
/// With `SkinMesher::kOwn` and no subdivision, the complex and mesh come from
/// build_skin_complex (the same mesh as CGAL's, to rounding, in a fraction of the time and
/// memory); when that reports a broken result, and for subdivisions, CGAL's skin is used.
///
/// Degenerate layouts (coplanar centres, equal balls evenly spaced on a line or on a circle)
/// make CGAL's subdivision fail an internal assertion (CGAL issue 6147). Every centre is
/// therefore moved by a tiny deterministic offset (1e-7 of the smallest radius on the first
/// attempt, then 1e-5 and 1e-3 when CGAL still throws or returns an invalid mesh).
///
/// @param[in] balls         at least one ball, radii > 0, coordinates of order 1..1e3
/// @param[in] shrink        skin shrink factor s in (0, 1)
/// @param[in] subdivisions  CGAL subdivision steps for `fine` (>= 0; each one x4 triangles)
/// @param[in] mesher        see SkinMesher
/// @param[in] max_bytes     bound on the complex's memory (0: none), see JointOptions::max_memory_mib
/// @throws core::ExternalToolError when every attempt fails; JointWorkLimitError past max_bytes
SkinMeshes mesh_skin_surface(const std::vector<SkinBall>& balls, double shrink, int subdivisions,
                             SkinMesher mesher = SkinMesher::kOwn, double max_bytes = 0.0);

}  // namespace arbormesh::joints::detail
