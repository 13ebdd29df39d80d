#include "arbormesh/core/largest_first.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <numeric>

namespace arbormesh::core {

void run_largest_first(const std::vector<double>& cost, const std::function<void(std::size_t)>& job) {
  std::vector<std::size_t> order(cost.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  const std::size_t workers =
      std::min({order.size(), limit, static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()))});
  // Each worker takes the next job in cost order; a job is never split.
  std::atomic<std::size_t> next{0};
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, workers, 1),
      [&](const tbb::blocked_range<std::size_t>&) {
        for (std::size_t k = next++; k < order.size(); k = next++) job(order[k]);
      },
      tbb::simple_partitioner());
}

}  // namespace arbormesh::core
