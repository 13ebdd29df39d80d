// LAS 1.0-1.4 point clouds (ASPRS LAS specification R15, 2019): the public header block, the
// variable-length records (extra-byte descriptions, `LASF_Spec` record 4, also as extended
// records in 1.4), and point formats 0-10. Every size and count in the header is checked
// against the file before anything is read or reserved, so that a corrupted header gives an
// InputError and never a huge allocation.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "cloud_readers.h"
#include "text_file.h"

namespace arbormesh::skeleton::detail {

using core::InputError;

namespace {

// Bytes of each point format's standard fields (R15 table 7 onwards); extra bytes follow.
constexpr int kFormatSize[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
// Smallest public header of each minor version (1.0-1.2: 227, 1.3: 235, 1.4: 375).
int min_header_size(int minor) { return minor >= 4 ? 375 : minor == 3 ? 235 : 227; }

template <class T>
T get(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);  // LAS is little endian, as x86-64 and aarch64
  return v;
}

std::string fixed_string(const std::string& b, std::size_t at, std::size_t size) {
  std::string s = b.substr(at, size);
  const std::size_t nul = s.find('\0');
  return nul == std::string::npos ? s : s.substr(0, nul);
}

/// One extra-byte field of every point record (R15 table 24).
struct ExtraField {
  std::string name;
  int type = 0;               ///< 0 = undocumented bytes, 1-10 scalar, 11-30 deprecated tuples
  std::size_t offset = 0;     ///< within the record
  std::size_t size = 0;       ///< bytes
  double scale = 1, shift = 0;
};

std::size_t extra_base_size(int type) {
  static const std::size_t sizes[] = {0, 1, 1, 2, 2, 4, 4, 8, 8, 4, 8};
  const int base = type <= 10 ? type : type <= 20 ? type - 10 : type - 20;
  return sizes[base];
}

double extra_value(const std::string& b, std::size_t at, int type) {
  const int base = type <= 10 ? type : type <= 20 ? type - 10 : type - 20;
  switch (base) {
    case 1: return get<std::uint8_t>(b, at);
    case 2: return get<std::int8_t>(b, at);
    case 3: return get<std::uint16_t>(b, at);
    case 4: return get<std::int16_t>(b, at);
    case 5: return get<std::uint32_t>(b, at);
    case 6: return get<std::int32_t>(b, at);
    case 7: return static_cast<double>(get<std::uint64_t>(b, at));
    case 8: return static_cast<double>(get<std::int64_t>(b, at));
    case 9: return get<float>(b, at);
    case 10: return get<double>(b, at);
    default: return 0;
  }
}

/// The full header and where its parts lie.
struct Layout {
  LasHeader header;
  std::size_t header_size = 0, point_offset = 0;
  std::vector<ExtraField> extra;
};

/// Extra-byte descriptions of one record's payload at `at`, `length` bytes.
void read_extra_descriptions(const std::string& b, std::size_t at, std::size_t length, int record_length,
                             int standard, const std::string& path, Layout& layout) {
  if (length % 192 != 0)
    throw InputError(path, 0,
                     "the extra-bytes record is " + std::to_string(length) +
                         " bytes long, not a multiple of the 192 bytes of one field's description");
  std::size_t offset = static_cast<std::size_t>(standard);
  for (std::size_t d = 0; d < length / 192; ++d) {
    const std::size_t p = at + d * 192;
    ExtraField f;
    f.type = get<std::uint8_t>(b, p + 2);
    const int options = get<std::uint8_t>(b, p + 3);
    f.name = fixed_string(b, p + 4, 32);
    if (f.type > 30)
      throw InputError(path, 0, "extra-bytes field '" + f.name + "' has data type " + std::to_string(f.type) +
                                    " (known: 0-30)");
    const std::size_t count = f.type <= 10 ? 1 : f.type <= 20 ? 2 : 3;
    f.size = f.type == 0 ? static_cast<std::size_t>(options) : extra_base_size(f.type) * count;
    if (f.type != 0 && (options & 0x08)) f.scale = get<double>(b, p + 112);
    if (f.type != 0 && (options & 0x10)) f.shift = get<double>(b, p + 136);
    if (!std::isfinite(f.scale) || !std::isfinite(f.shift))
      throw InputError(path, 0, "extra-bytes field '" + f.name + "' has a scale or offset that is not a number");
    f.offset = offset;
    offset += f.size;
    if (offset > static_cast<std::size_t>(record_length))
      throw InputError(path, 0,
                       "the extra-bytes fields need " + std::to_string(offset - static_cast<std::size_t>(standard)) +
                           " bytes per point but the records have " + std::to_string(record_length - standard) +
                           " beyond point format " + std::to_string(layout.header.point_format) + "'s " +
                           std::to_string(standard));
    layout.header.extra_fields.push_back(f.name);
    layout.extra.push_back(f);
  }
}

Layout parse_layout(const std::string& b, const std::string& path) {
  const std::string ext = to_lower(std::filesystem::path(path).extension().string());
  if (b.size() < 227)
    throw InputError(path, 0,
                     "not a LAS file: " + std::to_string(b.size()) + " bytes, shorter than a LAS header (227 bytes)");
  if (b.compare(0, 4, "LASF") != 0) throw InputError(path, 0, "not a LAS file: it does not start with 'LASF'");
  Layout L;
  LasHeader& h = L.header;
  const int raw_format = get<std::uint8_t>(b, 104);
  // laszip marks compressed points by setting bit 7 (bit 6 in early versions) of the format.
  h.compressed = (raw_format & 0xC0) != 0 || ext == ".laz";
  if (h.compressed) throw_laz(path);
  h.version_major = get<std::uint8_t>(b, 24);
  h.version_minor = get<std::uint8_t>(b, 25);
  if (h.version_major != 1 || h.version_minor > 4)
    throw InputError(path, 0,
                     "LAS version " + std::to_string(h.version_major) + "." + std::to_string(h.version_minor) +
                         " is not one arbormesh reads (1.0 to 1.4)");
  L.header_size = get<std::uint16_t>(b, 94);
  L.point_offset = get<std::uint32_t>(b, 96);
  const std::uint32_t vlr_count = get<std::uint32_t>(b, 100);
  h.point_format = raw_format;
  h.record_length = get<std::uint16_t>(b, 105);
  const std::string version = std::to_string(h.version_major) + "." + std::to_string(h.version_minor);
  if (L.header_size < static_cast<std::size_t>(min_header_size(h.version_minor)))
    throw InputError(path, 0,
                     "the header size is " + std::to_string(L.header_size) + " bytes; LAS " + version + " needs " +
                         std::to_string(min_header_size(h.version_minor)));
  if (L.header_size > b.size() || L.point_offset > b.size())
    throw InputError(path, 0,
                     "the header says it is " + std::to_string(L.header_size) + " bytes and the points start at byte " +
                         std::to_string(L.point_offset) + ", but the file has " + std::to_string(b.size()) +
                         " bytes (truncated?)");
  if (L.point_offset < L.header_size)
    throw InputError(path, 0,
                     "the points start at byte " + std::to_string(L.point_offset) + ", inside the " +
                         std::to_string(L.header_size) + "-byte header");
  if (h.point_format > 10)
    throw InputError(path, 0, "point data format " + std::to_string(h.point_format) + " is not a LAS one (0 to 10)");
  const int standard = kFormatSize[h.point_format];
  if (h.record_length < standard)
    throw InputError(path, 0,
                     "point records of " + std::to_string(h.record_length) + " bytes are shorter than point format " +
                         std::to_string(h.point_format) + "'s " + std::to_string(standard));
  for (int k = 0; k < 3; ++k) {
    h.scale[k] = get<double>(b, 131 + 8 * k);
    h.offset[k] = get<double>(b, 155 + 8 * k);
    h.max[k] = get<double>(b, 179 + 16 * k);
    h.min[k] = get<double>(b, 187 + 16 * k);
    const char axis = "xyz"[k];
    if (!std::isfinite(h.scale[k]) || h.scale[k] == 0.0 || !std::isfinite(h.offset[k]))
      throw InputError(path, 0,
                       std::string("the ") + axis + " scale factor (" + core::format_number(h.scale[k]) +
                           ") or offset (" + core::format_number(h.offset[k]) + ") is not a usable number");
    if (!std::isfinite(h.min[k]) || !std::isfinite(h.max[k]))
      throw InputError(path, 0, std::string("the header's ") + axis + " bounds are not numbers");
  }
  // Point count: the legacy 32-bit field, or LAS 1.4's 64-bit one (formats 6-10 leave the legacy
  // one 0).
  const std::uint64_t legacy = get<std::uint32_t>(b, 107);
  h.point_count = legacy;
  std::size_t data_limit = b.size();  // where the points must end at the latest
  if (h.version_minor >= 4) {
    const std::uint64_t count64 = get<std::uint64_t>(b, 247);
    if (legacy != 0 && count64 != 0 && legacy != count64)
      throw InputError(path, 0,
                       "the header gives two point counts that differ: " + std::to_string(legacy) + " (legacy) and " +
                           std::to_string(count64) + " (LAS 1.4)");
    if (legacy == 0) h.point_count = count64;
    const std::uint64_t evlr_start = get<std::uint64_t>(b, 235);
    const std::uint32_t evlr_count = get<std::uint32_t>(b, 243);
    if (evlr_count > 0 && evlr_start >= L.point_offset && evlr_start <= b.size())
      data_limit = static_cast<std::size_t>(evlr_start);
  }
  if (h.version_minor >= 3) {
    const std::uint64_t waveform = get<std::uint64_t>(b, 227);
    if (waveform >= L.point_offset && waveform < data_limit) data_limit = static_cast<std::size_t>(waveform);
  }
  // Variable-length records: each must lie between the header and the points.
  std::size_t at = L.header_size;
  for (std::uint32_t v = 0; v < vlr_count; ++v) {
    if (at + 54 > L.point_offset)
      throw InputError(path, 0,
                       "variable-length record " + std::to_string(v + 1) + " of " + std::to_string(vlr_count) +
                           " starts at byte " + std::to_string(at) + " and runs into the points (byte " +
                           std::to_string(L.point_offset) + ")");
    const std::string user = fixed_string(b, at + 2, 16);
    const int id = get<std::uint16_t>(b, at + 18);
    const std::size_t length = get<std::uint16_t>(b, at + 20);
    if (at + 54 + length > L.point_offset)
      throw InputError(path, 0,
                       "variable-length record " + std::to_string(v + 1) + " ('" + user + "' " + std::to_string(id) +
                           ", " + std::to_string(length) + " bytes) runs into the points at byte " +
                           std::to_string(L.point_offset));
    if (user == "LASF_Spec" && id == 4)
      read_extra_descriptions(b, at + 54, length, h.record_length, standard, path, L);
    at += 54 + length;
  }
  // Extended records (1.4) may hold the extra-byte description instead.
  if (h.version_minor >= 4 && L.extra.empty() && data_limit < b.size()) {
    std::size_t e = data_limit;
    const std::uint32_t evlr_count = get<std::uint32_t>(b, 243);
    for (std::uint32_t v = 0; v < evlr_count && e + 60 <= b.size(); ++v) {
      const std::string user = fixed_string(b, e + 2, 16);
      const int id = get<std::uint16_t>(b, e + 18);
      const std::uint64_t length = get<std::uint64_t>(b, e + 20);
      if (length > b.size() - e - 60)
        throw InputError(path, 0, "extended variable-length record " + std::to_string(v + 1) + " runs past the end of the file");
      if (user == "LASF_Spec" && id == 4)
        read_extra_descriptions(b, e + 60, static_cast<std::size_t>(length), h.record_length, standard, path, L);
      e += 60 + static_cast<std::size_t>(length);
    }
  }
  // The points must fit in the file, and the file must not hold more of them than declared.
  const std::size_t room = data_limit >= L.point_offset ? data_limit - L.point_offset : 0;
  const std::size_t record = static_cast<std::size_t>(h.record_length);
  if (h.point_count > room / record)
    throw InputError(path, 0,
                     "the header declares " + std::to_string(h.point_count) + " points of " + std::to_string(record) +
                         " bytes from byte " + std::to_string(L.point_offset) + ", but the file holds only " +
                         std::to_string(room / record) + " (truncated, or a wrong point count)");
  const std::size_t left = room - static_cast<std::size_t>(h.point_count) * record;
  if (left >= record)
    throw InputError(path, 0,
                     "the file holds " + std::to_string(left) + " bytes after the " + std::to_string(h.point_count) +
                         " points its header declares, room for " + std::to_string(left / record) +
                         " more: the point count is wrong");
  if (h.point_count == 0) throw InputError(path, 0, "the header declares no points");
  return L;
}

}  // namespace

[[noreturn]] void throw_laz(const std::string& path) {
  throw InputError(path, 0,
                   "LAZ (compressed LAS) cannot be read; convert it first: pdal translate " + path +
                       " out.las  (or laszip -i " + path + " -o out.las)");
}

LasHeader parse_las_header(const std::string& bytes, const std::string& path) { return parse_layout(bytes, path).header; }

PointCloud read_las_cloud(const std::string& b, const std::string& path, const CloudReadOptions& options) {
  const Layout L = parse_layout(b, path);
  const LasHeader& h = L.header;
  const std::size_t n = static_cast<std::size_t>(h.point_count);
  const std::size_t record = static_cast<std::size_t>(h.record_length);
  auto raw = [&](std::size_t i, int k) {
    return get<std::int32_t>(b, L.point_offset + i * record + 4 * static_cast<std::size_t>(k));
  };
  // The points' own bounds, against the header's: a header that lies about them has a wrong
  // count, scale or offset (or was edited by hand). The tolerance covers headers that store the
  // bounds rounded (to float, or before quantization).
  Eigen::Array3i lo = Eigen::Array3i::Constant(std::numeric_limits<int>::max()), hi = -lo - 1;
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t v = raw(i, k);
      lo[k] = std::min(lo[k], v);
      hi[k] = std::max(hi[k], v);
    }
  Eigen::Vector3d data_min, data_max;
  bool lies = false;
  for (int k = 0; k < 3; ++k) {
    const double a = lo[k] * h.scale[k] + h.offset[k], z = hi[k] * h.scale[k] + h.offset[k];
    data_min[k] = std::min(a, z);
    data_max[k] = std::max(a, z);
    const double tol =
        std::max(2 * std::fabs(h.scale[k]), 1e-6 * std::max({1.0, std::fabs(h.min[k]), std::fabs(h.max[k])}));
    lies = lies || data_min[k] < h.min[k] - tol || data_max[k] > h.max[k] + tol;
  }
  PointCloud cloud;
  cloud.path = path;
  cloud.format = "LAS " + std::to_string(h.version_major) + "." + std::to_string(h.version_minor) +
                 " point format " + std::to_string(h.point_format);
  if (lies) {
    auto corner = [](const Eigen::Vector3d& v) {
      return "[" + core::format_number(v.x(), "%.10g") + ", " + core::format_number(v.y(), "%.10g") + ", " +
             core::format_number(v.z(), "%.10g") + "]";
    };
    const std::string what = "the points span " + corner(data_min) + " - " + corner(data_max) +
                             ", outside the header's bounds " + corner(h.min) + " - " + corner(h.max);
    if (!options.tolerate_bad_bounds)
      throw InputError(path, 0,
                       what + ": the header lies (a wrong point count, scale or offset?); lasinfo -repair_bb or pdal "
                              "translate rewrites the bounds");
    cloud.warnings.push_back(what + " (the points' own bounds are used)");
  }
  cloud.origin = lies ? local_origin(data_min, data_max) : local_origin(h.min, h.max);
  // Which intensity: the standard field, an extra-byte field, or none.
  const ExtraField* field = nullptr;
  const bool standard_intensity = options.intensity_field.empty() || iequals(options.intensity_field, "intensity");
  if (!standard_intensity && !iequals(options.intensity_field, "none")) {
    for (const ExtraField& f : L.extra)
      if (iequals(f.name, options.intensity_field)) field = &f;
    if (!field || field->type == 0) {
      std::string known;
      for (const ExtraField& f : L.extra) known += ", " + f.name;
      throw InputError(path, 0,
                       "--intensity-field " + options.intensity_field + ": no such " + (field ? "typed " : "") +
                           "field (the file has: intensity" + known + ")");
    }
  }
  cloud.intensity_name = field ? field->name : standard_intensity ? "intensity" : "";
  cloud.points.resize(n);
  if (standard_intensity || field) cloud.intensity.resize(n);
  // Local coordinates: X * scale + (offset - origin), every term in double precision.
  const Eigen::Vector3d shift = h.offset - cloud.origin;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = L.point_offset + i * record;
    Eigen::Vector3d& p = cloud.points[i];
    for (int k = 0; k < 3; ++k) p[k] = raw(i, k) * h.scale[k] + shift[k];
    if (field) {
      const double v = extra_value(b, at + field->offset, field->type) * field->scale + field->shift;
      if (!to_intensity(v, cloud.intensity[i]))
        throw InputError(path, 0,
                         "point " + std::to_string(i) + ": extra-bytes field '" + field->name + "' is " +
                             core::format_number(v) + ", not a finite number of float range");
    } else if (standard_intensity) {
      cloud.intensity[i] = get<std::uint16_t>(b, at + 12);
    }
  }
  drop_constant_intensity(cloud);
  return cloud;
}

}  // namespace arbormesh::skeleton::detail
