#include "arbormesh/core/thread_limit.h"

#include <tbb/global_control.h>

namespace arbormesh::core {

struct ThreadLimit::Control {
  tbb::global_control control;
};

ThreadLimit::ThreadLimit(int threads) {
  if (threads > 0)
    control_.reset(new Control{tbb::global_control(tbb::global_control::max_allowed_parallelism,
                                                   static_cast<std::size_t>(threads))});
}

ThreadLimit::~ThreadLimit() = default;

}  // namespace arbormesh::core
