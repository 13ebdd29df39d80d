// SWC reading and writing.
//
// SWC has one node per line, `id type x y z radius parent`, whitespace separated, with `#`
// comments. The format has no unit; arbormesh records one in a comment, `# unit: cm`, which
// write_swc() writes and read_swc() honours (see unit_from_comment()).

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/core/units.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/tree_builder.h"
#include "text_file.h"

namespace arbormesh::skeleton {

using core::InputError;

namespace {

using detail::unit_from_comment;

constexpr const char* kColumns = "id type x y z radius parent";

// Parses an integer field. Some writers print ids as floating-point numbers ("12.0"), so an
// integral double within +-2^53 is accepted too; anything else is an error naming the column.
long long require_integral(std::string_view s, const std::string& path, long line, const std::string& what) {
  long long v = 0;
  if (detail::parse_int(s, v)) return v;
  double d = 0;
  if (detail::parse_double(s, d) && std::isfinite(d) && std::floor(d) == d &&
      std::fabs(d) <= 9007199254740992.0)
    return static_cast<long long>(d);
  throw InputError(path, line, what + ": expected an integer, found '" + std::string(detail::trim(s)) + "'");
}



// Replaces line breaks and other control characters so a name cannot end the comment line.
std::string one_line(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  return out;
}

}  // namespace

/// Reads SWC text. Any negative parent marks a root; each root gives one Tree. The type column
/// is kept as attribute "swc_type". A full-line comment `# unit: <name>` with a known unit sets
/// Tree::unit (an unknown name gives a warning and no unit).
/// @throws InputError naming `path`, the line and the column of the first problem
std::vector<Tree> read_swc(const std::string& text, const std::string& path, const ReadOptions& /*options*/) {
  std::string unit;
  long unit_line = 0;
  std::vector<std::string> warnings;
  TreeBuilder builder(path, "", {"swc_type"});
  const auto lines = detail::split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const long line_no = static_cast<long>(i) + 1;
    std::string_view line = detail::trim(lines[i]);
    // A `#` starts a comment, also after the data on a line.
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) {
      std::string declared;
      if (hash == 0 && unit_from_comment(line.substr(1), declared) && !declared.empty()) {
        if (!core::metres_per_unit(declared)) {
          warnings.push_back("line " + std::to_string(line_no) + ": unknown unit '" + declared +
                             "' in the unit comment; the unit is left undeclared");
        } else if (unit_line == 0) {
          unit = declared;
          unit_line = line_no;
        } else if (detail::to_lower(declared) != detail::to_lower(unit)) {
          warnings.push_back("line " + std::to_string(line_no) + ": second unit comment '" + declared +
                             "' ignored; line " + std::to_string(unit_line) + " declared '" + unit + "'");
        }
      }
      line = detail::trim(line.substr(0, hash));
    }
    if (line.empty()) continue;
    const auto fields = detail::split_ws(line);
    if (fields.size() != 7)
      throw InputError(
          path, line_no,
          "expected 7 columns (" + std::string(kColumns) + "), found " + std::to_string(fields.size()));
    NodeRecord r;
    r.id = require_integral(fields[0], path, line_no, "id");
    const long long type = require_integral(fields[1], path, line_no, "type");
    r.position.x() = detail::require_double(fields[2], path, line_no, "x");
    r.position.y() = detail::require_double(fields[3], path, line_no, "y");
    r.position.z() = detail::require_double(fields[4], path, line_no, "z");
    r.radius = detail::require_double(fields[5], path, line_no, "radius");
    r.parent_id = require_integral(fields[6], path, line_no, "parent");
    // SWC marks roots with -1; any negative parent is taken the same way.
    r.has_parent = r.parent_id >= 0;
    r.source.line = line_no;
    r.source.label = std::to_string(r.id);
    r.attributes.push_back(std::to_string(type));
    builder.add(std::move(r));
  }
  std::vector<Tree> trees = builder.build();
  for (Tree& t : trees) {
    t.unit = unit;
    t.warnings.insert(t.warnings.end(), warnings.begin(), warnings.end());
  }
  return trees;
}

/// Writes one tree as SWC: `# unit: <unit>` (or `# unit undeclared`), then nodes numbered
/// 1..n in depth-first parent-first order, positions and radii with 17 significant digits so
/// that read_swc() gives the same numbers back. Type comes from attribute "swc_type", else 0.
void write_swc(std::ostream& out, const Tree& tree) {
  AM_ASSERT(tree.root >= 0 && static_cast<std::size_t>(tree.root) < tree.nodes.size(),
            "write_swc: tree has no root");
  // Parent-first (depth-first preorder) numbering, so every parent line precedes its children
  // and each branch is a contiguous run of lines. Iterative: trees can be deeper than the stack.
  const std::vector<int> order = preorder(tree);
  AM_ASSERT(order.size() == tree.nodes.size(), "write_swc: nodes not reachable from the root");
  std::vector<long long> id(tree.nodes.size(), -1);
  for (std::size_t k = 0; k < order.size(); ++k)
    id[static_cast<std::size_t>(order[k])] = static_cast<long long>(k) + 1;

  const int type_index = tree.attribute_index("swc_type");
  out << "# arbormesh SWC\n";
  if (!tree.name.empty()) out << "# tree: " << one_line(tree.name) << "\n";
  if (tree.unit.empty())
    out << "# unit undeclared\n";
  else
    out << "# unit: " << one_line(tree.unit) << "\n";
  out << "# " << kColumns << "\n";
  std::string line;
  for (const int i : order) {
    const Node& n = tree.nodes[static_cast<std::size_t>(i)];
    // Type 0 is SWC's "undefined"; a type read from an SWC file is written back unchanged.
    long long type = 0;
    if (type_index >= 0 && static_cast<std::size_t>(type_index) < n.attributes.size()) {
      long long v = 0;
      if (detail::parse_int(n.attributes[static_cast<std::size_t>(type_index)], v)) type = v;
    }
    const long long parent = n.parent < 0 ? -1 : id[static_cast<std::size_t>(n.parent)];
    line = std::to_string(id[static_cast<std::size_t>(i)]);
    line += ' ';
    line += std::to_string(type);
    for (int k = 0; k < 3; ++k) {
      line += ' ';
      line += core::format_exact(n.position[k]);
    }
    line += ' ';
    line += core::format_exact(n.radius);
    line += ' ';
    line += std::to_string(parent);
    line += '\n';
    out << line;
  }
}

}  // namespace arbormesh::skeleton
