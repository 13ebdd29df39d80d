#pragma once
// LAS files written at test time (cloud_readers_test.cpp, mutation_test.cpp, the read bench's
// generator): any version 1.0-1.4 and point format 0-10, extra-byte fields, and fields to make
// a header lie. Written after the ASPRS LAS specification R15, independently of the reader.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace arbormesh::test {

/// One extra-byte field (LAS R15 table 24): data type 1-10, optional scale and offset.
struct LasExtraField {
  std::string name;
  int type = 9;  ///< 1 uchar, 2 char, 3 ushort, 4 short, 5 ulong, 6 long, 7 ulonglong, 8 longlong, 9 float, 10 double
  double scale = 0, offset = 0;  ///< 0 scale = none written
  std::vector<double> values;    ///< one per point, in the field's units (before the raw encoding)
};

struct LasSpec {
  int minor = 2;   ///< version 1.minor
  int format = 0;  ///< point data format 0-10
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint16_t> intensity;  ///< one per point, or empty (0)
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.001);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<LasExtraField> extra;
  // Corruption (for the error tests): values written instead of the true ones when set.
  long long legacy_count = -1;  ///< -1: the true count (0 for formats 6-10 in 1.4)
  long long count64 = -1;       ///< LAS 1.4's count; -1: the true count
  bool bounds_given = false;
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  int header_size = -1;      ///< -1: the version's
  int record_length = -1;    ///< -1: the format's plus the extra bytes
  int raw_format_bits = 0;   ///< or-ed into the format byte (0x80: laszip's compressed bit)
};

inline int las_format_size(int format) {
  static const int sizes[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  return sizes[format];
}

inline std::size_t las_extra_size(int type) {
  static const std::size_t sizes[] = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
  return sizes[type];
}

/// The bytes of a LAS file as `spec` describes it.
inline std::string write_las(const LasSpec& s) {
  const int header = s.header_size >= 0 ? s.header_size : s.minor >= 4 ? 375 : s.minor == 3 ? 235 : 227;
  std::size_t extra_bytes = 0;
  for (const auto& f : s.extra) extra_bytes += las_extra_size(f.type);
  const int record = s.record_length >= 0 ? s.record_length : las_format_size(s.format) + static_cast<int>(extra_bytes);
  const std::size_t vlr = s.extra.empty() ? 0 : 54 + 192 * s.extra.size();
  const std::size_t offset = static_cast<std::size_t>(std::max(header, 227)) + vlr;
  std::string b(offset, '\0');
  auto put = [&](std::size_t at, const auto& v) {
    if (b.size() < at + sizeof v) b.resize(at + sizeof v, '\0');
    std::memcpy(&b[at], &v, sizeof v);
  };
  b.replace(0, 4, "LASF");
  put(24, static_cast<std::uint8_t>(1));
  put(25, static_cast<std::uint8_t>(s.minor));
  const char software[] = "arbormesh tests";
  std::memcpy(&b[58], software, sizeof software);
  put(94, static_cast<std::uint16_t>(header));
  put(96, static_cast<std::uint32_t>(offset));
  put(100, static_cast<std::uint32_t>(s.extra.empty() ? 0 : 1));
  put(104, static_cast<std::uint8_t>(s.format | s.raw_format_bits));
  put(105, static_cast<std::uint16_t>(record));
  const std::size_t n = s.points.size();
  const long long legacy = s.legacy_count >= 0 ? s.legacy_count : (s.minor >= 4 && s.format >= 6 ? 0 : static_cast<long long>(n));
  put(107, static_cast<std::uint32_t>(legacy));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : s.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (s.bounds_given) {
    lo = s.min;
    hi = s.max;
  }
  for (int k = 0; k < 3; ++k) {
    put(131 + 8 * k, s.scale[k]);
    put(155 + 8 * k, s.offset[k]);
    put(179 + 16 * k, hi[k]);
    put(187 + 16 * k, lo[k]);
  }
  if (s.minor >= 4 && header >= 375) put(247, static_cast<std::uint64_t>(s.count64 >= 0 ? s.count64 : static_cast<long long>(n)));
  if (!s.extra.empty()) {
    const std::size_t at = static_cast<std::size_t>(std::max(header, 227));
    const char user[] = "LASF_Spec";
    std::memcpy(&b[at + 2], user, sizeof user);
    put(at + 18, static_cast<std::uint16_t>(4));
    put(at + 20, static_cast<std::uint16_t>(192 * s.extra.size()));
    for (std::size_t d = 0; d < s.extra.size(); ++d) {
      const std::size_t p = at + 54 + 192 * d;
      const LasExtraField& f = s.extra[d];
      put(p + 2, static_cast<std::uint8_t>(f.type));
      put(p + 3, static_cast<std::uint8_t>(f.scale != 0 ? 0x18 : 0));
      std::memcpy(&b[p + 4], f.name.data(), std::min<std::size_t>(f.name.size(), 32));
      if (f.scale != 0) {
        put(p + 112, f.scale);
        put(p + 136, f.offset);
      }
    }
  }
  b.resize(offset + n * static_cast<std::size_t>(record), '\0');
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = offset + i * static_cast<std::size_t>(record);
    for (int k = 0; k < 3; ++k)
      put(at + 4 * k, static_cast<std::int32_t>(std::llround((s.points[i][k] - s.offset[k]) / s.scale[k])));
    if (!s.intensity.empty()) put(at + 12, s.intensity[i]);
    std::size_t e = static_cast<std::size_t>(las_format_size(s.format));
    for (const auto& f : s.extra) {
      const double raw = f.scale != 0 ? std::round((f.values[i] - f.offset) / f.scale) : f.values[i];
      switch (f.type) {
        case 1: put(at + e, static_cast<std::uint8_t>(raw)); break;
        case 2: put(at + e, static_cast<std::int8_t>(raw)); break;
        case 3: put(at + e, static_cast<std::uint16_t>(raw)); break;
        case 4: put(at + e, static_cast<std::int16_t>(raw)); break;
        case 5: put(at + e, static_cast<std::uint32_t>(raw)); break;
        case 6: put(at + e, static_cast<std::int32_t>(raw)); break;
        case 7: put(at + e, static_cast<std::uint64_t>(raw)); break;
        case 8: put(at + e, static_cast<std::int64_t>(raw)); break;
        case 9: put(at + e, static_cast<float>(raw)); break;
        default: put(at + e, raw); break;
      }
      e += las_extra_size(f.type);
    }
  }
  return b;
}

}  // namespace arbormesh::test
