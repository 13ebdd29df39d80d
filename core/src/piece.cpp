#include "arbormesh/core/piece.h"

#include <cstring>

namespace arbormesh::core {

const char* piece_kind_name(PieceKind kind) {
  switch (kind) {
    case PieceKind::trunk: return "trunk";
    case PieceKind::branch: return "branch";
    case PieceKind::joint: return "joint";
  }
  return "piece";
}

bool rings_match_exactly(const SurfaceMesh& surface, const std::vector<std::vector<Eigen::Vector3d>>& rings,
                         const std::vector<std::vector<int>>& ring_vertices) {
  if (rings.size() != ring_vertices.size()) return false;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    if (rings[r].size() != ring_vertices[r].size()) return false;
    for (std::size_t k = 0; k < rings[r].size(); ++k) {
      const int v = ring_vertices[r][k];
      if (v < 0 || static_cast<std::size_t>(v) >= surface.positions.size()) return false;
      // Bit for bit: the port contract allows no tolerance.
      if (std::memcmp(surface.positions[static_cast<std::size_t>(v)].data(), rings[r][k].data(), 3 * sizeof(double)) != 0)
        return false;
    }
  }
  return true;
}

}  // namespace arbormesh::core
