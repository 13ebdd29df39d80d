#include "arbormesh/core/units.h"

#include <algorithm>
#include <cctype>
#include <utility>

#include "arbormesh/core/error.h"

namespace arbormesh::core {

std::optional<double> metres_per_unit(const std::string& unit_in) {
  std::string u;
  for (char c : unit_in) u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::pair<const char*, double> table[] = {
      {"m", 1.0},        {"metre", 1.0},         {"meter", 1.0},         {"metres", 1.0},
      {"meters", 1.0},   {"dm", 0.1},            {"cm", 0.01},           {"centimetre", 0.01},
      {"centimeter", 0.01}, {"centimetres", 0.01}, {"centimeters", 0.01}, {"mm", 0.001},
      {"millimetre", 0.001}, {"millimeter", 0.001}, {"millimetres", 0.001},
      {"millimeters", 0.001}, {"um", 1e-6},      {"km", 1000.0},         {"in", 0.0254},
      {"inch", 0.0254},  {"inches", 0.0254},     {"ft", 0.3048},         {"foot", 0.3048},
      {"feet", 0.3048}};
  for (const auto& [name, f] : table)
    if (u == name) return f;
  return std::nullopt;
}

double unit_conversion_factor(const std::string& from, const std::string& to) {
  if (from.empty() || to.empty() || from == to) return 1.0;
  const auto a = metres_per_unit(from);
  if (!a) throw InputError("unknown length unit '" + from + "' (known: " + known_units_help() + ")");
  const auto b = metres_per_unit(to);
  if (!b) throw InputError("unknown length unit '" + to + "' (known: " + known_units_help() + ")");
  return *a / *b;
}

const char* known_units_help() { return "m, dm, cm, mm, um, km, in, ft"; }

}  // namespace arbormesh::core
