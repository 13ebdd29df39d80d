#pragma once
/// @file geodesic.h
/// Private to quadpatch/: geodesic distances on a triangle mesh by Dijkstra on its edge graph
/// (edge lengths; the joint skins' meshes are fine enough against the patch sizes that the
/// graph metric's zigzag, at most a few per cent, does not change which regions touch).

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::quadpatch::detail {

/// The edge graph of a triangle mesh: per vertex, its neighbours and the edge lengths.
struct EdgeGraph {
  std::vector<std::vector<int>> neighbours;
  std::vector<std::vector<double>> lengths;
  explicit EdgeGraph(const core::SurfaceMesh& mesh);
};

/// Multi-source Dijkstra: per vertex, the distance to the nearest source and its index in
/// `sources` (the discrete geodesic Voronoi regions); -1 for vertices no source reaches. Ties
/// go to the lower source index, so the result is deterministic.
struct VoronoiRegions {
  std::vector<double> distance;
  std::vector<int> label;
};
VoronoiRegions geodesic_voronoi(const EdgeGraph& graph, const std::vector<int>& sources);

/// The shortest path from vertex `from` to vertex `to` through vertices `allowed` accepts
/// (from and to always are), as a vertex list from `from` to `to`; empty when there is none.
std::vector<int> shortest_path(const EdgeGraph& graph, int from, int to, const std::function<bool(int)>& allowed);

}  // namespace arbormesh::quadpatch::detail
