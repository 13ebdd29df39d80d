#include "arbormesh/skeleton/cloud_skeleton.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"

namespace arbormesh::skeleton {

namespace {

void check_range(const char* name, double value, double low, double high) {
  if (!(value >= low && value <= high))
    throw core::InputError(std::string("cloud skeleton option ") + name + " = " +
                           core::format_number(value) + " is outside [" + core::format_number(low) +
                           ", " + core::format_number(high) + "]");
}

}  // namespace

void validate_cloud_skeleton_options(const CloudSkeletonOptions& o) {
  check_range("neighbours", o.neighbours, 6, 12);
  check_range("bin_fraction", o.bin_fraction, 0.005, 0.05);
  check_range("trunk_sample_fraction", o.trunk_sample_fraction, 0.05, 0.5);
  check_range("sigma_factor", o.sigma_factor, 0.5, 5.0);
  check_range("ground_tolerance", o.ground_tolerance, 0.0, 10.0);
  check_range("ground_window", o.ground_window, 0.1, 1000.0);
  check_range("trunk_slice_low", o.trunk_slice_low, 0.0, 100.0);
  check_range("trunk_slice_high", o.trunk_slice_high, o.trunk_slice_low + 1e-6, 100.0);
  check_range("trunk_min_points", static_cast<double>(o.trunk_min_points), 3, 1e9);
  check_range("trunk_radius_min", o.trunk_radius_min, 0.0, 100.0);
  check_range("trunk_radius_max", o.trunk_radius_max, o.trunk_radius_min, 100.0);
  check_range("max_edge", o.max_edge, 0.0, 1e6);
  check_range("min_cluster_points", static_cast<double>(o.min_cluster_points), 1, 1e6);
  check_range("min_tree_points", static_cast<double>(o.min_tree_points), 1, 1e9);
}

// First version: the whole cloud is one tree with a vertical two-node skeleton from its lowest
// to its highest point. The stages of paper §3 replace it.
CloudSkeleton skeletonize_cloud(const PointCloud& cloud, const CloudSkeletonOptions& options) {
  validate_cloud_skeleton_options(options);
  if (cloud.size() < static_cast<std::size_t>(options.neighbours) + 1)
    throw core::InputError(cloud.path + ": " + std::to_string(cloud.size()) +
                           " points, too few for a skeleton");
  CloudSkeleton out;
  const std::size_t n = cloud.size();
  out.tree_of_point.assign(n, 0);
  out.label_of_point.assign(n, 1);
  out.cluster_of_point.assign(n, 0);
  Eigen::Vector3d lo = cloud.points[0], hi = cloud.points[0], mean = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) {
    if (!p.allFinite()) throw core::InputError(cloud.path + ": a point has a non-finite coordinate");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    mean += p;
  }
  mean /= static_cast<double>(n);
  Tree tree;
  tree.unit = cloud.unit;
  tree.source_file = cloud.path;
  tree.name = "tree 0";
  Node base, top;
  base.position = Eigen::Vector3d(mean.x(), mean.y(), lo.z());
  top.position = Eigen::Vector3d(mean.x(), mean.y(), hi.z());
  base.radius = top.radius = std::max(0.01, 0.01 * (hi.z() - lo.z()));
  top.parent = 0;
  base.children = {1};
  tree.nodes = {base, top};
  tree.root = 0;
  out.trees.push_back(tree);
  CloudTreeSummary s;
  s.position = base.position;
  s.height = hi.z() - lo.z();
  s.trunk_diameter = 2 * base.radius;
  s.points = s.wood_points = n;
  out.summaries.push_back(s);
  out.notes.push_back("placeholder skeleton: a vertical line through the cloud");
  return out;
}

}  // namespace arbormesh::skeleton
