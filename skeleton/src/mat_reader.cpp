// Reader of TreeQSM's native MATLAB output (.mat, MATLAB's v5 format as its default -v7 and
// -v6 saves write it, compressed or not, through libmatio; v7.3 HDF5 files are refused, see
// check_mat5_file). Two layouts: TreeQSM 2.3+ (the first top-level struct with a `cylinder`
// struct field; each model of a struct array is its own tree, named `OptQSM(2)`, with a
// warning) and TreeQSM 2.0 (top-level Rad, Len, Sta, Axe, CPar, CExt, BoC, BOrd, ...).
// Cylinders are numbered from 1 by row; other per-cylinder fields become node attributes
// (an n x k field as name_1 .. name_k); the conversion is qsm_reader.cpp's (see
// docs/architecture.md, "Readers"). Messages name the variable and the cylinder:
// `OptQSM.cylinder.radius(17)`; matio's own messages are routed into the InputError.

#include <matio.h>
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "qsm_cylinders.h"
#include "text_file.h"

namespace arbormesh::skeleton {

using core::InputError;
using detail::QsmCylinder;

namespace {

// ---------------------------------------------------------------------------------------------
// matio plumbing

thread_local std::string t_matio_message;  // matio's last log message on this thread

extern "C" void keep_matio_message(int /*log_level*/, char* message) {
  t_matio_message = message ? message : "";
}

void route_matio_log() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("arbormesh", keep_matio_message); });
}

/// " (matio: ...)" when matio said why, else "".
std::string matio_reason() {
  std::string m = detail::trim(t_matio_message).empty() ? "" : " (matio: " + t_matio_message + ")";
  t_matio_message.clear();
  return m;
}

struct MatClose {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFree {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatFile = std::unique_ptr<mat_t, MatClose>;
using Var = std::unique_ptr<matvar_t, VarFree>;

const char* class_name(matio_classes c) {
  switch (c) {
    case MAT_C_EMPTY: return "empty";
    case MAT_C_CELL: return "cell";
    case MAT_C_STRUCT: return "struct";
    case MAT_C_OBJECT: return "object";
    case MAT_C_CHAR: return "char";
    case MAT_C_SPARSE: return "sparse";
    case MAT_C_DOUBLE: return "double";
    case MAT_C_SINGLE: return "single";
    case MAT_C_INT8: return "int8";
    case MAT_C_UINT8: return "uint8";
    case MAT_C_INT16: return "int16";
    case MAT_C_UINT16: return "uint16";
    case MAT_C_INT32: return "int32";
    case MAT_C_UINT32: return "uint32";
    case MAT_C_INT64: return "int64";
    case MAT_C_UINT64: return "uint64";
    case MAT_C_FUNCTION: return "function";
    case MAT_C_OPAQUE: return "opaque";
  }
  return "unknown";
}

/// Number of elements, or nullopt when the dimensions overflow.
std::optional<std::size_t> element_count(const matvar_t& v) {
  if (v.rank < 0 || (v.rank > 0 && !v.dims)) return std::nullopt;
  std::size_t n = 1;
  for (int k = 0; k < v.rank; ++k) {
    if (v.dims[k] != 0 && n > std::numeric_limits<std::size_t>::max() / v.dims[k]) return std::nullopt;
    n *= v.dims[k];
  }
  return n;
}

/// "1136x3"
std::string dims_text(const matvar_t& v) {
  std::string s;
  for (int k = 0; k < v.rank && v.dims; ++k) s += (k ? "x" : "") + std::to_string(v.dims[k]);
  return s.empty() ? "0x0" : s;
}

// ---------------------------------------------------------------------------------------------
// The structure of a v5 file, checked before matio reads it
//
// matio believes the sizes a file declares: a damaged struct whose dimensions claim billions of
// members makes it allocate a field for each, for minutes (the mutation test found one). So a
// v5 file's elements are walked here first: every element must fit inside the one holding it,
// a struct's or cell's members must fit in its bytes, and a numeric array's data must hold its
// dimensions' elements. Compressed variables are inflated one at a time for the walk. v7.3
// files are HDF5 and are left to HDF5's own checks.

constexpr std::uint32_t kMiInt8 = 1, kMiInt32 = 5, kMiUint32 = 6, kMiMatrix = 14, kMiCompressed = 15;
constexpr int kMaxDepth = 64;                               // nested structs and cells
constexpr std::size_t kMaxInflated = std::size_t{1} << 30;  // bytes of one decompressed variable

/// Size of one element of a MAT data type, 0 for a type that is not numeric.
std::size_t mat_type_size(std::uint32_t type) {
  switch (type) {
    case 1:
    case 2: return 1;  // miINT8, miUINT8
    case 3:
    case 4: return 2;  // miINT16, miUINT16
    case 5:
    case 6:
    case 7: return 4;  // miINT32, miUINT32, miSINGLE
    case 9:
    case 12:
    case 13: return 8;  // miDOUBLE, miINT64, miUINT64
    default: return 0;
  }
}

class Mat5Structure {
 public:
  explicit Mat5Structure(bool swap) : swap_(swap) {}

  /// Checks the file's bytes after its 128-byte header; "" or what is wrong.
  std::string check_file(const std::string& bytes) const {
    std::size_t at = 128;
    for (int variable = 1; at < bytes.size(); ++variable) {
      const std::string where =
          "variable " + std::to_string(variable) + " (at byte " + std::to_string(at) + ")";
      Tag tag;
      if (!read_tag(bytes, at, bytes.size(), tag))
        return where + ": the file ends inside its header (a truncated file?)";
      if (tag.data + tag.nbytes > bytes.size())
        return where + ": the file ends inside it (a truncated file?)";
      std::string problem;
      if (tag.type == kMiCompressed && !tag.small) {
        std::string inflated;
        problem = inflate(bytes.data() + tag.data, tag.nbytes, inflated);
        if (problem.empty()) {
          Tag inner;
          if (!read_tag(inflated, 0, inflated.size(), inner) || inner.end > inflated.size())
            problem = "its decompressed data ends inside its first element";
          else if (inner.type == kMiMatrix)
            problem = matrix(inflated, inner, 0);
        }
        at = tag.data + tag.nbytes;  // compressed elements are not padded
      } else {
        if (tag.type == kMiMatrix) problem = matrix(bytes, tag, 0);
        at = tag.end;
      }
      if (!problem.empty()) return where + ": " + problem;
    }
    return {};
  }

 private:
  struct Tag {
    std::uint32_t type = 0, nbytes = 0;
    bool small = false;
    std::size_t data = 0, end = 0;  // offsets of the data and past the padded element
  };

  std::uint32_t u32(const std::string& b, std::size_t at) const {
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return swap_ ? ((v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24)) : v;
  }

  /// The tag at `at`, its data ending by `limit`; false when the tag itself does not fit.
  bool read_tag(const std::string& b, std::size_t at, std::size_t limit, Tag& t) const {
    if (limit > b.size() || at > limit || limit - at < 8) return false;
    const std::uint32_t w = u32(b, at);
    if (w >> 16) {  // small data element: type, size and up to 4 bytes of data in 8 bytes
      t.small = true;
      t.type = w & 0xffffu;
      t.nbytes = w >> 16;
      t.data = at + 4;
      t.end = at + 8;
      return t.nbytes <= 4;
    }
    t.small = false;
    t.type = w;
    t.nbytes = u32(b, at + 4);
    t.data = at + 8;
    t.end = t.data + ((static_cast<std::size_t>(t.nbytes) + 7) & ~std::size_t{7});
    return true;
  }

  /// Reads the next sub-element of a matrix into `t`; "" or what is wrong.
  std::string next(const std::string& b, std::size_t& at, std::size_t limit, Tag& t, const char* what) const {
    if (!read_tag(b, at, limit, t)) return std::string("its ") + what + " is missing or cut";
    if (t.data + t.nbytes > limit) return std::string("its ") + what + " runs past the array's end";
    at = std::min(t.end, limit);
    return {};
  }

  std::string matrix(const std::string& b, const Tag& m, int depth) const {
    if (depth > kMaxDepth) return "structs or cells nested more than " + std::to_string(kMaxDepth) + " deep";
    if (m.nbytes == 0) return {};  // an empty array
    const std::size_t limit = m.data + m.nbytes;
    std::size_t at = m.data;
    Tag t;
    std::string p = next(b, at, limit, t, "array flags");
    if (!p.empty()) return p;
    if (t.type != kMiUint32 || t.nbytes != 8) return "its array flags are not two 32-bit words";
    const std::uint32_t flags = u32(b, t.data);
    const int cls = static_cast<int>(flags & 0xffu);
    const bool complex = (flags & 0x0800u) != 0;
    if (cls == MAT_C_FUNCTION || cls == MAT_C_OPAQUE) return {};  // not read by this reader
    if ((p = next(b, at, limit, t, "dimensions")).size()) return p;
    if (t.type != kMiInt32 || t.nbytes % 4 != 0 || t.nbytes < 8)
      return "its dimensions are not two or more 32-bit integers";
    std::size_t count = 1;
    for (std::uint32_t k = 0; k < t.nbytes / 4; ++k) {
      const auto d = static_cast<std::int32_t>(u32(b, t.data + 4 * k));
      if (d < 0) return "a dimension is negative (" + std::to_string(d) + ")";
      if (d != 0 && count > (std::size_t{1} << 40) / static_cast<std::size_t>(d))
        return "its dimensions are absurdly large";
      count *= static_cast<std::size_t>(d);
    }
    if ((p = next(b, at, limit, t, "name")).size()) return p;
    if (t.type != kMiInt8) return "its name is not 8-bit text";
    if (cls >= MAT_C_DOUBLE && cls <= MAT_C_UINT64) {
      for (int part = 0; part < (complex ? 2 : 1); ++part) {
        if ((p = next(b, at, limit, t, part ? "imaginary part" : "data")).size()) return p;
        const std::size_t size = mat_type_size(t.type);
        if (size == 0) return "its data has type " + std::to_string(t.type) + ", which is not numeric";
        if (t.nbytes / size < count)
          return "its data holds " + std::to_string(t.nbytes / size) + " values for " +
                 std::to_string(count) + " elements";
      }
      return {};
    }
    if (cls == MAT_C_CELL || cls == MAT_C_STRUCT || cls == MAT_C_OBJECT) {
      std::size_t fields = 1;
      if (cls == MAT_C_OBJECT) {
        if ((p = next(b, at, limit, t, "class name")).size()) return p;
      }
      if (cls != MAT_C_CELL) {
        if ((p = next(b, at, limit, t, "field name length")).size()) return p;
        if (t.type != kMiInt32 || t.nbytes != 4) return "its field name length is not a 32-bit integer";
        const std::uint32_t len = u32(b, t.data);
        if ((p = next(b, at, limit, t, "field names")).size()) return p;
        if (t.type != kMiInt8) return "its field names are not 8-bit text";
        if (len == 0 ? t.nbytes != 0 : t.nbytes % len != 0)
          return "its field names (" + std::to_string(t.nbytes) + " bytes) are not a whole number of " +
                 std::to_string(len) + "-byte names";
        fields = len == 0 ? 0 : t.nbytes / len;
      }
      // Every member is an element of at least 8 bytes.
      if (count != 0 && fields > (limit - at) / 8 / count)
        return std::to_string(count) + " members of " + std::to_string(fields) +
               " field(s) cannot fit in its " + std::to_string(limit - at) + " bytes";
      for (std::size_t k = 0; k < count * fields; ++k) {
        if ((p = next(b, at, limit, t, "member")).size()) return p;
        if (t.type != kMiMatrix) return "a member is not an array";
        if ((p = matrix(b, t, depth + 1)).size()) return p;
      }
      return {};
    }
    return {};  // char, sparse, empty: matio's own reading copes with what remains
  }

  static std::string inflate(const char* data, std::size_t size, std::string& out) {
    z_stream z{};
    if (inflateInit(&z) != Z_OK) return "zlib could not start";
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data));
    z.avail_in = static_cast<uInt>(std::min<std::size_t>(size, std::numeric_limits<uInt>::max()));
    int rc = Z_OK;
    char buf[1 << 16];
    while (rc == Z_OK) {
      z.next_out = reinterpret_cast<Bytef*>(buf);
      z.avail_out = sizeof buf;
      rc = ::inflate(&z, Z_NO_FLUSH);
      out.append(buf, sizeof buf - z.avail_out);
      if (out.size() > kMaxInflated) rc = Z_MEM_ERROR;
      if (rc == Z_BUF_ERROR && z.avail_in == 0) break;  // the data ended before the stream did
    }
    const bool ended = rc == Z_STREAM_END;
    const std::string reason = z.msg ? z.msg : rc == Z_MEM_ERROR ? "more than 1 GiB" : "the data ends early";
    inflateEnd(&z);
    return ended ? std::string() : "its compressed data is damaged (zlib: " + reason + ")";
  }

  bool swap_;
};

/// Checks that `path` is a MATLAB v5 file (what MATLAB's default `-v7` and `-v6` saves write)
/// whose structure holds. v7.3 files are HDF5: the HDF5 library crashes on damaged ones (the
/// mutation test found a segfault in H5HG_read from a few flipped bits) instead of reporting
/// them, so they are refused, saying how to save a v7 file instead. A file without a v5 header
/// would be read by matio as the headerless v4 format, which cannot hold TreeQSM's structs.
/// @throws InputError saying what is wrong
void check_mat5_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.eof() && in.fail()) throw InputError(path, 0, "cannot be read");
  const std::string endian = bytes.size() >= 128 ? bytes.substr(126, 2) : std::string();
  if (endian != "IM" && endian != "MI")
    throw InputError(
        path, 0,
        "not a MATLAB .mat file of version 5 to 7 (no MAT-file header" +
            std::string(bytes.size() < 128 ? ": the file has only " + std::to_string(bytes.size()) + " bytes"
                                           : "") +
            ")");
  const bool swap = endian == "MI";
  const auto version = static_cast<unsigned>(static_cast<unsigned char>(bytes[swap ? 125 : 124]) |
                                             static_cast<unsigned char>(bytes[swap ? 124 : 125]) << 8);
  if (version == 0x0200)
    throw InputError(path, 0,
                     "a MATLAB v7.3 (HDF5) file, which is not read: the HDF5 library crashes on damaged "
                     "files instead of reporting them. Save the model as a v7 file in MATLAB, e.g. "
                     "save('tree.mat', 'OptQSM', '-v7')");
  if (version != 0x0100)
    throw InputError(
        path, 0, "MAT-file header with an unknown version 0x" + [&] {
          char buf[8];
          std::snprintf(buf, sizeof buf, "%04x", version);
          return std::string(buf);
        }() + " (expected 0x0100: MATLAB v5 to v7)");
  const std::string damage = Mat5Structure(swap).check_file(bytes);
  if (!damage.empty()) throw InputError(path, 0, "damaged MATLAB file: " + damage);
}

// ---------------------------------------------------------------------------------------------
// Numeric arrays

/// A real numeric array as doubles, column-major like MATLAB: element (i, j) is values[i + j * rows].
struct Numbers {
  std::string name;  ///< as messages show it: "OptQSM.cylinder.radius", "Rad"
  std::size_t rows = 0, cols = 0;
  std::vector<double> values;
  bool integral_class = false;  ///< stored as an integer or logical class (attributes print as integers)
  bool single = false;          ///< stored in single precision
  double at(std::size_t i, std::size_t j) const { return values[i + j * rows]; }
};

template <class T>
void append_as_doubles(const void* data, std::size_t n, std::vector<double>& out) {
  const T* p = static_cast<const T*>(data);
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(static_cast<double>(p[i]));
}

/// Converts a real, full, 2-D numeric (or logical) array; "" or what is wrong with it.
std::string to_numbers(const matvar_t& v, const std::string& name, Numbers& out) {
  out = Numbers{};
  out.name = name;
  if (v.class_type == MAT_C_SPARSE) return name + " is a sparse matrix; expected a full numeric array";
  if (v.isComplex) return name + " is complex; expected real numbers";
  const std::size_t elem = Mat_SizeOfClass(v.class_type);
  const bool numeric = v.class_type >= MAT_C_DOUBLE && v.class_type <= MAT_C_UINT64;
  if (!numeric) return name + " is a " + class_name(v.class_type) + " array; expected numbers";
  if (v.rank != 2)
    return name + " has " + std::to_string(v.rank) + " dimensions (" + dims_text(v) + "); expected 2";
  const auto n = element_count(v);
  if (!n) return name + ": its dimensions " + dims_text(v) + " overflow";
  // matio holds the data in the class's own type; a corrupted file must not make us read past
  // what it allocated.
  if (*n > 0 &&
      (!v.data || elem == 0 || v.nbytes / elem < *n || static_cast<std::size_t>(v.data_size) != elem))
    return name + ": its data does not match its " + dims_text(v) + " " + class_name(v.class_type) +
           " dimensions (a damaged file?)";
  out.rows = v.dims[0];
  out.cols = v.dims[1];
  out.integral_class = v.class_type >= MAT_C_INT8;
  out.single = v.class_type == MAT_C_SINGLE;
  switch (v.class_type) {
    case MAT_C_DOUBLE: append_as_doubles<double>(v.data, *n, out.values); break;
    case MAT_C_SINGLE: append_as_doubles<float>(v.data, *n, out.values); break;
    case MAT_C_INT8: append_as_doubles<mat_int8_t>(v.data, *n, out.values); break;
    case MAT_C_UINT8: append_as_doubles<mat_uint8_t>(v.data, *n, out.values); break;
    case MAT_C_INT16: append_as_doubles<mat_int16_t>(v.data, *n, out.values); break;
    case MAT_C_UINT16: append_as_doubles<mat_uint16_t>(v.data, *n, out.values); break;
    case MAT_C_INT32: append_as_doubles<mat_int32_t>(v.data, *n, out.values); break;
    case MAT_C_UINT32: append_as_doubles<mat_uint32_t>(v.data, *n, out.values); break;
    case MAT_C_INT64: append_as_doubles<mat_int64_t>(v.data, *n, out.values); break;
    case MAT_C_UINT64: append_as_doubles<mat_uint64_t>(v.data, *n, out.values); break;
    default: break;
  }
  return {};
}

/// A value as an attribute's text: integers as integers, singles with the digits a float has.
std::string value_text(double v, const Numbers& a) {
  char buf[64];
  std::to_chars_result r{};
  if (a.single)
    r = std::to_chars(buf, buf + sizeof buf, static_cast<float>(v));
  else if (a.integral_class || (std::fabs(v) < 9.007199254740992e15 && v == std::floor(v)))
    r = std::to_chars(buf, buf + sizeof buf, static_cast<long long>(v));
  else
    r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// ---------------------------------------------------------------------------------------------
// One model's cylinder fields, from either layout

/// Where each quantity of a model lives, as named arrays.
struct ModelArrays {
  std::string label;  ///< "OptQSM(2)" for a model of a struct array, else ""
  std::optional<Numbers> radius, length, start, axis, parent, extension;
  std::vector<Numbers> extra;  ///< other per-cylinder arrays, in file order
  std::vector<std::string> warnings;
};

/// "" when `a` holds one value per cylinder (`cols` 1: an n x 1 or 1 x n vector) or one row of
/// `cols` values per cylinder (n x cols); else what is wrong, `what` saying what it should hold.
std::string require_rows(const Numbers& a, std::size_t n, std::size_t cols, const std::string& what) {
  const bool vector = cols == 1 && ((a.rows == n && a.cols == 1) || (a.rows == 1 && a.cols == n));
  const bool matrix = cols > 1 && a.rows == n && a.cols == cols;
  if (vector || matrix) return {};
  return a.name + " is " + std::to_string(a.rows) + "x" + std::to_string(a.cols) + "; expected " +
         std::to_string(n) + "x" + std::to_string(cols) + " (" + what + ")";
}

std::vector<Tree> model_to_trees(const ModelArrays& m, const std::string& path) {
  for (const auto* a : {&m.radius, &m.length, &m.start, &m.axis, &m.parent})
    AM_ASSERT(a->has_value(), "model arrays not checked");
  const std::size_t n = std::max(m.radius->rows, m.radius->cols);
  if (m.radius->values.empty()) throw InputError(path, 0, m.radius->name + " is empty: no cylinders");
  struct Check {
    const Numbers& a;
    std::size_t cols;
    const char* what;
  };
  std::vector<Check> checks{{*m.radius, 1, "one radius per cylinder"},
                            {*m.length, 1, "one length per cylinder"},
                            {*m.start, 3, "a start point x, y, z per cylinder"},
                            {*m.axis, 3, "an axis x, y, z per cylinder"},
                            {*m.parent, 1, "one parent per cylinder, 0 for none"}};
  for (const Check& c : checks) {
    const std::string problem = require_rows(c.a, n, c.cols, c.what);
    if (!problem.empty()) throw InputError(path, 0, problem);
  }
  // The extension only tells a continuation from a side branch (a hint): a damaged one is
  // ignored (it is also an attribute, which says so).
  const Numbers* extension =
      m.extension && require_rows(*m.extension, n, 1, "").empty() ? &*m.extension : nullptr;
  std::vector<std::string> attribute_names;
  std::vector<const Numbers*> attribute_arrays;
  std::vector<std::size_t> attribute_columns;
  std::vector<std::string> warnings = m.warnings;
  for (const Numbers& a : m.extra) {
    const std::size_t cols = a.rows == n ? a.cols : a.rows == 1 && a.cols == n ? 1 : 0;
    if (cols == 0 || a.values.empty()) {
      warnings.push_back(a.name + " (" + std::to_string(a.rows) + "x" + std::to_string(a.cols) +
                         ") has not one row per cylinder (" + std::to_string(n) +
                         "): not carried as an attribute");
      continue;
    }
    const std::string base = a.name.substr(a.name.rfind('.') + 1);
    for (std::size_t j = 0; j < cols; ++j) {
      attribute_names.push_back(cols == 1 ? base : base + "_" + std::to_string(j + 1));
      attribute_arrays.push_back(&a);
      attribute_columns.push_back(j);
    }
  }

  auto cylinder_name = [&](const Numbers& a, std::size_t i) {
    return a.name + "(" + std::to_string(i + 1) + ")";
  };
  std::vector<QsmCylinder> cyl(n);
  detail::AxisRenormalisations renormalised;
  for (std::size_t i = 0; i < n; ++i) {
    QsmCylinder& c = cyl[i];
    c.id = static_cast<long long>(i) + 1;
    c.radius = m.radius->values[i];
    if (!std::isfinite(c.radius) || !(c.radius > 0.0))
      throw InputError(path, 0,
                       cylinder_name(*m.radius, i) + " must be a positive number, found " +
                           value_text(c.radius, *m.radius));
    c.length = m.length->values[i];
    if (!std::isfinite(c.length) || c.length < 0.0)
      throw InputError(path, 0,
                       cylinder_name(*m.length, i) + " must be a non-negative number, found " +
                           value_text(c.length, *m.length));
    Eigen::Vector3d axis;
    for (std::size_t k = 0; k < 3; ++k) {
      c.start[static_cast<Eigen::Index>(k)] = m.start->at(i, k);
      axis[static_cast<Eigen::Index>(k)] = m.axis->at(i, k);
    }
    if (!c.start.allFinite())
      throw InputError(path, 0, m.start->name + "(" + std::to_string(i + 1) + ", :) is not a finite point");
    if (!axis.allFinite())
      throw InputError(path, 0, m.axis->name + "(" + std::to_string(i + 1) + ", :) is not a finite vector");
    const std::string axis_problem = detail::set_axis_and_end(c, axis, renormalised);
    if (!axis_problem.empty())
      throw InputError(path, 0, m.axis->name + "(" + std::to_string(i + 1) + ", :) " + axis_problem);
    if (!c.end.allFinite())
      throw InputError(path, 0,
                       "cylinder " + std::to_string(i + 1) + " ends too far away to be a real coordinate");
    const double p = m.parent->values[i];
    if (!(p >= 0.0) || p != std::floor(p) || p > 9.007199254740992e15)
      throw InputError(path, 0,
                       cylinder_name(*m.parent, i) + ": " + value_text(p, *m.parent) +
                           " is not a cylinder number (1-based, 0 for none)");
    c.parent_id = static_cast<long long>(p);
    c.has_parent = c.parent_id > 0;
    if (extension) {
      const double e = extension->values[i];
      if (e >= 1.0 && e == std::floor(e) && e <= static_cast<double>(n))
        c.extension = static_cast<long long>(e);
    }
    c.attributes.reserve(attribute_arrays.size());
    for (std::size_t k = 0; k < attribute_arrays.size(); ++k) {
      const Numbers& a = *attribute_arrays[k];
      c.attributes.push_back(value_text(a.values[i + attribute_columns[k] * (a.rows == 1 ? 1 : a.rows)], a));
    }
  }
  if (!renormalised.warning().empty()) warnings.push_back(renormalised.warning());
  std::vector<Tree> trees = detail::cylinders_to_trees(cyl, path, attribute_names, warnings);
  if (!m.label.empty())
    for (std::size_t k = 0; k < trees.size(); ++k)
      trees[k].name = m.label + (trees.size() > 1 ? " tree " + std::to_string(k) : "");
  return trees;
}

// ---------------------------------------------------------------------------------------------
// Finding the model in the file

/// The file's top-level variables (names and classes only, not their data).
struct Inventory {
  std::vector<std::string> names;
  std::vector<matio_classes> classes;
  std::vector<std::string> dims;
  int find(const std::string& name) const {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return static_cast<int>(k);
    return -1;
  }
  std::string listing() const {
    std::string s;
    for (std::size_t k = 0; k < names.size() && k < 20; ++k)
      s += (k ? ", " : "") + names[k] + " (" + class_name(classes[k]) + " " + dims[k] + ")";
    if (names.size() > 20) s += ", ...";
    return s.empty() ? "no variables" : s;
  }
};

Inventory take_inventory(mat_t* mat, const std::string& path) {
  Inventory inv;
  while (Var v{Mat_VarReadNextInfo(mat)}) {
    inv.names.emplace_back(v->name ? v->name : "");
    inv.classes.push_back(v->class_type);
    inv.dims.push_back(dims_text(*v));
    if (inv.names.size() > 100000)
      throw InputError(path, 0, "more than 100000 variables: not a TreeQSM file");
  }
  t_matio_message.clear();  // the end of the variables is reported as a failed read
  return inv;
}

Var read_variable(mat_t* mat, const std::string& name, const std::string& path) {
  t_matio_message.clear();
  Var v{Mat_VarRead(mat, name.c_str())};
  if (!v) throw InputError(path, 0, "cannot read variable " + name + matio_reason());
  return v;
}

/// Field `name` of struct element `index`, matched ignoring case; nullptr when absent.
matvar_t* struct_field(matvar_t* s, const char* name, std::size_t index) {
  if (!s || s->class_type != MAT_C_STRUCT) return nullptr;
  const unsigned nf = Mat_VarGetNumberOfFields(s);
  char* const* names = Mat_VarGetStructFieldnames(s);
  if (!names) return nullptr;
  for (unsigned k = 0; k < nf; ++k)
    if (names[k] && detail::iequals(names[k], name)) return Mat_VarGetStructFieldByIndex(s, k, index);
  return nullptr;
}

/// Number of elements of a struct array (0 for anything else).
std::size_t struct_elements(const matvar_t& s) {
  if (s.class_type != MAT_C_STRUCT) return 0;
  return element_count(s).value_or(0);
}

bool has_cylinder_struct(matvar_t* s) {
  const std::size_t k = struct_elements(*s);
  for (std::size_t i = 0; i < k; ++i) {
    matvar_t* c = struct_field(s, "cylinder", i);
    if (c && c->class_type == MAT_C_STRUCT) return true;
  }
  return false;
}

Numbers numbers_or_throw(const matvar_t& v, const std::string& name, const std::string& path) {
  Numbers out;
  const std::string problem = to_numbers(v, name, out);
  if (!problem.empty()) throw InputError(path, 0, problem);
  return out;
}

/// TreeQSM 2.3+: the models of struct variable `var`.
std::vector<ModelArrays> struct_models(matvar_t* var, const std::string& path) {
  static const char* const kGeometry[] = {"radius", "length", "start", "axis", "parent", "extension"};
  const std::string var_name = var->name ? var->name : "?";
  const std::size_t k = struct_elements(*var);
  std::vector<ModelArrays> models;
  for (std::size_t e = 0; e < k; ++e) {
    const std::string label = k > 1 ? var_name + "(" + std::to_string(e + 1) + ")" : var_name;
    matvar_t* cylinder = struct_field(var, "cylinder", e);
    if (!cylinder || cylinder->class_type != MAT_C_STRUCT)
      throw InputError(path, 0,
                       label + " has no cylinder struct (the other models of " + var_name + " have one)");
    if (struct_elements(*cylinder) != 1)
      throw InputError(path, 0,
                       label + ".cylinder is a " + dims_text(*cylinder) + " struct array; expected 1x1");
    ModelArrays m;
    if (k > 1) m.label = label;
    std::optional<Numbers>* slots[] = {&m.radius, &m.length, &m.start, &m.axis, &m.parent, &m.extension};
    const unsigned nf = Mat_VarGetNumberOfFields(cylinder);
    char* const* names = Mat_VarGetStructFieldnames(cylinder);
    for (unsigned f = 0; f < nf && names; ++f) {
      matvar_t* field = Mat_VarGetStructFieldByIndex(cylinder, f, 0);
      const std::string field_name = names[f] ? names[f] : "";
      const std::string full = label + ".cylinder." + field_name;
      int role = -1;
      for (int r = 0; r < 6; ++r)
        if (detail::iequals(field_name, kGeometry[r])) role = r;
      if (!field) {
        if (role >= 0 && role < 5) throw InputError(path, 0, "cannot read " + full + matio_reason());
        continue;
      }
      if (role >= 0 && role < 5) {
        *slots[role] = numbers_or_throw(*field, full, path);
        continue;
      }
      // Every other field, extension included (as in the text formats), is an attribute.
      Numbers extra;
      const std::string problem = to_numbers(*field, full, extra);
      if (!problem.empty()) {
        m.warnings.push_back(problem + ": not used");
        continue;
      }
      if (role == 5) m.extension = extra;
      m.extra.push_back(std::move(extra));
    }
    std::string missing;
    for (int r = 0; r < 5; ++r)
      if (!slots[r]->has_value()) missing += std::string(missing.empty() ? "" : ", ") + kGeometry[r];
    if (!missing.empty())
      throw InputError(
          path, 0,
          label + ".cylinder lacks the field(s) " + missing +
              " (TreeQSM's cylinder struct has radius, length, start, axis, parent, extension, ...)");
    if (k > 1)
      m.warnings.push_back("the file holds " + std::to_string(k) + " models in the struct array " + var_name +
                           " (TreeQSM keeps the alternative models of one tree, or one model per tree, in "
                           "such an array); each is read as a tree, this one is " +
                           label);
    models.push_back(std::move(m));
  }
  if (models.empty()) throw InputError(path, 0, var_name + " is an empty struct array: no model");
  return models;
}

/// TreeQSM 2.0: top-level arrays.
ModelArrays array_model(mat_t* mat, const Inventory& inv, const std::string& path) {
  ModelArrays m;
  auto read = [&](const char* name) { return numbers_or_throw(*read_variable(mat, name, path), name, path); };
  m.radius = read("Rad");
  m.length = read("Len");
  m.start = read("Sta");
  m.axis = read("Axe");
  m.parent = read("CPar");
  // Per-cylinder arrays of TreeQSM 2.0 files, carried as attributes; CExt is the extension too.
  // (Others, like the point cloud P or the cover sets, are not per cylinder.)
  for (const char* name :
       {"CExt", "Added", "UnmodRad", "UnmodRadius", "BoC", "BranchOrder", "PositionInBranch", "SoC"})
    if (inv.find(name) >= 0) {
      Numbers a;
      const std::string problem = to_numbers(*read_variable(mat, name, path), name, a);
      if (!problem.empty()) {
        m.warnings.push_back(problem + ": not used");
        continue;
      }
      if (a.name == "CExt") m.extension = a;
      m.extra.push_back(std::move(a));
    }
  // The order of each branch (BOrd) and the branch of each cylinder (BoC) give each cylinder's
  // branch order, as TreeQSM 2.3+ stores it.
  const auto boc =
      std::find_if(m.extra.begin(), m.extra.end(), [](const Numbers& a) { return a.name == "BoC"; });
  const bool has_order =
      std::any_of(m.extra.begin(), m.extra.end(), [](const Numbers& a) { return a.name == "BranchOrder"; });
  if (boc != m.extra.end() && boc->cols == 1 && !has_order && inv.find("BOrd") >= 0) {
    Numbers bord;
    if (to_numbers(*read_variable(mat, "BOrd", path), "BOrd", bord).empty()) {
      Numbers order;
      order.name = "BranchOrder";
      order.rows = boc->rows;
      order.cols = 1;
      order.integral_class = true;
      bool ok = true;
      for (double b : boc->values) {
        ok = ok && b >= 1.0 && b == std::floor(b) && b <= static_cast<double>(bord.values.size());
        order.values.push_back(ok ? bord.values[static_cast<std::size_t>(b) - 1] : 0.0);
      }
      if (ok)
        m.extra.push_back(std::move(order));
      else
        m.warnings.push_back("BoC holds a branch that BOrd does not have: no BranchOrder attribute");
    }
  }
  return m;
}

}  // namespace

/// Reads a TreeQSM .mat file (see the top of this file).
/// @throws InputError naming the variable, field and cylinder of the first problem
std::vector<Tree> read_treeqsm_mat(const std::string& path, const ReadOptions& /*options*/) {
  route_matio_log();
  t_matio_message.clear();
  check_mat5_file(path);
  MatFile mat{Mat_Open(path.c_str(), MAT_ACC_RDONLY)};
  if (!mat) throw InputError(path, 0, "not a MATLAB .mat file that can be read" + matio_reason());
  const Inventory inv = take_inventory(mat.get(), path);

  // TreeQSM 2.3+: the first struct with a cylinder struct.
  std::vector<std::string> other_models;
  std::vector<ModelArrays> models;
  std::string model_variable;
  for (std::size_t k = 0; k < inv.names.size(); ++k) {
    if (inv.classes[k] != MAT_C_STRUCT || inv.names[k].empty()) continue;
    Var var = read_variable(mat.get(), inv.names[k], path);
    if (!has_cylinder_struct(var.get())) continue;
    if (models.empty()) {
      models = struct_models(var.get(), path);
      model_variable = inv.names[k];
    } else {
      other_models.push_back(inv.names[k]);
    }
  }
  if (models.empty()) {
    const bool old_layout = inv.find("Rad") >= 0 || inv.find("CPar") >= 0;
    if (!old_layout)
      throw InputError(path, 0,
                       "no TreeQSM model found: expected a struct with a cylinder struct field (TreeQSM "
                       "2.3+: qsm, QSM, OptQSM) or the arrays Rad, Len, Sta, Axe and CPar (TreeQSM 2.0); the "
                       "file has " +
                           inv.listing());
    std::string missing;
    for (const char* name : {"Rad", "Len", "Sta", "Axe", "CPar"})
      if (inv.find(name) < 0) missing += std::string(missing.empty() ? "" : ", ") + name;
    if (!missing.empty())
      throw InputError(path, 0,
                       "TreeQSM 2.0 cylinder arrays incomplete: " + missing +
                           " missing (needs Rad, Len, Sta, Axe, CPar; the file has " + inv.listing() + ")");
    models.push_back(array_model(mat.get(), inv, path));
  }
  if (!other_models.empty()) {
    std::string list;
    for (const auto& o : other_models) list += (list.empty() ? "" : ", ") + o;
    for (ModelArrays& m : models)
      m.warnings.push_back("the file holds other structs with a cylinder field (" + list +
                           "): only the first, " + model_variable + ", is read");
  }
  std::vector<Tree> trees;
  for (const ModelArrays& m : models) {
    std::vector<Tree> t = model_to_trees(m, path);
    trees.insert(trees.end(), std::make_move_iterator(t.begin()), std::make_move_iterator(t.end()));
  }
  return trees;
}

}  // namespace arbormesh::skeleton
