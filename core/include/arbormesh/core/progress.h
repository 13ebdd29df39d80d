#pragma once
/// @file progress.h
/// Progress of a long run, on stderr. On a terminal: one status line, showing the stage in
/// progress and, for stages of many pieces, a bar with `done/total` and an estimate of the time
/// left. Elsewhere (a log file, a pipe): nothing, or with set_progress_lines(true) one line per
/// stage. Library code announces stages; the app decides whether anything is shown.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>

namespace arbormesh::core {

/// Globally enables or disables progress output (the app turns it off with -q). Default: on.
void set_progress_enabled(bool enabled);
/// When stderr is not a terminal: one line per stage (`arbormesh: 12.3 s: joints, 57 pieces`)
/// instead of nothing. Default: off, so that a library called from another program stays
/// silent; the command line turns it on.
void set_progress_lines(bool enabled);

/// Announces a stage without a count ("regularize", "export"): on a terminal it shows on the
/// status line until the next stage replaces it; elsewhere, with lines on, it prints one line.
void progress_stage(const std::string& stage);
/// Clears the terminal's status line (before printing something else); no-op elsewhere.
void progress_clear();

/// Reports `done / total` of one stage. Thread-safe `advance()`; draws at most ~10 times a
/// second. The estimate of the time left assumes the remaining pieces take as long on average as
/// the finished ones.
class Progress {
 public:
  /// @param[in] stage  short name shown before the bar ("joints")
  /// @param[in] total  number of work items; 0 shows nothing
  /// @param[in] items  what the items are, for the line printed on a non-terminal ("pieces")
  Progress(std::string stage, std::size_t total, std::string items = "pieces");
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::size_t n = 1);
  /// Clears the bar line; called by the destructor too.
  void finish();
  /// True when a bar is being drawn (stderr is a terminal and progress is enabled).
  bool visible() const { return visible_; }

 private:
  void draw(std::size_t done, double elapsed_s);
  std::string stage_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::atomic<long long> last_draw_ms_{0};
  std::chrono::steady_clock::time_point start_;
  bool visible_ = false;
  bool finished_ = false;
};

/// `m:ss` (or `h:mm:ss`) for an estimate of seconds; exposed for the tests.
std::string format_duration(double seconds);

}  // namespace arbormesh::core
