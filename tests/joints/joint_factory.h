#pragma once
// Hand-made joints for the joints/ tests: a TreeModel holding one joint, its ports and its
// balls, placed the way paper §4.1.2 does (start at P_TJ + r_i D_i, advance by r_i leaving a
// dormant copy while obstructed), with the obstruction test extended to the skin clearance
// rule of joints/src/opening.h, so that every port circle lies on the skin.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::test {

/// One branching point: branches leave `centre` along `directions` (any length, normalised
/// here) with `radii`. Branch 0 is the parent.
struct BranchingPoint {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> directions;
  std::vector<double> radii;
};

struct JointSpec {
  /// The first point is the joint; further points are joints merged into it: each hangs off
  /// branch `attach[k]` (global branch index, counting the branches of earlier points in
  /// order) and its branch 0 must be the reverse of that branch (the short internode between
  /// them, filled with dormant balls, carries no port).
  std::vector<BranchingPoint> points;
  std::vector<int> attach;
  /// Ring points per port, graded like skeleton::TreeModelOptions: the thickest port gets
  /// max_segments, which fixes the edge length h = 2 pi r_max / max_segments, and every other
  /// port clamp(ceil(2 pi r / h), min_segments, max_segments).
  int max_segments = 24;
  int min_segments = 8;
  std::string name;   ///< for messages
};

struct PlacementRule {
  double shrink = 0.25;  ///< the skin shrink factor the clearance rule protects
  /// Fraction of the clearance rule enforced: 1 keeps each ring on the skin exactly, 0 is the
  /// paper's half-cylinder test alone.
  double clearance = 1.0;
  int max_advances = 2000;
};

/// Places the balls and builds a model with one joint (id 0) and its ports.
skeleton::TreeModel make_joint_model(const JointSpec& spec, const PlacementRule& rule = {});

/// Random joints for the stress test, deterministic in `seed`: 2 to 8 children, child-child
/// angles down to 10 degrees, radius ratios down to 1:10, a unit scale between 1e-3 and 1e2,
/// and every tenth or so a degenerate layout (coplanar, symmetric star, straight continuation,
/// equal radii) or a merged neighbour joint on a short internode; the thickest ring has 8 to 24
/// points (seed % 17 + 8).
JointSpec random_joint(std::uint64_t seed);

}  // namespace arbormesh::test
