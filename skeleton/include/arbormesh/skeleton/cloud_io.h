#pragma once
/// @file cloud_io.h
/// Reading laser scans (paper §3) into a PointCloud, and writing one back as PLY with per-point
/// labels. Formats:
///  - LAS 1.0-1.4, uncompressed, point formats 0-10, extra-byte fields (`LASF_Spec` record 4);
///    LAZ (compressed) files are refused with a message naming a conversion;
///  - text: `x y z [intensity ...]` per line (.xyz, .txt, .csv, .asc, .pts), space, tab or comma
///    separated, an optional header line naming the columns, `#` and `//` comments, CRLF;
///    a .pts file may start with its point count;
///  - PLY: a `vertex` element with x, y, z (float or double) and no edges or faces, ASCII or
///    binary little or big endian.
///
/// Coordinates: LAS scale and offset are applied in double precision, then the local origin is
/// subtracted (PointCloud::origin): zero when every coordinate lies within 10,000 units of
/// zero, else the minimum corner (of the LAS header's bounds, or of the points) rounded down to
/// whole units. Millimetres survive coordinates thousands of kilometres out.
///
/// Intensity: LAS `intensity`, the text column or PLY property named `intensity` (or `i`,
/// `scalar_intensity`, else the first `scalar_*` one), the 4th column of a text file without a
/// header; or the field CloudReadOptions::intensity_field names (a LAS extra-byte field, a
/// text column name or 1-based column number, a PLY property). An intensity that is the same
/// at every point carries nothing and is dropped with a warning (has_intensity() is false).

#include <string>
#include <vector>

#include "arbormesh/skeleton/point_cloud.h"

namespace arbormesh::skeleton {

/// How to read a point cloud.
struct CloudReadOptions {
  /// "" = from the extension and content; else "las", "text" or "ply".
  std::string format;
  /// The field that holds the intensity: "" = the format's own (see the file comment);
  /// "none" = no intensity; else a LAS extra-byte field, a text column (its header name, or
  /// its 1-based number), a PLY vertex property. A name the file lacks is an error.
  std::string intensity_field;
  /// LAS points outside the header's bounds (by more than max(2 scale steps, 1e-6 of the
  /// coordinate)): false = an error (the header lies: the count, scale or offset is wrong),
  /// true = a warning.
  bool tolerate_bad_bounds = false;
};

/// The LAS header fields a user (and `arbormesh check`) wants to see.
struct LasHeader {
  int version_major = 1, version_minor = 0;
  int point_format = 0;          ///< 0-10 (compression bits cleared)
  bool compressed = false;       ///< LAZ
  int record_length = 0;         ///< bytes per point, extra bytes included
  unsigned long long point_count = 0;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones(), offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  ///< declared bounds
  std::vector<std::string> extra_fields;  ///< extra-byte field names, in record order
};

/// The format of a cloud file: "las", "text" or "ply"; "" when `path` is not a point cloud.
/// By extension: .las/.laz/.xyz/.pts/.asc always; .txt/.csv when the first data lines hold 3 or
/// more numeric columns (or a header naming x, y and z) and the file is not one of the
/// skeleton tables detect_input_format recognises (QSM cylinders, treetools, SWC-like 7
/// columns); .ply when it has a vertex element and no edge or face element with items.
/// Never throws: a file that cannot be opened is not a point cloud.
std::string point_cloud_format(const std::string& path);

/// point_cloud_format(path) is not empty.
bool is_point_cloud(const std::string& path);

/// Reads the LAS header of `path` (checked as read_point_cloud checks it).
/// @throws core::InputError as read_point_cloud
LasHeader read_las_header(const std::string& path);

/// Reads every point of `path`.
/// @returns the points in their local origin (see the file comment), with intensity when the
///          file has one; `warnings` says what was dropped or doubtful
/// @throws core::InputError `FILE: ...` or `FILE:LINE: ...`: LAZ (naming `pdal translate` and
///         `laszip`), header sizes, a point count the file size does not hold, a record length
///         shorter than the point format's, NaN or infinite coordinates, points outside the
///         header's bounds, extra-byte records that do not fit, text lines with too few or
///         non-numeric columns, an empty cloud
PointCloud read_point_cloud(const std::string& path, const CloudReadOptions& options = {});

/// A per-point property written beside the coordinates.
struct PointProperty {
  std::string name;
  bool is_float = false;       ///< float32, else int32
  std::vector<double> values;  ///< one per point
};

/// Writes `cloud` as binary little-endian PLY: local coordinates as double x y z, the
/// intensity (float) when it has one, then `properties` in order. The origin is recorded in a
/// `comment origin X Y Z` line (and the unit in `comment unit NAME`). Written atomically.
/// @throws core::LogicError when a property's size is not the cloud's; core::OutputError when
///         the file cannot be written
void write_point_cloud_ply(const std::string& path, const PointCloud& cloud,
                           const std::vector<PointProperty>& properties = {});

}  // namespace arbormesh::skeleton
