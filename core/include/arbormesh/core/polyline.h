#pragma once
/// @file polyline.h
/// Polyline helpers shared by the modules that walk a centre line (skeleton's branch curves,
/// branches' tube sweeps).

#include <Eigen/Core>
#include <vector>

namespace arbormesh::core {

/// Cumulative arc length at each point of a polyline: arc[0] = 0 and
/// arc[i] = arc[i - 1] + |points[i] - points[i - 1]| (same size as `points`; empty for none).
inline std::vector<double> arc_lengths(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> arc(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) arc[i] = arc[i - 1] + (points[i] - points[i - 1]).norm();
  return arc;
}

}  // namespace arbormesh::core
