#include "arbormesh/core/largest_first.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <numeric>

namespace arbormesh::core {

void run_largest_first(const std::vector<double>& cost, const std::function<void(std::size_t)>& job,
                       double exclusive_from) {
  std::vector<std::size_t> order(cost.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  const std::size_t workers =
      std::min({order.size(), limit, static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()))});
  // Each worker takes the first job in cost order that it may start: any, unless an exclusive
  // job is running and this one is exclusive too. A job is never split.
  std::mutex mutex;
  std::condition_variable exclusive_done;
  std::vector<char> taken(order.size(), 0);
  std::size_t first_open = 0;  // every job before it is taken
  bool exclusive_running = false;
  bool stopped = false;  // a job threw: the others end after their current job
  auto exclusive = [&](std::size_t k) { return cost[order[k]] >= exclusive_from; };
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, workers, 1),
      [&](const tbb::blocked_range<std::size_t>&) {
        std::unique_lock<std::mutex> lock(mutex);
        while (true) {
          while (first_open < order.size() && taken[first_open]) ++first_open;
          if (stopped || first_open == order.size()) return;
          std::size_t k = first_open;
          while (k < order.size() && (taken[k] || (exclusive_running && exclusive(k)))) ++k;
          if (k == order.size()) {  // only exclusive jobs are left, and one is running
            exclusive_done.wait(lock);
            continue;
          }
          taken[k] = 1;
          const bool alone = exclusive(k);
          exclusive_running |= alone;
          lock.unlock();
          try {
            job(order[k]);
          } catch (...) {
            lock.lock();
            stopped = true;  // no worker may wait for this job's end any more
            exclusive_done.notify_all();
            throw;
          }
          lock.lock();
          if (alone) {
            exclusive_running = false;
            exclusive_done.notify_all();
          }
        }
      },
      tbb::simple_partitioner());
}

}  // namespace arbormesh::core
