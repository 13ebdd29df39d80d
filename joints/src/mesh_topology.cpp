#include "mesh_topology.h"

#include <algorithm>
#include <cstdint>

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
  // Directed edges, sorted: a -> b is on the boundary when b -> a is not there.
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      directed.push_back(directed_key(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]));
  std::sort(directed.begin(), directed.end());
  // Boundary edge a -> b: next_of[a] = b (the first one, in key order, when a vertex has several).
  std::vector<int> next_of(mesh.positions.size(), -1);
  for (const std::uint64_t key : directed) {
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xFFFFFFFFu);
    if (next_of[at(a)] < 0 && !std::binary_search(directed.begin(), directed.end(), directed_key(b, a)))
      next_of[at(a)] = b;
  }
  std::vector<char> done(mesh.positions.size(), 0);
  std::vector<std::vector<int>> loops;
  for (std::size_t s = 0; s < next_of.size(); ++s) {  // deterministic loop order: by first vertex
    if (next_of[s] < 0 || done[s]) continue;
    std::vector<int> loop;
    int v = static_cast<int>(s);
    while (!done[at(v)]) {
      done[at(v)] = 1;
      loop.push_back(v);
      if (next_of[at(v)] < 0) break;
      v = next_of[at(v)];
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
