#pragma once
/// @file frames.h
/// Rotation-minimising frames along a polyline: the one home of the parallel-transport step
/// the tree model uses for the port rings and the tubes use for their sweep.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "arbormesh/core/port.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::core {

/// Rotates `u` by the smallest rotation taking unit `from` onto unit `to` (one step of discrete
/// parallel transport along a polyline; Rodrigues' formula). For a U-turn (from = -to), where
/// that rotation is not unique, `u` is returned as it is.
inline Eigen::Vector3d transport(const Eigen::Vector3d& u, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const double c = from.dot(to);
  if (c < -1.0 + tolerance::kRounding) return u;
  const Eigen::Vector3d k = from.cross(to);
  return u + k.cross(u) + k.cross(k.cross(u)) / (1.0 + c);
}

/// The unit vector along the part of `u` perpendicular to unit `axis`, or any_perpendicular(axis)
/// when `u` is (nearly) parallel to it.
inline Eigen::Vector3d orthonormal_to(const Eigen::Vector3d& u, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d w = u - u.dot(axis) * axis;
  const double n = w.norm();
  return n > tolerance::kContact ? Eigen::Vector3d(w / n) : any_perpendicular(axis);
}

}  // namespace arbormesh::core
