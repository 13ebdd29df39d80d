#include "arbormesh/core/port_disk.h"

#include <algorithm>
#include <cmath>

#include "arbormesh/core/error.h"

namespace arbormesh::core {
namespace {

double frac(double x) { return x - std::floor(x); }

}  // namespace

void stitch_loops(const std::vector<int>& a, const std::vector<double>& ta, const std::vector<int>& b,
                  const std::vector<double>& tb, std::vector<std::array<int, 3>>& out) {
  AM_ASSERT(a.size() == ta.size() && b.size() == tb.size(), "loop and parameter sizes differ");
  AM_ASSERT(!a.empty() && !b.empty() && a.size() + b.size() >= 3, "loops too small to stitch");
  const std::size_t na = a.size(), nb = b.size();
  // Parameters relative to a[0], in [0, 1); b starts at its vertex closest after-or-at a[0]
  // going backwards half a step, so the first triangle is not a sliver.
  const double t0 = ta[0];
  std::vector<double> ra(na), rb(nb);
  for (std::size_t i = 0; i < na; ++i) ra[i] = frac(ta[i] - t0);
  ra[0] = 0.0;
  std::size_t b0 = 0;
  double best = 2.0;
  for (std::size_t j = 0; j < nb; ++j) {
    const double d = std::min(frac(tb[j] - t0), 1.0 - frac(tb[j] - t0));
    if (d < best) {
      best = d;
      b0 = j;
    }
  }
  for (std::size_t j = 0; j < nb; ++j) {
    double t = frac(tb[(b0 + j) % nb] - t0);
    if (j == 0 && t > 0.5) t -= 1.0;  // b's first vertex sits just before a[0]
    rb[j] = t;
  }
  // Make rb increasing (a loop's parameters increase modulo 1).
  for (std::size_t j = 1; j < nb; ++j)
    while (rb[j] < rb[j - 1]) rb[j] += 1.0;
  std::size_t i = 0, j = 0;
  while (i < na || j < nb) {
    const double next_a = i < na ? (i + 1 < na ? ra[i + 1] : 1.0) : 1e300;
    const double next_b = j < nb ? (j + 1 < nb ? rb[j + 1] : rb[0] + 1.0) : 1e300;
    const int ai = a[i % na], bj = b[(b0 + j) % nb];
    if (next_a <= next_b) {
      out.push_back({ai, a[(i + 1) % na], bj});
      ++i;
    } else {
      out.push_back({ai, b[(b0 + j + 1) % nb], bj});
      ++j;
    }
  }
}

PortDisk make_port_disk(const Port& port) {
  const int n = static_cast<int>(port.ring.size());
  AM_ASSERT(n >= 3, "port without a ring");
  PortDisk disk;
  const double two_pi = 2.0 * std::acos(-1.0);
  const double r = port.radius;
  const double h = two_pi * r / n;           // ring edge length
  const double dr = h * std::sqrt(3.0) / 2;  // row height of equilateral triangles
  // Outer loop: the ring itself, parameter in turns measured from u.
  std::vector<int> loop(static_cast<std::size_t>(n));
  std::vector<double> param(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    loop[static_cast<std::size_t>(k)] = k;
    param[static_cast<std::size_t>(k)] = (two_pi * k / n + port.phase) / two_pi;
  }
  int level = 1;
  double shift = param[0] + 0.5 / n;
  while (true) {
    const double ri = r - level * dr;
    const int ni = static_cast<int>(std::lround(two_pi * ri / h));
    if (ri <= 0.5 * dr || ni < 4) break;
    std::vector<int> inner(static_cast<std::size_t>(ni));
    std::vector<double> tin(static_cast<std::size_t>(ni));
    for (int k = 0; k < ni; ++k) {
      const double t = shift + static_cast<double>(k) / ni;
      const double ang = two_pi * t;
      inner[static_cast<std::size_t>(k)] = n + static_cast<int>(disk.interior.size());
      tin[static_cast<std::size_t>(k)] = t;
      disk.interior.push_back(port.centre + ri * (std::cos(ang) * port.u + std::sin(ang) * port.v));
    }
    stitch_loops(loop, param, inner, tin, disk.triangles);
    loop = std::move(inner);
    param = std::move(tin);
    shift += 0.5 / ni;
    ++level;
  }
  // Fan the last loop to the centre.
  const int c = n + static_cast<int>(disk.interior.size());
  disk.interior.push_back(port.centre);
  for (std::size_t k = 0; k < loop.size(); ++k)
    disk.triangles.push_back({loop[k], loop[(k + 1) % loop.size()], c});
  return disk;
}

}  // namespace arbormesh::core
