#pragma once
/// @file mesh_topology.h
/// Private to joints/: connectivity queries on an indexed triangle mesh (core::SurfaceMesh).

#include <array>
#include <vector>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::joints::detail {

/// The directed edges of a triangle mesh grouped by their first vertex (CSR): edge i of vertex a
/// runs a -> to(i) in face(i), for begin(a) <= i < end(a). Building it is linear in the mesh.
class DirectedEdges {
 public:
  explicit DirectedEdges(const core::SurfaceMesh& mesh);
  int begin(int a) const { return offset_[static_cast<std::size_t>(a)]; }
  int end(int a) const { return offset_[static_cast<std::size_t>(a) + 1]; }
  int to(int i) const { return to_[static_cast<std::size_t>(i)]; }
  int face(int i) const { return face_[static_cast<std::size_t>(i)]; }

 private:
  std::vector<int> offset_, to_, face_;
};

/// For every face and each of its edges (k: from corner k to corner k+1), the face across that
/// edge, or -1 on a boundary. An edge used by more than two faces (non-manifold) or twice in
/// the same direction (inconsistent orientation) counts as a boundary on every use and is
/// reported by `defects`. Construction is linear and cheap; each query looks at the edges of
/// two vertices, so a flood fill over part of a mesh costs only that part. The mesh must stay
/// alive and unchanged while the adjacency is used.
class FaceAdjacency {
 public:
  explicit FaceAdjacency(const core::SurfaceMesh& mesh) : mesh_(mesh), edges_(mesh) {}
  int neighbour(int face, int k) const;
  /// Number of edge uses that are non-manifold or inconsistently oriented (a full pass).
  int defects() const;

 private:
  /// The face across edge k of `face`, or -1; *defect tells whether the edge is non-manifold
  /// or inconsistently oriented.
  int across(int face, int k, bool* defect) const;
  const core::SurfaceMesh& mesh_;
  DirectedEdges edges_;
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
