#include "arbormesh/skeleton/union_volume.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "arbormesh/core/math.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::skeleton {

namespace tolerance = core::tolerance;
namespace {

using Vec = Eigen::Vector3d;
using core::kPi;

struct Capsule {
  Vec a, b;
  double r = 0.0;
  double volume() const { return kPi * r * r * (b - a).norm() + 4.0 / 3.0 * kPi * r * r * r; }
  /// Corners of the bounding box.
  Vec lo() const { return a.cwiseMin(b).array() - r; }
  Vec hi() const { return a.cwiseMax(b).array() + r; }
  bool contains(const Vec& p) const {
    const Vec d = b - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    return (p - (a + t * d)).squaredNorm() <= r * r;
  }
};

/// SplitMix64 (Steele, Lea and Flood 2014): a small, fast generator, good enough for sampling
/// and cheap to seed once per shape.
struct SplitMix {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  /// Uniform in [-1, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-52 - 1.0; }
};

/// A hierarchy of uniform grids: level L has cells of the finest size x 4^L, and a shape goes into the
/// cells of the finest level whose cells are at least as large as its bounding box (at most
/// 3 x 3 x 3 of them), so a trunk capsule costs a few cells, not millions of a twig's size.
struct Grid {
  static constexpr int kLevels = 16;
  Vec origin = Vec::Zero();
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  std::vector<int> levels;  ///< the levels that hold shapes, increasing
  double sizes[kLevels] = {};  ///< cell size per level (set_cell)
  void set_cell(double c) {
    for (int l = 0; l < kLevels; ++l) sizes[l] = c * std::pow(4.0, l);
  }
  double size(int level) const { return sizes[level]; }
  std::uint64_t key(int level, long i, long j, long k) const {
    return (static_cast<std::uint64_t>(level) << 60) | (static_cast<std::uint64_t>(i & 0xfffff) << 40) |
           (static_cast<std::uint64_t>(j & 0xfffff) << 20) | static_cast<std::uint64_t>(k & 0xfffff);
  }
  long coord(double x, int axis, int level) const { return static_cast<long>(std::floor((x - origin[axis]) / size(level))); }
  int level_of(double extent) const {
    int level = 0;
    while (level + 1 < kLevels && size(level) < extent) ++level;
    return level;
  }
  void insert(int shape, const Vec& lo, const Vec& hi) {
    const int level = level_of((hi - lo).maxCoeff());
    if (std::find(levels.begin(), levels.end(), level) == levels.end()) {
      levels.push_back(level);
      std::sort(levels.begin(), levels.end());
    }
    for (long i = coord(lo.x(), 0, level); i <= coord(hi.x(), 0, level); ++i)
      for (long j = coord(lo.y(), 1, level); j <= coord(hi.y(), 1, level); ++j)
        for (long k = coord(lo.z(), 2, level); k <= coord(hi.z(), 2, level); ++k) cells[key(level, i, j, k)].push_back(shape);
  }
  /// True when test(o) holds for a shape o < before whose cells hold p (lists are in shape
  /// order, so each level's list is read only up to `before`).
  template <class Test>
  bool any_before(const Vec& p, std::size_t before, Test&& test) const {
    for (const int level : levels) {
      const auto it = cells.find(key(level, coord(p.x(), 0, level), coord(p.y(), 1, level), coord(p.z(), 2, level)));
      if (it == cells.end()) continue;
      for (const int o : it->second) {
        if (static_cast<std::size_t>(o) >= before) break;
        if (test(o)) return true;
      }
    }
    return false;
  }
};

/// Ownership sampling over `shapes` (see union_volume.h).
UnionVolume union_of(const std::vector<Capsule>& shapes, int samples, std::uint64_t seed) {
  UnionVolume out;
  if (shapes.empty()) return out;

  // Finest cells: the median shape extent (twigs' balls and capsules); larger shapes go up.
  std::vector<double> extent;
  Vec lo = shapes[0].a, hi = shapes[0].a;
  for (const Capsule& c : shapes) {
    extent.push_back((c.b - c.a).norm() + 2 * c.r);
    lo = lo.cwiseMin(c.lo());
    hi = hi.cwiseMax(c.hi());
  }
  std::nth_element(extent.begin(), extent.begin() + static_cast<std::ptrdiff_t>(extent.size() / 2), extent.end());
  Grid g;
  g.set_cell(std::max(extent[extent.size() / 2], tolerance::kRounding * (hi - lo).norm()));
  g.origin = lo;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const Capsule& c = shapes[s];
    g.insert(static_cast<int>(s), c.lo(), c.hi());
  }

  // Each shape draws from a generator of its own (seeded by the seed and its index), so the
  // shapes are sampled in parallel and the sum, taken in shape order, is the same on any
  // number of threads.
  std::vector<double> owned_volume(shapes.size(), 0.0), variance(shapes.size(), 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, shapes.size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t s = range.begin(); s != range.end(); ++s) {
      SplitMix rng{seed * 0x9e3779b97f4a7c15ull + s};
      const Capsule& c = shapes[s];
      const double v = c.volume();
      const Vec lo_s = c.lo(), hi_s = c.hi();
      const Vec half = 0.5 * (hi_s - lo_s);
      int owned = 0, drawn = 0;
      while (drawn < samples) {
        const double x = rng.uniform(), y = rng.uniform(), z = rng.uniform();  // in this order
        const Vec p = lo_s + half + Vec(x * half.x(), y * half.y(), z * half.z());
        if (!c.contains(p)) continue;  // rejection: uniform inside the capsule
        ++drawn;
        // Owned unless an earlier shape contains p.
        const bool earlier = g.any_before(p, s, [&](int o) { return shapes[static_cast<std::size_t>(o)].contains(p); });
        owned += earlier ? 0 : 1;
      }
      const double f = static_cast<double>(owned) / samples;
      owned_volume[s] = v * f;
      variance[s] = v * v * f * (1.0 - f) / samples;
    }
  });
  double var = 0.0;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    out.sum += shapes[s].volume();
    out.volume += owned_volume[s];
    var += variance[s];
  }
  out.std_error = std::sqrt(var);
  return out;
}

}  // namespace

UnionVolume skeleton_union_volume(const TreeModel& model, int samples, std::uint64_t seed) {
  std::vector<Capsule> shapes;
  for (const ModelBranch& b : model.branches)
    for (std::size_t i = 0; i + 1 < b.path.size(); ++i)
      shapes.push_back({b.path[i], b.path[i + 1], 0.5 * (b.path_radius[i] + b.path_radius[i + 1])});
  for (const ModelJoint& j : model.joints)
    for (const Ball& ball : j.balls) shapes.push_back({ball.centre, ball.centre, ball.radius});
  return union_of(shapes, samples, seed);
}

UnionVolume balls_union_volume(const std::vector<Ball>& balls, int samples, std::uint64_t seed) {
  std::vector<Capsule> shapes;
  shapes.reserve(balls.size());
  for (const Ball& ball : balls) shapes.push_back({ball.centre, ball.centre, ball.radius});
  return union_of(shapes, samples, seed);
}

}  // namespace arbormesh::skeleton
