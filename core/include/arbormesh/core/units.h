#pragma once
/// @file units.h
/// Length units by name. arbormesh keeps a file's own units unless asked to convert; every
/// output states the unit its lengths are in ("" when the input never said).

#include <optional>
#include <string>

namespace arbormesh::core {

/// Metres per unit for "m", "dm", "cm", "mm", "um", "km", "in", "ft" (also long spellings such
/// as "metre", "millimeters"); std::nullopt for an unknown name.
std::optional<double> metres_per_unit(const std::string& unit);

/// Factor that converts a length in `from` into `to` (1 when either is empty or they are equal).
/// @throws InputError naming the unknown unit
double unit_conversion_factor(const std::string& from, const std::string& to);

/// The names accepted by metres_per_unit, for help texts.
const char* known_units_help();

}  // namespace arbormesh::core
