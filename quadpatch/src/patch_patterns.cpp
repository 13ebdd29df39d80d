#include "patch_patterns.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "arbormesh/core/error.h"
#include "arbormesh/core/polyline.h"

namespace arbormesh::quadpatch::detail {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

std::vector<int> slice(const std::vector<int>& s, int from, int to) {
  return std::vector<int>(s.begin() + from, s.begin() + to + 1);
}

std::vector<int> reversed(std::vector<int> s) {
  std::reverse(s.begin(), s.end());
  return s;
}

/// The skew of the valence-5 layout of a pentagon with side counts m, -1 where it has none
/// (centre_splits without allocating: the two-fives search calls it millions of times).
double pentagon_skew(const std::array<int, 5>& m) {
  const int perimeter = m[0] + m[1] + m[2] + m[3] + m[4];
  if (perimeter % 2 != 0) return -1.0;
  int lo = perimeter, hi = 0;
  for (int j = 0; j < 5; ++j) {
    const int f = perimeter / 2 - m[at((j + 1) % 5)] - m[at((j + 2) % 5)];
    if (f < 1) return -1.0;
    lo = std::min(lo, f), hi = std::max(hi, f);
  }
  return 1.0 - static_cast<double>(lo) / hi;
}

}  // namespace

std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& polyline, int count) {
  const std::vector<double> s = core::arc_lengths(polyline);
  std::vector<Eigen::Vector3d> out{polyline.front()};
  std::size_t seg = 1;
  for (int k = 1; k < count; ++k) {
    const double target = s.back() * k / count;
    while (seg + 1 < s.size() && s[seg] < target) ++seg;
    const double span = s[seg] - s[seg - 1];
    const double w = span > 0.0 ? (target - s[seg - 1]) / span : 0.0;
    out.push_back((1.0 - w) * polyline[seg - 1] + w * polyline[seg]);
  }
  out.push_back(polyline.back());
  return out;
}

bool centre_splits(const std::vector<int>& m, std::vector<int>& f) {
  const int n = static_cast<int>(m.size());
  f.assign(at(n), 0);
  if (n == 6) {
    for (int start = 0; start < 2; ++start) {
      const int a = m[at(start)], b = m[at(start + 2)], c = m[at(start + 4)];
      if ((a + b + c) % 2 != 0) return false;
      // m_s = f_s + f_{s+2}, m_{s+2} = f_{s+2} + f_{s+4}, m_{s+4} = f_{s+4} + f_s
      f[at(start)] = (a - b + c) / 2;
      f[at(start + 2)] = (a + b - c) / 2;
      f[at(start + 4)] = (-a + b + c) / 2;
    }
  } else if (n == 3 || n == 5) {
    int perimeter = 0;
    for (int x : m) perimeter += x;
    if (perimeter % 2 != 0) return false;
    // f_j + f_{j+2} = m_j around an odd cycle: f_j = P/2 - (sum of m over the cycle's other
    // pairs), which for n = 5 is P/2 - m_{j+1} - m_{j+2} and for n = 3 P/2 - m_{j+1}.
    for (int j = 0; j < n; ++j)
      f[at(j)] = n == 5 ? perimeter / 2 - m[at((j + 1) % 5)] - m[at((j + 2) % 5)] : perimeter / 2 - m[at((j + 1) % 3)];
  } else {
    return false;
  }
  for (int x : f)
    if (x < 1) return false;
  return true;
}

double split_skew(const std::vector<int>& f) {
  const auto [lo, hi] = std::minmax_element(f.begin(), f.end());
  return 1.0 - static_cast<double>(*lo) / static_cast<double>(*hi);
}

PatchPattern choose_hexagon_pattern(const std::array<int, 6>& m, double max_skew,
                                    const std::array<double, 3>& band_target) {
  PatchPattern six;
  std::vector<int> f;
  if (centre_splits(std::vector<int>(m.begin(), m.end()), f)) {
    six.kind = PatchPattern::kCentre;
    six.f = f;
    six.skew = split_skew(f);
    if (six.skew <= max_skew) return six;
  }
  PatchPattern best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    const int n0 = m[at(axis)], n1 = m[at(axis + 1)], n2 = m[at(axis + 2)];
    const int n3 = m[at(axis + 3)], n4 = m[at((axis + 4) % 6)], n5 = m[at((axis + 5) % 6)];
    const double target = std::max(1.0, band_target[at(axis)]);
    const int max_length = std::max(static_cast<int>(std::ceil(2.0 * target)), std::max({n1, n2, n4, n5})) + 2;
    for (int t = 0; t <= std::min(n0, n3) - 2; ++t)
      for (int alpha = 1; alpha <= n0 - t - 1; ++alpha)
        for (int length = 1; length <= max_length; ++length) {
          const int beta = n0 - t - alpha;
          // gamma + length <= beta + n1 + n2 - 2 (left pentagon) and delta + length <=
          // alpha + n4 + n5 - 2 (right) bound gamma = n3 - t - delta from both sides.
          const int lo = std::max(1, n3 - t - (alpha + n4 + n5 - 2 - length));
          const int hi = std::min(n3 - t - 1, beta + n1 + n2 - 2 - length);
          for (int gamma = lo; gamma <= hi; ++gamma) {
            const int delta = n3 - t - gamma;
            const double sl = pentagon_skew({beta, n1, n2, gamma, length});
            if (sl < 0.0) continue;
            const double sr = pentagon_skew({delta, n4, n5, alpha, length});
            if (sr < 0.0) continue;
            const double skew = std::max(sl, sr);
            const double cost = skew + std::abs(length - target) / target;
            if (cost < best_cost) {
              best_cost = cost;
              best.kind = PatchPattern::kTwoFives;
              best.axis = axis, best.t = t, best.alpha = alpha, best.gamma = gamma, best.length = length;
              best.skew = skew;
            }
          }
        }
  }
  if (best.kind != PatchPattern::kNone && (six.kind == PatchPattern::kNone || best.skew < six.skew)) return best;
  return six;
}

Eigen::Vector3d PatchMesher::midpoint(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d n = (project(a).second + project(b).second).normalized();
  const Eigen::Vector3d m = 0.5 * (a + b);
  return project(n.allFinite() ? Eigen::Vector3d(m + 0.25 * (b - a).norm() * n) : m).first;
}

std::vector<int> PatchMesher::line(int a, int b, int count) {
  std::vector<Eigen::Vector3d> curve{positions[at(a)], positions[at(b)]};
  const double piece = (curve[1] - curve[0]).norm() / (4.0 * count);
  for (int level = 0; level < 6; ++level) {
    double longest = 0.0;
    for (std::size_t k = 1; k < curve.size(); ++k) longest = std::max(longest, (curve[k] - curve[k - 1]).norm());
    if (longest <= piece || curve.size() > static_cast<std::size_t>(8 * count)) break;
    std::vector<Eigen::Vector3d> finer{curve.front()};
    for (std::size_t k = 1; k < curve.size(); ++k) finer.push_back(midpoint(curve[k - 1], curve[k])), finer.push_back(curve[k]);
    curve = std::move(finer);
  }
  const std::vector<Eigen::Vector3d> points = resample(curve, count);
  std::vector<int> ids{a};
  for (int k = 1; k < count; ++k) {
    positions.push_back(project(points[at(k)]).first);
    singular.push_back(0);
    ids.push_back(static_cast<int>(positions.size()) - 1);
  }
  ids.push_back(b);
  return ids;
}

void PatchMesher::grid(const std::vector<int>& s0, const std::vector<int>& s1, const std::vector<int>& s2,
                       const std::vector<int>& s3, int patch) {
  const int nu = static_cast<int>(s0.size()) - 1, nv = static_cast<int>(s1.size()) - 1;
  AM_ASSERT(static_cast<int>(s2.size()) - 1 == nu && static_cast<int>(s3.size()) - 1 == nv,
            "a quad region's opposite sides differ");
  std::vector<int> id(at((nu + 1) * (nv + 1)), -1);
  auto g = [&](int i, int j) -> int& { return id[at(j * (nu + 1) + i)]; };
  for (int i = 0; i <= nu; ++i) g(i, 0) = s0[at(i)], g(i, nv) = s2[at(nu - i)];
  for (int j = 0; j <= nv; ++j) g(nu, j) = s1[at(j)], g(0, j) = s3[at(nv - j)];
  auto p = [&](int i, int j) { return positions[at(g(i, j))]; };
  for (int j = 1; j < nv; ++j)
    for (int i = 1; i < nu; ++i) {
      const double u = static_cast<double>(i) / nu, v = static_cast<double>(j) / nv;
      // Coons patch of the four sides [Gordon & Hall 1973]
      const Eigen::Vector3d x = (1 - v) * p(i, 0) + v * p(i, nv) + (1 - u) * p(0, j) + u * p(nu, j) -
                                ((1 - u) * (1 - v) * p(0, 0) + u * (1 - v) * p(nu, 0) + (1 - u) * v * p(0, nv) +
                                 u * v * p(nu, nv));
      positions.push_back(project(x).first);
      singular.push_back(0);
      g(i, j) = static_cast<int>(positions.size()) - 1;
    }
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      quads.push_back({g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)});
      quad_patch.push_back(patch);
    }
}

void PatchMesher::centre_patch(const std::vector<std::vector<int>>& sides, const std::vector<int>& f, int patch,
                               const Eigen::Vector3d& centre) {
  const int n = static_cast<int>(sides.size());
  Eigen::Vector3d c = centre;
  if (!c.allFinite()) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
    int count = 0;
    for (const auto& s : sides)
      for (std::size_t k = 1; k < s.size(); ++k) mean += positions[at(s[k])], normal += project(positions[at(s[k])]).second, ++count;
    mean /= count;
    double reach = 0.0;
    for (const auto& s : sides)
      for (int v : s) reach = std::max(reach, (positions[at(v)] - mean).norm());
    c = project(mean + 0.5 * reach * normal.normalized()).first;
  }
  positions.push_back(c);
  singular.push_back(1);
  const int centre_id = static_cast<int>(positions.size()) - 1;
  std::vector<std::vector<int>> spoke(at(n));
  for (int j = 0; j < n; ++j) spoke[at(j)] = line(centre_id, sides[at(j)][at(f[at(j)])], f[at((j + 1) % n)]);
  for (int j = 0; j < n; ++j) {
    const int k = (j + 1) % n;
    const auto& sj = sides[at(j)];
    grid(slice(sj, f[at(j)], static_cast<int>(sj.size()) - 1), slice(sides[at(k)], 0, f[at(k)]),
         reversed(spoke[at(k)]), spoke[at(j)], patch);
  }
}

void PatchMesher::hexagon(const std::vector<std::vector<int>>& sides, const PatchPattern& pattern, int patch,
                          const Eigen::Vector3d& centre) {
  if (pattern.kind == PatchPattern::kCentre) return centre_patch(sides, pattern.f, patch, centre);
  AM_ASSERT(pattern.kind == PatchPattern::kTwoFives, "no layout for a patch");
  std::vector<std::vector<int>> s(6);
  for (int j = 0; j < 6; ++j) s[at(j)] = sides[at((j + pattern.axis) % 6)];
  const int n0 = static_cast<int>(s[0].size()) - 1, n3 = static_cast<int>(s[3].size()) - 1;
  const int a0 = pattern.alpha, b0 = pattern.alpha + pattern.t;  // on side 0
  const int a3 = pattern.gamma, b3 = pattern.gamma + pattern.t;  // on side 3
  const std::vector<int> l1 = line(s[0][at(b0)], s[3][at(a3)], pattern.length);
  const std::vector<int> l2 = pattern.t > 0 ? line(s[3][at(b3)], s[0][at(a0)], pattern.length) : reversed(l1);
  if (pattern.t > 0) grid(slice(s[0], a0, b0), l1, slice(s[3], a3, b3), l2, patch);
  std::vector<int> f;
  const std::vector<std::vector<int>> left{slice(s[0], b0, n0), s[1], s[2], slice(s[3], 0, a3), reversed(l1)};
  const std::vector<std::vector<int>> right{slice(s[3], b3, n3), s[4], s[5], slice(s[0], 0, a0), reversed(l2)};
  for (const auto* pent : {&left, &right}) {
    std::vector<int> m;
    for (const auto& side : *pent) m.push_back(static_cast<int>(side.size()) - 1);
    const bool ok = centre_splits(m, f);
    AM_ASSERT(ok, "a pentagon of a two-fives layout has no splits");
    centre_patch(*pent, f, patch, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
}

}  // namespace arbormesh::quadpatch::detail
