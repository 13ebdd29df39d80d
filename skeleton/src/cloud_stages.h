#pragma once
/// @file cloud_stages.h
/// The stages of skeletonize_cloud() (paper §3), private to skeleton/: tree isolation
/// (cloud_isolation.cpp), trunk sampling §3.1 (cloud_trunk_sampling.cpp), classification §3.2
/// (cloud_classification.cpp) and connectivity §3.3 (cloud_connectivity.cpp).

#include <string>
#include <vector>

#include "arbormesh/skeleton/cloud_skeleton.h"
#include "cloud_graph.h"

namespace arbormesh::skeleton::cloud {

/// A trunk found in the slice above the ground: its fitted circle and the ground under it.
struct Trunk {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double ground_z = 0.0;
};

/// The result of tree isolation, per cloud point and per trunk (ordered by x, then y).
struct Isolation {
  std::vector<float> height;       ///< above the local ground
  std::vector<int> tree_of_point;  ///< trunk index, -1 for ground or dropped
  std::vector<Trunk> trunks;
  std::size_t ground_points = 0, dropped_points = 0;
};

/// Ground, trunks in the slice, every point to the trunk it is nearest to along the neighbour
/// graph (multi-source Dijkstra); points reachable from no trunk are dropped.
Isolation isolate_trees(const PointCloud& cloud, const NeighbourGraph& graph, const CloudSkeletonOptions& options,
                        std::vector<std::string>& notes);

/// One isolated tree: its points as a subgraph, its base and the points the paths end at.
struct TreePoints {
  SubGraph sub;
  std::vector<Index> root_points;  ///< local indices: the lowest band of the trunk
  double base_height = 0.0;        ///< lowest point near the trunk axis, above the ground
  double height = 0.0;             ///< highest point above the base
  double bin_width = 0.0;          ///< §3.3 bin: bin_fraction x height
};
TreePoints gather_tree(const Isolation& isolation, int tree, const PointCloud& cloud,
                       const CloudSkeletonOptions& options);

/// §3.1: limits from the trunk sample (lowest trunk_sample_fraction of the tree, near the
/// trunk axis, weighted towards the base).
struct TrunkLimits {
  double intensity_low = 0.0, intensity_high = 0.0;
  double sparsity_limit = 0.0;  ///< largest mean distance to the k nearest neighbours on wood
  bool used_intensity = false;
};
TrunkLimits sample_trunk(const PointCloud& cloud, const NeighbourGraph& graph, const Isolation& isolation,
                         const TreePoints& tree, const Trunk& trunk, const CloudSkeletonOptions& options);

/// §3.2: 1 per local point on wood, 0 on leaves.
std::vector<char> classify_wood(const PointCloud& cloud, const NeighbourGraph& graph, const TreePoints& tree,
                                const TrunkLimits& limits, const CloudSkeletonOptions& options,
                                std::vector<std::string>& notes);

/// §3.3: the skeleton of the wood points; cluster (node index) per local point, -1 off wood.
Tree connect_clusters(const PointCloud& cloud, const NeighbourGraph& graph, const TreePoints& tree,
                      const std::vector<char>& wood, const CloudSkeletonOptions& options,
                      std::vector<int>& cluster_of_local);

}  // namespace arbormesh::skeleton::cloud
