#pragma once
/// @file mesh_topology.h
/// Private to joints/: connectivity queries on an indexed triangle mesh (core::SurfaceMesh).

#include <array>
#include <vector>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::joints::detail {

/// For every face and each of its edges (k: from corner k to corner k+1), the face across that
/// edge, or -1 on a boundary. An edge used by more than two faces (non-manifold) or twice in
/// the same direction (inconsistent orientation) counts as a boundary on every use and is
/// reported by `defects`.
class FaceAdjacency {
 public:
  explicit FaceAdjacency(const core::SurfaceMesh& mesh);
  int neighbour(int face, int k) const { return across_[static_cast<std::size_t>(face)][static_cast<std::size_t>(k)]; }
  /// Number of edge uses that are non-manifold or inconsistently oriented.
  int defects() const { return defects_; }

 private:
  std::vector<std::array<int, 3>> across_;
  int defects_ = 0;
};

/// Boundary loops (directed edges without an opposite edge), each as vertex indices in the
/// direction of its faces. Assumes every boundary vertex is on exactly one boundary loop.
std::vector<std::vector<int>> boundary_loops(const core::SurfaceMesh& mesh);

/// Component index of every face (edge-connected), and the number of components.
std::vector<int> face_components(const core::SurfaceMesh& mesh, int* count);

/// Drops vertices no triangle uses and renumbers; `old_to_new` (optional) receives the map
/// (-1 for dropped vertices).
void remove_unused_vertices(core::SurfaceMesh& mesh, std::vector<int>* old_to_new = nullptr);

}  // namespace arbormesh::joints::detail
