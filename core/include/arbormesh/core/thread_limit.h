#pragma once
/// @file thread_limit.h
/// The `--threads` option: a bound on oneTBB's threads for as long as the object lives.

#include <cstddef>
#include <memory>

namespace arbormesh::core {

/// Bounds oneTBB's parallelism to `threads` while alive (tbb::global_control); 0 leaves it as
/// it is (all cores, or an outer limit).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Control;  // the tbb::global_control, kept out of this header
  std::unique_ptr<Control> control_;
};

}  // namespace arbormesh::core
