#include "arbormesh/volume/materials.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "arbormesh/core/error.h"

namespace arbormesh::volume {
namespace {

using nlohmann::json;

const char* kBuiltinName = "green_wood";

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw core::InputError(path, 0, what); }

std::string kind_list() { return "trunk, branch, joint"; }

core::PieceKind parse_kind(const std::string& path, const std::string& where, const json& v) {
  if (!v.is_string()) fail(path, where + ": \"kind\" must be a text or a list of texts (" + kind_list() + ")");
  const std::string s = v.get<std::string>();
  if (s == "trunk") return core::PieceKind::trunk;
  if (s == "branch") return core::PieceKind::branch;
  if (s == "joint") return core::PieceKind::joint;
  fail(path, where + ": unknown kind \"" + s + "\" (accepted: " + kind_list() + ")");
}

/// [min, max] from a number (min = max) or a two-number list.
std::pair<double, double> parse_range(const std::string& path, const std::string& where, const std::string& key,
                                      const json& v) {
  if (v.is_number()) return {v.get<double>(), v.get<double>()};
  if (v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number()) {
    const double a = v[0].get<double>(), b = v[1].get<double>();
    if (a > b) fail(path, where + ": \"" + key + "\" range [" + v[0].dump() + ", " + v[1].dump() + "] is empty");
    return {a, b};
  }
  fail(path, where + ": \"" + key + "\" must be a number or a list [min, max]");
}

double number(const std::string& path, const std::string& where, const json& obj, const char* key) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(path, where + ": missing \"" + key + "\"");
  if (!it->is_number()) fail(path, where + ": \"" + key + "\" must be a number");
  return it->get<double>();
}

Material parse_material(const std::string& path, const json& m, std::size_t index) {
  std::string where = "materials[" + std::to_string(index) + "]";
  if (!m.is_object()) fail(path, where + " must be an object");
  const auto nit = m.find("name");
  if (nit == m.end() || !nit->is_string() || nit->get<std::string>().empty())
    fail(path, where + ": missing \"name\" (a non-empty text)");
  Material out;
  out.name = nit->get<std::string>();
  where += " (\"" + out.name + "\")";
  const bool isotropic = m.contains("E");
  static const std::set<std::string> ortho_keys = {"name",  "E_L",  "E_R",  "E_T",  "nu_LR", "nu_LT",
                                                   "nu_RT", "G_LR", "G_LT", "G_RT", "density"};
  static const std::set<std::string> iso_keys = {"name", "E", "nu", "density"};
  for (const auto& [key, value] : m.items()) {
    (void)value;
    const auto& allowed = isotropic ? iso_keys : ortho_keys;
    if (!allowed.count(key))
      fail(path, where + ": unknown key \"" + key + "\" (" +
                     (isotropic ? "isotropic: E, nu, density" : "orthotropic: E_L E_R E_T nu_LR nu_LT nu_RT G_LR G_LT G_RT density") +
                     ")");
  }
  out.density = number(path, where, m, "density");
  if (isotropic) {
    const double e = number(path, where, m, "E"), nu = number(path, where, m, "nu");
    if (!(nu > -1.0 && nu < 0.5)) fail(path, where + ": nu = " + m["nu"].dump() + " is outside (-1, 0.5)");
    out.E_L = out.E_R = out.E_T = e;
    out.nu_LR = out.nu_LT = out.nu_RT = nu;
    out.G_LR = out.G_LT = out.G_RT = e / (2.0 * (1.0 + nu));
  } else {
    out.E_L = number(path, where, m, "E_L");
    out.E_R = number(path, where, m, "E_R");
    out.E_T = number(path, where, m, "E_T");
    out.nu_LR = number(path, where, m, "nu_LR");
    out.nu_LT = number(path, where, m, "nu_LT");
    out.nu_RT = number(path, where, m, "nu_RT");
    out.G_LR = number(path, where, m, "G_LR");
    out.G_LT = number(path, where, m, "G_LT");
    out.G_RT = number(path, where, m, "G_RT");
  }
  const std::string bad = validate_material(out);
  if (!bad.empty()) fail(path, where + ": " + bad);
  return out;
}

/// The value of a piece's attribute, or nullptr.
const std::string* attribute_value(const PieceFacts& p, const std::string& name) {
  for (const auto& [k, v] : p.attributes)
    if (k == name) return &v;
  return nullptr;
}

}  // namespace

Material default_green_wood() {
  // USDA Forest Products Laboratory, Wood Handbook: Wood as an Engineering Material,
  // FPL-GTR-190 (2010): black walnut (Juglans nigra), green. See materials.h for the tables.
  constexpr double e_l = 9.8e9;
  Material m;
  m.name = kBuiltinName;
  m.E_L = e_l;
  m.E_R = 0.106 * e_l;
  m.E_T = 0.056 * e_l;
  m.nu_LR = 0.495;
  m.nu_LT = 0.632;
  m.nu_RT = 0.718;
  m.G_LR = 0.085 * e_l;
  m.G_LT = 0.062 * e_l;
  m.G_RT = 0.021 * e_l;
  m.density = 0.51 * (1.0 + 0.81) * 1000.0;
  return m;
}

std::string validate_material(const Material& m) {
  const std::pair<const char*, double> positive[] = {{"E_L", m.E_L},   {"E_R", m.E_R},   {"E_T", m.E_T},
                                                     {"G_LR", m.G_LR}, {"G_LT", m.G_LT}, {"G_RT", m.G_RT},
                                                     {"density", m.density}};
  for (const auto& [name, v] : positive)
    if (!(v > 0.0) || !std::isfinite(v)) return std::string(name) + " must be a positive number";
  // Compliance in (L, R, T): positive definite <=> a material that stores energy for every strain.
  Eigen::Matrix3d s;
  s << 1.0 / m.E_L, -m.nu_LR / m.E_L, -m.nu_LT / m.E_L,  //
      -m.nu_LR / m.E_L, 1.0 / m.E_R, -m.nu_RT / m.E_R,   //
      -m.nu_LT / m.E_L, -m.nu_RT / m.E_R, 1.0 / m.E_T;
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s).eigenvalues();
  if (!(ev.minCoeff() > 0.0))
    return "the Poisson's ratios make the compliance matrix indefinite (no real material; check nu_ij = -strain_j/strain_i "
           "under stress along i)";
  return "";
}

bool MaterialRule::matches(const PieceFacts& p) const {
  if (!kinds.empty() && std::find(kinds.begin(), kinds.end(), p.kind) == kinds.end()) return false;
  if (has_order && (p.branch_order < order_min || p.branch_order > order_max)) return false;
  if (has_radius && (p.radius < radius_min || p.radius > radius_max)) return false;
  if (!attribute.empty()) {
    const std::string* v = attribute_value(p, attribute);
    if (!v || v->empty()) return false;
    if (attribute_is_text) return *v == equals;
    char* end = nullptr;
    const double x = std::strtod(v->c_str(), &end);
    if (end == v->c_str() || *end != '\0') return false;
    return x >= value_min && x <= value_max;
  }
  return true;
}

MaterialRules read_material_rules(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, "cannot open the material rule file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    // nlohmann reports a byte offset: turn it into a line number.
    std::ifstream again(path);
    const std::string text((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
    const auto n = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(n), '\n'));
    std::string what = e.what();
    const auto colon = what.find("error: ");
    throw core::InputError(path, line, "not valid JSON: " + (colon == std::string::npos ? what : what.substr(colon + 7)));
  }
  if (!doc.is_object()) fail(path, "the material rule file must hold one JSON object with \"materials\" and \"rules\"");
  for (const auto& [key, value] : doc.items()) {
    (void)value;
    if (key != "materials" && key != "rules" && key != "default")
      fail(path, "unknown key \"" + key + "\" (accepted: materials, rules, default)");
  }
  MaterialRules out;
  out.source = path;
  std::map<std::string, int> index;
  if (doc.contains("materials")) {
    if (!doc["materials"].is_array()) fail(path, "\"materials\" must be a list of objects");
    for (std::size_t i = 0; i < doc["materials"].size(); ++i) {
      Material m = parse_material(path, doc["materials"][i], i);
      if (index.count(m.name)) fail(path, "material \"" + m.name + "\" is defined twice");
      index[m.name] = static_cast<int>(out.materials.size());
      out.materials.push_back(std::move(m));
    }
  }
  auto material_index = [&](const std::string& where, const json& v) {
    if (!v.is_string()) fail(path, where + ": \"material\" must be a material name");
    const std::string name = v.get<std::string>();
    auto it = index.find(name);
    if (it == index.end() && name == kBuiltinName) {
      it = index.emplace(name, static_cast<int>(out.materials.size())).first;
      out.materials.push_back(default_green_wood());
    }
    if (it == index.end()) fail(path, where + ": unknown material \"" + name + "\" (define it under \"materials\")");
    return it->second;
  };
  if (!doc.contains("rules") && !doc.contains("default"))
    fail(path, "no \"rules\" and no \"default\": nothing assigns a material");
  if (doc.contains("rules")) {
    if (!doc["rules"].is_array()) fail(path, "\"rules\" must be a list of objects");
    for (std::size_t i = 0; i < doc["rules"].size(); ++i) {
      const json& r = doc["rules"][i];
      const std::string where = "rules[" + std::to_string(i) + "]";
      if (!r.is_object()) fail(path, where + " must be an object");
      MaterialRule rule;
      if (!r.contains("material")) fail(path, where + ": missing \"material\"");
      for (const auto& [key, v] : r.items()) {
        if (key == "material") {
          rule.material = material_index(where, v);
        } else if (key == "kind") {
          if (v.is_array()) {
            for (const auto& k : v) rule.kinds.push_back(parse_kind(path, where, k));
          } else {
            rule.kinds.push_back(parse_kind(path, where, v));
          }
        } else if (key == "order") {
          const auto [a, b] = parse_range(path, where, key, v);
          rule.has_order = true;
          rule.order_min = static_cast<int>(std::ceil(a));
          rule.order_max = static_cast<int>(std::floor(b));
        } else if (key == "radius") {
          const auto [a, b] = parse_range(path, where, key, v);
          rule.has_radius = true;
          rule.radius_min = a;
          rule.radius_max = b;
        } else if (key == "attribute") {
          if (!v.is_string() || v.get<std::string>().empty()) fail(path, where + ": \"attribute\" must be a name");
          rule.attribute = v.get<std::string>();
        } else if (key == "equals") {
          if (!v.is_string() && !v.is_number()) fail(path, where + ": \"equals\" must be a text or a number");
          rule.attribute_is_text = true;
          rule.equals = v.is_string() ? v.get<std::string>() : v.dump();
        } else if (key == "range") {
          const auto [a, b] = parse_range(path, where, key, v);
          rule.attribute_is_text = false;
          rule.value_min = a;
          rule.value_max = b;
        } else {
          fail(path, where + ": unknown key \"" + key + "\" (accepted: material, kind, order, radius, attribute, equals, range)");
        }
      }
      const bool has_value = r.contains("equals") || r.contains("range");
      if (!rule.attribute.empty() && !has_value) fail(path, where + ": \"attribute\" needs \"equals\" or \"range\"");
      if (rule.attribute.empty() && has_value) fail(path, where + ": \"equals\"/\"range\" need an \"attribute\"");
      if (r.contains("equals") && r.contains("range")) fail(path, where + ": give \"equals\" or \"range\", not both");
      out.rules.push_back(std::move(rule));
    }
  }
  if (doc.contains("default")) out.default_material = material_index("\"default\"", doc["default"]);
  return out;
}

MaterialAssignment default_materials(std::size_t n_pieces) {
  MaterialAssignment a;
  a.materials.push_back(default_green_wood());
  a.piece_material.assign(n_pieces, 0);
  return a;
}

MaterialAssignment assign_materials(const MaterialRules& rules, const std::vector<PieceFacts>& pieces,
                                    const std::vector<std::string>& names) {
  MaterialAssignment a;
  a.from_rules = true;
  std::map<int, int> used;  // rule-file material -> index in a.materials
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    int m = rules.default_material;
    for (const auto& r : rules.rules)
      if (r.matches(pieces[i])) {
        m = r.material;
        break;
      }
    if (m < 0) {
      std::ostringstream what;
      what << "no rule matches piece " << (i < names.size() ? names[i] : std::to_string(i)) << " (kind "
           << core::piece_kind_name(pieces[i].kind) << ", branch order " << pieces[i].branch_order << ", radius "
           << pieces[i].radius << ") and there is no \"default\" material";
      throw core::InputError(rules.source, 0, what.str());
    }
    auto it = used.find(m);
    if (it == used.end()) {
      it = used.emplace(m, static_cast<int>(a.materials.size())).first;
      a.materials.push_back(rules.materials[static_cast<std::size_t>(m)]);
    }
    a.piece_material.push_back(it->second);
  }
  return a;
}

}  // namespace arbormesh::volume
