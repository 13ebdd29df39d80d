#include "text_file.h"

#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "arbormesh/core/error.h"

namespace arbormesh::skeleton::detail {
namespace {
bool is_valid_utf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    if (c < 0x80) n = 0;
    else if ((c & 0xE0) == 0xC0 && c >= 0xC2) n = 1;
    else if ((c & 0xF0) == 0xE0) n = 2;
    else if ((c & 0xF8) == 0xF0 && c <= 0xF4) n = 3;
    else return false;
    if (i + n >= s.size()) return false;
    for (std::size_t k = 1; k <= n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    i += n + 1;
  }
  return true;
}
std::string latin1_to_utf8(const std::string& s) {
  std::string out;
  out.reserve(s.size() + s.size() / 8);
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x80) {
      out += ch;
    } else {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}
}  // namespace

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw core::InputError(path, 0, "cannot open file");
  // Read at once into a string of the file's size (a stream copy would copy it twice more).
  const std::streamoff size = in.tellg();
  std::string text;
  if (size > 0) {
    text.resize(static_cast<std::size_t>(size));
    in.seekg(0);
    in.read(text.data(), size);
    text.resize(static_cast<std::size_t>(in.gcount()));
  } else {
    std::ostringstream ss;  // not seekable (a pipe) or empty
    ss << in.rdbuf();
    text = ss.str();
  }
  if (in.bad()) throw core::InputError(path, 0, "cannot read file");
  const auto nul = text.find('\0');
  if (nul != std::string::npos) {
    long line = 1;
    for (std::size_t i = 0; i < nul; ++i) line += text[i] == '\n';
    throw core::InputError(path, line, "binary data (a NUL byte) in a text file");
  }
  // UTF-8 byte order mark.
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  if (!is_valid_utf8(text)) text = latin1_to_utf8(text);
  return text;
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (end == text.size() && line.empty()) break;
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(sep, start);
    if (end == std::string_view::npos) {
      out.push_back(s.substr(start));
      return out;
    }
    out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
}

std::vector<std::string_view> split_any(std::string_view s, std::string_view seps) {
  std::vector<std::string_view> out;
  split_any(s, seps, out);
  return out;
}

void split_any(std::string_view s, std::string_view seps, std::vector<std::string_view>& out) {
  out.clear();
  // A table of the separators: string_view::find would call memchr once per character.
  std::array<bool, 256> sep{};
  for (const char x : seps) sep[static_cast<unsigned char>(x)] = true;
  const auto is_sep = [&](char c) { return sep[static_cast<unsigned char>(c)]; };
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_sep(s[i])) ++i;
    std::size_t j = i;
    while (j < s.size() && !is_sep(s[j])) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
}

std::vector<std::string_view> split_ws(std::string_view s) { return split_any(s, " \t\r\f\v"); }

std::string_view trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty() || s.size() > 64) return false;
  char buf[80];
  s.copy(buf, s.size());
  buf[s.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(buf, &end);
  if (end != buf + s.size()) return false;
  // Hex floats are not a tree format's business.
  if (s.find_first_of("xX") != std::string_view::npos) return false;
  out = v;
  return true;
}

bool parse_int(std::string_view s, long long& out) {
  s = trim(s);
  if (s.empty() || s.size() > 30) return false;
  char buf[40];
  s.copy(buf, s.size());
  buf[s.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(buf, &end, 10);
  if (end != buf + s.size() || errno == ERANGE) return false;
  out = v;
  return true;
}

bool parse_integral(std::string_view s, long long& v) {
  if (parse_int(s, v)) return true;
  double d = 0;
  if (!parse_double(s, d) || !std::isfinite(d) || std::floor(d) != d || std::fabs(d) > 9007199254740992.0)
    return false;
  v = static_cast<long long>(d);
  return true;
}

bool unit_from_comment(std::string_view comment, std::string& unit) {
  comment = trim(comment);
  if (comment.size() < 4 || !iequals(comment.substr(0, 4), "unit")) return false;
  std::size_t k = 4;
  if (k < comment.size() && (comment[k] == 's' || comment[k] == 'S')) ++k;
  while (k < comment.size() && (comment[k] == ' ' || comment[k] == '\t')) ++k;
  if (k >= comment.size() || (comment[k] != ':' && comment[k] != '=')) return false;
  unit = std::string(trim(comment.substr(k + 1)));
  return true;
}

double require_double(std::string_view s, const std::string& path, long line, const std::string& what) {
  double v = 0;
  if (!parse_double(s, v))
    throw core::InputError(path, line, what + ": expected a number, found '" + std::string(trim(s)) + "'");
  return v;
}

long long require_int(std::string_view s, const std::string& path, long line, const std::string& what) {
  long long v = 0;
  if (!parse_int(s, v))
    throw core::InputError(path, line, what + ": expected an integer, found '" + std::string(trim(s)) + "'");
  return v;
}

}  // namespace arbormesh::skeleton::detail
