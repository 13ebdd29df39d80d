#include "arbormesh/skeleton/union_volume.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>
#include <vector>

namespace arbormesh::skeleton {
namespace {

using Vec = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

struct Capsule {
  Vec a, b;
  double r = 0.0;
  double volume() const { return kPi * r * r * (b - a).norm() + 4.0 / 3.0 * kPi * r * r * r; }
  bool contains(const Vec& p) const {
    const Vec d = b - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    return (p - (a + t * d)).squaredNorm() <= r * r;
  }
};

/// Cells of a uniform grid holding the shapes whose bounding boxes meet them.
struct Grid {
  double cell = 1.0;
  Vec origin = Vec::Zero();
  std::unordered_map<std::uint64_t, std::vector<int>> cells;
  std::uint64_t key(long i, long j, long k) const {
    return (static_cast<std::uint64_t>(i & 0x1fffff) << 42) | (static_cast<std::uint64_t>(j & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(k & 0x1fffff);
  }
  long coord(double x, int axis) const { return static_cast<long>(std::floor((x - origin[axis]) / cell)); }
};

}  // namespace

UnionVolume skeleton_union_volume(const TreeModel& model, int samples, std::uint64_t seed) {
  std::vector<Capsule> shapes;
  for (const ModelBranch& b : model.branches)
    for (std::size_t i = 0; i + 1 < b.path.size(); ++i)
      shapes.push_back({b.path[i], b.path[i + 1], 0.5 * (b.path_radius[i] + b.path_radius[i + 1])});
  for (const ModelJoint& j : model.joints)
    for (const Ball& ball : j.balls) shapes.push_back({ball.centre, ball.centre, ball.radius});
  UnionVolume out;
  if (shapes.empty()) return out;

  // Grid cell: the median shape extent, so most shapes touch a few cells.
  std::vector<double> extent;
  Vec lo = shapes[0].a, hi = shapes[0].a;
  for (const Capsule& c : shapes) {
    extent.push_back((c.b - c.a).norm() + 2 * c.r);
    const Vec clo = c.a.cwiseMin(c.b).array() - c.r, chi = c.a.cwiseMax(c.b).array() + c.r;
    lo = lo.cwiseMin(clo);
    hi = hi.cwiseMax(chi);
  }
  std::nth_element(extent.begin(), extent.begin() + static_cast<std::ptrdiff_t>(extent.size() / 2), extent.end());
  Grid g;
  g.cell = std::max(extent[extent.size() / 2], 1e-12 * (hi - lo).norm());
  g.origin = lo;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const Capsule& c = shapes[s];
    const Vec a = c.a.cwiseMin(c.b).array() - c.r, b = c.a.cwiseMax(c.b).array() + c.r;
    for (long i = g.coord(a.x(), 0); i <= g.coord(b.x(), 0); ++i)
      for (long j = g.coord(a.y(), 1); j <= g.coord(b.y(), 1); ++j)
        for (long k = g.coord(a.z(), 2); k <= g.coord(b.z(), 2); ++k) g.cells[g.key(i, j, k)].push_back(static_cast<int>(s));
  }

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double var = 0.0;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const Capsule& c = shapes[s];
    const double v = c.volume();
    out.sum += v;
    const Vec lo_s = c.a.cwiseMin(c.b).array() - c.r, hi_s = c.a.cwiseMax(c.b).array() + c.r;
    const Vec half = 0.5 * (hi_s - lo_s);
    int owned = 0, drawn = 0;
    while (drawn < samples) {
      const Vec p = lo_s + half + Vec(u(rng) * half.x(), u(rng) * half.y(), u(rng) * half.z());
      if (!c.contains(p)) continue;  // rejection: uniform inside the capsule
      ++drawn;
      bool earlier = false;
      const auto it = g.cells.find(g.key(g.coord(p.x(), 0), g.coord(p.y(), 1), g.coord(p.z(), 2)));
      if (it != g.cells.end())
        for (int o : it->second) {
          if (static_cast<std::size_t>(o) >= s) break;  // cell lists are in shape order
          if (shapes[static_cast<std::size_t>(o)].contains(p)) {
            earlier = true;
            break;
          }
        }
      owned += earlier ? 0 : 1;
    }
    const double f = static_cast<double>(owned) / samples;
    out.volume += v * f;
    var += v * v * f * (1.0 - f) / samples;
  }
  out.std_error = std::sqrt(var);
  return out;
}

}  // namespace arbormesh::skeleton
