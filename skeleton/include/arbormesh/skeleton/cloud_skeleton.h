#pragma once
/// @file cloud_skeleton.h
/// From a laser scan to skeletons (paper §3): tree isolation, trunk sampling (§3.1), wood/leaf
/// classification (§3.2) and branch connectivity (§3.3), one skeleton::Tree per tree found.
/// The stages live in src/cloud_isolation.cpp, src/cloud_trunk_sampling.cpp,
/// src/cloud_classification.cpp and src/cloud_connectivity.cpp; src/cloud_graph.h holds the
/// neighbour graph (nanoflann k-d tree, Boost.Graph) they share.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "arbormesh/skeleton/point_cloud.h"
#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton {

/// Parameters of skeletonize_cloud(). Lengths are in the cloud's unit (metres for the limits'
/// defaults; a cloud in another unit should be scaled, or these set, accordingly).
struct CloudSkeletonOptions {
  /// k of the k-nearest-neighbour graph every stage uses (paper §3.2: "typically a small
  /// number between 6 to 12"), 6..12.
  int neighbours = 8;
  /// Width of the distance-to-root bins of §3.3 as a fraction of the tree's height, 0.005..0.05
  /// (the paper: 1-2%).
  double bin_fraction = 0.015;
  /// Share of the tree's height, above its base, sampled for intensity and sparsity (§3.1),
  /// 0.05..0.5. Samples are weighted 1 at the base falling linearly to 0 at the top of it.
  double trunk_sample_fraction = 0.2;
  /// Multiple of the trunk sample's standard deviation at which the limits sit (the paper: 2).
  double sigma_factor = 2.0;
  /// Ground: points lower than ground_tolerance above the local ground level are ground and
  /// dropped. The ground level on a grid of ground_window / 20 cells is the lowest of (a
  /// cell's lowest point + ground_slope x the distance to it) over the cells within
  /// ground_window / 2: the ground under a crown is the ground beside it, where the terrain
  /// may rise by ground_slope (unit per unit).
  double ground_tolerance = 0.15;
  double ground_window = 20.0;
  double ground_slope = 0.2;
  /// The horizontal slice above the ground where trunks are looked for (isolation), and where
  /// CloudTreeSummary::trunk_diameter is measured (its middle: 1.3 m, breast height, by
  /// default).
  double trunk_slice_low = 1.0;
  double trunk_slice_high = 1.6;
  /// A trunk cluster in the slice needs this many points and a fitted circle radius in
  /// [trunk_radius_min, trunk_radius_max].
  std::size_t trunk_min_points = 20;
  double trunk_radius_min = 0.01;
  double trunk_radius_max = 2.0;
  /// Longest neighbour-graph edge, absolute (0 = automatic: 8 x the median of the points' mean
  /// distance to their k nearest neighbours). Points linked to no trunk through such edges are dropped as noise.
  double max_edge = 0.0;
  /// Clusters of fewer points are dropped as outliers (§3.2: 3) or, in §3.3, merged into the
  /// cluster below them.
  std::size_t min_cluster_points = 3;
  /// §3.2's shortest paths to the root weigh an edge into a point not yet classified as wood
  /// by this factor, 1..100 (1: plain lengths), so that paths keep to the wood found before.
  double path_leaf_penalty = 3.0;
  /// Trees with fewer wood points than this are not skeletonized (a note says so).
  std::size_t min_tree_points = 50;
};

/// What skeletonize_cloud() found for one tree, in the cloud's local coordinates.
struct CloudTreeSummary {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< trunk centre at the ground
  double height = 0.0;           ///< highest point above the ground, cloud unit
  /// Of the skeleton's trunk (the thickest child at each node) at the middle of the trunk
  /// slice above the ground (1.3 m by default), or of the circle fitted to the slice where the
  /// skeleton does not reach that height; cloud unit.
  double trunk_diameter = 0.0;
  std::size_t points = 0;        ///< points given to the tree
  std::size_t wood_points = 0;   ///< of which classified as wood
  /// §3.1 limits from the trunk sample: its intensity range mean -/+ sigma_factor σ (NaN when
  /// not used) and its sparsity limit, mean + sigma_factor σ of the mean distance to the k
  /// nearest neighbours, cloud unit (also the neighbourhood distance limit of §3.2's growth).
  double intensity_low = 0.0, intensity_high = 0.0;
  double sparsity_limit = 0.0;
  bool used_intensity = false;   ///< false: sparsity alone (no or constant intensity)
};

/// The skeletons of a scan and the labels of its points.
struct CloudSkeleton {
  /// One per tree found, ordered by position (x, then y); trees[i].unit is the cloud's unit,
  /// source_file its path, name "tree i"; positions in the cloud's local origin (its warnings
  /// say which file coordinates that is). Node attribute "points": the node's cluster size.
  std::vector<Tree> trees;
  std::vector<CloudTreeSummary> summaries;  ///< one per tree, same order
  /// One entry per cloud point: its tree (index into trees), its label (1 wood, 0 leaf) and its
  /// cluster (the node of trees[tree] it made, §3.3); -1 = none (ground, dropped, or a leaf).
  std::vector<int> tree_of_point, label_of_point, cluster_of_point;
  std::size_t ground_points = 0;   ///< dropped as ground
  std::size_t dropped_points = 0;  ///< dropped otherwise (reachable from no trunk, outliers)
  /// What was done: the limits used per tree (§3.1), what was dropped and why.
  std::vector<std::string> notes;
  /// Seconds per stage, in order (neighbours, isolation, sampling, classification,
  /// connectivity).
  std::vector<std::pair<std::string, double>> stage_seconds;
};

/// Checks `options` against the ranges documented on CloudSkeletonOptions.
/// @throws core::InputError naming the first bad option and its allowed range
void validate_cloud_skeleton_options(const CloudSkeletonOptions& options);

/// Finds the trees of `cloud` and a skeleton for each (paper §3). Deterministic: the same cloud
/// and options give the same result, whatever the number of threads.
/// @param[in] cloud    points in a local origin (PointCloud), intensity optional
/// @param[in] options  see CloudSkeletonOptions
/// @return the trees (possibly none: notes say why) and per-point labels
/// @throws core::InputError when options are out of range or the cloud has fewer than
///         neighbours + 1 points or non-finite coordinates
CloudSkeleton skeletonize_cloud(const PointCloud& cloud, const CloudSkeletonOptions& options = {});

}  // namespace arbormesh::skeleton
