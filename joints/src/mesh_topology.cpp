#include "mesh_topology.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace arbormesh::joints::detail {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

std::uint64_t directed_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace

FaceAdjacency::FaceAdjacency(const core::SurfaceMesh& mesh) {
  const std::size_t nf = mesh.triangles.size();
  across_.assign(nf, {-1, -1, -1});
  // Faces around each vertex (CSR), then each edge a->b looks for faces around a holding b.
  std::vector<int> offset(mesh.positions.size() + 1, 0);
  for (const auto& t : mesh.triangles)
    for (const int v : t) ++offset[at(v) + 1];
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) offset[v + 1] += offset[v];
  std::vector<int> faces(at(offset.back()));
  std::vector<int> fill(offset.begin(), offset.end() - 1);
  for (std::size_t f = 0; f < nf; ++f)
    for (const int v : mesh.triangles[f]) faces[at(fill[at(v)]++)] = static_cast<int>(f);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      int opposite = -1, same = 0, uses = 0;
      for (int i = offset[at(a)]; i < offset[at(a) + 1]; ++i) {
        const int g = faces[at(i)];
        if (g == static_cast<int>(f)) continue;
        const auto& u = mesh.triangles[at(g)];
        for (int j = 0; j < 3; ++j) {
          const int c = u[static_cast<std::size_t>(j)], d = u[static_cast<std::size_t>((j + 1) % 3)];
          if (c == b && d == a) opposite = g, ++uses;
          if (c == a && d == b) ++same;
        }
      }
      if (same > 0 || uses > 1) {
        ++defects_;  // non-manifold or inconsistently oriented: treat as a boundary
        continue;
      }
      across_[f][static_cast<std::size_t>(k)] = opposite;
    }
  }
}

std::vector<std::vector<int>> boundary_loops(const core::SurfaceMesh& mesh) {
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) directed.emplace(directed_key(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]), 1);
  // Boundary edge a -> b (no b -> a): next_of[a] = b.
  std::unordered_map<int, int> next_of;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)];
      const int b = t[static_cast<std::size_t>((k + 1) % 3)];
      if (directed.find(directed_key(b, a)) == directed.end()) next_of.emplace(a, b);
    }
  std::vector<int> starts;
  starts.reserve(next_of.size());
  for (const auto& [a, b] : next_of) starts.push_back(a);
  std::sort(starts.begin(), starts.end());  // deterministic loop order
  std::unordered_map<int, char> done;
  std::vector<std::vector<int>> loops;
  for (const int s : starts) {
    if (done.count(s)) continue;
    std::vector<int> loop;
    int v = s;
    while (!done.count(v)) {
      done.emplace(v, 1);
      loop.push_back(v);
      const auto it = next_of.find(v);
      if (it == next_of.end()) break;
      v = it->second;
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<int> face_components(const core::SurfaceMesh& mesh, int* count) {
  const FaceAdjacency adj(mesh);
  std::vector<int> comp(mesh.triangles.size(), -1);
  int c = 0;
  for (std::size_t f0 = 0; f0 < mesh.triangles.size(); ++f0) {
    if (comp[f0] >= 0) continue;
    std::vector<int> stack{static_cast<int>(f0)};
    comp[f0] = c;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int k = 0; k < 3; ++k) {
        const int g = adj.neighbour(f, k);
        if (g >= 0 && comp[at(g)] < 0) {
          comp[at(g)] = c;
          stack.push_back(g);
        }
      }
    }
    ++c;
  }
  if (count) *count = c;
  return comp;
}

void remove_unused_vertices(core::SurfaceMesh& mesh, std::vector<int>* old_to_new) {
  std::vector<int> map(mesh.positions.size(), -1);
  for (const auto& t : mesh.triangles)
    for (const int v : t) map[at(v)] = 0;
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(mesh.positions.size());
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] == 0) {
      map[v] = static_cast<int>(kept.size());
      kept.push_back(mesh.positions[v]);
    }
  for (auto& t : mesh.triangles)
    for (int& v : t) v = map[at(v)];
  mesh.positions = std::move(kept);
  if (old_to_new) *old_to_new = std::move(map);
}

}  // namespace arbormesh::joints::detail
