#pragma once
/// @file regularize.h
/// Skeleton regularization before meshing (paper §6.1-6.2): pruning of twigs and implausible
/// connections, merging of near-coincident nodes, radius averaging along branches and
/// Leonardo da Vinci's rule at joints. Each step can be turned off and reports what it changed.

#include <string>
#include <vector>

#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton {

struct RegularizeOptions {
  /// Prune every branch (with everything it carries) whose mean radius is below this; 0 keeps
  /// all. In the tree's unit.
  double min_radius = 0.0;
  /// Merge a node into its parent when their distance is below this fraction of the larger of
  /// their radii (the tube could not resolve the step anyway); 0 turns merging off.
  double merge_fraction = 0.25;
  /// Remove a node inside a branch where the centre line turns by more than this many degrees
  /// (zig-zags of measured and reconstructed skeletons that no tube can follow); 180 keeps all.
  double max_bend_deg = 100.0;
  /// Prune a child branch that leaves its joint turning back by more than this many degrees
  /// against the parent's direction (a connection no real tree makes); 180 keeps all.
  double max_joint_angle_deg = 150.0;
  /// Keep radii tapered along each branch (linear between nodes) instead of replacing them by
  /// the mean of the branch's node radii (one radius per branch: the paper's choice, §6.2).
  bool taper = false;
  /// Leonardo da Vinci's rule at joints: where the children's summed cross-section exceeds the
  /// parent's by more than this fraction, scale the children (and what they carry) down to
  /// match it. A child is never left thicker than its parent. Negative turns the rule off.
  /// The default (1: children more than twice the parent's area) acts only on large
  /// discrepancies: the scaling compounds down the tree, and on walnut.mtg a tolerance of
  /// 0.25 thins its twigs so much that the surface grows from 2.2 to 8.3 million triangles.
  double da_vinci_tolerance = 1.0;
};

/// What regularization changed, one line per step that did something (for the report).
struct RegularizeReport {
  std::size_t pruned_twigs = 0, pruned_twig_nodes = 0;
  std::size_t merged_nodes = 0;
  std::size_t smoothed_bends = 0;
  std::size_t pruned_joint_branches = 0, pruned_joint_nodes = 0;
  std::size_t averaged_branches = 0;
  double max_average_change = 0.0;  ///< largest relative radius change by averaging
  std::size_t da_vinci_joints = 0;  ///< joints where children were scaled
  double da_vinci_min_factor = 1.0;
  std::vector<std::string> lines;
};

/// Returns the regularized tree (node indices are renumbered; sources and attributes are kept).
/// The input must be valid (check_tree_invariants). The root is never removed.
/// @throws core::InputError when an option is out of range
Tree regularize_tree(const Tree& tree, const RegularizeOptions& options, RegularizeReport* report = nullptr);

}  // namespace arbormesh::skeleton
