#pragma once
/// @file point_cloud.h
/// A laser scan as the skeleton module reads it (paper §3): points in a local origin, with an
/// intensity per point when the file has one.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace arbormesh::skeleton {

/// The points of one scan. Coordinates are kept in double precision relative to `origin`
/// (subtracted in double precision from the file's coordinates, after LAS scale and offset),
/// so that projected coordinates hundreds of kilometres from the file's origin keep
/// millimetres; every output made from the cloud says which origin it is in.
struct PointCloud {
  std::string path;                                  ///< the file, for messages
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< file coordinates of local (0, 0, 0)
  std::vector<Eigen::Vector3d> points;               ///< local coordinates
  std::vector<float> intensity;                      ///< one per point, or empty (none in the file)
  std::string intensity_name;                        ///< the field the intensity came from
  std::string unit;                                  ///< length unit ("" = undeclared)
  std::string format;                                ///< what was read, e.g. "LAS 1.2 point format 3"
  std::vector<std::string> warnings;                 ///< what the reader dropped or doubts

  std::size_t size() const { return points.size(); }
  bool has_intensity() const { return !intensity.empty(); }
};

}  // namespace arbormesh::skeleton
