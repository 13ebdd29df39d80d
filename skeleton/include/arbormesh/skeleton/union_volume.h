#pragma once
/// @file union_volume.h
/// The volume of the regularized skeleton as a solid: the union of its branch segments (each a
/// capsule with the mean radius of its two ends) and its joints' balls. The meshed surface must
/// enclose about this volume (issue: whole-tree surface within 10%).

#include <cstdint>

#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::skeleton {

struct UnionVolume {
  double volume = 0.0;     ///< Monte Carlo estimate of the union's volume
  double sum = 0.0;        ///< sum of the shapes' volumes (overlaps counted twice)
  double std_error = 0.0;  ///< standard error of `volume`
};

/// Estimates the union volume by ownership sampling: `samples` points drawn uniformly in each
/// shape, each counted only when no earlier shape contains it. Deterministic for a given seed,
/// on any number of threads (each shape has a generator of its own).
UnionVolume skeleton_union_volume(const TreeModel& model, int samples = 256, std::uint64_t seed = 1);

/// The same estimate for the union of a set of balls (a joint's, against its skin's volume).
UnionVolume balls_union_volume(const std::vector<Ball>& balls, int samples = 256, std::uint64_t seed = 1);

}  // namespace arbormesh::skeleton
