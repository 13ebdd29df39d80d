#include "arbormesh/core/port_disk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace arbormesh::core;

namespace {
Port make_port(const Eigen::Vector3d& c, const Eigen::Vector3d& axis, double r, int n, double phase) {
  Port p;
  p.centre = c;
  p.axis = axis.normalized();
  p.u = any_perpendicular(p.axis);
  p.v = p.axis.cross(p.u);
  p.radius = r;
  p.phase = phase;
  make_ring(p, n);
  return p;
}
}  // namespace

TEST(PortDisk, IsAFlatOrientedDiskBoundedByTheRing) {
  for (int n : {6, 7, 12, 24, 30, 61}) {
    const Port p = make_port({1, 2, 3}, {0.3, -0.2, 0.9}, 0.7, n, 0.1 * n);
    const PortDisk d = make_port_disk(p);
    std::vector<Eigen::Vector3d> pos = p.ring;
    pos.insert(pos.end(), d.interior.begin(), d.interior.end());
    std::map<std::pair<int, int>, int> directed;
    double area = 0;
    double min_angle = 180;
    for (const auto& t : d.triangles) {
      for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
      const Eigen::Vector3d nrm = (pos[t[1]] - pos[t[0]]).cross(pos[t[2]] - pos[t[0]]);
      EXPECT_GT(nrm.dot(p.axis), 0.0) << "n=" << n;  // counter-clockwise about the axis
      area += 0.5 * nrm.norm();
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d a = (pos[t[(k + 1) % 3]] - pos[t[k]]).normalized();
        const Eigen::Vector3d b = (pos[t[(k + 2) % 3]] - pos[t[k]]).normalized();
        min_angle = std::min(min_angle, std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180 / M_PI);
      }
    }
    for (const auto& q : d.interior) EXPECT_NEAR((q - p.centre).dot(p.axis), 0.0, 1e-12);
    // Boundary edges: exactly the ring's, in ring order.
    std::size_t boundary = 0;
    for (const auto& [e, c] : directed) {
      EXPECT_EQ(c, 1);
      if (!directed.count({e.second, e.first})) {
        ++boundary;
        EXPECT_LT(e.first, n);
        EXPECT_EQ(e.second, (e.first + 1) % n);
      }
    }
    EXPECT_EQ(boundary, static_cast<std::size_t>(n));
    const double polygon = 0.5 * n * std::sin(2 * M_PI / n) * p.radius * p.radius;
    EXPECT_NEAR(area, polygon, 1e-9 * polygon);
    EXPECT_GT(min_angle, 20.0) << "n=" << n;
    // Deterministic: the same port gives the same disk, bit for bit.
    const PortDisk again = make_port_disk(p);
    EXPECT_EQ(again.interior, d.interior);
    EXPECT_EQ(again.triangles, d.triangles);
  }
}
