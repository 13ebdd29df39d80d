#pragma once
/// @file port.h
/// The one contract between pieces (DESIGN.md, "The port"): where a joint meets a branch, or
/// the trunk meets the ground. Computed once in the TreeModel; the joint's opening and the
/// branch's end ring are both `ring`, bit for bit.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace arbormesh::core {

struct Port {
  int id = -1;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  /// Unit axis pointing from the joint into the branch (for the ground port: up, into the trunk).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  /// Unit frame vectors with u x v = axis.
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  double radius = 0.0;
  double phase = 0.0;  ///< angle of ring[0] from u, radians
  /// The boundary template: N points centre + radius (cos t_k u + sin t_k v),
  /// t_k = 2 pi k / N + phase, counter-clockwise about `axis`. Computed once by make_ring().
  std::vector<Eigen::Vector3d> ring;
  int joint = -1;   ///< TreeModel joint on one side; -1 for the ground port
  int branch = -1;  ///< TreeModel branch on the other side

  std::size_t segments() const { return ring.size(); }
};

/// Fills port.ring with `n` points from centre, radius, u, v, phase (n >= 3).
void make_ring(Port& port, int n);

/// A unit vector perpendicular to `axis`, chosen deterministically (stable for nearby axes
/// except near the switch-over, which is documented in the implementation).
Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& axis);

}  // namespace arbormesh::core
