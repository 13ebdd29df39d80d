#include "synthetic_scan.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "arbormesh/core/math.h"

namespace arbormesh::examples {

namespace {

// Uniform and normal numbers from std::mt19937_64 through this file's own mappings (the
// standard distributions differ between library implementations).
class ScanRandom {
 public:
  explicit ScanRandom(unsigned seed) : engine_(seed) {}
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double normal() {  // Box-Muller
    const double a = 1.0 - unit(), b = unit();
    return std::sqrt(-2.0 * std::log(a)) * std::cos(core::kTwoPi * b);
  }
  Eigen::Vector3d normal3() { return {normal(), normal(), normal()}; }
  // Number of events for an expected count: its floor plus one with the fractional chance.
  std::size_t count(double expected) {
    const double f = std::floor(expected);
    return static_cast<std::size_t>(f) + (unit() < expected - f ? 1 : 0);
  }

 private:
  std::mt19937_64 engine_;
};

// A voxel is missing when its hashed coordinates fall under the fraction.
bool in_hole(const Eigen::Vector3d& p, const ScanOptions& o) {
  if (o.hole_fraction <= 0) return false;
  const auto h = [](double x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x))); };
  std::uint64_t key = h(p.x() / o.hole_voxel) * 0x9E3779B97F4A7C15ull ^ h(p.y() / o.hole_voxel) * 0xC2B2AE3D27D4EB4Full ^
                      h(p.z() / o.hole_voxel) * 0x165667B19E3779F9ull ^ o.seed;
  key ^= key >> 31;
  key *= 0xD6E8FEB86659FD93ull;
  key ^= key >> 32;
  return static_cast<double>(key >> 11) * 0x1.0p-53 < o.hole_fraction;
}

// Nodes on a terminal internode: no branching node at or above them.
std::vector<char> terminal_nodes(const skeleton::Tree& tree) {
  std::vector<char> terminal(tree.size(), 1);
  for (int i : skeleton::preorder(tree))
    if (tree.nodes[static_cast<std::size_t>(i)].children.size() > 1)
      for (int a = i; a >= 0; a = tree.nodes[static_cast<std::size_t>(a)].parent) {
        if (!terminal[static_cast<std::size_t>(a)]) break;
        terminal[static_cast<std::size_t>(a)] = 0;
      }
  return terminal;
}

}  // namespace

SyntheticScan scan_trees(const std::vector<skeleton::Tree>& trees, const std::vector<Eigen::Vector3d>& positions,
                         const ScanOptions& o) {
  SyntheticScan scan;
  ScanRandom random(o.seed);
  skeleton::PointCloud& cloud = scan.cloud;
  cloud.path = "synthetic scan";
  cloud.unit = trees.empty() ? "m" : trees.front().unit;
  cloud.intensity_name = o.intensity ? "intensity" : "";
  auto add = [&](const Eigen::Vector3d& p, double intensity, int tree, int wood, int node) {
    cloud.points.push_back(p);
    if (o.intensity) cloud.intensity.push_back(static_cast<float>(intensity + o.intensity_noise * random.normal()));
    scan.tree_of_point.push_back(tree);
    scan.wood_of_point.push_back(wood);
    scan.node_of_point.push_back(node);
  };
  std::vector<Eigen::Vector2d> views;
  for (int s = 0; s < o.scanners; ++s) {
    const double a = 0.3 + core::kTwoPi * s / 3.0;
    views.emplace_back(std::cos(a), std::sin(a));
  }
  double top = 0;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (std::size_t t = 0; t < trees.size(); ++t) {
    skeleton::Tree tree = trees[t];
    for (auto& node : tree.nodes) {
      node.position += positions[t];
      top = std::max(top, node.position.z());
      lo = lo.cwiseMin(node.position.head<2>() - Eigen::Vector2d::Constant(node.radius));
      hi = hi.cwiseMax(node.position.head<2>() + Eigen::Vector2d::Constant(node.radius));
    }
    scan.trees.push_back(std::move(tree));
  }
  const double base_density = 1.0 / (o.wood_spacing * o.wood_spacing);
  for (std::size_t t = 0; t < scan.trees.size(); ++t) {
    const skeleton::Tree& tree = scan.trees[t];
    const std::vector<char> terminal = terminal_nodes(tree);
    for (int i : skeleton::preorder(tree)) {
      const skeleton::Node& child = tree.nodes[static_cast<std::size_t>(i)];
      if (child.parent < 0) continue;
      const skeleton::Node& parent = tree.nodes[static_cast<std::size_t>(child.parent)];
      const Eigen::Vector3d a = parent.position, axis = child.position - parent.position;
      const double length = axis.norm();
      if (length <= 0) continue;
      const Eigen::Vector3d d = axis / length;
      const Eigen::Vector3d u = d.cross(std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX()).normalized();
      const Eigen::Vector3d v = d.cross(u);
      const double r_mean = 0.5 * (parent.radius + child.radius);
      const double z_mid = 0.5 * (a.z() + child.position.z());
      const double density = base_density * (1.0 - (1.0 - o.top_density) * std::clamp(z_mid / top, 0.0, 1.0));
      const std::size_t n = random.count(core::kTwoPi * r_mean * length * density);
      for (std::size_t k = 0; k < n; ++k) {
        const double s = random.unit(), theta = core::kTwoPi * random.unit();
        const double r = parent.radius + s * (child.radius - parent.radius);
        const Eigen::Vector3d normal = std::cos(theta) * u + std::sin(theta) * v;
        const Eigen::Vector3d p = a + s * axis + r * normal + o.noise * random.normal3();
        bool seen = views.empty();
        for (const auto& view : views) seen = seen || normal.head<2>().dot(view) > 0.05;
        if (!seen || in_hole(p, o)) continue;
        add(p, o.wood_intensity, static_cast<int>(t), 1, i);
      }
      if (terminal[static_cast<std::size_t>(i)] && terminal[static_cast<std::size_t>(child.parent)]) {
        const std::size_t leaves = random.count(o.leaf_points_per_length * length);
        for (std::size_t k = 0; k < leaves; ++k) {
          Eigen::Vector3d offset;
          do offset = Eigen::Vector3d(random.unit(), random.unit(), random.unit()) * 2.0 - Eigen::Vector3d::Ones();
          while (offset.squaredNorm() > 1.0);
          add(a + random.unit() * axis + o.leaf_spread * offset, o.leaf_intensity, static_cast<int>(t), 0, -1);
        }
      }
    }
  }
  if (o.ground_spacing > 0 && !scan.trees.empty()) {
    lo -= Eigen::Vector2d::Constant(o.ground_margin);
    hi += Eigen::Vector2d::Constant(o.ground_margin);
    for (double x = lo.x(); x <= hi.x(); x += o.ground_spacing)
      for (double y = lo.y(); y <= hi.y(); y += o.ground_spacing) {
        const Eigen::Vector3d jitter = 0.3 * o.ground_spacing * random.normal3();
        add(Eigen::Vector3d(x + jitter.x(), y + jitter.y(), 0.01 * random.normal()), o.ground_intensity, -1, 0, -1);
      }
  }
  return scan;
}

}  // namespace arbormesh::examples
