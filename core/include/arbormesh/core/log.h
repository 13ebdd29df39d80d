#pragma once
/// @file log.h
/// A tagged logger. Library code never writes to stdout/stderr; it calls log::warn("mtg", ...)
/// and the application decides where messages go (stderr by default) and how verbose to be.

#include <functional>
#include <string>

namespace arbormesh::core {

enum class LogLevel { debug = 0, info = 1, warning = 2, error = 3, quiet = 4 };

/// Receives every message at or above the current level. Thread-safe calls are serialised.
using LogSink = std::function<void(LogLevel, const std::string& tag, const std::string& message)>;

/// Sets the minimum level that reaches the sink (default: warning).
void set_log_level(LogLevel level);
LogLevel log_level();
/// Replaces the sink (default: `arbormesh: warning: [tag] message` on stderr).
void set_log_sink(LogSink sink);

void log_message(LogLevel level, const std::string& tag, const std::string& message);
inline void log_debug(const std::string& tag, const std::string& m) { log_message(LogLevel::debug, tag, m); }
inline void log_info(const std::string& tag, const std::string& m) { log_message(LogLevel::info, tag, m); }
inline void log_warning(const std::string& tag, const std::string& m) { log_message(LogLevel::warning, tag, m); }

}  // namespace arbormesh::core
