#include "arbormesh/core/port.h"

#include <cmath>

#include "arbormesh/core/error.h"

namespace arbormesh::core {

void make_ring(Port& port, int n) {
  AM_ASSERT(n >= 3, "a port ring needs at least 3 points");
  port.ring.resize(static_cast<std::size_t>(n));
  const double two_pi = 2.0 * std::acos(-1.0);
  for (int k = 0; k < n; ++k) {
    const double t = two_pi * k / n + port.phase;
    port.ring[static_cast<std::size_t>(k)] = port.centre + port.radius * (std::cos(t) * port.u + std::sin(t) * port.v);
  }
}

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& axis) {
  // Cross with the coordinate axis least aligned with `axis`: never degenerate.
  const Eigen::Vector3d a = axis.cwiseAbs();
  Eigen::Vector3d e = Eigen::Vector3d::UnitX();
  if (a.y() <= a.x() && a.y() <= a.z()) e = Eigen::Vector3d::UnitY();
  else if (a.z() <= a.x() && a.z() <= a.y()) e = Eigen::Vector3d::UnitZ();
  return axis.cross(e).normalized();
}

}  // namespace arbormesh::core
