#pragma once
/// @file progress.h
/// Progress of a long stage: a bar on stderr when stderr is a terminal, silent otherwise.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>

namespace arbormesh::core {

/// Globally enables or disables progress bars (the app turns them off with -q).
void set_progress_enabled(bool enabled);

/// Reports `done / total` of one stage. Thread-safe `advance()`; draws at most ~10 times a second.
class Progress {
 public:
  /// @param[in] stage  short name shown before the bar ("joints")
  /// @param[in] total  number of work items; 0 draws nothing
  Progress(std::string stage, std::size_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::size_t n = 1);
  /// Clears the bar line; called by the destructor too.
  void finish();
  /// True when a bar is being drawn (stderr is a terminal and bars are enabled).
  bool visible() const { return visible_; }

 private:
  void draw(std::size_t done);
  std::string stage_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::atomic<long long> last_draw_ms_{0};
  std::chrono::steady_clock::time_point start_;
  bool visible_ = false;
  bool finished_ = false;
};

}  // namespace arbormesh::core
