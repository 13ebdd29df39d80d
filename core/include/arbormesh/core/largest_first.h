#pragma once
/// @file largest_first.h
/// Runs independent jobs of very different cost (a tree's pieces: a few merged joints can take
/// as long as hundreds of small ones) on all threads, the costliest first, so that no large job
/// starts last and leaves the other threads idle at the end (longest-processing-time order).

#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

namespace arbormesh::core {

/// Calls job(i) once for every i in [0, cost.size()), in parallel (oneTBB, within the current
/// tbb::global_control limit), handing out the jobs in decreasing cost, ties by index. Jobs of
/// cost >= exclusive_from never run at the same time as each other (their memory would add
/// up: two merged joints of a thousand balls each); the other threads take smaller jobs
/// meanwhile. The jobs must be independent; the results cannot depend on the order. A job that
/// throws ends the call with that exception.
void run_largest_first(const std::vector<double>& cost, const std::function<void(std::size_t)>& job,
                       double exclusive_from = std::numeric_limits<double>::infinity());

}  // namespace arbormesh::core
