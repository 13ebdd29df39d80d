#include "arbormesh/skeleton/cloud_skeleton.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "cloud_stages.h"

namespace arbormesh::skeleton {

namespace {

void check_range(const char* name, double value, double low, double high) {
  if (!(value >= low && value <= high))
    throw core::InputError(std::string("cloud skeleton option ") + name + " = " +
                           core::format_number(value) + " is outside [" + core::format_number(low) +
                           ", " + core::format_number(high) + "]");
}

// Adds the seconds since the previous lap to a list of stages.
class StageClock {
 public:
  explicit StageClock(std::vector<std::pair<std::string, double>>& out) : out_(out) {}
  void lap(const std::string& stage) {
    out_.emplace_back(stage, since(start_));
    start_ = std::chrono::steady_clock::now();
  }
  static double since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  }

 private:
  std::vector<std::pair<std::string, double>>& out_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Diameter of the skeleton's trunk (from the root, the thickest child at each node) where it
// crosses height z; 0 when it does not reach it.
double trunk_diameter_at(const Tree& tree, double z) {
  for (int i = tree.root; i >= 0;) {
    const Node& node = tree.nodes[static_cast<std::size_t>(i)];
    int next = -1;
    for (int c : node.children)
      if (next < 0 || tree.nodes[static_cast<std::size_t>(c)].radius > tree.nodes[static_cast<std::size_t>(next)].radius)
        next = c;
    if (next < 0) break;
    const Node& up = tree.nodes[static_cast<std::size_t>(next)];
    if ((node.position.z() - z) * (up.position.z() - z) <= 0 && up.position.z() != node.position.z()) {
      const double t = (z - node.position.z()) / (up.position.z() - node.position.z());
      return 2 * (node.radius + t * (up.radius - node.radius));
    }
    i = next;
  }
  return 0.0;
}

}  // namespace

void validate_cloud_skeleton_options(const CloudSkeletonOptions& o) {
  check_range("neighbours", o.neighbours, 6, 12);
  check_range("bin_fraction", o.bin_fraction, 0.005, 0.05);
  check_range("trunk_sample_fraction", o.trunk_sample_fraction, 0.05, 0.5);
  check_range("sigma_factor", o.sigma_factor, 0.5, 5.0);
  check_range("ground_tolerance", o.ground_tolerance, 0.0, 10.0);
  check_range("ground_window", o.ground_window, 0.1, 1000.0);
  check_range("ground_slope", o.ground_slope, 0.0, 10.0);
  check_range("path_leaf_penalty", o.path_leaf_penalty, 1.0, 100.0);
  check_range("trunk_slice_low", o.trunk_slice_low, 0.0, 100.0);
  check_range("trunk_slice_high", o.trunk_slice_high, o.trunk_slice_low + 1e-6, 100.0);
  check_range("trunk_min_points", static_cast<double>(o.trunk_min_points), 3, 1e9);
  check_range("trunk_radius_min", o.trunk_radius_min, 0.0, 100.0);
  check_range("trunk_radius_max", o.trunk_radius_max, o.trunk_radius_min, 100.0);
  check_range("max_edge", o.max_edge, 0.0, 1e6);
  check_range("min_cluster_points", static_cast<double>(o.min_cluster_points), 1, 1e6);
  check_range("min_tree_points", static_cast<double>(o.min_tree_points), 1, 1e9);
}

CloudSkeleton skeletonize_cloud(const PointCloud& cloud, const CloudSkeletonOptions& options) {
  validate_cloud_skeleton_options(options);
  const std::size_t n = cloud.size();
  if (n < static_cast<std::size_t>(options.neighbours) + 1)
    throw core::InputError(cloud.path + ": " + std::to_string(n) + " points, too few for a skeleton (at least " +
                           std::to_string(options.neighbours + 1) + ")");
  if (n >= static_cast<std::size_t>(cloud::kNone))
    throw core::InputError(cloud.path + ": " + std::to_string(n) + " points, more than this stage can index");
  for (std::size_t i = 0; i < n; ++i)
    if (!cloud.points[i].allFinite())
      throw core::InputError(cloud.path + ": point " + std::to_string(i + 1) + " has a non-finite coordinate");
  if (cloud.has_intensity() && cloud.intensity.size() != n)
    throw core::InputError(cloud.path + ": " + std::to_string(cloud.intensity.size()) + " intensities for " +
                           std::to_string(n) + " points");
  CloudSkeleton out;
  StageClock clock(out.stage_seconds);
  const cloud::NeighbourGraph graph = cloud::build_neighbour_graph(cloud.points, options.neighbours, options.max_edge);
  clock.lap("neighbours");
  const cloud::Isolation iso = cloud::isolate_trees(cloud, graph, options, out.notes);
  clock.lap("isolation");
  out.ground_points = iso.ground_points;
  out.dropped_points = iso.dropped_points;
  out.tree_of_point.assign(n, -1);
  out.label_of_point.assign(n, -1);
  out.cluster_of_point.assign(n, -1);
  const std::string origin = "positions in the local origin (" + core::format_exact(cloud.origin.x()) + ", " +
                             core::format_exact(cloud.origin.y()) + ", " + core::format_exact(cloud.origin.z()) +
                             ") of " + (cloud.path.empty() ? std::string("the cloud") : cloud.path) +
                             "'s coordinates";
  double sampling = 0, classification = 0, connectivity = 0;
  for (std::size_t t = 0; t < iso.trunks.size(); ++t) {
    const cloud::Trunk& trunk = iso.trunks[t];
    const std::string tag = "tree at (" + core::format_number(trunk.centre.x()) + ", " +
                            core::format_number(trunk.centre.y()) + ")";
    auto start = std::chrono::steady_clock::now();
    const cloud::TreePoints tree = cloud::gather_tree(iso, static_cast<int>(t), cloud, options);
    const cloud::TrunkLimits limits = cloud::sample_trunk(cloud, graph, iso, tree, trunk, options);
    sampling += StageClock::since(start);
    out.notes.push_back(tag + ": trunk sampling: sparsity limit " + core::format_number(limits.sparsity_limit) +
                        " (mean distance to the " + std::to_string(options.neighbours) +
                        " nearest neighbours: mean + " + core::format_number(options.sigma_factor) + " sigma), " +
                        (limits.used_intensity
                             ? "intensity range " + core::format_number(limits.intensity_low) + " to " +
                                   core::format_number(limits.intensity_high) + " (mean -/+ " +
                                   core::format_number(options.sigma_factor) + " sigma)"
                             : std::string(cloud.has_intensity() ? "intensity constant: sparsity alone"
                                                                 : "no intensity: sparsity alone")));
    start = std::chrono::steady_clock::now();
    const std::vector<char> wood = cloud::classify_wood(cloud, graph, tree, limits, options, out.notes);
    classification += StageClock::since(start);
    out.notes.back() = tag + ": " + out.notes.back();
    const auto wood_points = static_cast<std::size_t>(std::count(wood.begin(), wood.end(), 1));
    if (wood_points < options.min_tree_points) {
      out.notes.push_back(tag + ": " + std::to_string(wood_points) + " wood point(s), fewer than " +
                          std::to_string(options.min_tree_points) + ": no skeleton; its " +
                          std::to_string(tree.sub.global.size()) + " point(s) dropped");
      out.dropped_points += tree.sub.global.size();
      continue;
    }
    start = std::chrono::steady_clock::now();
    std::vector<int> cluster;
    Tree skeleton = cloud::connect_clusters(cloud, graph, tree, wood, options, cluster);
    connectivity += StageClock::since(start);
    const int index = static_cast<int>(out.trees.size());
    skeleton.unit = cloud.unit;
    skeleton.source_file = cloud.path;
    skeleton.name = "tree " + std::to_string(index);
    skeleton.warnings.push_back(origin);
    for (cloud::Index v = 0; v < tree.sub.global.size(); ++v) {
      const cloud::Index g = tree.sub.global[v];
      out.tree_of_point[g] = index;
      out.label_of_point[g] = wood[v] ? 1 : 0;
      out.cluster_of_point[g] = cluster[v];
    }
    CloudTreeSummary s;
    s.position = Eigen::Vector3d(trunk.centre.x(), trunk.centre.y(), trunk.ground_z);
    s.height = tree.base_height + tree.height;
    s.trunk_diameter = trunk_diameter_at(
        skeleton, trunk.ground_z + 0.5 * (options.trunk_slice_low + options.trunk_slice_high));
    if (s.trunk_diameter <= 0) s.trunk_diameter = 2 * trunk.radius;
    s.points = tree.sub.global.size();
    s.wood_points = wood_points;
    s.intensity_low = limits.used_intensity ? limits.intensity_low : std::nan("");
    s.intensity_high = limits.used_intensity ? limits.intensity_high : std::nan("");
    s.sparsity_limit = limits.sparsity_limit;
    s.used_intensity = limits.used_intensity;
    out.trees.push_back(std::move(skeleton));
    out.summaries.push_back(s);
  }
  out.stage_seconds.emplace_back("sampling", sampling);
  out.stage_seconds.emplace_back("classification", classification);
  out.stage_seconds.emplace_back("connectivity", connectivity);
  return out;
}

}  // namespace arbormesh::skeleton
