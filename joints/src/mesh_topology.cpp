#include "mesh_topology.h"

#include <algorithm>

namespace arbormesh::joints::detail {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

}  // namespace

DirectedEdges::DirectedEdges(const core::SurfaceMesh& mesh) : offset_(mesh.positions.size() + 1, 0) {
  for (const auto& t : mesh.triangles)
    for (const int v : t) ++offset_[at(v) + 1];
  for (std::size_t v = 0; v + 1 < offset_.size(); ++v) offset_[v + 1] += offset_[v];
  to_.resize(at(offset_.back()));
  face_.resize(to_.size());
  std::vector<int> fill(offset_.begin(), offset_.end() - 1);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t slot = at(fill[at(t[k])]++);
      to_[slot] = t[(k + 1) % 3];
      face_[slot] = static_cast<int>(f);
    }
  }
}

int FaceAdjacency::across(int face, int k, bool* defect) const {
  const auto& t = mesh_.triangles[at(face)];
  const int a = t[at(k)], b = t[at((k + 1) % 3)];
  int opposite = -1, uses = 0;
  for (int i = edges_.begin(b); i < edges_.end(b); ++i)
    if (edges_.to(i) == a && edges_.face(i) != face) opposite = edges_.face(i), ++uses;
  bool same = false;  // another face with a -> b: inconsistently oriented
  for (int i = edges_.begin(a); i < edges_.end(a) && !same; ++i) same = edges_.to(i) == b && edges_.face(i) != face;
  *defect = same || uses > 1;
  return *defect ? -1 : opposite;
}

int FaceAdjacency::neighbour(int face, int k) const {
  bool defect = false;
  return across(face, k, &defect);
}

int FaceAdjacency::defects() const {
  int count = 0;
  for (std::size_t f = 0; f < mesh_.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      bool defect = false;
      across(static_cast<int>(f), k, &defect);
      count += defect ? 1 : 0;
    }
  return count;
}

std::vector<std::vector<int>> boundary_loops(const core::SurfaceMesh& mesh) {
  // a -> b is on the boundary when b -> a is not there. next_of[a] = b, the smallest such b
  // when a vertex has several.
  const DirectedEdges edges(mesh);
  std::vector<int> next_of(mesh.positions.size(), -1);
  for (std::size_t va = 0; va < mesh.positions.size(); ++va) {
    const int a = static_cast<int>(va);
    for (int i = edges.begin(a); i < edges.end(a); ++i) {
      const int b = edges.to(i);
      if (next_of[va] >= 0 && next_of[va] <= b) continue;
      bool paired = false;
      for (int j = edges.begin(b); j < edges.end(b) && !paired; ++j) paired = edges.to(j) == a;
      if (!paired) next_of[va] = b;
    }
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
