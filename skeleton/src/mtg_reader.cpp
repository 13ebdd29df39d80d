// OpenAlea MTG text reader (FORM-A), as the format is written in the wild.
//
// Two stages (docs/architecture.md, "Readers"):
//  1. Syntax: the header sections and the code are parsed into a multiscale model — every
//     entity with its class, scale, complex (decomposition parent) and same-scale parent
//     (predecessor `<` or bearer `+`), plus the raw feature values of its line.
//  2. Geometry: the entities of the finest scale that carries XX/YY/ZZ become skeleton nodes,
//     with radii from a radius or diameter feature, and go through TreeBuilder.
//
// Everything is iterative: a file is an arbitrarily deep tree, and a corrupted one must give an
// InputError, never a stack overflow, a hang or an out-of-range read.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/core/units.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/tree_builder.h"
#include "text_file.h"

namespace arbormesh::skeleton {
namespace {

using core::InputError;
using detail::iequals;
using detail::split;
using detail::split_ws;
using detail::trim;

/// A `<<` range longer than this is a typo or a corrupted file, not a plant.
constexpr long long max_range_length = 100000;
/// Bounds memory on hostile input; real MTGs have at most tens of thousands of entities.
constexpr std::size_t max_entities = 2000000;
/// No real file has more than a handful of scales, or more than a few dozen features.
constexpr long long max_scale = 1000;
constexpr std::size_t max_features = 10000;
/// Feature cells kept (code lines with values x features): bounds memory like max_entities.
constexpr std::size_t max_cells = 20000000;

std::string in_quotes(std::string_view s) { return "'" + std::string(s) + "'"; }

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

/// "a", "a or b", "a, b or c".
std::string join_or(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i)
    out += (i == 0 ? "" : i + 1 == items.size() ? " or " : ", ") + items[i];
  return out;
}

// ---------------------------------------------------------------------------------------------
// The multiscale model built by the syntax stage
// ---------------------------------------------------------------------------------------------

struct ClassInfo {
  std::string symbol;
  int scale = 0;
  long line = 0;
  std::string decomposition;  ///< the DECOMPOSITION column, upper-cased ("FREE", "<-LINEAR", ...)
};

struct FeatureInfo {
  std::string name;
  std::string type;  ///< upper-cased declared type; "" for a column the FEATURES table lacks
  long line = 0;
  int column = -1;  ///< tab field of its values on code lines; -1 when the header omits it
};

/// One MTG entity. Entity 0 is the implicit scale-0 root. Every link (complex, parent) points
/// to an entity created earlier, so the model is acyclic by construction.
struct Entity {
  int cls = -1;  ///< index into Model::classes; -1 for the root
  int scale = 0;
  long long index = -1;    ///< numeric part of the label; -1 when the label has none
  std::string_view label;  ///< as written; empty for entities made by a `<<` range
  int complex = -1;        ///< decomposition parent (one or more scales coarser)
  int parent = -1;         ///< same-scale predecessor or bearer
  char edge = 0;           ///< '<' or '+' towards `parent`
  /// For an entity made by `<` or `+` from a finer entity: that finer entity. The first
  /// component of this entity (written with `/` later) follows or is borne by it — this is how
  /// `+D94/E1` makes E1 a branch of the last E, not of the U that contains it.
  int link = -1;
  char link_edge = 0;
  int first_component = -1;
  int successor = -1;  ///< first same-scale child with edge '<'
  long line = 0;
  int row = -1;  ///< index of its values row in Model::values; -1 when none
};

struct Model {
  std::vector<ClassInfo> classes;
  std::unordered_map<std::string, int> class_of;
  std::vector<FeatureInfo> features;  ///< declared ones in FEATURES order, then header-only ones
  std::vector<Entity> entities;
  std::vector<std::string_view> values;  ///< rows of features.size() trimmed cells
  std::vector<std::string> warnings;
  std::size_t suppressed_warnings = 0;  ///< beyond the first max_warnings
  std::string unit;                     ///< from an arbormesh `# unit: NAME` comment
  std::string root_label;               ///< `Scene0` when the code names its scale-0 root
  long dated_lines = 0;                 ///< `*` re-observation lines

  static constexpr std::size_t max_warnings = 50;
  void warn(std::string message) {
    if (warnings.size() < max_warnings)
      warnings.push_back(std::move(message));
    else
      ++suppressed_warnings;
  }

  int feature(std::string_view name) const {
    for (std::size_t i = 0; i < features.size(); ++i)
      if (features[i].name == name) return static_cast<int>(i);
    for (std::size_t i = 0; i < features.size(); ++i)
      if (iequals(features[i].name, name)) return static_cast<int>(i);
    return -1;
  }
  std::string_view value(int entity, int feature) const {
    const int row = entities[static_cast<std::size_t>(entity)].row;
    if (row < 0 || feature < 0) return {};
    return values[static_cast<std::size_t>(row) * features.size() + static_cast<std::size_t>(feature)];
  }
  std::string label(int e) const {
    const Entity& x = entities[static_cast<std::size_t>(e)];
    if (!x.label.empty()) return std::string(x.label);
    if (x.cls < 0) return root_label.empty() ? "root" : root_label;
    return classes[static_cast<std::size_t>(x.cls)].symbol + (x.index >= 0 ? std::to_string(x.index) : "");
  }
  /// `P1/U94/E3`: the labels of the complexes down to the entity.
  std::string path_label(int e) const {
    std::vector<int> chain;
    for (int x = e; x > 0 && chain.size() < 64; x = entities[static_cast<std::size_t>(x)].complex)
      chain.push_back(x);
    std::string out;
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) out += (out.empty() ? "" : "/") + label(*it);
    return out;
  }
  /// The entity itself or the complex containing it at `scale`; -1 when there is none.
  int at_scale(int e, int scale) const {
    while (e >= 0 && entities[static_cast<std::size_t>(e)].scale > scale)
      e = entities[static_cast<std::size_t>(e)].complex;
    return e >= 0 && entities[static_cast<std::size_t>(e)].scale == scale ? e : -1;
  }
  /// The end of the axis of components at `scale` inside `e` (PlantFrame's last component):
  /// at each scale, the first component followed along its successors while they stay inside.
  int last_component_at(int e, int scale) const {
    while (e >= 0 && entities[static_cast<std::size_t>(e)].scale < scale) {
      int c = entities[static_cast<std::size_t>(e)].first_component;
      if (c < 0) return -1;
      for (int s = entities[static_cast<std::size_t>(c)].successor;
           s >= 0 && entities[static_cast<std::size_t>(s)].complex == e;
           s = entities[static_cast<std::size_t>(s)].successor)
        c = s;
      e = c;
    }
    return e >= 0 && entities[static_cast<std::size_t>(e)].scale == scale ? e : -1;
  }
  void set_parent(int e, int parent, char edge) {
    Entity& x = entities[static_cast<std::size_t>(e)];
    x.parent = parent;
    x.edge = edge;
    if (edge == '<' && entities[static_cast<std::size_t>(parent)].successor < 0)
      entities[static_cast<std::size_t>(parent)].successor = e;
  }
};

// ---------------------------------------------------------------------------------------------
// Syntax stage
// ---------------------------------------------------------------------------------------------

enum class Section { none, code, classes, description, features };

/// Recognises `KEYWORD :` at the start of a trimmed line and returns the text after the colon.
bool match_section(std::string_view t, std::string_view keyword, std::string_view& rest) {
  if (t.size() < keyword.size() || !iequals(t.substr(0, keyword.size()), keyword)) return false;
  std::size_t i = keyword.size();
  while (i < t.size() && (t[i] == ' ' || t[i] == '\t')) ++i;
  if (i >= t.size() || t[i] != ':') return false;
  rest = trim(t.substr(i + 1));
  return true;
}

std::string_view strip_comment(std::string_view s) {
  const auto hash = s.find('#');
  return hash == std::string_view::npos ? s : s.substr(0, hash);
}

bool is_symbol_char(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool is_mark(char c) { return c == '/' || c == '<' || c == '+'; }

struct Cursor {
  int cur = 0;  ///< the entity the next item relates to
  int sup = 0;  ///< the finest entity reached on this path (openalea's "vid")
};

/// One open indentation level of the code.
struct Frame {
  std::size_t depth = 0;
  Cursor origin;  ///< state of the enclosing line when this level opened
  Cursor cursor;  ///< state after the last line at this level
};

class Parser {
 public:
  Parser(const std::string& text, const std::string& path) : path_(path), lines_(detail::split_lines(text)) {}

  Model parse() {
    m_.entities.reserve(std::min(lines_.size(), max_entities));
    m_.entities.emplace_back();  // the scale-0 root
    const std::size_t code_start = header();
    column_header(code_start);
    code();
    return std::move(m_);
  }

 private:
  [[noreturn]] void fail(long line, const std::string& what) const { throw InputError(path_, line, what); }
  void warn(long line, const std::string& what) {
    m_.warn(path_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
  }

  // ----- header -----

  /// Reads CODE/CLASSES/DESCRIPTION/FEATURES; returns the index of the line after `MTG:`.
  std::size_t header() {
    Section section = Section::none;
    bool seen[5] = {false, false, false, false, false};
    static const char* const names[5] = {"CODE", "CLASSES", "DESCRIPTION", "FEATURES", "MTG"};
    for (std::size_t i = 0; i < lines_.size(); ++i) {
      const long line = static_cast<long>(i) + 1;
      const std::string_view t = trim(lines_[i]);
      if (t.empty()) continue;
      if (t[0] == '#') {
        if (section == Section::none) unit_comment(t, line);
        continue;
      }
      int which = -1;
      std::string_view rest;
      for (int k = 0; k < 5 && which < 0; ++k)
        if (match_section(t, names[k], rest)) which = k;
      if (which >= 0) {
        if (seen[which]) fail(line, std::string("second ") + names[which] + ": section");
        seen[which] = true;
        if (which == 0) {
          const std::string form(trim(strip_comment(rest)));
          if (form.find("FORM-B") != std::string::npos)
            fail(line, "CODE: FORM-B is not supported (only FORM-A, the form every known file uses)");
          if (form.find("FORM-A") == std::string::npos)
            warn(line, "CODE: expected FORM-A, found " + in_quotes(form));
          section = Section::code;
        } else if (which == 4) {
          if (!seen[1]) fail(line, "MTG: section before any CLASSES: section");
          return i + 1;
        } else {
          section = which == 1 ? Section::classes : which == 2 ? Section::description : Section::features;
        }
        continue;
      }
      switch (section) {
        case Section::none:
          fail(line, "expected the MTG header (CODE:, CLASSES:, ...), found " + in_quotes(t.substr(0, 40)));
        case Section::code:
          fail(line, "unexpected text after CODE: " + in_quotes(t.substr(0, 40)));
        case Section::classes:
          class_row(t, line);
          break;
        case Section::description:
          break;  // only validated by openalea, never used for topology
        case Section::features:
          feature_row(t, line);
          break;
      }
    }
    fail(0, seen[1] ? "no MTG: section (the code of the plants)"
                    : "not an MTG file: no CLASSES: or MTG: section");
  }

  /// arbormesh's writers state the unit of the coordinates in a `# unit: NAME` comment.
  void unit_comment(std::string_view t, long line) {
    std::string unit;
    if (!detail::unit_from_comment(t.substr(1), unit) || unit.empty()) return;
    if (core::metres_per_unit(unit))
      m_.unit = unit;
    else
      warn(line, "unknown unit " + in_quotes(unit) + " in the unit comment; the unit is left undeclared");
  }

  void class_row(std::string_view t, long line) {
    const auto tok = split_ws(strip_comment(t));
    if (tok.empty()) return;
    if (iequals(tok[0], "SYMBOL")) return;  // the column header
    if (tok.size() < 2) fail(line, "class row " + in_quotes(t) + " needs a SYMBOL and a SCALE");
    long long scale = 0;
    if (!detail::parse_int(tok[1], scale) || scale < 0 || scale > max_scale)
      fail(line, "class " + in_quotes(tok[0]) + ": SCALE must be an integer from 0 to " +
                     std::to_string(max_scale) + ", found " + in_quotes(tok[1]));
    if (tok[0] == "$") return;  // the root row; the root always exists
    for (char c : tok[0])
      if (!is_symbol_char(c)) fail(line, "class symbol " + in_quotes(tok[0]) + " must be made of letters");
    const std::string symbol(tok[0]);
    const auto it = m_.class_of.find(symbol);
    if (it != m_.class_of.end())
      fail(line, "class " + in_quotes(symbol) + " declared twice (first on line " +
                     std::to_string(m_.classes[static_cast<std::size_t>(it->second)].line) + ")");
    std::string decomposition;
    if (tok.size() > 2)
      for (char c : tok[2]) decomposition += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    m_.class_of.emplace(symbol, static_cast<int>(m_.classes.size()));
    m_.classes.push_back({symbol, static_cast<int>(scale), line, decomposition});
  }

  void feature_row(std::string_view t, long line) {
    const auto tok = split_ws(strip_comment(t));
    if (tok.empty()) return;
    if (tok.size() == 2 && iequals(tok[0], "NAME") && iequals(tok[1], "TYPE")) return;
    if (tok.size() == 1) fail(line, "feature " + in_quotes(tok[0]) + " has no TYPE");
    if (tok.size() > 2) warn(line, "feature row " + in_quotes(t) + ": text after NAME and TYPE ignored");
    const std::string name(tok[0]);
    if (const auto it = feature_index_.find(name); it != feature_index_.end())
      fail(line, "feature " + in_quotes(name) + " declared twice (first on line " +
                     std::to_string(m_.features[static_cast<std::size_t>(it->second)].line) + ")");
    if (m_.features.size() >= max_features)
      fail(line, "more than " + std::to_string(max_features) + " features");
    std::string type;
    for (char c : tok[1]) type += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    static const char* const known[] = {"INT",      "REAL",       "ALPHA",  "STRING",
                                        "DD/MM/YY", "DD/MM/YYYY", "BOOLEAN"};
    if (std::find(std::begin(known), std::end(known), type) == std::end(known))
      warn(line,
           "feature " + in_quotes(name) + ": unknown type " + in_quotes(tok[1]) + ", values kept as text");
    feature_index_.emplace(name, static_cast<int>(m_.features.size()));
    m_.features.push_back({name, type, line, -1});
  }

  // ----- MTG section -----

  /// The `ENTITY-CODE` (or `TOPO`) line: each feature's values sit in the tab field where its
  /// name sits in this line (absolute columns; the padding shrinks as indentation grows).
  void column_header(std::size_t start) {
    std::size_t i = start;
    while (i < lines_.size() && (trim(lines_[i]).empty() || trim(lines_[i])[0] == '#')) ++i;
    if (i >= lines_.size())
      fail(static_cast<long>(lines_.size()), "MTG: section without the ENTITY-CODE line and code");
    const long line = static_cast<long>(i) + 1;
    const auto fields = split(lines_[i], '\t');
    const std::string_view first = trim(fields[0]);
    if (!iequals(first, "ENTITY-CODE") && !iequals(first, "TOPO"))
      fail(line, "expected the column header (ENTITY-CODE or TOPO, then the feature names), found " +
                     in_quotes(trim(lines_[i]).substr(0, 40)));
    for (std::size_t k = 1; k < fields.size(); ++k) {
      const std::string_view name = trim(fields[k]);
      if (name.empty()) continue;
      if (name[0] == '#') break;
      if (name.find_first_of(" \t") != std::string_view::npos)
        fail(line, "column header: names must be separated by tabs, found " + in_quotes(name));
      const auto known = feature_index_.find(std::string(name));
      int f = known == feature_index_.end() ? -1 : known->second;
      if (f < 0) {
        warn(line, "column " + in_quotes(name) + " is not declared in FEATURES:, values kept as text");
        if (m_.features.size() >= max_features)
          fail(line, "more than " + std::to_string(max_features) + " features");
        f = static_cast<int>(m_.features.size());
        feature_index_.emplace(std::string(name), f);
        m_.features.push_back({std::string(name), "", line, -1});
      }
      FeatureInfo& info = m_.features[static_cast<std::size_t>(f)];
      if (info.column >= 0) fail(line, "column " + in_quotes(name) + " appears twice in the column header");
      info.column = static_cast<int>(k);
      first_value_column_ = std::min(first_value_column_, k);
      last_value_column_ = std::max(last_value_column_, k);
    }
    code_line_ = i + 1;
  }

  std::string first_feature_name() const {
    for (const FeatureInfo& f : m_.features)
      if (f.column == static_cast<int>(first_value_column_)) return f.name;
    return "the first feature";
  }

  int new_entity(int cls, long long index, std::string_view label, long line) {
    if (m_.entities.size() >= max_entities)
      fail(line, "more than " + std::to_string(max_entities) + " entities: not a plausible plant");
    Entity e;
    e.cls = cls;
    e.scale = m_.classes[static_cast<std::size_t>(cls)].scale;
    e.index = index;
    e.label = label;
    e.line = line;
    m_.entities.push_back(e);
    return static_cast<int>(m_.entities.size()) - 1;
  }
  Entity& ent(int e) { return m_.entities[static_cast<std::size_t>(e)]; }

  void code() {
    std::vector<Frame> frames{Frame{}};
    int last_line_entity = -1;  // for `*` re-observations
    long beyond_columns = 0, first_beyond = 0;
    const std::size_t nf = m_.features.size();
    std::vector<std::string_view> row(nf);
    for (std::size_t i = code_line_; i < lines_.size(); ++i) {
      const long line = static_cast<long>(i) + 1;
      const std::string_view t = trim(lines_[i]);
      if (t.empty() || t[0] == '#') continue;  // blank, tab-only rows, comments, commented-out code
      const auto fields = split(lines_[i], '\t');
      std::size_t depth = 0;
      while (depth < fields.size() && trim(fields[depth]).empty()) ++depth;
      if (depth >= first_value_column_)
        fail(line, "no entity code: the line starts in tab field " + std::to_string(depth) +
                       ", a value column (entity codes must be in the first " +
                       std::to_string(first_value_column_) + " tab fields)");
      const std::string_view field = trim(fields[depth]);
      std::size_t end = 0;
      while (end < field.size() && field[end] != ' ') ++end;
      const std::string_view token = field.substr(0, end);
      const std::string_view after = trim(field.substr(end));
      if (!after.empty() && after[0] != '#')
        fail(line, "unexpected text " + in_quotes(after) + " after the entity code " + in_quotes(token));
      for (std::size_t k = depth + 1; k < fields.size() && k < first_value_column_; ++k) {
        const std::string_view extra = trim(fields[k]);
        if (extra.empty()) continue;
        if (extra[0] == '#') break;
        fail(line, "unexpected text " + in_quotes(extra) + " in tab field " + std::to_string(k) + " after " +
                       in_quotes(token) + ": values start at tab field " +
                       std::to_string(first_value_column_) + " (the column of " + first_feature_name() +
                       " in the ENTITY-CODE line); is a tab missing?");
      }
      bool has_values = false;
      for (std::size_t f = 0; f < nf; ++f) {
        const int c = m_.features[f].column;
        row[f] = c >= 0 && static_cast<std::size_t>(c) < fields.size()
                     ? trim(fields[static_cast<std::size_t>(c)])
                     : std::string_view();
        has_values = has_values || !row[f].empty();
      }
      for (std::size_t k = std::max(last_value_column_ + 1, first_value_column_); k < fields.size(); ++k)
        if (!trim(fields[k]).empty()) {
          if (beyond_columns++ == 0) first_beyond = line;
          break;
        }

      std::string_view tok = token;
      std::size_t digits = 0;
      while (digits < tok.size() && std::isdigit(static_cast<unsigned char>(tok[digits]))) ++digits;
      if (digits > 0 && digits < tok.size() && (is_mark(tok[digits]) || tok[digits] == '^')) {
        // MAppleT writes `1/G1` and `2^<G2`: a stray number glued before the mark.
        warn(line,
             "ignored " + in_quotes(tok.substr(0, digits)) + " before " + in_quotes(tok.substr(digits)));
        tok.remove_prefix(digits);
      }
      if (tok == "*") {
        if (last_line_entity < 0) fail(line, "'*' re-observation line before any entity");
        ++m_.dated_lines;
        if (has_values) reobserve(last_line_entity, row, line);
        continue;
      }
      if (tok[0] == '*') fail(line, "unexpected text after '*' in " + in_quotes(token));
      const bool caret = tok[0] == '^';
      if (caret) tok.remove_prefix(1);
      if (tok.empty()) fail(line, "'^' without an entity");
      if (!is_mark(tok[0]))
        fail(line, "entity code " + in_quotes(token) + " must start with '/', '<', '+' or '^'");

      // Indentation: a deeper line opens a branch of the previous line's last entity; `^`
      // continues at this level; `+` or `/` without `^` closes the level's branch and opens a
      // sibling from the same origin. Closing a branch returns to the finest entity reached
      // before it (openalea's bracket semantics), not to a coarse complex written last.
      Cursor context;
      if (depth > frames.back().depth) {
        frames.push_back(Frame{depth, frames.back().cursor, frames.back().cursor});
        context = frames.back().cursor;
      } else {
        if (depth < frames.back().depth) {
          while (frames.back().depth > depth) frames.pop_back();
          if (frames.back().depth != depth)
            fail(line, "indentation of " + std::to_string(depth) +
                           " tab(s) matches no enclosing line (open levels end at " +
                           std::to_string(frames.back().depth) + " tab(s))");
          frames.back().cursor.cur = frames.back().cursor.sup;
        }
        Frame& f = frames.back();
        if (!caret && frames.size() > 1 && (tok[0] == '+' || tok[0] == '/'))
          f.cursor = {f.origin.sup, f.origin.sup};
        context = f.cursor;
      }
      const int before = static_cast<int>(m_.entities.size());
      const Cursor after_chain = chain(tok, token, context, line);
      frames.back().cursor = after_chain;
      if (static_cast<int>(m_.entities.size()) > before) {
        last_line_entity = static_cast<int>(m_.entities.size()) - 1;
        if (has_values) ent(last_line_entity).row = add_row(row, line);
      }
    }
    if (beyond_columns > 0)
      warn(first_beyond,
           std::to_string(beyond_columns) + " line(s) have values right of the last named column (ignored)");
  }

  int add_row(const std::vector<std::string_view>& row, long line) {
    if (m_.values.size() + row.size() > max_cells)
      fail(line, "more than " + std::to_string(max_cells) + " feature values: not a plausible plant");
    const auto index = static_cast<int>(m_.values.size() / row.size());
    m_.values.insert(m_.values.end(), row.begin(), row.end());
    return index;
  }

  /// A `*` line re-observes the previous line's entity at a later date: the latest non-empty
  /// value of each feature wins, so the skeleton is the plant's last observed state.
  void reobserve(int e, const std::vector<std::string_view>& row, long line) {
    const std::size_t nf = m_.features.size();
    if (ent(e).row < 0) {
      ent(e).row = add_row(row, line);
      return;
    }
    const Entity& x = ent(e);
    for (std::size_t f = 0; f < nf; ++f)
      if (!row[f].empty()) m_.values[static_cast<std::size_t>(x.row) * nf + f] = row[f];
  }

  /// Parses `<mark><label>` items such as `/E1<<E35+D94/E1` starting from `c`.
  Cursor chain(std::string_view tok, std::string_view whole, Cursor c, long line) {
    std::size_t pos = 0;
    while (pos < tok.size()) {
      char mark = tok[pos];
      if (!is_mark(mark)) fail(line, "expected '/', '<' or '+' in " + in_quotes(whole));
      bool range = false;
      ++pos;
      if (mark == '<' && pos < tok.size() && tok[pos] == '<') {
        range = true;
        ++pos;
      }
      const std::size_t start = pos;
      while (pos < tok.size() && !is_mark(tok[pos])) ++pos;
      const std::string_view label = tok.substr(start, pos - start);
      if (label.empty())
        fail(line, std::string("missing entity label after '") + (range ? "<<" : std::string(1, mark)) +
                       "' in " + in_quotes(whole));
      std::size_t k = 0;
      while (k < label.size() && is_symbol_char(label[k])) ++k;
      const std::string_view symbol = label.substr(0, k);
      long long index = -1;
      if (k < label.size()) {
        const std::string_view digits = label.substr(k);
        for (char ch : digits)
          if (!std::isdigit(static_cast<unsigned char>(ch)))
            fail(line, "bad entity label " + in_quotes(label) + " in " + in_quotes(whole) +
                           " (expected letters then digits)");
        if (symbol.empty())
          fail(line, "entity label " + in_quotes(label) + " in " + in_quotes(whole) + " has no class symbol");
        if (digits.size() > 15) fail(line, "index of " + in_quotes(label) + " is too large");
        detail::parse_int(digits, index);
      }
      const auto it = m_.class_of.find(std::string(symbol));
      const bool first_item = m_.entities.size() == 1 && m_.root_label.empty() && c.cur == 0;
      if (it == m_.class_of.end() || m_.classes[static_cast<std::size_t>(it->second)].scale == 0) {
        // MultiScaleTreeGraph.jl files start with `/Scene0`: a name for the scale-0 root.
        if (first_item && mark == '/' && !range) {
          if (it == m_.class_of.end())
            warn(line, "undeclared class " + in_quotes(symbol) + " in " + in_quotes(whole) +
                           " taken as the scale-0 root");
          m_.root_label = std::string(label);
          continue;
        }
        if (it == m_.class_of.end())
          fail(line, "undeclared class " + in_quotes(symbol) + " in " + in_quotes(whole));
        fail(line, "class " + in_quotes(symbol) +
                       " is at scale 0 (the root) and can only be the first entity, in " + in_quotes(whole));
      }
      const int cls = it->second;
      if (range)
        c = add_range(c, cls, index, label, whole, line);
      else if (mark == '/')
        c = add_component(c, cls, index, label, line);
      else
        c = add_linked(c, mark, cls, index, label, whole, line);
    }
    return c;
  }

  Cursor add_component(Cursor c, int cls, long long index, std::string_view label, long line) {
    const int sx = m_.classes[static_cast<std::size_t>(cls)].scale;
    if (sx > ent(c.cur).scale) {
      const int x = new_entity(cls, index, label, line);
      ent(x).complex = c.cur;
      Entity& complex = ent(c.cur);
      if (complex.first_component < 0) {
        complex.first_component = x;
        if (complex.link >= 0) {
          const int link = complex.link;
          const char link_edge = complex.link_edge;
          ent(x).link = link;
          ent(x).link_edge = link_edge;
          const int p = m_.at_scale(link, sx);
          if (p >= 0) m_.set_parent(x, p, link_edge);
        }
      }
      if (sx >= ent(c.sup).scale) c.sup = x;
      c.cur = x;
      return c;
    }
    // `/P2` after P1, or `/M1` after M20: a new component of the enclosing complex, with no
    // predecessor at its scale (a new plant, or a new root inside the complex).
    int a = c.cur;
    while (a > 0 && ent(a).scale >= sx) a = ent(a).complex;
    const int x = new_entity(cls, index, label, line);
    ent(x).complex = a;
    if (ent(a).first_component < 0) ent(a).first_component = x;
    return {x, x};
  }

  Cursor add_linked(Cursor c, char mark, int cls, long long index, std::string_view label,
                    std::string_view whole, long line) {
    const int sx = m_.classes[static_cast<std::size_t>(cls)].scale;
    const int a = m_.at_scale(c.cur, sx);
    if (a <= 0) {
      const std::string from =
          c.cur > 0 ? in_quotes(m_.label(c.cur)) + " (scale " + std::to_string(ent(c.cur).scale) + ")"
                    : std::string("the root");
      fail(line, in_quotes(std::string(1, mark) + std::string(label)) + " in " + in_quotes(whole) +
                     ": class " + in_quotes(m_.classes[static_cast<std::size_t>(cls)].symbol) +
                     " is at scale " + std::to_string(sx) + " but " + from +
                     " has no entity at that scale to " + (mark == '<' ? "follow" : "branch from") +
                     " (use '/' to decompose)");
    }
    const int x = new_entity(cls, index, label, line);
    ent(x).complex = ent(a).complex;
    m_.set_parent(x, a, mark);
    if (ent(c.sup).scale > sx) {
      ent(x).link = c.sup;
      ent(x).link_edge = mark;
    }
    if (sx >= ent(c.sup).scale) c.sup = x;
    c.cur = x;
    return c;
  }

  Cursor add_range(Cursor c, int cls, long long index, std::string_view label, std::string_view whole,
                   long line) {
    const Entity& from = ent(c.cur);
    const long long from_index = from.index;
    const std::string symbol = m_.classes[static_cast<std::size_t>(cls)].symbol;
    if (c.cur <= 0 || from.cls != cls)
      fail(line, "range '<<" + std::string(label) + "' in " + in_quotes(whole) +
                     " must follow an entity of class " + in_quotes(symbol));
    if (from_index < 0 || index < 0)
      fail(line, "range '<<" + std::string(label) + "' in " + in_quotes(whole) +
                     " needs numbered labels at both ends");
    if (index <= from_index)
      fail(line, "range " + in_quotes(m_.label(c.cur) + "<<" + std::string(label)) + " in " +
                     in_quotes(whole) + " does not go up (the end index must be larger)");
    if (index - from_index > max_range_length)
      fail(line, "range " + in_quotes(m_.label(c.cur) + "<<" + std::string(label)) + " would create " +
                     std::to_string(index - from_index) + " entities (more than " +
                     std::to_string(max_range_length) + ")");
    int prev = c.cur;
    const int complex = from.complex;
    for (long long i = from_index + 1; i <= index; ++i) {
      const int x = new_entity(cls, i, i == index ? label : std::string_view(), line);
      ent(x).complex = complex;
      m_.set_parent(x, prev, '<');
      prev = x;
    }
    if (ent(prev).scale >= ent(c.sup).scale) c.sup = prev;
    c.cur = prev;
    return c;
  }

  const std::string& path_;
  std::vector<std::string_view> lines_;
  Model m_;
  std::unordered_map<std::string, int> feature_index_;
  std::size_t code_line_ = 0;
  std::size_t first_value_column_ = std::numeric_limits<std::size_t>::max();
  std::size_t last_value_column_ = 0;
};

/// The edge that links the components of a complex of this DECOMPOSITION into one connected
/// whole, or 0 when the decomposition allows separate parts (FREE, NOTCONNECTED, NONE, ...).
/// LINEAR, <-LINEAR and PURELINEAR chain them by `<`, +-LINEAR by `+`; CONNECTED only says
/// they are connected, and a part written after the others continues the code from the last.
char connecting_edge(const std::string& decomposition) {
  if (decomposition == "+-LINEAR") return '+';
  if (decomposition == "LINEAR" || decomposition == "<-LINEAR" || decomposition == "PURELINEAR" ||
      decomposition == "CONNECTED")
    return '<';
  return 0;
}

/// MTG's DECOMPOSITION column: the components of a complex whose class decomposes LINEAR,
/// <-LINEAR, +-LINEAR, PURELINEAR or CONNECTED form one connected whole. A component written
/// with `/` after the complex already has components, and linked to none of them, continues
/// from the last component before it (the end of their chain). MAppleT writes its growth units
/// (G: <-LINEAR) so: mappleT_1995_06_11.mtg's G1 holds M1..M20, then `^/M1` starts M1..M35
/// again (line 67); openalea leaves that second M1 without a parent, splitting the tree.
/// Runs before resolve_cross_scale_parents, so that the last component of such a complex is
/// the end of all its chains.
void link_components_of_connected_complexes(Model& m, const std::string& path) {
  std::unordered_map<int, int> chain_end;  // complex -> last component so far
  std::size_t linked = 0;
  std::string first;
  for (std::size_t e = 1; e < m.entities.size(); ++e) {
    const Entity& x = m.entities[e];
    if (x.parent >= 0 || x.complex <= 0) continue;
    const int complex = x.complex;
    const Entity& c = m.entities[static_cast<std::size_t>(complex)];
    if (c.first_component == static_cast<int>(e) || c.cls < 0) continue;
    const char edge = connecting_edge(m.classes[static_cast<std::size_t>(c.cls)].decomposition);
    if (!edge) continue;
    auto [it, fresh] = chain_end.emplace(complex, -1);
    if (fresh) it->second = m.last_component_at(complex, x.scale);
    const int target = it->second;
    if (target < 0 || target >= static_cast<int>(e) ||
        m.entities[static_cast<std::size_t>(target)].scale != x.scale)
      continue;
    m.set_parent(static_cast<int>(e), target, edge);
    if (linked++ == 0) {
      const ClassInfo& cls = m.classes[static_cast<std::size_t>(c.cls)];
      first = in_quotes(m.path_label(static_cast<int>(e))) + " (line " + std::to_string(x.line) + ") after " +
              in_quotes(m.path_label(target)) + " (line " +
              std::to_string(m.entities[static_cast<std::size_t>(target)].line) + ") in " +
              in_quotes(m.path_label(complex)) + ", whose class " + in_quotes(cls.symbol) + " decomposes " +
              cls.decomposition;
    }
    // The chain now ends where this component's own chain ends.
    int end = static_cast<int>(e);
    for (int s = m.entities[static_cast<std::size_t>(end)].successor;
         s >= 0 && m.entities[static_cast<std::size_t>(s)].complex == complex;
         s = m.entities[static_cast<std::size_t>(s)].successor)
      end = s;
    it->second = end;
  }
  if (linked > 0)
    m.warn(path + ": " + std::to_string(linked) +
           " component(s) written with '/' into a complex that already had components linked after the last "
           "of them, as the complex's DECOMPOSITION requires: first " +
           first);
}

/// A component whose complex follows (or is borne by) another complex, and which no `/` link
/// placed, follows the last component of that other complex — PlantFrame's rule for finding
/// the finest-scale parent across scales. Without it, `/P1/U1` then `^<U2` then `^/E1` would
/// leave E1 of U2 as a separate root.
void resolve_cross_scale_parents(Model& m) {
  // Many complexes may follow or branch from one: remember each walk. The links added below
  // leave the complex they start from, so they never change a remembered answer.
  std::unordered_map<long long, int> last_component;
  for (std::size_t e = 1; e < m.entities.size(); ++e) {
    const Entity& x = m.entities[e];
    if (x.parent >= 0 || x.complex <= 0) continue;
    const Entity& complex = m.entities[static_cast<std::size_t>(x.complex)];
    if (complex.first_component != static_cast<int>(e) || complex.parent < 0) continue;
    const long long key = static_cast<long long>(complex.parent) * (max_scale + 1) + x.scale;
    auto [it, fresh] = last_component.emplace(key, -1);
    if (fresh) it->second = m.last_component_at(complex.parent, x.scale);
    const int target = it->second;
    if (target < 0 || target >= static_cast<int>(e)) continue;
    m.set_parent(static_cast<int>(e), target, complex.edge);
  }
}

// ---------------------------------------------------------------------------------------------
// Geometry stage
// ---------------------------------------------------------------------------------------------

/// Units from an AMAPmod/openalea dressing file (`agraf.drf` beside `agraf.mtg`). PlantFrame
/// divides coordinates by LengthUnit and diameters by DiameterUnit to bring both into one
/// model unit; so a diameter d is d * LengthUnit / DiameterUnit in the file's coordinate unit.
/// agraf checks this: DiameterUnit = 10, LengthUnit = 1, the trunk reaches ZZ ~ 2000 and its
/// TopDia is 330-375, i.e. 33-37.5 coordinate units (millimetres, by the look of it) — a
/// plausible young apple trunk, where 3300 would not be.
struct DressingUnits {
  double length_unit = 1.0;
  double diameter_unit = 1.0;
  std::string file;
};

DressingUnits read_dressing(const std::string& mtg_path) {
  DressingUnits units;
  if (mtg_path.empty()) return units;
  std::error_code ec;
  std::filesystem::path drf(mtg_path);
  drf.replace_extension(".drf");
  if (!std::filesystem::is_regular_file(drf, ec)) return units;
  units.file = drf.string();
  const std::string text = detail::read_text_file(units.file);
  const auto lines = detail::split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view t = trim(strip_comment(lines[i]));
    const auto eq = t.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view key = trim(t.substr(0, eq));
    double* target = iequals(key, "LengthUnit")     ? &units.length_unit
                     : iequals(key, "DiameterUnit") ? &units.diameter_unit
                                                    : nullptr;
    if (!target) continue;
    double v = 0;
    if (!detail::parse_double(t.substr(eq + 1), v) || !std::isfinite(v) || !(v > 0))
      throw InputError(
          units.file, static_cast<long>(i) + 1,
          std::string(key) + " must be a positive number, found " + in_quotes(trim(t.substr(eq + 1))));
    *target = v;
  }
  return units;
}

enum class SizeKind { radius, diameter };

struct SizeFeatures {
  int top = -1;
  SizeKind kind = SizeKind::diameter;
  int bottom = -1;  ///< a bottom diameter (walnut, MTG_test); only with automatic selection
};

class GeometryBuilder {
 public:
  GeometryBuilder(Model& m, const std::string& path, const ReadOptions& options)
      : m_(m), path_(path), options_(options) {}

  std::vector<Tree> build() {
    link_components_of_connected_complexes(m_, path_);
    resolve_cross_scale_parents(m_);
    locate();
    choose_size_features();
    choose_classes();
    const DressingUnits units = read_dressing(path_);
    size_factor_ = units.length_unit / units.diameter_unit;
    if (!units.file.empty() && size_factor_ != 1.0)
      warn("diameters converted by LengthUnit/DiameterUnit = " + core::format_number(size_factor_) + " from " +
           units.file);
    select_nodes();
    read_sizes();
    interpolate_radii();
    return make_trees();
  }

  std::vector<MtgClassSummary> summary() {
    link_components_of_connected_complexes(m_, path_);
    resolve_cross_scale_parents(m_);
    locate();
    choose_size_features();
    const std::vector<char> located = located_;  // choose_classes unlocates what it leaves out
    choose_classes();
    std::vector<MtgClassSummary> out(m_.classes.size());
    for (std::size_t c = 0; c < out.size(); ++c) {
      out[c].symbol = m_.classes[c].symbol;
      out[c].scale = m_.classes[c].scale;
      out[c].left_out = left_out_[c] != 0;
    }
    for (std::size_t e = 1; e < m_.entities.size(); ++e) {
      const int c = m_.entities[e].cls;
      if (c < 0) continue;
      MtgClassSummary& k = out[static_cast<std::size_t>(c)];
      ++k.entities;
      k.with_coordinates += located[e] != 0;
      k.with_diameter += has_size(static_cast<int>(e));
    }
    return out;
  }

 private:
  [[noreturn]] void fail(long line, const std::string& what) const { throw InputError(path_, line, what); }
  void warn(const std::string& what) { m_.warn(path_ + ": " + what); }
  const Entity& ent(int e) const { return m_.entities[static_cast<std::size_t>(e)]; }

  /// A geometry value: empty stays NaN; anything else must be a finite number.
  double geometry_value(int e, int feature) const {
    const std::string_view v = m_.value(e, feature);
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    double d = 0;
    if (!detail::parse_double(v, d) || !std::isfinite(d))
      fail(ent(e).line, "feature " + m_.features[static_cast<std::size_t>(feature)].name + " of " +
                            in_quotes(m_.path_label(e)) + ": expected a number, found " + in_quotes(v));
    return d;
  }

  std::size_t plant_count() const {
    std::size_t n = 0;
    for (std::size_t e = 1; e < m_.entities.size(); ++e)
      n += m_.entities[e].complex == 0 && m_.entities[e].parent < 0;
    return n;
  }

  /// What the file has, for messages about what it lacks.
  std::string inventory() const {
    std::vector<std::size_t> count(m_.classes.size(), 0);
    for (std::size_t e = 1; e < m_.entities.size(); ++e)
      ++count[static_cast<std::size_t>(m_.entities[e].cls)];
    std::vector<std::string> classes, features;
    for (std::size_t c = 0; c < m_.classes.size(); ++c)
      if (count[c])
        classes.push_back(std::to_string(count[c]) + " " + m_.classes[c].symbol + " at scale " +
                          std::to_string(m_.classes[c].scale));
    for (const FeatureInfo& f : m_.features) features.push_back(f.name);
    const std::size_t plants = plant_count();
    return std::to_string(m_.entities.size() - 1) + " entities in " + std::to_string(plants) +
           (plants == 1 ? " plant" : " plants") + " (" + (classes.empty() ? "none" : join(classes)) +
           "), features: " + (features.empty() ? "none" : join(features));
  }

  void locate() {
    coord_[0] = m_.feature("XX");
    coord_[1] = m_.feature("YY");
    coord_[2] = m_.feature("ZZ");
    const bool declared = coord_[0] >= 0 && coord_[1] >= 0 && coord_[2] >= 0;
    std::size_t located = 0;
    if (declared) {
      position_.assign(m_.entities.size(),
                       Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
      located_.assign(m_.entities.size(), 0);
      for (std::size_t e = 1; e < m_.entities.size(); ++e) {
        if (m_.entities[e].row < 0) continue;
        Eigen::Vector3d p;
        int present = 0;
        for (int k = 0; k < 3; ++k) {
          p[k] = geometry_value(static_cast<int>(e), coord_[k]);
          present += !std::isnan(p[k]);
        }
        if (present == 0) continue;
        if (present < 3) {
          std::vector<std::string> missing;
          for (int k = 0; k < 3; ++k)
            if (std::isnan(p[k])) missing.push_back(m_.features[static_cast<std::size_t>(coord_[k])].name);
          fail(m_.entities[e].line, in_quotes(m_.path_label(static_cast<int>(e))) +
                                        " has only some coordinates: " + join(missing, " and ") + " missing");
        }
        position_[e] = p;
        located_[e] = 1;
        ++located;
        scale_ = std::max(scale_, m_.entities[e].scale);
      }
    }
    if (located == 0) {
      std::string lack;
      if (!declared) {
        std::vector<std::string> missing;
        for (int k = 0; k < 3; ++k)
          if (coord_[k] < 0) missing.push_back(std::string(1, "XYZ"[k]) + "XYZ"[k]);
        lack = "the file has no " + join_or(missing) + " feature";
      } else {
        lack = "no entity has values for them";
      }
      fail(0, "no coordinates: " + inventory() +
                  "; a skeleton needs XX, YY and ZZ (each entity's end point) but " + lack +
                  " (reconstructing positions from lengths and angles is not supported)");
    }
  }

  int find_named(const std::string& name, const char* option) const {
    const int f = m_.feature(name);
    if (f < 0) {
      std::vector<std::string> names;
      for (const FeatureInfo& x : m_.features) names.push_back(x.name);
      fail(0, std::string(option) + " " + in_quotes(name) + " is not a feature of this file (features: " +
                  (names.empty() ? "none" : join(names)) + ")");
    }
    return f;
  }

  bool has_values_at_geometric_scale(int f) const {
    for (std::size_t e = 1; e < m_.entities.size(); ++e)
      if (m_.entities[e].scale == scale_ && !m_.value(static_cast<int>(e), f).empty()) return true;
    return false;
  }

  /// Picks the first usual name (by priority) that has values, else the first declared one.
  int pick(std::initializer_list<const char*> names) const {
    int fallback = -1;
    for (const char* n : names) {
      const int f = m_.feature(n);
      if (f < 0) continue;
      if (has_values_at_geometric_scale(f)) return f;
      if (fallback < 0) fallback = f;
    }
    return fallback;
  }

  void choose_size_features() {
    if (!options_.radius_feature.empty() && !options_.diameter_feature.empty())
      fail(0, "give either a radius feature or a diameter feature, not both");
    if (!options_.radius_feature.empty()) {
      size_.top = find_named(options_.radius_feature, "radius feature");
      size_.kind = SizeKind::radius;
    } else if (!options_.diameter_feature.empty()) {
      size_.top = find_named(options_.diameter_feature, "diameter feature");
    } else {
      size_.top = pick({"radius"});
      if (size_.top >= 0 && has_values_at_geometric_scale(size_.top)) {
        size_.kind = SizeKind::radius;
      } else {
        const int d = pick({"TopDia", "topdiameter", "Diameter", "diam", "diameter_mm"});
        if (d >= 0)
          size_.top = d;
        else if (size_.top >= 0)
          size_.kind = SizeKind::radius;
      }
      size_.bottom = pick({"BottomDia", "bottomdiameter"});
    }
    if (size_.top < 0 && size_.bottom < 0) {
      std::vector<std::string> names;
      for (const FeatureInfo& x : m_.features) names.push_back(x.name);
      fail(0, "coordinates but no diameters: no radius or diameter feature among " + join(names) +
                  " (usual names: radius, TopDia, TopDiameter, Diameter, diam); if one of the features holds "
                  "them, name it with --radius-feature NAME or --diameter-feature NAME");
    }
  }

  /// Whether entity `e` has a value of the size feature(s) in use.
  bool has_size(int e) const {
    return (size_.top >= 0 && !m_.value(e, size_.top).empty()) ||
           (size_.bottom >= 0 && !m_.value(e, size_.bottom).empty());
  }

  int class_index(const std::string& symbol, const char* option) const {
    const auto it = m_.class_of.find(symbol);
    if (it == m_.class_of.end()) {
      std::vector<std::string> known;
      for (const ClassInfo& c : m_.classes) known.push_back(c.symbol);
      fail(0, std::string(option) + " " + in_quotes(symbol) + " is not a class of this file (classes: " +
                  (known.empty() ? "none" : join(known)) + ")");
    }
    return it->second;
  }

  /// Which entities are left out (ReadOptions::symbols, drop_symbols, or classes without
  /// diameters beside classes with them): excluded_ per entity, with what hangs on them.
  void choose_classes() {
    const std::size_t nc = m_.classes.size(), n = m_.entities.size();
    std::vector<char> keep(nc, 0), drop(nc, 0);
    for (const std::string& s : options_.symbols) keep[static_cast<std::size_t>(class_index(s, "--symbols"))] = 1;
    for (const std::string& s : options_.drop_symbols) {
      const auto c = static_cast<std::size_t>(class_index(s, "--drop-symbols"));
      if (keep[c]) fail(0, "class " + in_quotes(s) + " is in both --symbols and --drop-symbols");
      drop[c] = 1;
    }
    left_out_.assign(nc, 0);
    excluded_.assign(n, 0);
    // The class of an entity or of one of its complexes is in the list.
    auto in_list = [&](std::size_t e, const std::vector<char>& list) {
      for (int x = static_cast<int>(e); x > 0; x = ent(x).complex)
        if (ent(x).cls >= 0 && list[static_cast<std::size_t>(ent(x).cls)]) return true;
      return false;
    };
    std::vector<char> automatic(nc, 0);
    std::vector<char> sized_below(n, 0);
    const bool by_options = !options_.symbols.empty() || !options_.drop_symbols.empty();
    std::vector<std::size_t> count(nc, 0);
    if (!by_options) {
      // Organs without measurements beside measured stems: leaves, flowers, petioles.
      std::vector<std::size_t> sized(nc, 0);
      for (std::size_t e = 1; e < n; ++e) {
        const Entity& x = m_.entities[e];
        if (x.scale != scale_ || x.cls < 0) continue;
        ++count[static_cast<std::size_t>(x.cls)];
        if (has_size(static_cast<int>(e))) {
          ++sized[static_cast<std::size_t>(x.cls)];
          sized_below[e] = 1;
        }
      }
      bool any = false;
      for (std::size_t c = 0; c < nc; ++c) any = any || sized[c] > 0;
      for (std::size_t c = 0; c < nc; ++c) automatic[c] = any && count[c] > 0 && sized[c] == 0;
      // Parents come before their children: one backward pass marks what bears a measured entity.
      for (std::size_t e = n; e-- > 1;)
        if (sized_below[e] && ent(static_cast<int>(e)).parent > 0)
          sized_below[static_cast<std::size_t>(ent(static_cast<int>(e)).parent)] = 1;
    }
    std::vector<std::size_t> left(nc, 0);
    std::size_t hanging = 0;
    for (std::size_t e = 1; e < n; ++e) {
      const Entity& x = m_.entities[e];
      if (x.scale != scale_) continue;
      bool out = false;
      if (by_options)
        out = (!options_.symbols.empty() && !in_list(e, keep)) || in_list(e, drop);
      else
        out = x.cls >= 0 && automatic[static_cast<std::size_t>(x.cls)] && !sized_below[e];
      if (out && x.cls >= 0) ++left[static_cast<std::size_t>(x.cls)];
      if (!out && x.parent > 0 && excluded_[static_cast<std::size_t>(x.parent)]) {
        out = true;
        ++hanging;
      }
      excluded_[e] = out;
      if (out) located_[e] = 0;
    }
    std::vector<std::string> names, kept;
    for (std::size_t c = 0; c < nc; ++c) {
      if (left[c] > 0 && m_.classes[c].scale == scale_) left_out_[c] = 1;
      if (automatic[c] && left[c] > 0) names.push_back(m_.classes[c].symbol + " (" + std::to_string(left[c]) + ")");
      else if (!automatic[c] && count[c] > 0) kept.push_back(m_.classes[c].symbol);
    }
    if (!names.empty()) {
      std::vector<std::string> all = kept;
      for (std::size_t c = 0; c < nc; ++c)
        if (automatic[c] && left[c] > 0) all.push_back(m_.classes[c].symbol);
      warn("entities of class(es) " + join(names) + " at scale " + std::to_string(scale_) +
           " carry no diameter while " + join(kept) + " do: left out" +
           (hanging ? " with the " + std::to_string(hanging) + " entities that hang on them" : std::string()) +
           "; to keep them (their radii interpolated from their neighbours'), give --symbols " +
           join(all, ","));
    } else if (by_options && hanging > 0) {
      warn(std::to_string(hanging) + " entities left out because they hang on entities of the classes left out");
    }
    std::size_t remaining = 0;
    for (std::size_t e = 1; e < n; ++e) remaining += m_.entities[e].scale == scale_ && located_[e];
    if (remaining == 0)
      fail(0, "no entity with coordinates is left at scale " + std::to_string(scale_) +
                  " after --symbols/--drop-symbols: " + inventory());
  }

  /// Nodes are the entities at the geometric scale with coordinates. One without coordinates
  /// lying on an axis between two located ones (agraf: `^/E1<<E5` with values on E5 only) is
  /// placed evenly between them by entity count, so branches it bears start at the right place.
  /// The others — before the first located entity of an axis or after the last — are dropped
  /// and their children hang from the nearest kept ancestor: there is nothing to place them by.
  void select_nodes() {
    const std::size_t n = m_.entities.size();
    std::vector<int> up(n, -1), up_steps(n, 0), down(n, -1), down_steps(n, 0);
    for (std::size_t e = 1; e < n; ++e) {
      const Entity& x = m_.entities[e];
      if (x.scale != scale_ || excluded_[e]) continue;
      if (x.parent < 0) {
        // PlantFrame's origin: the first entities of a plant (agraf: E1..E34 of the trunk,
        // located only at E35) start from the nearest complex with coordinates (U94 at 0,0,0).
        if (located_[e]) continue;
        for (int c = x.complex; c > 0; c = ent(c).complex)
          if (located_[static_cast<std::size_t>(c)]) {
            up[e] = c;
            up_steps[e] = 1;
            break;
          }
        continue;
      }
      const auto p = static_cast<std::size_t>(x.parent);
      if (located_[p]) {
        up[e] = x.parent;
        up_steps[e] = 1;
      } else if (up[p] >= 0) {
        up[e] = up[p];
        up_steps[e] = up_steps[p] + 1;
      }
    }
    for (std::size_t e = n; e-- > 1;) {
      const Entity& x = m_.entities[e];
      if (x.scale != scale_ || x.successor < 0 || excluded_[e]) continue;
      const auto s = static_cast<std::size_t>(x.successor);
      if (located_[s]) {
        down[e] = x.successor;
        down_steps[e] = 1;
      } else if (down[s] >= 0) {
        down[e] = down[s];
        down_steps[e] = down_steps[s] + 1;
      }
    }
    node_of_.assign(n, -1);
    std::vector<int> kept_anchor(n, -1);  // nearest kept entity at or above
    std::vector<char> branch(n, 0);       // a '+' on the way up to that entity
    std::size_t interpolated = 0, dropped = 0;
    for (std::size_t e = 1; e < n; ++e) {
      const Entity& x = m_.entities[e];
      if (x.scale != scale_ || excluded_[e]) continue;
      const bool inside = !located_[e] && up[e] >= 0 && down[e] >= 0;
      const int p = x.parent;
      const int anchor = p < 0 ? -1 : kept_anchor[static_cast<std::size_t>(p)];
      const bool via_branch = x.edge == '+' || (p >= 0 && node_of_[static_cast<std::size_t>(p)] < 0 &&
                                                branch[static_cast<std::size_t>(p)]);
      if (!located_[e] && !inside) {
        ++dropped;
        kept_anchor[e] = anchor;
        branch[e] = via_branch;
        continue;
      }
      if (inside) {
        const double f = static_cast<double>(up_steps[e]) / static_cast<double>(up_steps[e] + down_steps[e]);
        const Eigen::Vector3d& a = position_[static_cast<std::size_t>(up[e])];
        position_[e] = a + f * (position_[static_cast<std::size_t>(down[e])] - a);
        ++interpolated;
      }
      node_of_[e] = static_cast<int>(nodes_.size());
      kept_anchor[e] = static_cast<int>(e);
      NodeInfo info;
      info.entity = static_cast<int>(e);
      info.parent = anchor < 0 ? -1 : node_of_[static_cast<std::size_t>(anchor)];
      info.branch = via_branch;
      nodes_.push_back(info);
    }
    for (std::size_t k = 0; k < nodes_.size(); ++k)
      if (nodes_[k].parent >= 0)
        nodes_[static_cast<std::size_t>(nodes_[k].parent)].children.push_back(static_cast<int>(k));
    if (interpolated || dropped)
      warn(std::to_string(interpolated) + " entities at scale " + std::to_string(scale_) +
           " without coordinates placed evenly between located neighbours on their axis; " +
           std::to_string(dropped) + " skipped (no located entity before or after them on their axis)");
  }

  /// A size value in the coordinate unit; NaN when missing. Zero or negative values mean "not
  /// measured" in practice (a trunk is never 0 wide): they count as missing, with a warning.
  double size_value(int e, int feature, bool is_radius) {
    double v = geometry_value(e, feature);
    if (std::isnan(v)) return v;
    if (!(v > 0)) {
      if (nonpositive_++ == 0) first_nonpositive_ = ent(e).line;
      return std::numeric_limits<double>::quiet_NaN();
    }
    return (is_radius ? v : v / 2) * size_factor_;
  }

  void read_sizes() {
    const std::size_t n = m_.entities.size();
    std::vector<double> top(n, std::numeric_limits<double>::quiet_NaN()), bottom = top;
    // Only the geometric scale's own values count. PlantFrame also copies a complex's top
    // diameter to its last component, but in the files seen a complex's values describe its
    // base (agraf: U94 at 0,0,0 with TopDia 375) or restate its first component's (MAppleT's
    // T1 and G1): copied to the top of the last component they would make a bulge.
    for (std::size_t e = 1; e < n; ++e) {
      if (m_.entities[e].scale != scale_ || m_.entities[e].row < 0) continue;
      if (size_.top >= 0) top[e] = size_value(static_cast<int>(e), size_.top, size_.kind == SizeKind::radius);
      if (size_.bottom >= 0) bottom[e] = size_value(static_cast<int>(e), size_.bottom, false);
    }
    for (NodeInfo& node : nodes_) node.radius = top[static_cast<std::size_t>(node.entity)];
    // Within a scale: BottomDiameter(x) = TopDiameter(Parent(x)) for the axis continuation or
    // an only child, so a bottom value fills its parent's missing top.
    for (NodeInfo& node : nodes_) {
      const double b = bottom[static_cast<std::size_t>(node.entity)];
      if (std::isnan(b) || node.parent < 0) continue;
      NodeInfo& p = nodes_[static_cast<std::size_t>(node.parent)];
      if (std::isnan(p.radius) && (!node.branch || p.children.size() == 1)) p.radius = b;
    }
    // A node still without a top value but with its own bottom value (a tip) keeps that.
    for (NodeInfo& node : nodes_)
      if (std::isnan(node.radius) && node.children.empty())
        node.radius = bottom[static_cast<std::size_t>(node.entity)];
    if (nonpositive_)
      m_.warn(path_ + ":" + std::to_string(first_nonpositive_) + ": " + std::to_string(nonpositive_) +
              " zero or negative diameter/radius value(s) taken as missing");
  }

  /// Fills missing radii along each axis (a chain of '<' links): linearly in arc length between
  /// known values, constant before the first and after the last known one. An axis without any
  /// value takes its bearer's radius; a whole first axis without any, the largest known radius
  /// of its tree (a trunk is at least as thick as what it bears).
  void interpolate_radii() {
    const std::size_t n = nodes_.size();
    std::vector<int> continuation(n, -1), tree_root(n, -1);
    for (std::size_t k = 0; k < n; ++k) {
      for (int c : nodes_[k].children)
        if (!nodes_[static_cast<std::size_t>(c)].branch) {
          continuation[k] = c;
          break;
        }
      const int p = nodes_[k].parent;
      tree_root[k] = p < 0 ? static_cast<int>(k) : tree_root[static_cast<std::size_t>(p)];
    }
    std::unordered_map<int, double> max_known;
    std::unordered_map<int, int> count;
    for (std::size_t k = 0; k < n; ++k) {
      ++count[tree_root[k]];
      if (std::isnan(nodes_[k].radius)) continue;
      auto [it, fresh] = max_known.emplace(tree_root[k], nodes_[k].radius);
      if (!fresh) it->second = std::max(it->second, nodes_[k].radius);
    }
    for (std::size_t k = 0; k < n; ++k)
      if (nodes_[k].parent < 0 && !max_known.count(static_cast<int>(k))) {
        const int e = nodes_[k].entity;
        const std::string feature =
            m_.features[static_cast<std::size_t>(size_.top >= 0 ? size_.top : size_.bottom)].name;

        std::string elsewhere;
        const int f = size_.top >= 0 ? size_.top : size_.bottom;
        for (std::size_t x = 1; x < m_.entities.size() && elsewhere.empty(); ++x)
          if (m_.entities[x].scale != scale_ && !m_.value(static_cast<int>(x), f).empty())
            elsewhere = " (it has values at scale " + std::to_string(m_.entities[x].scale) +
                        ", not at the scale of the coordinates, " + std::to_string(scale_) + ")";
        fail(ent(e).line, "no radius for the tree starting at " + in_quotes(m_.path_label(e)) +
                              ": none of its " + std::to_string(count[static_cast<int>(k)]) +
                              " nodes has a value of " + in_quotes(feature) + elsewhere);
      }
    std::vector<int> axis;
    std::vector<double> arc;
    for (std::size_t start = 0; start < n; ++start) {
      const int p = nodes_[start].parent;
      if (p >= 0 && continuation[static_cast<std::size_t>(p)] == static_cast<int>(start))
        continue;  // not an axis start
      axis.clear();
      arc.clear();
      double s = 0;
      for (int k = static_cast<int>(start); k >= 0; k = continuation[static_cast<std::size_t>(k)]) {
        if (!axis.empty())
          s += (position_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(k)].entity)] -
                position_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(axis.back())].entity)])
                   .norm();
        axis.push_back(k);
        arc.push_back(s);
      }
      int previous = -1;  // index in `axis` of the last known value
      for (std::size_t i = 0; i < axis.size(); ++i) {
        if (std::isnan(nodes_[static_cast<std::size_t>(axis[i])].radius)) continue;
        const double r1 = nodes_[static_cast<std::size_t>(axis[i])].radius;
        if (previous < 0) {
          for (std::size_t j = 0; j < i; ++j) nodes_[static_cast<std::size_t>(axis[j])].radius = r1;
        } else {
          const auto i0 = static_cast<std::size_t>(previous);
          const double r0 = nodes_[static_cast<std::size_t>(axis[i0])].radius;
          const double span = arc[i] - arc[i0];
          for (std::size_t j = i0 + 1; j < i; ++j) {
            const double f = span > 0 ? (arc[j] - arc[i0]) / span
                                      : static_cast<double>(j - i0) / static_cast<double>(i - i0);
            nodes_[static_cast<std::size_t>(axis[j])].radius = r0 + f * (r1 - r0);
          }
        }
        previous = static_cast<int>(i);
      }
      double fill;
      std::size_t from;
      if (previous >= 0) {
        fill = nodes_[static_cast<std::size_t>(axis[static_cast<std::size_t>(previous)])].radius;
        from = static_cast<std::size_t>(previous) + 1;
      } else {
        fill = p >= 0 ? nodes_[static_cast<std::size_t>(p)].radius : max_known.at(tree_root[start]);
        from = 0;
      }
      for (std::size_t j = from; j < axis.size(); ++j)
        nodes_[static_cast<std::size_t>(axis[j])].radius = fill;
    }
  }

  /// The plant of every entity: the top-level entity whose topology it belongs to (walnut has
  /// no plant class: its plant is the first S). One pass, as links point to earlier entities.
  void find_plants() {
    plant_.assign(m_.entities.size(), 0);
    for (std::size_t e = 1; e < m_.entities.size(); ++e) {
      const Entity& x = m_.entities[e];
      if (x.complex > 0)
        plant_[e] = plant_[static_cast<std::size_t>(x.complex)];
      else
        plant_[e] = x.parent >= 0 ? plant_[static_cast<std::size_t>(x.parent)] : static_cast<int>(e);
    }
  }
  int plant_of(int e) const { return plant_[static_cast<std::size_t>(e)]; }

  std::vector<Tree> make_trees() {
    find_plants();
    std::vector<std::string> names;
    for (const FeatureInfo& f : m_.features) names.push_back(f.name);
    TreeBuilder builder(path_, m_.unit, names);
    std::vector<int> roots;
    std::vector<char> plant_has_nodes(m_.entities.size(), 0);
    for (const NodeInfo& node : nodes_) {
      NodeRecord r;
      const int e = node.entity;
      r.id = e;
      if (node.parent >= 0) {
        r.parent_id = nodes_[static_cast<std::size_t>(node.parent)].entity;
        r.has_parent = true;
      } else {
        roots.push_back(e);
      }
      r.position = position_[static_cast<std::size_t>(e)];
      r.radius = node.radius;
      r.source.line = ent(e).line;
      r.source.label = m_.path_label(e);
      r.attributes.resize(names.size());
      if (ent(e).row >= 0)
        for (std::size_t f = 0; f < names.size(); ++f)
          r.attributes[f] = std::string(m_.value(e, static_cast<int>(f)));
      plant_has_nodes[static_cast<std::size_t>(plant_of(e))] = 1;
      builder.add(std::move(r));
    }
    std::vector<std::string> skipped;
    for (std::size_t e = 1; e < m_.entities.size(); ++e)
      if (m_.entities[e].complex == 0 && m_.entities[e].parent < 0 && !plant_has_nodes[e])
        skipped.push_back(m_.label(static_cast<int>(e)));
    if (!skipped.empty())
      warn(std::to_string(skipped.size()) + " plant(s) without coordinates at scale " +
           std::to_string(scale_) + " skipped: " +
           join(std::vector<std::string>(
               skipped.begin(),
               skipped.begin() + std::min<std::ptrdiff_t>(5, static_cast<std::ptrdiff_t>(skipped.size())))) +
           (skipped.size() > 5 ? ", ..." : ""));
    if (m_.dated_lines > 0)
      warn(std::to_string(m_.dated_lines) +
           " '*' re-observation line(s): the latest value of each feature kept");
    if (m_.suppressed_warnings > 0)
      m_.warnings.push_back(path_ + ": " + std::to_string(m_.suppressed_warnings) +
                            " more warning(s) not shown");

    std::vector<Tree> trees = builder.build();
    AM_ASSERT(trees.size() == roots.size(), "MTG: one tree per root");
    std::unordered_map<int, int> per_plant;
    for (std::size_t t = 0; t < trees.size(); ++t) {
      const int plant = plant_of(roots[t]);
      const int k = ++per_plant[plant];
      trees[t].name = m_.label(plant) + (k > 1 ? " (" + std::to_string(k) + ")" : "");
    }
    // A plant read as several trees: each part after the first says why it is not linked (the
    // first few: a damaged file can split into thousands).
    constexpr std::size_t kPartsDescribed = 5;
    std::unordered_map<int, std::vector<std::string>> splits;
    for (std::size_t t = 0; t < trees.size(); ++t) {
      const int plant = plant_of(roots[t]);
      if (per_plant[plant] < 2 || trees[t].name == m_.label(plant)) continue;
      std::vector<std::string>& described = splits[plant];
      if (described.size() == kPartsDescribed) {
        described.push_back(path_ + ": plant " + in_quotes(m_.label(plant)) + ": " +
                            std::to_string(static_cast<std::size_t>(per_plant[plant]) - 1 - kPartsDescribed) +
                            " more part(s) not linked to the rest are not described");
        continue;
      }
      if (described.size() > kPartsDescribed) continue;
      described.push_back(path_ + ":" + std::to_string(ent(roots[t]).line) + ": plant " +
                          in_quotes(m_.label(plant)) + " splits into " + std::to_string(per_plant[plant]) +
                          " trees at scale " + std::to_string(scale_) + ": " + in_quotes(trees[t].name) +
                          " starts at " + in_quotes(m_.path_label(roots[t])) + ", which " +
                          split_reason(roots[t]));
    }
    for (std::size_t t = 0; t < trees.size(); ++t) {
      Tree& tree = trees[t];
      tree.warnings = m_.warnings;
      const auto split = splits.find(plant_of(roots[t]));
      if (split != splits.end())
        tree.warnings.insert(tree.warnings.end(), split->second.begin(), split->second.end());
      // Undeclared units are kept as they are; a radius larger than half the whole tree almost
      // always means diameters and coordinates are in different units (MAppleT: mm and m).
      Eigen::Vector3d lo = tree.nodes[0].position, hi = lo;
      double rmax = 0;
      for (const Node& node : tree.nodes) {
        lo = lo.cwiseMin(node.position);
        hi = hi.cwiseMax(node.position);
        rmax = std::max(rmax, node.radius);
      }
      const double size = (hi - lo).norm();
      if (size > 0 && rmax > 0.5 * size)
        tree.warnings.push_back(path_ + ": tree " + in_quotes(tree.name) + ": largest radius " +
                                core::format_number(rmax) + " is more than half the tree's size " +
                                core::format_number(size) +
                                ": are diameters in another unit than coordinates? (see --radius-unit)");
    }
    return trees;
  }

  /// Why the entity `e`, the root of a tree that is not its plant's first, is linked to nothing
  /// before it. Either an entity it hangs from is skipped for lack of coordinates, or the code
  /// links it to nothing: then the coarsest entity that starts the unlinked part is named.
  std::string split_reason(int e) const {
    const Entity& x = ent(e);
    if (x.parent >= 0) {
      int a = x.parent;
      for (std::size_t k = 0;
           k < m_.entities.size() && ent(a).parent >= 0 && node_of_[static_cast<std::size_t>(a)] < 0; ++k)
        a = ent(a).parent;
      return "hangs from " + in_quotes(m_.path_label(x.parent)) + " (line " +
             std::to_string(ent(x.parent).line) + "), but neither it nor what it hangs from down to " +
             in_quotes(m_.path_label(a)) + " has coordinates";
    }
    // Up the complexes while the part is their first component and they are linked to nothing.
    int u = e;
    while (ent(u).complex > 0) {
      const Entity& c = ent(ent(u).complex);
      if (c.first_component != u || c.parent >= 0 || c.complex <= 0) break;
      u = ent(u).complex;
    }
    const std::string where = u == e ? std::string("it") : in_quotes(m_.path_label(u));
    const int complex = ent(u).complex;
    if (complex > 0 && ent(complex).first_component != u) {
      const Entity& c = ent(complex);
      const std::string decomposition =
          c.cls >= 0 ? m_.classes[static_cast<std::size_t>(c.cls)].decomposition : "";
      return "is not linked to anything before it: " + where + " (line " + std::to_string(ent(u).line) +
             ") is written with '/' as a further component of " + in_quotes(m_.path_label(complex)) +
             " after its first, " + in_quotes(m_.path_label(c.first_component)) +
             ", without following ('<') or branching from ('+') one of them, and class " +
             in_quotes(c.cls >= 0 ? m_.classes[static_cast<std::size_t>(c.cls)].symbol : "") +
             " decomposes " +
             (decomposition.empty() ? std::string("without a DECOMPOSITION") : decomposition) +
             ", which allows separate parts";
    }
    if (complex > 0 && ent(complex).parent >= 0)
      return "is not linked to anything before it: its complex " + in_quotes(m_.path_label(complex)) +
             " follows or branches from " + in_quotes(m_.path_label(ent(complex).parent)) +
             ", which has no component at scale " + std::to_string(x.scale) + " to link it to";
    return "is not linked to anything before it: " + where + " (line " + std::to_string(ent(u).line) +
           ") has no predecessor ('<') or bearer ('+')";
  }

  struct NodeInfo {
    int entity = -1;
    int parent = -1;  ///< index into nodes_
    bool branch = false;
    double radius = std::numeric_limits<double>::quiet_NaN();
    std::vector<int> children;
  };

  Model& m_;
  const std::string& path_;
  const ReadOptions& options_;
  int coord_[3] = {-1, -1, -1};
  int scale_ = 0;  ///< the geometric scale: finest with coordinates
  std::vector<Eigen::Vector3d> position_;
  std::vector<char> located_;
  SizeFeatures size_;
  double size_factor_ = 1.0;
  std::vector<int> node_of_;
  std::vector<char> excluded_;  ///< per entity: left out by class (choose_classes)
  std::vector<char> left_out_;  ///< per class: some of its entities left out
  std::vector<NodeInfo> nodes_;
  std::vector<int> plant_;
  long nonpositive_ = 0;
  long first_nonpositive_ = 0;
};

}  // namespace

std::vector<Tree> read_mtg(const std::string& text, const std::string& path, const ReadOptions& options) {
  Model model = Parser(text, path).parse();
  return GeometryBuilder(model, path, options).build();
}

std::vector<MtgClassSummary> summarize_mtg_classes(const std::string& text, const std::string& path,
                                                   const ReadOptions& options) {
  Model model = Parser(text, path).parse();
  return GeometryBuilder(model, path, options).summary();
}

}  // namespace arbormesh::skeleton
