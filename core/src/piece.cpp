#include "arbormesh/core/piece.h"

#include <cstring>
#include <unordered_map>

namespace arbormesh::core {

const char* piece_kind_name(PieceKind kind) {
  switch (kind) {
    case PieceKind::trunk: return "trunk";
    case PieceKind::branch: return "branch";
    case PieceKind::joint: return "joint";
  }
  return "piece";
}

namespace {
struct ExactKey {
  std::uint64_t bits[3];
  bool operator==(const ExactKey& o) const { return std::memcmp(bits, o.bits, sizeof bits) == 0; }
};
struct ExactHash {
  std::size_t operator()(const ExactKey& k) const {
    return std::hash<std::uint64_t>()(k.bits[0] * 0x9E3779B97F4A7C15ull ^ k.bits[1] * 0xC2B2AE3D27D4EB4Full ^ k.bits[2]);
  }
};
ExactKey key_of(const Eigen::Vector3d& p) {
  ExactKey k;
  for (int i = 0; i < 3; ++i) std::memcpy(&k.bits[i], &p[i], sizeof(double));
  return k;
}
}  // namespace

bool find_ring_vertices(const SurfaceMesh& surface, const std::vector<std::vector<Eigen::Vector3d>>& rings,
                        std::vector<std::vector<int>>& ring_vertices) {
  std::unordered_map<ExactKey, int, ExactHash> wanted;
  for (const auto& ring : rings)
    for (const auto& p : ring) wanted.emplace(key_of(p), -1);
  for (std::size_t v = 0; v < surface.positions.size(); ++v) {
    const auto it = wanted.find(key_of(surface.positions[v]));
    if (it == wanted.end()) continue;
    if (it->second >= 0) return false;  // the same point twice in one piece
    it->second = static_cast<int>(v);
  }
  ring_vertices.assign(rings.size(), {});
  for (std::size_t r = 0; r < rings.size(); ++r)
    for (const auto& p : rings[r]) {
      const int v = wanted.at(key_of(p));
      if (v < 0) return false;
      ring_vertices[r].push_back(v);
    }
  return true;
}

}  // namespace arbormesh::core
