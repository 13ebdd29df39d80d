#include "arbormesh/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>

namespace arbormesh::core {
namespace {

std::atomic<bool> g_enabled{true};
std::atomic<bool> g_lines{false};
std::mutex g_draw;  // one writer of the status line at a time
// The run's clock for the lines on a non-terminal: they say when each stage began.
const std::chrono::steady_clock::time_point g_start = std::chrono::steady_clock::now();

bool on_terminal() {
  static const bool tty = isatty(STDERR_FILENO) == 1;
  return tty;
}

bool shows_status_line() { return g_enabled && on_terminal(); }
bool prints_lines() { return g_enabled && g_lines && !on_terminal(); }

double run_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - g_start).count();
}

void print_line(const std::string& text) {
  const std::lock_guard<std::mutex> lock(g_draw);
  std::fprintf(stderr, "arbormesh: %.1f s: %s\n", run_seconds(), text.c_str());
  std::fflush(stderr);
}

}  // namespace

void set_progress_enabled(bool enabled) { g_enabled = enabled; }
void set_progress_lines(bool enabled) { g_lines = enabled; }

void progress_stage(const std::string& stage) {
  if (prints_lines()) {
    print_line(stage);
  } else if (shows_status_line()) {
    const std::lock_guard<std::mutex> lock(g_draw);
    std::fprintf(stderr, "\r\033[K%s ...", stage.c_str());
    std::fflush(stderr);
  }
}

void progress_clear() {
  if (!shows_status_line()) return;
  const std::lock_guard<std::mutex> lock(g_draw);
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

std::string format_duration(double seconds) {
  const long long s = std::llround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
  return buf;
}

Progress::Progress(std::string stage, std::size_t total, std::string items)
    : stage_(std::move(stage)), total_(total), start_(std::chrono::steady_clock::now()) {
  if (total_ == 0) return;
  visible_ = shows_status_line();
  if (total_ == 1 && !items.empty() && items.back() == 's') items.pop_back();  // "1 piece"
  if (prints_lines()) print_line(stage_ + ", " + std::to_string(total_) + " " + items);
  if (visible_) draw(0, 0.0);
}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t n) {
  const std::size_t done = done_.fetch_add(n) + n;
  if (!visible_) return;
  const long long now =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start_).count();
  if (done >= total_) {  // the last piece: always drawn
    draw(done, static_cast<double>(now) / 1000.0);
    return;
  }
  long long last = last_draw_ms_.load();
  if (now - last < 100) return;
  if (!last_draw_ms_.compare_exchange_strong(last, now)) return;
  draw(done, static_cast<double>(now) / 1000.0);
}

void Progress::draw(std::size_t done, double elapsed_s) {
  constexpr int width = 30;
  const double f = total_ ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total_)) : 1.0;
  std::string bar(static_cast<std::size_t>(f * width), '#');
  bar.resize(width, '.');
  // No estimate before a second has passed and a piece is done: the first pieces are the
  // largest (core::run_largest_first), so an early estimate is the least reliable one.
  std::string eta;
  if (done > 0 && done < total_ && elapsed_s >= 1.0)
    eta = "  ~" + format_duration(elapsed_s * static_cast<double>(total_ - done) / static_cast<double>(done)) +
          " left";
  std::unique_lock<std::mutex> lock(g_draw, std::defer_lock);
  if (done >= total_)
    lock.lock();
  else if (!lock.try_lock())
    return;  // another thread is drawing: skip this frame
  std::fprintf(stderr, "\r\033[K%-14s [%s] %zu/%zu%s", stage_.c_str(), bar.c_str(), done, total_, eta.c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (visible_) {
    const std::lock_guard<std::mutex> lock(g_draw);
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }
}

}  // namespace arbormesh::core
