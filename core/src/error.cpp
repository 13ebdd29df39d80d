#include "arbormesh/core/error.h"

namespace arbormesh::core {
namespace {
std::string located(const std::string& file, long line, const std::string& what) {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    out += ": ";
  }
  return out + what;
}
}  // namespace

InputError::InputError(const std::string& file_, long line_, const std::string& what)
    : Error(located(file_, line_, what)), file(file_), line(line_) {}

OutputError::OutputError(const std::string& file_, const std::string& what)
    : Error(located(file_, 0, what)), file(file_) {}

void throw_logic_error(const char* file, int line, const std::string& what) {
  throw LogicError(std::string("internal error at ") + file + ":" + std::to_string(line) + ": " + what);
}

std::string node_list(const std::vector<int>& nodes, std::size_t max_shown) {
  std::string s;
  for (std::size_t i = 0; i < nodes.size() && i < max_shown; ++i) s += " " + std::to_string(nodes[i]);
  if (nodes.size() > max_shown) s += " ...";
  return s;
}

}  // namespace arbormesh::core
