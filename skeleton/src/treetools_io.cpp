// raycloudtools / treetools "tree files": reading and writing.
//
//   # Tree file ...
//   x,y,z,radius,parent_id[,more per-segment attributes]
//   x,y,z,r,-1, x,y,z,r,0, x,y,z,r,1, ...
//
// One tree per line; each group is a segment (its tip, its radius, its parent's 0-based index
// in the line, -1 for the root) and becomes one skeleton node. Also read: per-tree attributes
// before the segment fields (the treetools README; they go on the root node) and a second
// `x,y,z,radius` section (raycloudtools' writer). A header without parent_id (trunks only) is
// rejected. See docs/architecture.md, "Readers".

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

using detail::parse_integral;



bool is_reserved(std::string_view name) {
  return detail::iequals(name, "x") || detail::iequals(name, "y") || detail::iequals(name, "z") ||
         detail::iequals(name, "radius") || detail::iequals(name, "parent_id");
}

// The fields of one header section (`x,y,z,radius[,parent_id][,attributes]`).
struct Section {
  std::vector<std::string> names;  // as written
  int parent_column = -1;          // index of parent_id, or -1
  std::vector<int> attribute;      // per column: index into the tree's attribute names, or -1
};

struct Header {
  std::vector<std::string> tree_names;  // per-tree attributes before the first section
  std::vector<int> tree_attribute;      // their attribute indices
  Section root;                         // fields of the first segment of a line
  Section branch;                       // fields of every other segment
  std::vector<std::string> attribute_names;
};

int add_attribute(std::vector<std::string>& names, const std::string& name) {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  names.push_back(name);
  return static_cast<int>(names.size()) - 1;
}

Header parse_header(std::string_view line, const std::string& path, long line_no) {
  const auto tokens = detail::split_any(line, ", \t");
  std::vector<std::size_t> starts;  // where `x,y,z,radius` begins
  for (std::size_t k = 0; k + 3 < tokens.size(); ++k)
    if (detail::iequals(tokens[k], "x") && detail::iequals(tokens[k + 1], "y") &&
        detail::iequals(tokens[k + 2], "z") && detail::iequals(tokens[k + 3], "radius"))
      starts.push_back(k);
  if (starts.empty()) {
    std::string shown(line.substr(0, 80));
    throw InputError(path, line_no,
                     "expected the tree file header naming the fields, 'x,y,z,radius' (optionally "
                     "followed by parent_id and attributes), found '" +
                         shown + (line.size() > 80 ? "...'" : "'"));
  }
  if (starts.size() > 2)
    throw InputError(
        path, line_no,
        "the header has " + std::to_string(starts.size()) +
            " 'x,y,z,radius' sections; a tree file has one, or two (root segment, other segments)");
  Header h;
  auto fill = [&](Section& s, std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to; ++k) {
      const std::string name(tokens[k]);
      for (const auto& prev : s.names)
        if (detail::iequals(prev, name))
          throw InputError(path, line_no, "column '" + name + "' appears twice in the header");
      s.names.push_back(name);
    }
    for (std::size_t k = 4; k < s.names.size(); ++k)
      if (detail::iequals(s.names[k], "parent_id")) s.parent_column = static_cast<int>(k);
  };
  for (std::size_t k = 0; k < starts[0]; ++k) h.tree_names.emplace_back(tokens[k]);
  if (starts.size() == 2) {
    fill(h.root, starts[0], starts[1]);
    fill(h.branch, starts[1], tokens.size());
  } else {
    fill(h.branch, starts[0], tokens.size());
    h.root = h.branch;
  }
  // Attribute columns: segment attributes first (shared by name between the two sections),
  // then per-tree ones, renamed when they clash with a segment attribute.
  for (Section* s : {&h.root, &h.branch}) {
    s->attribute.assign(s->names.size(), -1);
    for (std::size_t k = 4; k < s->names.size(); ++k)
      if (static_cast<int>(k) != s->parent_column)
        s->attribute[k] = add_attribute(h.attribute_names, s->names[k]);
  }
  for (std::size_t k = 0; k < h.tree_names.size(); ++k)
    for (std::size_t j = 0; j < k; ++j)
      if (detail::iequals(h.tree_names[j], h.tree_names[k]))
        throw InputError(path, line_no,
                         "per-tree column '" + h.tree_names[k] + "' appears twice in the header");
  for (const auto& name : h.tree_names) {
    std::string n = name;
    bool clash = is_reserved(n);
    for (const auto& a : h.attribute_names) clash = clash || a == n;
    if (clash) n = "tree_" + n;
    for (const auto& a : h.attribute_names)
      if (a == n)
        throw InputError(path, line_no, "per-tree column '" + name + "' clashes with column '" + a + "'");
    h.tree_attribute.push_back(add_attribute(h.attribute_names, n));
  }
  return h;
}


}  // namespace

/// Reads a treetools tree file: one Tree per data line, one node per segment, extra columns as
/// attributes. A `# unit: <name>` comment before the header sets Tree::unit.
/// @throws InputError for a trunks-only file (no parent_id: nothing to mesh), a malformed
///         header or line, or a line whose parent_id values do not form one tree
std::vector<Tree> read_treetools(const std::string& text, const std::string& path,
                                 const ReadOptions& /*options*/) {
  const auto lines = detail::split_lines(text);
  std::string unit;
  std::vector<std::string> warnings;
  std::size_t i = 0;
  // Leading comments; one of them may declare the unit.
  for (; i < lines.size(); ++i) {
    const std::string_view line = detail::trim(lines[i]);
    if (line.empty()) continue;
    if (line.front() != '#') break;
    std::string declared;
    if (unit_from_comment(line.substr(1), declared) && !declared.empty() && unit.empty()) {
      if (core::metres_per_unit(declared))
        unit = declared;
      else
        warnings.push_back("line " + std::to_string(i + 1) + ": unknown unit '" + declared +
                           "' in the unit comment; the unit is left undeclared");
    }
  }
  if (i == lines.size())
    throw InputError(path, 0, "no header and no trees: the file has only comments or is empty");
  const long header_line = static_cast<long>(i) + 1;
  const Header h = parse_header(detail::trim(lines[i]), path, header_line);
  ++i;

  if (h.branch.parent_column < 0) {
    // Without parent_id nothing connects segments: raycloudtools writes such files for trunk
    // positions only (one trunk base per line). A single node per tree has no volume to mesh.
    std::size_t count = 0;
    for (std::size_t k = i; k < lines.size(); ++k) {
      const std::string_view line = detail::trim(lines[k]);
      if (!line.empty() && line.front() != '#') ++count;
    }
    throw InputError(path, header_line,
                     "trunks-only tree file: the header '" + std::string(detail::trim(lines[i - 1])) +
                         "' has no parent_id, so each of its " + std::to_string(count) +
                         " line(s) holds one trunk position and radius, with no branch structure to "
                         "mesh (a tree file with branches has x,y,z,radius,parent_id segments)");
  }

  const std::size_t n_tree = h.tree_names.size();
  const std::size_t n_root = h.root.names.size();
  const std::size_t n_branch = h.branch.names.size();
  std::vector<Tree> trees;
  for (; i < lines.size(); ++i) {
    const long line_no = static_cast<long>(i) + 1;
    const std::string_view line = detail::trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    auto fields = detail::split(line, ',');
    for (auto& f : fields) f = detail::trim(f);
    if (fields.size() > 1 && fields.back().empty()) fields.pop_back();  // a trailing comma
    const std::size_t n = fields.size();
    if (n < n_tree + n_root || (n - n_tree - n_root) % n_branch != 0) {
      std::string expected = std::to_string(n_root) + " values for the first segment";
      if (n_tree > 0) expected = std::to_string(n_tree) + " per-tree values, then " + expected;
      expected += ", then " + std::to_string(n_branch) + " per further segment";
      throw InputError(path, line_no,
                       "found " + std::to_string(n) + " comma-separated values; expected " + expected +
                           " (header on line " + std::to_string(header_line) + ")");
    }
    TreeBuilder builder(path, unit, h.attribute_names);
    const std::size_t segments = 1 + (n - n_tree - n_root) / n_branch;
    std::size_t pos = n_tree;
    for (std::size_t s = 0; s < segments; ++s) {
      const Section& sec = s == 0 ? h.root : h.branch;
      const std::string where = "segment " + std::to_string(s) + ", ";
      NodeRecord r;
      r.id = static_cast<long long>(s);
      for (int k = 0; k < 3; ++k)
        r.position[k] = detail::require_double(fields[pos + static_cast<std::size_t>(k)], path, line_no,
                                               where + sec.names[static_cast<std::size_t>(k)]);
      r.radius = detail::require_double(fields[pos + 3], path, line_no, where + sec.names[3]);
      if (sec.parent_column >= 0) {
        const std::string_view f = fields[pos + static_cast<std::size_t>(sec.parent_column)];
        long long p = 0;
        if (!parse_integral(f, p))
          throw InputError(path, line_no,
                           where + "parent_id: expected a segment index, found '" + std::string(f) + "'");
        r.parent_id = p;
        r.has_parent = p >= 0;  // -1 marks the root
      }
      r.source.line = line_no;
      r.source.label = std::to_string(s);
      r.attributes.assign(h.attribute_names.size(), std::string());
      for (std::size_t k = 0; k < sec.names.size(); ++k)
        if (sec.attribute[k] >= 0)
          r.attributes[static_cast<std::size_t>(sec.attribute[k])] = std::string(fields[pos + k]);
      if (s == 0)
        for (std::size_t k = 0; k < n_tree; ++k)
          r.attributes[static_cast<std::size_t>(h.tree_attribute[k])] = std::string(fields[k]);
      builder.add(std::move(r));
      pos += sec.names.size();
    }
    std::vector<Tree> built = builder.build();
    if (built.size() != 1) {
      // One line is one tree: several parentless segments mean a broken parent_id column.
      std::string roots;
      for (std::size_t k = 0; k < built.size() && k < 5; ++k)
        roots += (k ? ", " : "") + built[k].nodes[static_cast<std::size_t>(built[k].root)].source.label;
      throw InputError(path, line_no,
                       "tree has " + std::to_string(built.size()) +
                           " root segments (parent_id -1): segments " + roots +
                           (built.size() > 5 ? ", ..." : "") + "; a line holds one tree with one root");
    }
    Tree& t = built.front();
    t.name = "tree " + std::to_string(trees.size());
    t.warnings = warnings;
    if (t.nodes.size() == 1)
      t.warnings.push_back("line " + std::to_string(line_no) +
                           ": the tree has a single segment (no branches)");
    trees.push_back(std::move(t));
  }
  if (trees.empty()) throw InputError(path, header_line, "header but no trees: no data line follows it");
  return trees;
}

/// Writes trees as one treetools tree file, one line per tree, segments in depth-first
/// parent-first order with 17 significant digits. Attributes that every tree has and that are
/// numbers on every node become extra columns. The unit goes into a `# unit:` comment.
/// @throws InputError when the trees do not all have the same unit
void write_treetools(std::ostream& out, const std::vector<Tree>& trees) {
  const std::string unit = trees.empty() ? std::string() : trees.front().unit;
  for (const Tree& t : trees)
    if (t.unit != unit)
      throw InputError("cannot write trees with different units ('" + unit + "' and '" + t.unit +
                       "') into one tree file; convert them to one unit first");
  // Extra columns: attributes every tree has and every node holds as a number (the format's
  // additional fields are doubles). Others cannot be represented and are left out.
  std::vector<std::string> names;
  std::vector<std::vector<int>> index;  // [tree][column] -> attribute index
  if (!trees.empty()) {
    for (const std::string& name : trees.front().attribute_names) {
      bool ok = !name.empty() && !is_reserved(name) && name.find_first_of(", \t\r\n#") == std::string::npos;
      for (const auto& prev : names) ok = ok && prev != name;
      std::vector<int> idx;
      for (const Tree& t : trees) {
        if (!ok) break;
        const int k = t.attribute_index(name);
        ok = k >= 0;
        for (std::size_t i = 0; ok && i < t.nodes.size(); ++i) {
          const auto& values = t.nodes[i].attributes;
          double v = 0;
          ok = static_cast<std::size_t>(k) < values.size() &&
               detail::parse_double(values[static_cast<std::size_t>(k)], v) && std::isfinite(v);
        }
        idx.push_back(k);
      }
      if (!ok) continue;
      names.push_back(name);
      index.push_back(idx);
    }
  }
  out << "# Tree file written by arbormesh: one tree per line; segments 'x,y,z,radius,parent_id' and "
         "any per-segment attributes, separated by ', '\n";
  if (unit.empty())
    out << "# unit undeclared\n";
  else
    out << "# unit: " << unit << "\n";
  out << "x,y,z,radius,parent_id";
  for (const auto& n : names) out << ',' << n;
  out << '\n';
  std::string line;
  for (std::size_t ti = 0; ti < trees.size(); ++ti) {
    const Tree& t = trees[ti];
    AM_ASSERT(t.root >= 0 && static_cast<std::size_t>(t.root) < t.nodes.size(),
              "write_treetools: tree has no root");
    // Depth-first preorder, iterative: the root is segment 0 and parents precede children.
    const std::vector<int> order = preorder(t);
    AM_ASSERT(order.size() == t.nodes.size(), "write_treetools: nodes not reachable from the root");
    std::vector<long long> seg(t.nodes.size(), -1);
    for (std::size_t k = 0; k < order.size(); ++k)
      seg[static_cast<std::size_t>(order[k])] = static_cast<long long>(k);
    line.clear();
    for (std::size_t k = 0; k < order.size(); ++k) {
      const Node& n = t.nodes[static_cast<std::size_t>(order[k])];
      if (k) line += ", ";
      line += core::format_exact(n.position.x()) + ',' + core::format_exact(n.position.y()) + ',' +
              core::format_exact(n.position.z()) + ',' + core::format_exact(n.radius) + ',' +
              std::to_string(n.parent < 0 ? -1 : seg[static_cast<std::size_t>(n.parent)]);
      for (std::size_t c = 0; c < names.size(); ++c)
        line += ',' + std::string(detail::trim(n.attributes[static_cast<std::size_t>(index[c][ti])]));
    }
    line += '\n';
    out << line;
  }
}

}  // namespace arbormesh::skeleton
