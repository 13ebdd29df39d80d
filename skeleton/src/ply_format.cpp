// PLY header and body (ply_format.h).

#include "ply_format.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "arbormesh/core/error.h"
#include "text_file.h"

namespace arbormesh::skeleton::detail {

using core::InputError;

namespace {

bool parse_ply_type(std::string_view s, PlyType& t) {
  const std::string n = to_lower(s);
  if (n == "char" || n == "int8") t = PlyType::int8;
  else if (n == "uchar" || n == "uint8") t = PlyType::uint8;
  else if (n == "short" || n == "int16") t = PlyType::int16;
  else if (n == "ushort" || n == "uint16") t = PlyType::uint16;
  else if (n == "int" || n == "int32") t = PlyType::int32;
  else if (n == "uint" || n == "uint32") t = PlyType::uint32;
  else if (n == "float" || n == "float32") t = PlyType::float32;
  else if (n == "double" || n == "float64") t = PlyType::float64;
  else return false;
  return true;
}

}  // namespace

std::size_t ply_type_size(PlyType t) {
  switch (t) {
    case PlyType::int8:
    case PlyType::uint8: return 1;
    case PlyType::int16:
    case PlyType::uint16: return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32: return 4;
    case PlyType::float64: return 8;
  }
  return 1;
}

bool is_integer_ply_type(PlyType t) { return t != PlyType::float32 && t != PlyType::float64; }

const PlyElement* PlyHeader::find(const std::string& name) const {
  for (const PlyElement& e : elements)
    if (e.name == name) return &e;
  return nullptr;
}

PlyHeader parse_ply_header(std::string_view bytes, const std::string& path) {
  // ASCII lines up to end_header.
  std::size_t pos = 0;
  long line_no = 0;
  auto next_line = [&](std::string_view& out) {
    if (pos >= bytes.size()) return false;
    std::size_t nl = bytes.find('\n', pos);
    if (nl == std::string_view::npos) nl = bytes.size();
    out = bytes.substr(pos, nl - pos);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos = nl + 1;
    ++line_no;
    return true;
  };
  std::string_view line;
  if (!next_line(line) || trim(line) != "ply") throw InputError(path, 1, "not a PLY file: the first line must be 'ply'");
  PlyHeader h;
  bool have_format = false, ended = false;
  while (next_line(line)) {
    const auto f = split_ws(line);
    if (f.empty()) continue;
    const std::string key = to_lower(f[0]);
    if (key == "comment" || key == "obj_info") {
      if (key == "comment") h.comments.emplace_back(trim(trim(line).substr(7)));
      continue;
    }
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      if (f.size() < 2) throw InputError(path, line_no, "format line without a format");
      const std::string name = to_lower(f[1]);
      if (name == "ascii") h.format = PlyFormat::ascii;
      else if (name == "binary_little_endian") h.format = PlyFormat::binary_le;
      else if (name == "binary_big_endian") h.format = PlyFormat::binary_be;
      else
        throw InputError(path, line_no,
                         "unknown PLY format '" + std::string(f[1]) +
                             "' (known: ascii, binary_little_endian, binary_big_endian)");
      have_format = true;
    } else if (key == "element") {
      long long count = 0;
      if (f.size() != 3 || !parse_int(f[2], count) || count < 0)
        throw InputError(path, line_no, "expected 'element NAME COUNT'");
      h.elements.push_back({to_lower(f[1]), count, line_no, {}});
    } else if (key == "property") {
      if (h.elements.empty()) throw InputError(path, line_no, "property before any element");
      PlyProperty p;
      bool ok = false;
      if (f.size() == 5 && to_lower(f[1]) == "list") {
        p.is_list = true;
        ok = parse_ply_type(f[2], p.count_type) && is_integer_ply_type(p.count_type) && parse_ply_type(f[3], p.type);
        p.name = std::string(f[4]);
      } else if (f.size() == 3) {
        ok = parse_ply_type(f[1], p.type);
        p.name = std::string(f[2]);
      }
      if (!ok)
        throw InputError(path, line_no,
                         "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME' with PLY types "
                         "(char uchar short ushort int uint float double, or int8 ... float64)");
      h.elements.back().properties.push_back(p);
    } else {
      throw InputError(path, line_no, "unknown PLY header line '" + std::string(trim(line)) + "'");
    }
  }
  if (!ended) throw InputError(path, line_no, "the PLY header has no end_header line");
  if (!have_format) throw InputError(path, 2, "the PLY header has no format line");
  h.body_start = pos;
  h.body_line = line_no + 1;
  return h;
}

std::string PlyBody::what() const {
  return element_ ? element_->name + " " + std::to_string(item_) : std::string("header");
}

std::string PlyBody::value_name(const PlyProperty& p, bool count) const {
  return what() + " " + p.name + (count ? " count" : "");
}

double PlyBody::read(const PlyProperty& property, bool count) {
  const PlyType t = count ? property.count_type : property.type;
  if (format_ == PlyFormat::ascii) {
    const std::string_view token = next_token(property, count);
    double v = 0;
    if (is_integer_ply_type(t)) {
      long long i = 0;
      if (!parse_integral(token, i))
        throw InputError(path_, line_,
                         value_name(property, count) + ": expected an integer, found '" + std::string(token) + "'");
      v = static_cast<double>(i);
    } else if (!parse_double(token, v)) {
      throw InputError(path_, line_,
                       value_name(property, count) + ": expected a number, found '" + std::string(token) + "'");
    }
    return v;
  }
  const std::size_t size = ply_type_size(t);
  if (bytes_.size() - pos_ < size)
    throw InputError(path_, 0,
                     value_name(property, count) + ": the file ends at byte " + std::to_string(bytes_.size()));
  unsigned char b[8];
  std::memcpy(b, bytes_.data() + pos_, size);
  pos_ += size;
  const bool little = format_ == PlyFormat::binary_le;
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < size; ++k) u |= static_cast<std::uint64_t>(b[little ? k : size - 1 - k]) << (8 * k);
  switch (t) {
    case PlyType::int8: return static_cast<std::int8_t>(u);
    case PlyType::uint8: return static_cast<double>(u);
    case PlyType::int16: return static_cast<std::int16_t>(u);
    case PlyType::uint16: return static_cast<double>(u);
    case PlyType::int32: return static_cast<std::int32_t>(u);
    case PlyType::uint32: return static_cast<double>(u);
    case PlyType::float32: {
      const std::uint32_t w = static_cast<std::uint32_t>(u);
      float f = 0;
      std::memcpy(&f, &w, 4);
      return f;
    }
    case PlyType::float64: {
      double d = 0;
      std::memcpy(&d, &u, 8);
      return d;
    }
  }
  return 0;
}

std::size_t PlyBody::capacity(std::size_t min_size) const {
  const std::size_t rest = bytes_.size() - pos_;
  return format_ == PlyFormat::ascii ? rest / 2 + 1 : rest / std::max<std::size_t>(1, min_size);
}

void PlyBody::check_fits(const PlyElement& el) const {
  std::size_t min_size = 0;
  for (const PlyProperty& p : el.properties) min_size += ply_type_size(p.is_list ? p.count_type : p.type);
  if (static_cast<unsigned long long>(el.count) > capacity(min_size))
    throw InputError(path_, el.line,
                     "element " + el.name + " has " + std::to_string(el.count) +
                         " items, more than the rest of the file can hold");
}

void PlyBody::end_instance() {
  if (format_ != PlyFormat::ascii) return;
  while (pos_ < bytes_.size() && bytes_[pos_] != '\n') {
    const char c = bytes_[pos_];
    if (c != ' ' && c != '\t' && c != '\r')
      throw InputError(path_, line_, what() + ": more values than the header's properties");
    ++pos_;
  }
}

std::string_view PlyBody::next_token(const PlyProperty& property, bool count) {
  for (;;) {
    while (pos_ < bytes_.size() && (bytes_[pos_] == ' ' || bytes_[pos_] == '\t' || bytes_[pos_] == '\r')) ++pos_;
    if (pos_ >= bytes_.size()) throw InputError(path_, line_, value_name(property, count) + ": the file ends here");
    if (bytes_[pos_] != '\n') break;
    ++pos_;
    ++line_;
  }
  const std::size_t start = pos_;
  while (pos_ < bytes_.size() && bytes_[pos_] != ' ' && bytes_[pos_] != '\t' && bytes_[pos_] != '\r' &&
         bytes_[pos_] != '\n')
    ++pos_;
  return bytes_.substr(start, pos_ - start);
}

}  // namespace arbormesh::skeleton::detail
