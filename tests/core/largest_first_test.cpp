// run_largest_first: every job once, the costliest handed out first, exclusive jobs never
// at the same time.

#include "arbormesh/core/largest_first.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <stdexcept>
#include <chrono>
#include <mutex>
#include <thread>

using namespace arbormesh;

TEST(LargestFirst, OneThreadRunsEveryJobOnceCostliestFirst) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const std::vector<double> cost = {3, 9, 1, 9, 5};
  std::vector<std::size_t> ran;
  core::run_largest_first(cost, [&](std::size_t i) { ran.push_back(i); });
  EXPECT_EQ(ran, (std::vector<std::size_t>{1, 3, 4, 0, 2}));  // ties by index
}

TEST(LargestFirst, ExclusiveJobsNeverOverlapAndEveryJobRuns) {
  std::vector<double> cost;
  for (int i = 0; i < 40; ++i) cost.push_back(i % 5 == 0 ? 1000.0 + i : static_cast<double>(i));
  std::vector<std::atomic<int>> runs(cost.size());
  std::atomic<int> exclusive_now{0}, most_at_once{0}, any_now{0}, most_any{0};
  core::run_largest_first(
      cost,
      [&](std::size_t i) {
        const bool exclusive = cost[i] >= 1000.0;
        const int a = ++any_now;
        int m = most_any.load();
        while (a > m && !most_any.compare_exchange_weak(m, a)) {}
        if (exclusive) {
          const int e = ++exclusive_now;
          int seen = most_at_once.load();
          while (e > seen && !most_at_once.compare_exchange_weak(seen, e)) {}
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(exclusive ? 20 : 2));
        if (exclusive) --exclusive_now;
        --any_now;
        ++runs[i];
      },
      1000.0);
  for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
  EXPECT_EQ(most_at_once.load(), 1);
  // With more than one thread, small jobs ran beside the exclusive ones.
  if (std::thread::hardware_concurrency() > 1) EXPECT_GT(most_any.load(), 1);
}

TEST(LargestFirst, AJobsExceptionReachesTheCaller) {
  const std::vector<double> cost(10, 1.0);
  EXPECT_THROW(core::run_largest_first(cost,
                                       [](std::size_t i) {
                                         if (i == 7) throw std::runtime_error("job 7");
                                       }),
               std::runtime_error);
}

TEST(LargestFirst, AnExclusiveJobThatThrowsDoesNotLeaveTheOthersWaiting) {
  const std::vector<double> cost = {5, 5, 5, 1, 1};
  EXPECT_THROW(core::run_largest_first(
                   cost,
                   [](std::size_t i) {
                     if (i == 0) throw std::runtime_error("job 0");
                     std::this_thread::sleep_for(std::chrono::milliseconds(5));
                   },
                   5.0),
               std::runtime_error);
}
