#pragma once
/// @file morton.h
/// Private to joints/: a Morton (Z-order) key, for putting points that are near each other in
/// space near each other in memory or in a sequence of queries.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>

namespace arbormesh::joints::detail {

/// Position of p along a Morton curve through the box [lo, hi], 21 bits per axis (points
/// outside the box are clamped onto it).
inline std::uint64_t morton_key(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  constexpr double kCells = 2097151.0;  // 2^21 - 1
  std::uint64_t c[3];
  for (int a = 0; a < 3; ++a) {
    const double extent = hi[a] - lo[a];
    const double u = extent > 0.0 ? (p[a] - lo[a]) / extent : 0.0;
    c[a] = static_cast<std::uint64_t>(std::clamp(u, 0.0, 1.0) * kCells);
  }
  std::uint64_t key = 0;
  for (int bit = 20; bit >= 0; --bit)
    for (int a = 0; a < 3; ++a) key = (key << 1) | ((c[a] >> bit) & 1u);
  return key;
}

}  // namespace arbormesh::joints::detail
