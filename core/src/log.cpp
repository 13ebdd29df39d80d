#include "arbormesh/core/log.h"

#include "arbormesh/core/progress.h"

#include <iostream>
#include <mutex>

namespace arbormesh::core {
namespace {
const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warning: return "warning";
    case LogLevel::error: return "error";
    default: return "";
  }
}
struct LoggerState {
  std::mutex mutex;
  LogLevel level = LogLevel::warning;
  LogSink sink = [](LogLevel l, const std::string& tag, const std::string& m) {
    progress_clear();  // a message starts its own line, not the end of a progress bar's
    std::cerr << "arbormesh: " << level_name(l) << ": [" << tag << "] " << m << '\n';
  };
};
LoggerState& state() {
  static LoggerState s;
  return s;
}
}  // namespace

void set_log_level(LogLevel level) {
  std::lock_guard<std::mutex> lock(state().mutex);
  state().level = level;
}
LogLevel log_level() {
  std::lock_guard<std::mutex> lock(state().mutex);
  return state().level;
}
void set_log_sink(LogSink sink) {
  std::lock_guard<std::mutex> lock(state().mutex);
  state().sink = std::move(sink);
}
void log_message(LogLevel level, const std::string& tag, const std::string& message) {
  std::lock_guard<std::mutex> lock(state().mutex);
  if (level < state().level || !state().sink) return;
  state().sink(level, tag, message);
}

}  // namespace arbormesh::core
