// Point clouds (cloud_io.h): the format from the extension and content, text and PLY clouds,
// the local origin, and the labelled PLY writer. LAS is in las_reader.cpp.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/skeleton/read_tree.h"
#include "cloud_readers.h"
#include "ply_format.h"
#include "text_file.h"

namespace arbormesh::skeleton {

using core::InputError;

namespace detail {

Eigen::Vector3d local_origin(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  constexpr double kNear = 1e4;  // units; closer to zero, the file's coordinates are kept
  if (min.cwiseAbs().maxCoeff() <= kNear && max.cwiseAbs().maxCoeff() <= kNear) return Eigen::Vector3d::Zero();
  return min.array().floor().matrix();
}

void move_to_local_origin(PointCloud& cloud) {
  Eigen::Vector3d lo = cloud.points.front(), hi = lo;
  for (const auto& p : cloud.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  cloud.origin = local_origin(lo, hi);
  for (auto& p : cloud.points) p -= cloud.origin;
}

void drop_constant_intensity(PointCloud& cloud) {
  if (cloud.intensity.empty()) return;
  const auto [lo, hi] = std::minmax_element(cloud.intensity.begin(), cloud.intensity.end());
  if (*lo != *hi) return;
  cloud.warnings.push_back(cloud.intensity_name + " is " + core::format_number(*lo) +
                           " at every point: read as no intensity");
  cloud.intensity.clear();
  cloud.intensity_name.clear();
}

namespace {

// ---------------------------------------------------------------------------------------------
// Text clouds

/// A whole token as a double (from_chars: no locale, no copy); a leading '+' is accepted.
bool parse_number(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

constexpr std::string_view kSeparators = " \t,;";

/// Splits a line on separators, runs counting as one (so trailing ones do not make a column).
void split_fields(std::string_view line, std::vector<std::string_view>& out) { split_any(line, kSeparators, out); }

bool all_numeric(const std::vector<std::string_view>& fields) {
  double v = 0;
  for (const auto f : fields)
    if (!parse_number(f, v)) return false;
  return !fields.empty();
}

/// A column name as a header writes it: `//X`, `"x"`, `Scalar_Intensity` -> lower case, bare.
std::string column_name(std::string_view f) {
  while (!f.empty() && (f.front() == '/' || f.front() == '#' || f.front() == '"' || f.front() == '\'')) f.remove_prefix(1);
  while (!f.empty() && (f.back() == '"' || f.back() == '\'')) f.remove_suffix(1);
  return to_lower(f);
}

bool is_intensity_name(const std::string& n) {
  return n == "intensity" || n == "i" || n == "scalar_intensity" || n == "intensities";
}

/// Which columns hold x, y, z and the intensity.
struct Columns {
  int x = 0, y = 1, z = 2, intensity = -1;
  std::size_t count = 0;  ///< columns on every data line
  std::vector<std::string> names;
};

/// The intensity column the options and the header names choose (-1: none).
int choose_intensity(const Columns& c, const CloudReadOptions& o, const std::string& path, long header_line) {
  const std::string& want = o.intensity_field;
  if (iequals(want, "none")) return -1;
  if (!want.empty()) {
    long long number = 0;
    if (parse_int(want, number)) {
      if (number < 1 || number > static_cast<long long>(c.count))
        throw InputError(path, 0,
                         "--intensity-field " + want + ": the file has " + std::to_string(c.count) +
                             " columns (numbered from 1)");
      return static_cast<int>(number - 1);
    }
    if (c.names.empty())
      throw InputError(path, 0,
                       "--intensity-field " + want +
                           ": the file has no header line naming its columns; give the column's number (from 1)");
    for (std::size_t k = 0; k < c.names.size(); ++k)
      if (c.names[k] == to_lower(want)) return static_cast<int>(k);
    std::string known;
    for (const auto& n : c.names) known += (known.empty() ? "" : ", ") + n;
    throw InputError(path, header_line, "--intensity-field " + want + ": no such column (the header names: " + known + ")");
  }
  if (c.names.empty()) return c.count >= 4 ? 3 : -1;
  for (std::size_t k = 0; k < c.names.size(); ++k)
    if (is_intensity_name(c.names[k])) return static_cast<int>(k);
  for (std::size_t k = 0; k < c.names.size(); ++k)
    if (c.names[k].rfind("scalar_", 0) == 0) return static_cast<int>(k);
  return -1;
}

/// Reads a header line's names into `c`; false when it does not name x, y and z.
bool read_header(const std::vector<std::string_view>& fields, Columns& c) {
  c.names.clear();
  c.x = c.y = c.z = -1;
  for (const auto f : fields) c.names.push_back(column_name(f));
  for (std::size_t k = 0; k < c.names.size(); ++k) {
    const int i = static_cast<int>(k);
    if (c.names[k] == "x" && c.x < 0) c.x = i;
    if (c.names[k] == "y" && c.y < 0) c.y = i;
    if (c.names[k] == "z" && c.z < 0) c.z = i;
  }
  c.count = fields.size();
  return c.x >= 0 && c.y >= 0 && c.z >= 0;
}

bool is_comment(std::string_view t) {
  return t.front() == '#' || t.front() == '%' || (t.size() >= 2 && t[0] == '/' && t[1] == '/');
}

}  // namespace

PointCloud read_text_cloud(const std::string& text, const std::string& path, const CloudReadOptions& options) {
  const auto lines = split_lines(text);
  PointCloud cloud;
  cloud.path = path;
  cloud.format = "text";
  Columns c;
  bool have_columns = false;
  long header_line = 0, first_data_line = 0;
  long long declared = -1;  // a .pts file's first line
  long declared_line = 0;
  std::vector<std::string_view> f;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const long line_no = static_cast<long>(i) + 1;
    const std::string_view t = trim(lines[i]);
    if (t.empty()) continue;
    if (!have_columns) {
      // Before the data: comments, a header line (also CloudCompare's `//X,Y,Z,...`), a count.
      std::string_view body = t;
      const bool comment = is_comment(t);
      if (comment) {
        while (!body.empty() && (body.front() == '/' || body.front() == '#' || body.front() == '%')) body.remove_prefix(1);
      }
      split_fields(body, f);
      if (f.empty()) continue;
      if (!all_numeric(f)) {
        Columns h;
        if (read_header(f, h)) {
          c = h;
          header_line = line_no;
          continue;
        }
        if (comment) continue;
        if (header_line == 0)
          throw InputError(path, line_no,
                           "expected 'x y z [intensity ...]' numbers or a header line naming x, y and z columns, "
                           "found '" + std::string(t.substr(0, 80)) + "'");
      }
      if (comment) continue;
      if (f.size() == 1 && declared < 0 && header_line == 0) {
        // `.pts`: the number of points first.
        long long n = 0;
        if (!parse_int(f[0], n) || n < 0)
          throw InputError(path, line_no, "expected 'x y z [intensity ...]', found one value '" + std::string(f[0]) + "'");
        declared = n;
        declared_line = line_no;
        continue;
      }
      if (header_line == 0) {
        c.count = f.size();
      } else if (f.size() != c.count) {
        throw InputError(path, line_no,
                         std::to_string(f.size()) + " columns, but the header on line " + std::to_string(header_line) +
                             " names " + std::to_string(c.count));
      }
      if (c.count < 3) throw InputError(path, line_no, "expected at least 3 columns (x y z), found " + std::to_string(f.size()));
      c.intensity = choose_intensity(c, options, path, header_line);
      cloud.intensity_name = c.intensity < 0 ? ""
                             : c.names.empty() ? "column " + std::to_string(c.intensity + 1)
                                               : c.names[static_cast<std::size_t>(c.intensity)];
      have_columns = true;
      first_data_line = line_no;
      cloud.points.reserve(std::min<std::size_t>(lines.size() - i, 1u << 26));
      if (c.intensity >= 0) cloud.intensity.reserve(cloud.points.capacity());
    } else {
      if (is_comment(t)) continue;
      split_fields(t, f);
    }
    if (f.size() != c.count)
      throw InputError(path, line_no,
                       std::to_string(f.size()) + " columns, expected " + std::to_string(c.count) + " as on line " +
                           std::to_string(first_data_line));
    double v[3];
    const int col[3] = {c.x, c.y, c.z};
    for (int k = 0; k < 3; ++k) {
      const std::string_view s = f[static_cast<std::size_t>(col[k])];
      if (!parse_number(s, v[k]))
        throw InputError(path, line_no, std::string(1, "xyz"[k]) + ": expected a number, found '" + std::string(s.substr(0, 40)) + "'");
      if (!std::isfinite(v[k]))
        throw InputError(path, line_no, std::string(1, "xyz"[k]) + " is not a finite number ('" + std::string(s) + "')");
    }
    cloud.points.emplace_back(v[0], v[1], v[2]);
    if (c.intensity >= 0) {
      double x = 0;
      float value = 0;
      const std::string_view s = f[static_cast<std::size_t>(c.intensity)];
      if (!parse_number(s, x) || !to_intensity(x, value))
        throw InputError(path, line_no,
                         cloud.intensity_name + ": expected a finite number (of float range), found '" +
                             std::string(s.substr(0, 40)) + "'");
      cloud.intensity.push_back(value);
    }
  }
  if (cloud.points.empty()) throw InputError(path, 0, "no points found (expected lines of 'x y z [intensity ...]')");
  if (declared >= 0 && static_cast<std::size_t>(declared) != cloud.points.size())
    throw InputError(path, declared_line,
                     "the first line says " + std::to_string(declared) + " points, the file has " +
                         std::to_string(cloud.points.size()));
  move_to_local_origin(cloud);
  drop_constant_intensity(cloud);
  return cloud;
}

// -----------------------------------------------------------------------------------------------
// PLY clouds

namespace {

/// `comment origin X Y Z` (as write_point_cloud_ply writes it): true with the origin.
bool origin_from_comments(const PlyHeader& h, Eigen::Vector3d& origin) {
  for (const std::string& c : h.comments) {
    const auto f = split_ws(c);
    if (f.size() == 4 && iequals(f[0], "origin") && parse_double(f[1], origin.x()) && parse_double(f[2], origin.y()) &&
        parse_double(f[3], origin.z()) && origin.allFinite())
      return true;
  }
  return false;
}

std::string unit_from_comments(const PlyHeader& h) {
  for (const std::string& c : h.comments) {
    const auto f = split_ws(c);
    if (f.size() == 2 && iequals(f[0], "unit")) return std::string(f[1]);
  }
  return "";
}

}  // namespace

PointCloud read_ply_cloud(const std::string& bytes, const std::string& path, const CloudReadOptions& options) {
  const PlyHeader header = parse_ply_header(bytes, path);
  const PlyElement* vertex = header.find("vertex");
  if (!vertex) throw InputError(path, 0, "the PLY file has no 'element vertex'");
  for (const PlyElement& e : header.elements)
    if ((e.name == "edge" || e.name == "face") && e.count > 0)
      throw InputError(path, e.line,
                       "not a point cloud: it has " + std::to_string(e.count) + " " + e.name +
                           (e.name == "edge" ? "s (a skeleton graph: `arbormesh mesh` and `check` read it)"
                                             : "s (a surface mesh)"));
  int ix = -1, iy = -1, iz = -1, ii = -1, iscalar = -1;
  std::string known;
  for (std::size_t k = 0; k < vertex->properties.size(); ++k) {
    const PlyProperty& p = vertex->properties[k];
    if (p.is_list) continue;
    const int i = static_cast<int>(k);
    const std::string n = to_lower(p.name);
    known += (known.empty() ? "" : ", ") + p.name;
    if (n == "x") ix = i;
    else if (n == "y") iy = i;
    else if (n == "z") iz = i;
    if (options.intensity_field.empty()) {
      if (ii < 0 && is_intensity_name(n)) ii = i;
      if (iscalar < 0 && n.rfind("scalar_", 0) == 0) iscalar = i;
    } else if (!iequals(options.intensity_field, "none") && iequals(p.name, options.intensity_field)) {
      ii = i;
    }
  }
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(path, vertex->line, "the vertex element needs x, y and z properties");
  if (!options.intensity_field.empty() && !iequals(options.intensity_field, "none") && ii < 0)
    throw InputError(path, vertex->line,
                     "--intensity-field " + options.intensity_field + ": no such vertex property (the file has: " +
                         known + ")");
  if (ii < 0) ii = iscalar;
  PointCloud cloud;
  cloud.path = path;
  cloud.format = std::string("PLY ") +
                 (header.format == PlyFormat::ascii ? "ascii" : header.format == PlyFormat::binary_le ? "binary little endian" : "binary big endian");
  cloud.unit = unit_from_comments(header);
  if (ii >= 0) cloud.intensity_name = vertex->properties[static_cast<std::size_t>(ii)].name;
  PlyBody body(bytes, header, path);
  for (const PlyElement& el : header.elements) {
    if (el.properties.empty() || el.count == 0) continue;
    const bool is_vertex = &el == vertex;
    body.check_fits(el);
    if (is_vertex) {
      cloud.points.reserve(static_cast<std::size_t>(el.count));
      if (ii >= 0) cloud.intensity.reserve(static_cast<std::size_t>(el.count));
    }
    for (long long item = 0; item < el.count; ++item) {
      body.begin_instance(el, item);
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      double value = 0;
      for (std::size_t k = 0; k < el.properties.size(); ++k) {
        const PlyProperty& prop = el.properties[k];
        if (prop.is_list) {
          const double count = body.read(prop, true);
          if (count < 0 || count > static_cast<double>(body.capacity(ply_type_size(prop.type))))
            throw InputError(path, body.line(), body.what() + " " + prop.name + ": a list longer than the rest of the file");
          for (long long c = 0; c < static_cast<long long>(count); ++c) body.read(prop);
          continue;
        }
        const double x = body.read(prop);
        if (!is_vertex) continue;
        const int i = static_cast<int>(k);
        if (i == ix) p.x() = x;
        else if (i == iy) p.y() = x;
        else if (i == iz) p.z() = x;
        if (i == ii) value = x;
      }
      if (is_vertex) {
        if (!p.allFinite())
          throw InputError(path, body.line(), body.what() + ": a coordinate is not a finite number");
        float intensity = 0;
        if (ii >= 0 && !to_intensity(value, intensity))
          throw InputError(path, body.line(),
                           body.what() + ": " + cloud.intensity_name + " is not a finite number (of float range)");
        cloud.points.push_back(p);
        if (ii >= 0) cloud.intensity.push_back(intensity);
      }
      body.end_instance();
    }
    if (is_vertex) break;  // what follows the vertices does not matter for a cloud
  }
  if (cloud.points.empty()) throw InputError(path, 0, "no points found (the vertex element is empty)");
  // A cloud written by write_point_cloud_ply is already in its local origin and says which.
  Eigen::Vector3d origin;
  if (origin_from_comments(header, origin)) {
    cloud.origin = origin;
  } else {
    move_to_local_origin(cloud);
  }
  drop_constant_intensity(cloud);
  return cloud;
}

namespace {

std::string read_file_bytes(const std::string& path, std::size_t limit = std::numeric_limits<std::size_t>::max()) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the file");
  std::string out;
  if (limit == std::numeric_limits<std::size_t>::max()) {
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(path, 0, "cannot read the file");
    return ss.str();
  }
  out.resize(limit);
  in.read(out.data(), static_cast<std::streamsize>(limit));
  out.resize(static_cast<std::size_t>(in.gcount()));
  return out;
}

/// .txt/.csv: a cloud when the first data lines are 3 or more numeric columns (or a header naming
/// x, y and z) and detect_input_format does not take the file for a skeleton table.
bool text_looks_like_cloud(const std::string& path) {
  try {
    detect_input_format(path);
    return false;  // a QSM table, treetools file or SWC-like table
  } catch (const InputError&) {
  }
  std::string head;
  try {
    head = read_file_bytes(path, 64 * 1024);
  } catch (const InputError&) {
    return false;
  }
  if (head.find('\0') != std::string::npos) return false;
  const auto lines = split_lines(head);
  std::vector<std::string_view> f;
  int numeric_lines = 0;
  bool header = false;
  for (std::size_t i = 0; i < lines.size() && i < 50 && numeric_lines < 3; ++i) {
    std::string_view t = trim(lines[i]);
    if (i + 1 == lines.size() && head.size() == 64 * 1024) break;  // possibly cut short
    if (t.empty()) continue;
    const bool comment = is_comment(t);
    while (!t.empty() && (t.front() == '/' || t.front() == '#' || t.front() == '%')) t.remove_prefix(1);
    split_fields(t, f);
    if (f.empty()) continue;
    if (!all_numeric(f)) {
      Columns c;
      if (numeric_lines == 0 && read_header(f, c)) {
        header = true;
        continue;
      }
      if (comment) continue;
      return false;
    }
    if (comment) continue;
    if (f.size() < 3) return false;
    ++numeric_lines;
  }
  return numeric_lines > 0 || header;
}

}  // namespace
}  // namespace detail

std::string point_cloud_format(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return "";
  const std::string ext = detail::to_lower(std::filesystem::path(path).extension().string());
  if (ext == ".las" || ext == ".laz") return "las";
  if (ext == ".xyz" || ext == ".pts" || ext == ".asc") return "text";
  if (ext == ".txt" || ext == ".csv") return detail::text_looks_like_cloud(path) ? "text" : "";
  if (ext == ".ply") {
    try {
      const std::string head = detail::read_file_bytes(path, 64 * 1024);
      const detail::PlyHeader h = detail::parse_ply_header(head, path);
      if (!h.find("vertex")) return "";
      for (const auto& e : h.elements)
        if ((e.name == "edge" || e.name == "face") && e.count > 0) return "";
      return "ply";
    } catch (const InputError&) {
      return "";
    }
  }
  return "";
}

bool is_point_cloud(const std::string& path) { return !point_cloud_format(path).empty(); }

LasHeader read_las_header(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "no such file");
  return detail::parse_las_header(detail::read_file_bytes(path), path);
}

PointCloud read_point_cloud(const std::string& path, const CloudReadOptions& options) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "no such file");
  if (std::filesystem::is_directory(path)) throw InputError(path, 0, "is a directory, not a file");
  std::string format = detail::to_lower(options.format);
  if (format.empty()) {
    format = point_cloud_format(path);
    const std::string ext = detail::to_lower(std::filesystem::path(path).extension().string());
    if (format.empty() && ext == ".ply") format = "ply";  // let the reader say what is wrong
    if (format.empty())
      throw InputError(path, 0,
                       "not a point cloud arbormesh reads (.las, .xyz, .pts, .asc, .ply vertices, or .txt/.csv of "
                       "'x y z [intensity ...]' lines); a .txt/.csv skeleton table goes to `arbormesh mesh`");
  }
  PointCloud cloud;
  if (format == "las") cloud = detail::read_las_cloud(detail::read_file_bytes(path), path, options);
  else if (format == "text") cloud = detail::read_text_cloud(detail::read_text_file(path), path, options);
  else if (format == "ply") cloud = detail::read_ply_cloud(detail::read_file_bytes(path), path, options);
  else throw InputError("unknown point-cloud format '" + options.format + "' (known: las, text, ply)");
  return cloud;
}

void write_point_cloud_ply(const std::string& path, const PointCloud& cloud, const std::vector<PointProperty>& properties) {
  const std::size_t n = cloud.size();
  for (const PointProperty& p : properties)
    AM_ASSERT(p.values.size() == n, "property " + p.name + " has " + std::to_string(p.values.size()) +
                                        " values for " + std::to_string(n) + " points");
  const bool with_intensity = cloud.has_intensity() && cloud.intensity.size() == n;
  core::write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by arbormesh\n";
    out << "comment origin " << core::format_exact(cloud.origin.x()) << " " << core::format_exact(cloud.origin.y())
        << " " << core::format_exact(cloud.origin.z()) << "\n";
    if (!cloud.unit.empty()) out << "comment unit " << cloud.unit << "\n";
    out << "element vertex " << n << "\nproperty double x\nproperty double y\nproperty double z\n";
    if (with_intensity) out << "property float " << (cloud.intensity_name.empty() ? "intensity" : cloud.intensity_name) << "\n";
    for (const PointProperty& p : properties) out << "property " << (p.is_float ? "float " : "int ") << p.name << "\n";
    out << "end_header\n";
    std::string row;
    auto put = [&](const void* v, std::size_t size) { row.append(static_cast<const char*>(v), size); };  // LE hosts
    for (std::size_t i = 0; i < n; ++i) {
      row.clear();
      put(cloud.points[i].data(), 24);
      if (with_intensity) put(&cloud.intensity[i], 4);
      for (const PointProperty& p : properties) {
        if (p.is_float) {
          const float f = static_cast<float>(p.values[i]);
          put(&f, 4);
        } else {
          const std::int32_t k = static_cast<std::int32_t>(p.values[i]);
          put(&k, 4);
        }
      }
      out.write(row.data(), static_cast<std::streamsize>(row.size()));
    }
  });
}

}  // namespace arbormesh::skeleton
