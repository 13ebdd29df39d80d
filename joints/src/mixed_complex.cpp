#include "mixed_complex.h"

#include <Eigen/Geometry>
#include <cmath>
#include "arbormesh/core/tolerance.h"

namespace arbormesh::joints::detail {

namespace tolerance = core::tolerance;

int MixedComplex::locate(const Eigen::Vector3d& x, int start) const {
  if (start < 0 || static_cast<std::size_t>(start) >= cells.size()) return -1;
  int c = start, previous = -1;
  for (int step = 0; step < 2000; ++step) {
    const auto& t = cells[static_cast<std::size_t>(c)];
    // Barycentric coordinates below -1e-12 count as outside: a point on an edge or a vertex
    // shared by many cells (the skin mesh's vertices lie on cell edges) would otherwise walk
    // round it on rounding noise.
    const double outside = -tolerance::kRounding * (t[1] - t[0]).dot((t[2] - t[0]).cross(t[3] - t[0]));
    int next = -1;
    // Rotate the first face tested so that the walk cannot cycle on degenerate cells.
    for (int j = 0; j < 4 && next < 0; ++j) {
      const int i = (j + step) & 3;
      const int n = neighbours[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
      if (n == previous && n >= 0) continue;
      // x beyond the face opposite vertex i: replacing vertex i by x flips the orientation.
      std::array<Eigen::Vector3d, 4> q = t;
      q[static_cast<std::size_t>(i)] = x;
      const double o = (q[1] - q[0]).dot((q[2] - q[0]).cross(q[3] - q[0]));
      if (o < outside) next = n >= 0 ? n : -2;
    }
    if (next == -1) return c;
    if (next == -2) return -1;
    previous = c;
    c = next;
  }
  return -1;
}

Eigen::Vector3d MixedComplex::snap(Eigen::Vector3d x, int* cell) const {
  int c = *cell;
  for (int k = 0; k < 6; ++k) {
    const int found = locate(x, c);
    if (found < 0) break;
    c = found;
    const Quadric& q = quadrics[static_cast<std::size_t>(quadric[static_cast<std::size_t>(c)])];
    const Eigen::Vector3d g = q.gradient(x);
    const double gg = g.squaredNorm();
    if (!(gg > 0.0)) break;
    const Eigen::Vector3d step = (q.value(x) / gg) * g;
    x -= step;
    if (step.squaredNorm() < 1e-24 * (1.0 + x.squaredNorm())) break;
  }
  *cell = c;
  return x;
}

double MixedComplex::snap_on_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double rho,
                                 int cell) const {
  int c = cell;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d x = origin + rho * dir;
    const int found = locate(x, c);
    if (found < 0) break;
    c = found;
    const Quadric& q = quadrics[static_cast<std::size_t>(quadric[static_cast<std::size_t>(c)])];
    const double d = q.gradient(x).dot(dir);
    if (!(std::abs(d) > 0.0)) break;
    const double step = q.value(x) / d;
    rho -= step;
    if (std::abs(step) < tolerance::kRounding * (1.0 + std::abs(rho))) break;
  }
  return rho;
}

}  // namespace arbormesh::joints::detail
