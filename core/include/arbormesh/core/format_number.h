#pragma once
/// @file format_number.h
/// The one number formatter of messages and skeleton writers: one double through one printf
/// conversion, so that a value reads the same in every message and file.

#include <cstdio>
#include <string>

namespace arbormesh::core {

/// `v` through the printf conversion `spec` (a single double conversion: "%g", "%.3g",
/// "%.1f", ...). The default, "%g" (six significant digits), is the form of values in messages.
inline std::string format_number(double v, const char* spec = "%g") {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, spec, v);
  if (n < 0) return std::string();
  if (static_cast<std::size_t>(n) < sizeof buf) return std::string(buf, static_cast<std::size_t>(n));
  std::string text(static_cast<std::size_t>(n) + 1, '\0');
  std::snprintf(text.data(), text.size(), spec, v);
  text.resize(static_cast<std::size_t>(n));
  return text;
}

/// `v` with 17 significant digits ("%.17g"): the text reads back to the same double. The form
/// of coordinates and radii in written skeleton files.
inline std::string format_exact(double v) { return format_number(v, "%.17g"); }

}  // namespace arbormesh::core
