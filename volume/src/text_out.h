#pragma once
// Private to volume/: buffered output for the mesh writers. Numbers are formatted with
// std::to_chars, locale-independent; a double is written with the fewest digits that read back
// as the same double, so ASCII meshes keep every coordinate exactly. Millions of elements go
// through here: no allocation per number, no stream call per token.

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

namespace arbormesh::volume::detail {

/// A double written with `digits` significant digits, exactly as printf's %.<digits>g writes it.
struct Significant {
  double value;
  int digits;
};

class TextOut {
 public:
  explicit TextOut(std::ostream& out) : out_(&out) {}
  /// Appends to a string instead (a chunk formatted on a worker thread).
  explicit TextOut(std::string& out) : text_(&out) {}
  ~TextOut() { flush(); }
  TextOut(const TextOut&) = delete;
  TextOut& operator=(const TextOut&) = delete;

  TextOut& operator<<(std::string_view s) {
    if (s.size() > kRoom) {
      flush();
      emit(s.data(), s.size());
      return *this;
    }
    reserve(s.size());
    std::memcpy(buf_ + used_, s.data(), s.size());
    used_ += s.size();
    return *this;
  }
  TextOut& operator<<(const std::string& s) { return *this << std::string_view(s); }
  TextOut& operator<<(const char* s) { return *this << std::string_view(s); }
  TextOut& operator<<(char c) {
    reserve(1);
    buf_[used_++] = c;
    return *this;
  }
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, char> && !std::is_same_v<T, bool>, int> = 0>
  TextOut& operator<<(T v) {
    reserve(kNumber);
    used_ = static_cast<std::size_t>(std::to_chars(buf_ + used_, buf_ + used_ + kNumber, v).ptr - buf_);
    return *this;
  }
  TextOut& operator<<(double v) {
    reserve(kNumber);
    used_ = static_cast<std::size_t>(std::to_chars(buf_ + used_, buf_ + used_ + kNumber, v).ptr - buf_);
    return *this;
  }

  TextOut& operator<<(Significant v) {
    reserve(kNumber);
    used_ = static_cast<std::size_t>(
        std::to_chars(buf_ + used_, buf_ + used_ + kNumber, v.value, std::chars_format::general, v.digits)
            .ptr -
        buf_);
    return *this;
  }

  /// Raw bytes of a plain value (binary sections).
  template <class T>
  void bytes(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    reserve(sizeof v);
    std::memcpy(buf_ + used_, &v, sizeof v);
    used_ += sizeof v;
  }

  void flush() {
    if (used_ > 0) emit(buf_, used_);
    used_ = 0;
  }

 private:
  static constexpr std::size_t kSize = 1 << 16;
  static constexpr std::size_t kNumber = 32;  // the longest double or 64-bit integer, with room
  static constexpr std::size_t kRoom = kSize / 2;
  void reserve(std::size_t n) {
    if (used_ + n > kSize) flush();
  }
  void emit(const char* p, std::size_t n) {
    if (text_) text_->append(p, n);
    else out_->write(p, static_cast<std::streamsize>(n));
  }
  std::ostream* out_ = nullptr;
  std::string* text_ = nullptr;
  char buf_[kSize];
  std::size_t used_ = 0;
};

/// Writes lines [0, n) of a file: `lines(text, begin, end)` formats lines [begin, end) into
/// `text`. Chunks of lines are formatted on all threads (within the current tbb limit) and
/// written to `out` in order, so the bytes are those of one pass; a few chunks are held at a
/// time. A single chunk's worth of lines or fewer is formatted straight into `out`.
template <class Lines>
void write_lines_in_order(TextOut& out, std::size_t n, const Lines& lines) {
  constexpr std::size_t kChunk = 1 << 14;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  if (chunks <= 1) {
    lines(out, std::size_t(0), n);
    return;
  }
  std::size_t next = 0;
  const auto tokens = static_cast<std::size_t>(2 * tbb::this_task_arena::max_concurrency());
  tbb::parallel_pipeline(
      tokens,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next == chunks) {
                                              fc.stop();
                                              return 0;
                                            }
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, std::string>(tbb::filter_mode::parallel,
                                                     [&](std::size_t c) {
                                                       std::string text;
                                                       {
                                                         TextOut chunk(text);
                                                         lines(chunk, c * kChunk, std::min(n, (c + 1) * kChunk));
                                                       }
                                                       return text;
                                                     }) &
          tbb::make_filter<std::string, void>(tbb::filter_mode::serial_in_order,
                                              [&](const std::string& text) { out << std::string_view(text); }));
}

}  // namespace arbormesh::volume::detail
