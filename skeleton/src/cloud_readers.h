#pragma once
// The per-format point-cloud readers behind read_point_cloud (cloud_io.h), and what they share:
// the choice of the local origin and the check of the intensity.

#include <cmath>
#include <limits>
#include <string>

#include "arbormesh/skeleton/cloud_io.h"

namespace arbormesh::skeleton::detail {

/// LAS (las_reader.cpp). `bytes` is the whole file.
PointCloud read_las_cloud(const std::string& bytes, const std::string& path, const CloudReadOptions& options);
/// The checked header of a LAS file's bytes (las_reader.cpp).
LasHeader parse_las_header(const std::string& bytes, const std::string& path);
/// Text clouds (cloud_readers.cpp). `text` as read_text_file gives it.
PointCloud read_text_cloud(const std::string& text, const std::string& path, const CloudReadOptions& options);
/// PLY vertex clouds (cloud_readers.cpp). `bytes` is the whole file.
PointCloud read_ply_cloud(const std::string& bytes, const std::string& path, const CloudReadOptions& options);

/// The local origin for coordinates between `min` and `max` (cloud_io.h): zero when all lie
/// within 10,000 units of zero, else `min` rounded down to whole units.
Eigen::Vector3d local_origin(const Eigen::Vector3d& min, const Eigen::Vector3d& max);

/// `v` as a float intensity; false when it is not finite or beyond float's range.
inline bool to_intensity(double v, float& out) {
  // Checked before the cast: a double beyond float's range does not convert.
  if (!(std::fabs(v) <= static_cast<double>(std::numeric_limits<float>::max()))) return false;
  out = static_cast<float>(v);
  return true;
}

/// Moves the points (in file coordinates) to local_origin of their bounds.
void move_to_local_origin(PointCloud& cloud);

/// Drops an intensity that is the same at every point (it carries nothing), with a warning.
void drop_constant_intensity(PointCloud& cloud);

/// The LAZ refusal: `FILE: LAZ (compressed LAS) cannot be read; convert it first: ...`.
[[noreturn]] void throw_laz(const std::string& path);

}  // namespace arbormesh::skeleton::detail
