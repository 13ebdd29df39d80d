#include "config.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "arbormesh/core/error.h"

namespace arbormesh::app {
namespace {

/// Options that name what a run writes (or the config itself): given on the command line only,
/// and not part of the configuration that makes a mesh.
const std::set<std::string> kCommandLineOnly = {"output", "report", "preview", "debug-dir", "config"};

/// A config table's name from its --help group: the group's words before any parenthesis,
/// lower case, joined by '-' ("Skeleton regularization (each step ...)" -> "skeleton-regularization").
std::string table_name(const std::string& group) {
  std::string head = group.substr(0, group.find(" ("));
  std::string out;
  for (char c : head) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (!out.empty() && out.back() != '-')
      out += '-';
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out;
}

std::string option_type(const CLI::Option& opt) {
  if (opt.get_type_size_max() == 0 || (opt.get_expected_min() == 0 && opt.get_items_expected_max() == 0))
    return "boolean";
  if (opt.get_items_expected_max() > 1) return "list";
  const std::string t = opt.get_type_name();
  const std::string base = t.substr(0, t.find(':'));
  if (base == "FLOAT") return "number";
  if (base == "INT" || base == "UINT") return "integer";
  return "string";
}

/// A value as CLI11 holds it (a string) in the option's type; null when it is not one.
nlohmann::json typed_value(const std::string& type, const std::string& s) {
  if (type == "boolean") return s == "true" || s == "1" || s == "on" || s == "yes";
  if (type == "string") return s;
  const char* begin = s.c_str();
  char* end = nullptr;
  if (type == "integer") {
    const long long v = std::strtoll(begin, &end, 10);
    if (end != begin && *end == '\0') return v;
    return nullptr;
  }
  const double v = std::strtod(begin, &end);
  if (end != begin && *end == '\0') return v;
  return nullptr;
}

nlohmann::json default_of(const CLI::Option& opt, const std::string& type) {
  const std::string d = opt.get_default_str();
  if (type == "boolean") return d.empty() ? nlohmann::json(false) : typed_value(type, d);
  if (type == "list") {
    nlohmann::json a = nlohmann::json::array();
    if (d.empty() || d == "[]") return a;
    std::string inner = d.front() == '[' && d.back() == ']' ? d.substr(1, d.size() - 2) : d;
    std::stringstream ss(inner);
    for (std::string item; std::getline(ss, item, ',');) a.push_back(item);
    return a;
  }
  if (d.empty()) return type == "string" ? nlohmann::json("") : nlohmann::json(nullptr);
  return typed_value(type, d);
}

/// The shortest text that reads back as the same double.
std::string shortest_double(double v) {
  char buf[40];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// One key = value of a config file.
struct ConfigItem {
  std::string table;  ///< "" at the top level
  std::string key;
  long line = 0;
  nlohmann::json value;
};

[[noreturn]] void fail(const std::string& path, long line, const std::string& what) {
  throw core::InputError(path, line, what);
}

nlohmann::json toml_value(const toml::node& n, const std::string& path, const std::string& key) {
  const long line = static_cast<long>(n.source().begin.line);
  if (const auto* v = n.as_boolean()) return v->get();
  if (const auto* v = n.as_integer()) return v->get();
  if (const auto* v = n.as_floating_point()) return v->get();
  if (const auto* v = n.as_string()) return v->get();
  if (const auto* a = n.as_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : *a) out.push_back(toml_value(e, path, key));
    return out;
  }
  if (n.is_table()) fail(path, line, key + ": a table inside a table (only one level: [group] key = value)");
  fail(path, line, key + ": dates and times are not option values");
}

std::vector<ConfigItem> read_toml(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    fail(path, static_cast<long>(e.source().begin.line), std::string(e.description()));
  }
  std::vector<ConfigItem> items;
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (const auto* t = v.as_table()) {
      for (const auto& [k2, v2] : *t) {
        const std::string key2(k2.str());
        items.push_back({key, key2, static_cast<long>(k2.source().begin.line), toml_value(v2, path, key2)});
      }
    } else {
      items.push_back({"", key, static_cast<long>(k.source().begin.line), toml_value(v, path, key)});
    }
  }
  return items;
}

/// Lines of the keys of a JSON text, by their path ("a\x1fb" for {"a": {"b": ...}}); throws
/// for a key set twice in one object (nlohmann would keep only the last).
std::map<std::string, long> json_key_lines(const std::string& text, const std::string& path) {
  std::map<std::string, long> lines;
  struct Level {
    bool object;
    std::string path;
    bool expect_key;
    std::map<std::string, long> keys;  // this object's keys, for those set twice
  };
  std::vector<Level> stack;
  std::string last_key;
  long line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    } else if (c == '"') {
      std::string s;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\' && i + 1 < text.size()) ++i;
        if (text[i] == '\n') ++line;
        s += text[i];
      }
      if (!stack.empty() && stack.back().object && stack.back().expect_key) {
        Level& level = stack.back();
        if (!level.keys.emplace(s, line).second)
          fail(path, line, s + ": set twice (also line " + std::to_string(level.keys[s]) + ")");
        last_key = level.path.empty() ? s : level.path + '\x1f' + s;
        lines.emplace(last_key, line);
        level.expect_key = false;
      }
    } else if (c == '{' || c == '[') {
      const std::string p = stack.empty() ? "" : stack.back().object ? last_key : stack.back().path + "\x1f[]";
      stack.push_back({c == '{', p, c == '{', {}});
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
    } else if (c == ',' && !stack.empty() && stack.back().object) {
      stack.back().expect_key = true;
    }
  }
  return lines;
}

std::vector<ConfigItem> read_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte: the offset of the failure; count the lines up to it.
    const std::size_t at = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    std::string what = e.what();
    const auto colon = what.find("syntax error");
    fail(path, line, colon == std::string::npos ? what : what.substr(colon));
  }
  if (!root.is_object()) fail(path, 1, "a config file is one object of options");
  const auto lines = json_key_lines(text, path);
  std::string prefix;
  // An arbormesh report or parts sidecar: its "configuration".
  if (root.contains("configuration") && root["configuration"].is_object()) {
    root = root["configuration"];
    prefix = std::string("configuration") + '\x1f';
  }
  auto line_of = [&](const std::string& p) {
    const auto it = lines.find(prefix + p);
    return it == lines.end() ? 0L : it->second;
  };
  std::vector<ConfigItem> items;
  for (const auto& [key, value] : root.items()) {
    if (value.is_object()) {
      for (const auto& [key2, value2] : value.items()) {
        if (value2.is_object() || value2.is_null())
          fail(path, line_of(key + '\x1f' + key2), key2 + ": not an option value (a number, string, true/false or list)");
        items.push_back({key, key2, line_of(key + '\x1f' + key2), value2});
      }
    } else {
      if (value.is_null()) fail(path, line_of(key), key + ": not an option value (a number, string, true/false or list)");
      items.push_back({"", key, line_of(key), value});
    }
  }
  return items;
}

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

/// The value as CLI11 takes it on a command line, one string per item; checks its type.
std::vector<std::string> as_arguments(const OptionSpec& s, const nlohmann::json& v, const std::string& path,
                                      long line) {
  auto wrong = [&](const std::string& expected) -> std::vector<std::string> {
    fail(path, line, s.key + ": expected " + expected + ", got " + v.dump());
  };
  if (s.type == "boolean") {
    if (!v.is_boolean()) return wrong("true or false");
    return {v.get<bool>() ? "true" : "false"};
  }
  if (s.type == "integer") {
    if (!v.is_number_integer()) return wrong("an integer");
    return {std::to_string(v.get<long long>())};
  }
  if (s.type == "number") {
    if (v.is_number_integer()) return {std::to_string(v.get<long long>())};
    if (!v.is_number()) return wrong("a number");
    return {shortest_double(v.get<double>())};
  }
  if (s.type == "list") {
    if (v.is_string()) return {v.get<std::string>()};
    if (!v.is_array()) return wrong("a list of strings");
    std::vector<std::string> out;
    for (const auto& e : v) {
      if (!e.is_string()) return wrong("a list of strings");
      out.push_back(e.get<std::string>());
    }
    return out;
  }
  if (!v.is_string()) return wrong("a string");
  return {v.get<std::string>()};
}

/// The option's value now: what the command line or a config file gave, else its default.
nlohmann::json current_value(const OptionSpec& s) {
  const CLI::Option& opt = *s.option;
  if (opt.count() == 0) return s.default_value;
  const auto& results = opt.results();
  if (s.type == "list") {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& r : results) a.push_back(r);
    return a;
  }
  if (results.empty()) return s.type == "boolean" ? nlohmann::json(true) : s.default_value;
  const nlohmann::json v = typed_value(s.type, results.back());
  return v.is_null() ? nlohmann::json(results.back()) : v;
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string toml_value_text(const nlohmann::json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    const double d = v.get<double>();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    std::string s = shortest_double(d);
    if (s.find_first_of(".en") == std::string::npos) s += ".0";  // stays a TOML float
    return s;
  }
  if (v.is_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + toml_value_text(v[i]);
    return out + "]";
  }
  if (v.is_string()) return toml_string(v.get<std::string>());
  return "\"\"";
}

}  // namespace

const char* version() { return ARBORMESH_VERSION; }

std::string option_unit(const std::string& key) {
  static const std::map<std::string, std::string> units = {
      // Input
      {"input-format", "format name"},
      {"radius-feature", "feature name"},
      {"diameter-feature", "feature name"},
      {"symbols", "MTG class symbols"},
      {"drop-symbols", "MTG class symbols"},
      {"length-unit", "unit name"},
      {"radius-unit", "unit name"},
      {"to-unit", "unit name"},
      {"tree", "tree index (-1: all)"},
      // Point cloud
      {"intensity-field", "field name or column number"},
      {"tolerate-bad-bounds", "-"},
      {"neighbours", "neighbours (k)"},
      {"bin-size", "fraction of the tree's height"},
      {"trunk-sample", "fraction of the tree's height"},
      {"sigma-factor", "standard deviations"},
      {"ground-tolerance", "cloud length unit"},
      {"max-edge", "cloud length unit (0: automatic)"},
      {"min-tree-points", "points"},
      // Outputs and run
      {"output", "file"},
      {"report", "file"},
      {"preview", "file"},
      {"config", "file"},
      {"debug-dir", "folder"},
      {"parts", "-"},
      {"quads", "-"},
      {"on-collision", "-"},
      {"threads", "threads (0: all cores)"},
      {"msh-version", "format version"},
      {"binary", "-"},
      {"json", "-"},
      // Sizing
      {"segments-per-circumference", "points per ring"},
      {"min-segments", "points per ring"},
      {"shrink", "factor (0-1)"},
      {"max-skin-excess", "fraction of the balls' volume"},
      {"max-joint-balls", "balls"},
      {"max-joint-memory", "MiB"},
      {"max-shrink", "factor (0-1)"},
      {"tip-cap-height", "tip radii"},
      // Regularization
      {"no-regularize", "-"},
      {"min-radius", "input length unit"},
      {"taper", "-"},
      {"merge-fraction", "node radii"},
      {"max-bend", "degrees"},
      {"max-joint-angle", "degrees"},
      {"da-vinci-tolerance", "fraction of the parent's cross-section"},
      // Volume
      {"mesher", "-"},
      {"max-radius-edge", "ratio"},
      {"min-dihedral", "degrees"},
      {"size-factor", "x the surface-graded size"},
      // Solver export
      {"order", "element order"},
      {"materials", "file"},
  };
  const auto it = units.find(key);
  return it == units.end() ? "" : it->second;
}

std::vector<OptionSpec> describe_options(CLI::App& command) {
  std::vector<OptionSpec> out;
  for (CLI::Option* opt : command.get_options()) {
    if (opt->get_lnames().empty() || opt->get_positional()) continue;
    const std::string key = opt->get_lnames().front();
    if (key == "help") continue;
    OptionSpec s;
    s.key = key;
    for (const auto& n : opt->get_snames()) s.flags += (s.flags.empty() ? "-" : ",-") + n;
    for (const auto& n : opt->get_lnames()) s.flags += (s.flags.empty() ? "--" : ",--") + n;
    s.group = opt->get_group();
    s.table = table_name(s.group);
    s.type = option_type(*opt);
    s.unit = option_unit(key);
    s.description = opt->get_description();
    s.default_value = default_of(*opt, s.type);
    s.configurable = kCommandLineOnly.count(key) == 0;
    s.option = opt;
    out.push_back(std::move(s));
  }
  // --help shows the groups in the order they first appear (--help itself in the first), each
  // with all of its options.
  std::vector<std::string> groups;
  for (const CLI::Option* opt : command.get_options())
    if (std::find(groups.begin(), groups.end(), opt->get_group()) == groups.end()) groups.push_back(opt->get_group());
  std::stable_sort(out.begin(), out.end(), [&](const OptionSpec& a, const OptionSpec& b) {
    return std::find(groups.begin(), groups.end(), a.group) < std::find(groups.begin(), groups.end(), b.group);
  });
  return out;
}

void apply_config_file(CLI::App& command, const std::string& path) {
  {
    std::ifstream probe(path);
    if (!probe) fail(path, 0, "cannot read the config file (no such file, or not readable)");
  }
  const std::string ext = lower_extension(path);
  std::vector<ConfigItem> items;
  if (ext == "toml")
    items = read_toml(path);
  else if (ext == "json")
    items = read_json(path);
  else
    fail(path, 0, "unknown config format: .toml or .json (an arbormesh report or .parts.json included)");

  const std::vector<OptionSpec> specs = describe_options(command);
  std::map<std::string, const OptionSpec*> by_key;
  std::set<std::string> tables;
  for (const auto& s : specs) {
    by_key[s.key] = &s;
    if (s.configurable) tables.insert(s.table);
  }
  std::map<std::string, long> seen;  // key -> line where it was set
  for (const ConfigItem& item : items) {
    std::string key = item.key;
    for (char& c : key)
      if (c == '_') c = '-';
    const std::string where = item.table.empty() ? key : "[" + item.table + "] " + key;
    if (!item.table.empty() && tables.count(item.table) == 0) {
      std::string known;
      for (const auto& t : tables) known += (known.empty() ? "" : ", ") + t;
      fail(path, item.line, "unknown table [" + item.table + "] (tables: " + known + ")");
    }
    const auto it = by_key.find(key);
    if (it == by_key.end())
      fail(path, item.line, where + ": unknown option (arbormesh params lists every option)");
    const OptionSpec& s = *it->second;
    if (!s.configurable)
      fail(path, item.line, key + ": --" + key + " names a file the run writes; give it on the command line");
    if (!item.table.empty() && item.table != s.table)
      fail(path, item.line, where + ": --" + key + " belongs in table [" + s.table + "]");
    if (!seen.emplace(key, item.line).second)
      fail(path, item.line, key + ": set twice (also line " + std::to_string(seen[key]) + ")");
    const std::vector<std::string> args = as_arguments(s, item.value, path, item.line);
    if (s.option->count() > 0) continue;  // the command line wins
    // A default stays as it is (some defaults, like --tree's -1 for "all", are outside the
    // range an explicit value must be in).
    if (s.type == "list" ? (item.value.is_array() ? item.value : nlohmann::json::array({item.value})) == s.default_value
                         : item.value == s.default_value)
      continue;
    if (s.type == "boolean" && !item.value.get<bool>()) continue;
    try {
      for (const auto& a : args) s.option->add_result(a);
      s.option->run_callback();
    } catch (const CLI::Error& e) {
      std::string what = e.what();
      const std::string prefix = "--" + key + ": ";
      if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
      s.option->clear();
      fail(path, item.line, key + ": " + what);
    }
  }
}

nlohmann::json effective_configuration(CLI::App& command) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& s : describe_options(command)) {
    if (!s.configurable) continue;
    const nlohmann::json v = current_value(s);
    if (!v.is_null()) out[s.table][s.key] = v;
  }
  return out;
}

std::string configuration_toml(CLI::App& command, const std::string& title) {
  std::ostringstream out;
  out << "# " << title << "\n"
      << "# arbormesh " << version() << ": read back with `arbormesh mesh INPUT -o OUT --config THIS_FILE`;\n"
      << "# options given on the command line win over this file.\n";
  std::string table = "\x1f";
  for (const auto& s : describe_options(command)) {
    if (!s.configurable) continue;
    if (s.table != table) {
      table = s.table;
      out << "\n[" << table << "]\n";
    }
    std::string doc = s.description;
    for (char& c : doc)
      if (c == '\n') c = ' ';
    out << "# " << doc << " [" << (s.unit.empty() ? "?" : s.unit) << "]\n";
    const nlohmann::json v = current_value(s);
    if (v.is_null())
      out << "# " << s.key << " = (no default)\n";
    else
      out << s.key << " = " << toml_value_text(v) << "\n";
  }
  return out.str();
}

}  // namespace arbormesh::app
