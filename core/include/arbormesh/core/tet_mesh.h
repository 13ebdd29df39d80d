#pragma once
/// @file tet_mesh.h
/// The exchange type for tetrahedral meshes.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace arbormesh::core {

/// Linear tetrahedra, positively oriented: (p1 - p0) . ((p2 - p0) x (p3 - p0)) > 0.
struct TetMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 4>> tets;
  std::vector<int> tet_tags;  ///< one per tet (piece id)
  /// Boundary triangles (outward), with a tag each (see the producer for the meaning).
  std::vector<std::array<int, 3>> boundary;
  std::vector<int> boundary_tags;
};

/// Signed volume of tet t (positive when correctly oriented).
inline double tet_volume(const TetMesh& m, std::size_t t) {
  const auto& e = m.tets[t];
  const Eigen::Vector3d a = m.positions[e[1]] - m.positions[e[0]];
  const Eigen::Vector3d b = m.positions[e[2]] - m.positions[e[0]];
  const Eigen::Vector3d c = m.positions[e[3]] - m.positions[e[0]];
  return a.dot(b.cross(c)) / 6.0;
}

}  // namespace arbormesh::core
