// Readers of quantitative structure models (QSMs): trees as lists of cylinders, converted to
// skeleton nodes: every cylinder's END point; a root cylinder's START point too; a child that
// continues its parent hangs from the parent's end node, a child that leaves it partway along
// from a BRANCH POINT inserted on the parent's axis. So n cylinders with k roots and b branch
// points give n + k + b nodes, with the attributes "cylinder" and "cylinder_point" (start,
// branch_point, end). The rules (continuations, snapping near the ends, shared branch points,
// absorbed gaps) are in docs/architecture.md, "Readers". The cylinder graph is walked
// iteratively (parents first): deep models cannot exhaust the stack, and cycles are reported.
// Units: TreeQSM, SimpleForest and rTwig work in metres, so both readers declare "m".

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/tree_builder.h"
#include "qsm_cylinders.h"
#include "text_file.h"

namespace arbormesh::skeleton {

using core::InputError;

namespace {

using detail::parse_integral;
using detail::QsmCylinder;



long long require_integral(std::string_view s, const std::string& path, long line, const std::string& what) {
  long long v = 0;
  if (!parse_integral(s, v))
    throw InputError(path, line,
                     what + ": expected an integer, found '" + std::string(detail::trim(s)) + "'");
  return v;
}

double require_finite(std::string_view s, const std::string& path, long line, const std::string& what) {
  const double v = detail::require_double(s, path, line, what);
  if (!std::isfinite(v))
    throw InputError(path, line, what + ": not a finite number ('" + std::string(detail::trim(s)) + "')");
  return v;
}

double require_radius(std::string_view s, const std::string& path, long line, const std::string& what) {
  const double v = detail::require_double(s, path, line, what);
  if (!std::isfinite(v) || !(v > 0.0))
    throw InputError(path, line, what + " must be a positive number, found " + std::string(detail::trim(s)));
  return v;
}

std::string cylinder_label(long long id) { return "cylinder " + std::to_string(id); }

// Strips one pair of surrounding double quotes (R's write.csv quotes every header name).
std::string_view unquote(std::string_view s) {
  s = detail::trim(s);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = detail::trim(s.substr(1, s.size() - 2));
  return s;
}

// Column name key: case, spaces, underscores, dashes and dots do not matter.
std::string column_key(std::string_view s) {
  std::string out;
  for (char ch : s)
    if (ch != ' ' && ch != '_' && ch != '-' && ch != '.' && ch != '\t')
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

}  // namespace

namespace detail {

std::string AxisRenormalisations::warning() const {
  if (count == 0) return {};
  return std::to_string(count) +
         " cylinder axis vector(s) were not of unit length and were normalised (first " +
         (first_line > 0 ? "on line " + std::to_string(first_line)
                         : "in cylinder " + std::to_string(first_cylinder)) +
         ")";
}

std::string set_axis_and_end(QsmCylinder& c, const Eigen::Vector3d& axis,
                             AxisRenormalisations& renormalised) {
  const double norm = axis.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    if (c.length > 0.0) return "is the zero vector";
    c.axis = Eigen::Vector3d::UnitZ();
  } else {
    if (std::fabs(norm - 1.0) > 1e-3 && renormalised.count++ == 0) {
      renormalised.first_line = c.line;
      renormalised.first_cylinder = c.id;
    }
    c.axis = axis / norm;
  }
  c.end = c.start + c.length * c.axis;
  return {};
}

// See the comment at the top of the file for the scheme.
std::vector<Tree> cylinders_to_trees(const std::vector<QsmCylinder>& cyl, const std::string& path,
                                     const std::vector<std::string>& file_attributes,
                                     std::vector<std::string> warnings) {
  const std::size_t n = cyl.size();
  if (n == 0) throw InputError(path, 0, "no cylinders found");
  std::unordered_map<long long, std::size_t> index;
  index.reserve(n * 2);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [it, fresh] = index.emplace(cyl[i].id, i);
    if (!fresh)
      throw InputError(path, cyl[i].line,
                       "duplicate cylinder id " + std::to_string(cyl[i].id) + " (first on line " +
                           std::to_string(cyl[it->second].line) + ")");
  }
  constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> parent(n, none);
  std::vector<std::vector<std::size_t>> children(n);
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < n; ++i) {
    if (!cyl[i].has_parent) {
      roots.push_back(i);
      continue;
    }
    const auto it = index.find(cyl[i].parent_id);
    if (it == index.end())
      throw InputError(path, cyl[i].line,
                       cylinder_label(cyl[i].id) + ": parent cylinder " + std::to_string(cyl[i].parent_id) +
                           " does not exist");
    if (it->second == i)
      throw InputError(path, cyl[i].line, cylinder_label(cyl[i].id) + " is its own parent");
    parent[i] = it->second;
    children[it->second].push_back(i);
  }
  // Parents-first order (breadth-first from the roots). Cylinders it misses hang from a cycle.
  std::vector<std::size_t> order;
  order.reserve(n);
  order.insert(order.end(), roots.begin(), roots.end());
  for (std::size_t k = 0; k < order.size(); ++k)
    for (std::size_t c : children[order[k]]) order.push_back(c);
  if (order.size() != n) {
    std::vector<char> reached(n, 0);
    for (std::size_t i : order) reached[i] = 1;
    std::size_t cur = 0;
    while (reached[cur]) ++cur;
    // n steps up from an unreached cylinder surely land on the cycle itself.
    for (std::size_t k = 0; k < n; ++k) cur = parent[cur];
    throw InputError(path, cyl[cur].line,
                     cylinder_label(cyl[cur].id) +
                         " is part of a parent cycle (its chain of parents never "
                         "reaches a root cylinder)");
  }

  std::vector<std::string> names{"cylinder", "cylinder_point"};
  for (const auto& a : file_attributes) {
    std::string name = a;
    while (std::find(names.begin(), names.end(), name) != names.end()) name = "qsm_" + name;
    names.push_back(name);
  }
  TreeBuilder builder(path, "m", names);
  long long next_id = 0;
  auto add_node = [&](std::size_t c, const Eigen::Vector3d& position, long long parent_node,
                      const char* point) {
    const long long node_id = next_id++;
    NodeRecord r;
    r.id = node_id;
    r.parent_id = parent_node;
    r.has_parent = parent_node >= 0;
    r.position = position;
    r.radius = cyl[c].radius;
    r.source.line = cyl[c].line;
    r.source.label = cylinder_label(cyl[c].id) + (point[0] == 'e' ? "" : std::string(" ") + point);
    r.attributes.reserve(names.size());
    r.attributes.push_back(std::to_string(cyl[c].id));
    r.attributes.emplace_back(point);
    r.attributes.insert(r.attributes.end(), cyl[c].attributes.begin(), cyl[c].attributes.end());
    builder.add(std::move(r));
    return node_id;
  };

  std::vector<long long> attach(n, -1);  // node each cylinder's chain starts from
  struct Junction {
    double d;  // distance along the parent's axis
    std::size_t child;
  };
  std::vector<Junction> junctions;
  std::vector<std::size_t> at_start, at_end;
  for (const std::size_t p : order) {
    const QsmCylinder& c = cyl[p];
    if (parent[p] == none) attach[p] = add_node(p, c.start, -1, "start");
    junctions.clear();
    at_start.clear();
    at_end.clear();
    const double tol = 0.5 * std::min(c.radius, c.length);
    for (const std::size_t ch : children[p]) {
      if (!(c.length > 0.0) || c.extension == cyl[ch].id) {
        at_end.push_back(ch);
        continue;
      }
      const double d = (cyl[ch].start - c.start).dot(c.axis);
      // Non-finite only for absurd coordinates; keep such a child at the end (never sort NaN).
      if (!std::isfinite(d) || c.length - d <= tol)
        at_end.push_back(ch);
      else if (d <= tol)
        at_start.push_back(ch);
      else
        junctions.push_back({d, ch});
    }
    std::stable_sort(junctions.begin(), junctions.end(),
                     [](const Junction& a, const Junction& b) { return a.d < b.d; });
    long long prev = attach[p];
    double cluster = -std::numeric_limits<double>::infinity();
    for (const Junction& j : junctions) {
      if (j.d - cluster > tol) {
        prev = add_node(p, c.start + j.d * c.axis, prev, "branch_point");
        cluster = j.d;
      }
      attach[j.child] = prev;
    }
    const long long end_node = add_node(p, c.end, prev, "end");
    for (std::size_t ch : at_end) attach[ch] = end_node;
    for (std::size_t ch : at_start) attach[ch] = attach[p];
  }
  std::vector<Tree> trees = builder.build();
  for (Tree& t : trees) t.warnings.insert(t.warnings.end(), warnings.begin(), warnings.end());
  return trees;
}

}  // namespace detail

/// Reads TreeQSM's headerless cylinder table (>= 9 whitespace-separated columns; cylinders are
/// numbered by row from 1, parent 0 = none) and converts it as described at the top of this file.
/// @throws InputError naming the line and column of the first problem
std::vector<Tree> read_treeqsm_txt(const std::string& text, const std::string& path,
                                   const ReadOptions& /*options*/) {
  // Columns after the nine geometric ones, in TreeQSM's order.
  static const char* const kExtraNames[] = {"extension", "added",        "unmod_radius",
                                            "branch",    "branch_order", "position_in_branch"};
  static const char* const kGeometry[] = {"radius", "length", "start_x", "start_y", "start_z",
                                          "axis_x", "axis_y", "axis_z",  "parent"};
  const auto lines = detail::split_lines(text);
  std::vector<QsmCylinder> cyl;
  std::vector<std::string> attribute_names;
  std::size_t columns = 0;
  long first_line = 0;
  detail::AxisRenormalisations renormalised;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const long line_no = static_cast<long>(i) + 1;
    const std::string_view line = detail::trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    const auto fields = detail::split_any(line, " \t,");
    if (columns == 0) {
      double v = 0;
      if (!fields.empty() && !detail::parse_double(fields[0], v) &&
          std::any_of(fields[0].begin(), fields[0].end(),
                      [](char ch) { return std::isalpha(static_cast<unsigned char>(ch)); }))
        throw InputError(path, line_no,
                         "this line looks like a header ('" + std::string(line.substr(0, 60)) +
                             "'); TreeQSM cylinder text files have none. A file with named columns is a "
                             "QSM CSV (--input-format qsm-csv)");
      if (fields.size() < 9)
        throw InputError(path, line_no,
                         "expected at least 9 columns (radius length start_x start_y start_z axis_x axis_y "
                         "axis_z parent ...), found " +
                             std::to_string(fields.size()));
      columns = fields.size();
      first_line = line_no;
      for (std::size_t k = 9; k < columns; ++k)
        attribute_names.push_back(k - 9 < 6 ? kExtraNames[k - 9] : "column_" + std::to_string(k + 1));
    } else if (fields.size() != columns) {
      throw InputError(path, line_no,
                       "expected " + std::to_string(columns) + " columns like line " +
                           std::to_string(first_line) + ", found " + std::to_string(fields.size()));
    }
    QsmCylinder c;
    c.line = line_no;
    c.id = static_cast<long long>(cyl.size()) + 1;  // TreeQSM numbers cylinders by row, from 1
    c.radius = require_radius(fields[0], path, line_no, kGeometry[0]);
    c.length = require_finite(fields[1], path, line_no, kGeometry[1]);
    if (c.length < 0)
      throw InputError(path, line_no, "length must not be negative, found " + std::string(fields[1]));
    for (int k = 0; k < 3; ++k) {
      c.start[k] = require_finite(fields[2 + static_cast<std::size_t>(k)], path, line_no, kGeometry[2 + k]);
      c.axis[k] = require_finite(fields[5 + static_cast<std::size_t>(k)], path, line_no, kGeometry[5 + k]);
    }
    const std::string axis_problem = detail::set_axis_and_end(c, c.axis, renormalised);
    if (!axis_problem.empty())
      throw InputError(path, line_no, "axis (axis_x, axis_y, axis_z) " + axis_problem);
    const long long parent = require_integral(fields[8], path, line_no, kGeometry[8]);
    if (parent < 0)
      throw InputError(
          path, line_no,
          "parent: " + std::to_string(parent) + " is not a cylinder number (1-based, 0 for none)");
    c.parent_id = parent;
    c.has_parent = parent > 0;
    if (columns > 9) {
      long long ext = 0;
      if (parse_integral(fields[9], ext) && ext > 0) c.extension = ext;
    }
    for (std::size_t k = 9; k < columns; ++k) c.attributes.emplace_back(fields[k]);
    cyl.push_back(std::move(c));
  }
  std::vector<std::string> warnings;
  if (!renormalised.warning().empty()) warnings.push_back(renormalised.warning());
  return detail::cylinders_to_trees(cyl, path, attribute_names, warnings);
}

/// Reads a QSM cylinder CSV whose columns are found by name (case, spaces, underscores and
/// quotes ignored): ID (optional; else the row number from 1), parentID/parent, startX/Y/Z,
/// endX/Y/Z or axisX/Y/Z with length, radius, extension (optional). Other columns become
/// attributes. Separator: `,`, else `;`, else tab, as the header uses.
/// @throws InputError naming missing columns, or the line and column of a bad value
std::vector<Tree> read_qsm_csv(const std::string& text, const std::string& path,
                               const ReadOptions& /*options*/) {
  const auto lines = detail::split_lines(text);
  std::size_t i = 0;
  while (i < lines.size() && (detail::trim(lines[i]).empty() || detail::trim(lines[i]).front() == '#')) ++i;
  if (i == lines.size()) throw InputError(path, 0, "no header line: the file is empty or has only comments");
  const long header_line = static_cast<long>(i) + 1;
  const std::string_view header = detail::trim(lines[i]);
  const char sep = header.find(',') != std::string_view::npos   ? ','
                   : header.find(';') != std::string_view::npos ? ';'
                                                                : '\t';
  std::vector<std::string> names;
  for (const auto f : detail::split(header, sep)) names.emplace_back(unquote(f));
  if (names.size() > 1 && names.back().empty()) names.pop_back();  // trailing separator

  // Roles of the columns: the name a message uses first, then the other names writers use
  // (SimpleForest/rTwig, TreeQSM exports, aRchi's cyl_ID/parent_ID/extension_ID/radius_cyl),
  // all compared by column_key.
  enum Role { id, parent, sx, sy, sz, ex, ey, ez, ax, ay, az, radius, length, extension, n_roles };
  static const std::vector<std::vector<const char*>> synonyms = {
      {"ID", "cyl_ID", "cylinder_ID"},
      {"parentID", "parent", "parent_ID", "parent_cylinder", "parent_cylinder_ID"},
      {"startX", "start_point_X"},
      {"startY", "start_point_Y"},
      {"startZ", "start_point_Z"},
      {"endX", "end_point_X"},
      {"endY", "end_point_Y"},
      {"endZ", "end_point_Z"},
      {"axisX", "axis_direction_X"},
      {"axisY", "axis_direction_Y"},
      {"axisZ", "axis_direction_Z"},
      {"radius", "radius_cyl", "cyl_radius", "cylinder_radius"},
      {"length", "cyl_length", "cylinder_length"},
      {"extension", "extension_ID", "extension_cylinder"}};
  int col[n_roles];
  std::fill(std::begin(col), std::end(col), -1);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string key = column_key(names[k]);
    if (key.empty())
      throw InputError(path, header_line, "column " + std::to_string(k + 1) + " of the header has no name");
    for (int r = 0; r < n_roles; ++r) {
      const auto& names_of = synonyms[static_cast<std::size_t>(r)];
      if (std::none_of(names_of.begin(), names_of.end(), [&](const char* a) { return key == column_key(a); }))
        continue;
      if (col[r] >= 0)
        throw InputError(path, header_line,
                         "columns '" + names[static_cast<std::size_t>(col[r])] + "' and '" + names[k] +
                             "' both name the same quantity");
      col[r] = static_cast<int>(k);
    }
  }
  const bool has_end = col[ex] >= 0 && col[ey] >= 0 && col[ez] >= 0;
  const bool has_axis = col[ax] >= 0 && col[ay] >= 0 && col[az] >= 0 && col[length] >= 0;
  std::vector<int> missing;
  bool or_axis = false;  // no end column at all: say that an axis and length would do too
  for (int r : {radius, parent, sx, sy, sz})
    if (col[r] < 0) missing.push_back(r);
  if (!has_end && !has_axis) {
    // Name what is lacking of the more complete alternative.
    const int end_count = (col[ex] >= 0) + (col[ey] >= 0) + (col[ez] >= 0);
    const int axis_count = (col[ax] >= 0) + (col[ay] >= 0) + (col[az] >= 0) + (col[length] >= 0);
    const bool by_end = end_count >= axis_count;
    for (int r : by_end ? std::vector<int>{ex, ey, ez} : std::vector<int>{ax, ay, az, length})
      if (col[r] < 0) missing.push_back(r);
    or_axis = by_end && end_count == 0;
  }
  if (!missing.empty()) {
    std::string m, accepted, found;
    for (std::size_t k = 0; k < missing.size(); ++k) {
      const auto& names_of = synonyms[static_cast<std::size_t>(missing[k])];
      m += (k ? ", " : "") + std::string(names_of[0]);
      accepted += (k ? "; " : "") + std::string(names_of[0]);
      for (std::size_t s = 1; s < names_of.size(); ++s)
        accepted += std::string(s == 1 ? " = " : ", ") + names_of[s];
    }
    if (or_axis) m += " (or axisX/Y/Z with length)";
    for (std::size_t k = 0; k < names.size() && k < 30; ++k) found += (k ? ", " : "") + names[k];
    if (names.size() > 30) found += ", ...";
    throw InputError(path, header_line,
                     "QSM CSV header lacks required column(s) " + m + " (the header has: " + found +
                         "). A QSM CSV needs parentID, startX/Y/Z, radius and endX/Y/Z or axisX/Y/Z with "
                         "length; ID and extension are optional. Accepted names: " +
                         accepted + " (case, spaces, underscores, dashes and dots are ignored)");
  }
  // Columns used for geometry and topology; the rest are carried as attributes.
  std::vector<char> used(names.size(), 0);
  for (int r : {id, parent, sx, sy, sz, radius})
    if (col[r] >= 0) used[static_cast<std::size_t>(col[r])] = 1;
  if (has_end) {
    for (int r : {ex, ey, ez}) used[static_cast<std::size_t>(col[r])] = 1;
  } else {
    for (int r : {ax, ay, az, length}) used[static_cast<std::size_t>(col[r])] = 1;
  }
  std::vector<std::string> attribute_names;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (used[k]) continue;
    std::string name = names[k];
    if (std::find(attribute_names.begin(), attribute_names.end(), name) != attribute_names.end())
      name += "_" + std::to_string(k + 1);
    attribute_names.push_back(name);
  }

  std::vector<QsmCylinder> cyl;
  detail::AxisRenormalisations renormalised;
  bool has_id_zero = false;
  for (++i; i < lines.size(); ++i) {
    const long line_no = static_cast<long>(i) + 1;
    const std::string_view line = detail::trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    auto fields = detail::split(line, sep);
    if (fields.size() == names.size() + 1 && detail::trim(fields.back()).empty()) fields.pop_back();
    if (fields.size() != names.size())
      throw InputError(path, line_no,
                       "expected " + std::to_string(names.size()) + " values like the header (line " +
                           std::to_string(header_line) + "), found " + std::to_string(fields.size()));
    for (auto& f : fields) f = unquote(f);
    auto field = [&](int role) { return fields[static_cast<std::size_t>(col[role])]; };
    auto name = [&](int role) { return names[static_cast<std::size_t>(col[role])]; };
    QsmCylinder c;
    c.line = line_no;
    c.id = col[id] >= 0 ? require_integral(field(id), path, line_no, name(id))
                        : static_cast<long long>(cyl.size()) + 1;
    has_id_zero = has_id_zero || c.id == 0;
    c.parent_id = require_integral(field(parent), path, line_no, name(parent));
    c.radius = require_radius(field(radius), path, line_no, name(radius));
    c.start = {require_finite(field(sx), path, line_no, name(sx)),
               require_finite(field(sy), path, line_no, name(sy)),
               require_finite(field(sz), path, line_no, name(sz))};
    if (has_end) {
      c.end = {require_finite(field(ex), path, line_no, name(ex)),
               require_finite(field(ey), path, line_no, name(ey)),
               require_finite(field(ez), path, line_no, name(ez))};
      c.length = (c.end - c.start).norm();
      if (!std::isfinite(c.length))
        throw InputError(path, line_no,
                         "the cylinder's start and end are too far apart to be real coordinates");
      if (c.length > 0.0) c.axis = (c.end - c.start) / c.length;
    } else {
      c.length = require_finite(field(length), path, line_no, name(length));
      if (c.length < 0)
        throw InputError(path, line_no,
                         name(length) + ": length must not be negative, found " + core::format_number(c.length));
      const Eigen::Vector3d axis{require_finite(field(ax), path, line_no, name(ax)),
                                 require_finite(field(ay), path, line_no, name(ay)),
                                 require_finite(field(az), path, line_no, name(az))};
      const std::string axis_problem = detail::set_axis_and_end(c, axis, renormalised);
      if (!axis_problem.empty())
        throw InputError(path, line_no,
                         "axis (" + name(ax) + ", " + name(ay) + ", " + name(az) + ") " + axis_problem);
    }
    if (col[extension] >= 0) {
      long long e = 0;
      if (parse_integral(field(extension), e)) c.extension = e;
    }
    for (std::size_t k = 0; k < names.size(); ++k)
      if (!used[k]) c.attributes.emplace_back(fields[k]);
    cyl.push_back(std::move(c));
  }
  if (cyl.empty()) throw InputError(path, header_line, "header but no cylinders: no data line follows it");
  // Roots: SimpleForest/rTwig write -1 (ids from 0); TreeQSM numbers cylinders from 1 and
  // writes 0 for "no parent". So a negative parent is a root, and 0 is one unless a cylinder
  // has id 0.
  for (QsmCylinder& c : cyl) c.has_parent = c.parent_id > 0 || (c.parent_id == 0 && has_id_zero);
  // An extension of 0 means "none" in TreeQSM; with ids from 0 it cannot be told apart from
  // cylinder 0, which is a root anyway and so never an extension.
  for (QsmCylinder& c : cyl)
    if (c.extension == 0 && !has_id_zero) c.extension = -1;
  std::vector<std::string> warnings;
  if (!renormalised.warning().empty()) warnings.push_back(renormalised.warning());
  return detail::cylinders_to_trees(cyl, path, attribute_names, warnings);
}

}  // namespace arbormesh::skeleton
