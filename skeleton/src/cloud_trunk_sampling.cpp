// Paper §3.1, trunk data sampling: the intensity and the neighbourhood sparsity of the points in
// the lowest part of the tree (the trunk), weighted towards its base, set the limits the
// classification uses.
#include <algorithm>
#include <cmath>

#include "cloud_stages.h"

namespace arbormesh::skeleton::cloud {

namespace {

struct WeightedStats {
  double sum_w = 0, sum = 0, sum_sq = 0;
  void add(double x, double w) {
    sum_w += w;
    sum += w * x;
    sum_sq += w * x * x;
  }
  double mean() const { return sum / sum_w; }
  double sigma() const { return std::sqrt(std::max(0.0, sum_sq / sum_w - mean() * mean())); }
};

}  // namespace

TrunkLimits sample_trunk(const PointCloud& cloud, const NeighbourGraph& graph, const Isolation& iso,
                         const TreePoints& tree, const Trunk& trunk, const CloudSkeletonOptions& o) {
  TrunkLimits limits;
  const auto n = static_cast<Index>(tree.sub.global.size());
  // The sample: near the trunk axis, in the lowest trunk_sample_fraction of the height, with a
  // weight falling linearly from 1 at the base to 0 at the top of that band.
  const double band = o.trunk_sample_fraction * tree.height;
  const double axis_reach = 1.5 * trunk.radius + 0.05;
  WeightedStats sparsity, intensity;
  float i_min = 0, i_max = 0;
  if (cloud.has_intensity()) {
    i_min = i_max = cloud.intensity[tree.sub.global[0]];
    for (Index g : tree.sub.global) {
      i_min = std::min(i_min, cloud.intensity[g]);
      i_max = std::max(i_max, cloud.intensity[g]);
    }
  }
  limits.used_intensity = cloud.has_intensity() && i_max > i_min;
  for (Index v = 0; v < n; ++v) {
    const Index g = tree.sub.global[v];
    const double above = iso.height[g] - tree.base_height;
    if (above > band || (cloud.points[g].head<2>() - trunk.centre).norm() > axis_reach) continue;
    const double w = std::max(1e-3, 1.0 - above / band);
    sparsity.add(graph.sparsity[g], w);
    if (limits.used_intensity) intensity.add(cloud.intensity[g], w);
  }
  if (sparsity.sum_w <= 0) sparsity.add(graph.sparsity[tree.sub.global[tree.root_points[0]]], 1.0);
  // The limits sit on the leaf side of the trunk's distributions (leaves are darker and
  // sparser): sparsity at mean + sigma_factor sigma; intensity within mean -/+ sigma_factor
  // sigma, the lower end keeping out the leaves. (The paper's intensity mean + 2 sigma and
  // sparsity mean - 2 sigma, read as limits on the wood's side, would keep only the trunk
  // sample's own far tails.)
  limits.sparsity_limit = sparsity.mean() + o.sigma_factor * sparsity.sigma();
  if (limits.used_intensity) {
    limits.intensity_low = intensity.mean() - o.sigma_factor * intensity.sigma();
    limits.intensity_high = intensity.mean() + o.sigma_factor * intensity.sigma();
  }
  return limits;
}

}  // namespace arbormesh::skeleton::cloud
