#include "arbormesh/core/progress.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>

namespace arbormesh::core {
namespace {
std::atomic<bool> g_enabled{true};
}

void set_progress_enabled(bool enabled) { g_enabled = enabled; }

Progress::Progress(std::string stage, std::size_t total)
    : stage_(std::move(stage)), total_(total), start_(std::chrono::steady_clock::now()) {
  visible_ = g_enabled && total_ > 0 && isatty(STDERR_FILENO) == 1;
}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t n) {
  const std::size_t done = done_.fetch_add(n) + n;
  if (!visible_) return;
  const long long now = std::chrono::duration_cast<std::chrono::milliseconds>(
                            std::chrono::steady_clock::now() - start_).count();
  long long last = last_draw_ms_.load();
  if (done < total_ && now - last < 100) return;
  if (!last_draw_ms_.compare_exchange_strong(last, now)) return;
  draw(done);
}

void Progress::draw(std::size_t done) {
  constexpr int width = 30;
  const double f = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  const int filled = static_cast<int>(f * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r%-10s [%s] %zu/%zu", stage_.c_str(), bar.c_str(), done, total_);
  std::fflush(stderr);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (visible_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }
}

}  // namespace arbormesh::core
