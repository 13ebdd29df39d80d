#pragma once
/// @file quality.h
/// Element quality of a tetrahedral mesh, for reports and tests: dihedral angles and the
/// radius-edge ratio (circumradius / shortest edge; 0.612 for the regular tetrahedron).

#include <cstddef>
#include <vector>

#include "arbormesh/core/tet_mesh.h"

namespace arbormesh::volume {

struct QualityReport {
  std::size_t tets = 0;
  double min_dihedral_deg = 0.0, max_dihedral_deg = 0.0;
  /// Percentiles of each tet's smallest dihedral angle: 1%, 5%, 50%.
  double dihedral_p01 = 0.0, dihedral_p05 = 0.0, dihedral_p50 = 0.0;
  double max_radius_edge = 0.0;
  /// Percentiles of the radius-edge ratio: 50%, 95%, 99%.
  double radius_edge_p50 = 0.0, radius_edge_p95 = 0.0, radius_edge_p99 = 0.0;
  std::size_t below_5deg = 0;  ///< tets with a dihedral angle under 5 degrees
  std::vector<std::size_t> tets_per_tag;  ///< index = tet tag (piece)
};

/// Smallest and largest dihedral angle of tet t, degrees.
void dihedral_range_deg(const core::TetMesh& mesh, std::size_t t, double& min_deg, double& max_deg);

/// Circumradius over shortest edge of tet t (infinite for a flat tet).
double radius_edge_ratio(const core::TetMesh& mesh, std::size_t t);

QualityReport measure_quality(const core::TetMesh& mesh);

}  // namespace arbormesh::volume
