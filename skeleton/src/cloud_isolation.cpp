// Tree isolation (paper §3, after Gobeawan et al. 2018): the ground, trunks in a slice above
// it fitted with circles, and every point given to one trunk's tree by connectivity.
#include <algorithm>
#include <cmath>
#include <limits>

#include "arbormesh/core/format_number.h"
#include "cloud_stages.h"

namespace arbormesh::skeleton::cloud {

namespace {

// Ground level on a grid of square cells: each cell's lowest point, then at each cell the
// lowest of (a cell's lowest point + ground_slope x the distance to it) over the cells within
// half the ground window, so that the ground under a crown is the ground beside it, and a
// crown's lowest twig is not taken for the ground where the terrain may rise.
class GroundGrid {
 public:
  GroundGrid(const std::vector<Eigen::Vector3d>& points, const CloudSkeletonOptions& o) {
    cell_ = o.ground_window / 20.0;
    lo_ = Eigen::Vector2d(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
    Eigen::Vector2d hi = -lo_;
    for (const auto& p : points) {
      lo_ = lo_.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    }
    nx_ = static_cast<int>((hi.x() - lo_.x()) / cell_) + 1;
    ny_ = static_cast<int>((hi.y() - lo_.y()) / cell_) + 1;
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> lowest(static_cast<std::size_t>(nx_) * ny_, inf);
    for (const auto& p : points) {
      double& m = lowest[cell_of(p.head<2>())];
      m = std::min(m, p.z());
    }
    ground_.assign(lowest.size(), inf);
    const int reach = 10;  // half the window, in cells
    for (int i = 0; i < nx_; ++i)
      for (int j = 0; j < ny_; ++j) {
        double g = inf;
        for (int a = std::max(0, i - reach); a <= std::min(nx_ - 1, i + reach); ++a)
          for (int b = std::max(0, j - reach); b <= std::min(ny_ - 1, j + reach); ++b) {
            const double m = lowest[static_cast<std::size_t>(a) * ny_ + b];
            if (m == inf) continue;
            const double d = cell_ * std::hypot(a - i, b - j);
            if (d > cell_ * reach) continue;
            g = std::min(g, m + o.ground_slope * d);
          }
        ground_[static_cast<std::size_t>(i) * ny_ + j] = g;
      }
  }
  double at(const Eigen::Vector2d& xy) const { return ground_[cell_of(xy)]; }

 private:
  std::size_t cell_of(const Eigen::Vector2d& xy) const {
    const int i = std::clamp(static_cast<int>((xy.x() - lo_.x()) / cell_), 0, nx_ - 1);
    const int j = std::clamp(static_cast<int>((xy.y() - lo_.y()) / cell_), 0, ny_ - 1);
    return static_cast<std::size_t>(i) * ny_ + j;
  }
  double cell_ = 1.0;
  Eigen::Vector2d lo_;
  int nx_ = 1, ny_ = 1;
  std::vector<double> ground_;
};

// A slice cluster whose lower and upper halves' circles lie further apart than tan(35 degrees)
// times their height difference is a branch crossing the slice, not a trunk.
bool leans_too_much(const PointCloud& cloud, const Isolation& iso, const std::vector<Index>& members, double middle) {
  std::vector<Eigen::Vector2d> low, high;
  double z_low = 0, z_high = 0;
  for (Index i : members) {
    if (iso.height[i] < middle) {
      low.push_back(cloud.points[i].head<2>());
      z_low += iso.height[i];
    } else {
      high.push_back(cloud.points[i].head<2>());
      z_high += iso.height[i];
    }
  }
  const Circle a = fit_circle(low), b = fit_circle(high);
  if (!a.ok || !b.ok) return false;
  const double rise = z_high / static_cast<double>(high.size()) - z_low / static_cast<double>(low.size());
  return (b.centre - a.centre).norm() > 0.7 * rise;
}

// Trunks: clusters of the slice points that cross most of the slice's height and fit a circle
// of a plausible radius closely.
std::vector<std::pair<Trunk, std::vector<Index>>> find_trunks(const PointCloud& cloud, const NeighbourGraph& graph,
                                                              const Isolation& iso, const GroundGrid& ground,
                                                              const CloudSkeletonOptions& o,
                                                              std::vector<std::string>& notes) {
  const SubGraph slice = select_points(cloud.size(), [&](Index i) {
    return iso.height[i] >= o.trunk_slice_low && iso.height[i] <= o.trunk_slice_high &&
           iso.height[i] >= o.ground_tolerance;
  });
  int count = 0;
  const std::vector<int> id = components(graph, slice, [](Index) { return true; }, nullptr, &count);
  std::vector<std::vector<Index>> members(static_cast<std::size_t>(count));
  for (Index v = 0; v < slice.global.size(); ++v) members[static_cast<std::size_t>(id[v])].push_back(slice.global[v]);
  std::vector<std::pair<Trunk, std::vector<Index>>> trunks;
  std::size_t rejected = 0;
  for (auto& m : members) {
    if (m.size() < o.trunk_min_points) continue;
    double hmin = std::numeric_limits<double>::max(), hmax = -hmin;
    std::vector<Eigen::Vector2d> xy;
    for (Index i : m) {
      hmin = std::min<double>(hmin, iso.height[i]);
      hmax = std::max<double>(hmax, iso.height[i]);
      xy.push_back(cloud.points[i].head<2>());
    }
    const Circle c = fit_circle(xy);
    if (hmax - hmin < 0.5 * (o.trunk_slice_high - o.trunk_slice_low) || !c.ok || c.radius < o.trunk_radius_min ||
        c.radius > o.trunk_radius_max || c.mean_residual > 0.3 * c.radius) {
      ++rejected;
      continue;
    }
    if (leans_too_much(cloud, iso, m, 0.5 * (o.trunk_slice_low + o.trunk_slice_high))) {
      ++rejected;
      continue;
    }
    Trunk t;
    t.centre = c.centre;
    t.radius = c.radius;
    t.ground_z = ground.at(c.centre);
    trunks.emplace_back(t, std::move(m));
  }
  std::sort(trunks.begin(), trunks.end(), [](const auto& a, const auto& b) {
    return std::make_pair(a.first.centre.x(), a.first.centre.y()) < std::make_pair(b.first.centre.x(), b.first.centre.y());
  });
  notes.push_back("isolation: " + std::to_string(trunks.size()) + " trunk(s) in the slice " +
                  core::format_number(o.trunk_slice_low) + "-" + core::format_number(o.trunk_slice_high) +
                  " above the ground, " + std::to_string(rejected) + " slice cluster(s) of " +
                  std::to_string(o.trunk_min_points) + "+ points not trunk-like (too short, leaning over 35 degrees, not round, radius outside [" +
                  core::format_number(o.trunk_radius_min) + ", " + core::format_number(o.trunk_radius_max) + "])");
  return trunks;
}

}  // namespace

Isolation isolate_trees(const PointCloud& cloud, const NeighbourGraph& graph, const CloudSkeletonOptions& o,
                        std::vector<std::string>& notes) {
  Isolation iso;
  const std::size_t n = cloud.size();
  const GroundGrid ground(cloud.points, o);
  iso.height.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = cloud.points[i];
    iso.height[i] = static_cast<float>(p.z() - ground.at(p.head<2>()));
  }
  auto trunks = find_trunks(cloud, graph, iso, ground, o, notes);
  iso.tree_of_point.assign(n, -1);
  const SubGraph above = select_points(n, [&](Index i) { return iso.height[i] >= o.ground_tolerance; });
  iso.ground_points = n - above.global.size();
  std::vector<Index> sources;
  std::vector<int> tree_of_local(above.global.size(), -1);
  for (std::size_t t = 0; t < trunks.size(); ++t) {
    iso.trunks.push_back(trunks[t].first);
    for (Index i : trunks[t].second) {
      sources.push_back(above.local_of[i]);
      tree_of_local[above.local_of[i]] = static_cast<int>(t);
    }
  }
  std::sort(sources.begin(), sources.end());
  const ShortestPaths paths = shortest_paths(graph, above, sources);
  // Each point takes the tree of its predecessor on its shortest path: in order of distance,
  // so that the predecessor's tree is known first.
  for (Index v : order_by_distance(paths)) {
    if (!std::isfinite(paths.distance[v])) continue;
    if (paths.predecessor[v] != kNone) tree_of_local[v] = tree_of_local[paths.predecessor[v]];
    iso.tree_of_point[above.global[v]] = tree_of_local[v];
  }
  for (Index v = 0; v < above.global.size(); ++v)
    if (iso.tree_of_point[above.global[v]] < 0) ++iso.dropped_points;
  notes.push_back("isolation: " + std::to_string(iso.ground_points) + " ground point(s) (lower than " +
                  core::format_number(o.ground_tolerance) + " above the ground level) and " +
                  std::to_string(iso.dropped_points) + " point(s) reachable from no trunk (neighbour edges up to " +
                  core::format_number(graph.max_edge) + ") dropped");
  return iso;
}

TreePoints gather_tree(const Isolation& iso, int tree, const PointCloud& cloud, const CloudSkeletonOptions& o) {
  TreePoints t;
  t.sub = select_points(cloud.size(), [&](Index i) { return iso.tree_of_point[i] == tree; });
  const Trunk& trunk = iso.trunks[static_cast<std::size_t>(tree)];
  const double axis_reach = 1.5 * trunk.radius + 0.05;
  auto near_axis = [&](Index g) { return (cloud.points[g].head<2>() - trunk.centre).norm() <= axis_reach; };
  double base = std::numeric_limits<double>::max(), top = -base;
  for (Index g : t.sub.global) {
    top = std::max<double>(top, iso.height[g]);
    if (near_axis(g)) base = std::min<double>(base, iso.height[g]);
  }
  if (base > top)  // no point near the axis below the slice: the tree's lowest point
    for (Index g : t.sub.global) base = std::min<double>(base, iso.height[g]);
  t.base_height = base;
  t.height = std::max(top - base, 1e-9);
  t.bin_width = o.bin_fraction * t.height;
  for (Index v = 0; v < t.sub.global.size(); ++v) {
    const Index g = t.sub.global[v];
    if (iso.height[g] <= base + t.bin_width && near_axis(g)) t.root_points.push_back(v);
  }
  if (t.root_points.empty())
    for (Index v = 0; v < t.sub.global.size(); ++v)
      if (iso.height[t.sub.global[v]] == static_cast<float>(base)) t.root_points.push_back(v);
  return t;
}

}  // namespace arbormesh::skeleton::cloud
