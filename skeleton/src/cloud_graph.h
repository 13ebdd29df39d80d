#pragma once
/// @file cloud_graph.h
/// The neighbour graph the cloud stages share (private to skeleton/): each point's k nearest
/// neighbours from a nanoflann k-d tree, symmetrized into a compressed adjacency, and the two
/// graph algorithms run on parts of it (Boost.Graph's Dijkstra, Boost's disjoint sets).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace arbormesh::skeleton::cloud {

using Index = std::uint32_t;
constexpr Index kNone = std::numeric_limits<Index>::max();

/// k-nearest-neighbour graph of a point set, symmetric (j is i's neighbour or i is j's), edges
/// longer than max_edge left out.
struct NeighbourGraph {
  std::vector<Index> offsets;  ///< n + 1; the neighbours of i are [offsets[i], offsets[i+1])
  std::vector<Index> targets;
  std::vector<float> lengths;
  /// Mean distance to the k nearest neighbours (not counting the point itself), per point:
  /// the neighbourhood sparsity of paper §3.1.
  std::vector<float> sparsity;
  double max_edge = 0.0;  ///< the limit used

  std::size_t size() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

/// Builds the graph. max_edge <= 0: 8 x the median sparsity.
NeighbourGraph build_neighbour_graph(const std::vector<Eigen::Vector3d>& points, int k,
                                     double max_edge);

/// A subset of the points as a graph of its own: local vertex v is global point `global[v]`.
struct SubGraph {
  std::vector<Index> global;
  std::vector<Index> local_of;  ///< per global point: its local index or kNone
};

/// The points `keep(i)` selects, in increasing global order.
SubGraph select_points(std::size_t n, const std::function<bool(Index)>& keep);

/// Shortest paths over the edges of `graph` between points of `sub`, from several sources
/// (local indices) at distance 0. Edge weight = length x weight_factor(target local index).
/// Unreached vertices get distance +inf and predecessor kNone; sources predecessor kNone.
struct ShortestPaths {
  std::vector<double> distance;
  std::vector<Index> predecessor;
};
ShortestPaths shortest_paths(const NeighbourGraph& graph, const SubGraph& sub,
                             const std::vector<Index>& sources,
                             const std::function<double(Index)>& weight_factor = nullptr);

/// The vertices in order of distance (ties by index): every vertex after its predecessor.
std::vector<Index> order_by_distance(const ShortestPaths& paths);

/// Connected components of the local vertices with `member(v)`, over the edges (u, v) of
/// `graph` with both ends members and `link(u, v, length)` true (null: every edge). Returns a
/// component id per local vertex (-1 for non-members), numbered in order of their lowest vertex.
std::vector<int> components(const NeighbourGraph& graph, const SubGraph& sub,
                            const std::function<bool(Index)>& member,
                            const std::function<bool(Index, Index, float)>& link = nullptr,
                            int* count = nullptr);

/// Circle fitted to 2-d points by algebraic least squares (Kasa). ok = false when degenerate.
struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double mean_residual = 0.0;  ///< mean | |p - centre| - radius |
  bool ok = false;
};
Circle fit_circle(const std::vector<Eigen::Vector2d>& points);

}  // namespace arbormesh::skeleton::cloud
