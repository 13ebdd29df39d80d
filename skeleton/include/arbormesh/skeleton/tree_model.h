#pragma once
/// @file tree_model.h
/// Decomposition of a Tree into pieces (DESIGN.md): joints (nodes joined to three or more
/// nodes, merged where their balls overlap, paper §4.1.3), branches (node chains between
/// joints, tips and the root) and one Port per joint<->branch contact (plus the ground port at
/// the trunk base). Ball placement (paper §4.1.1-4.1.2) happens here because it fixes where
/// each port sits; joints/ turns the balls into a skin surface and branches/ sweeps tubes
/// between the ports.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "arbormesh/core/port.h"
#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton {

/// A ball of the skin surface construction.
struct Ball {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  bool active = false;  ///< in B_active (an opening is cut for it) or B_dormant
  int branch = -1;      ///< ModelBranch it lies on; -1 on a swallowed or absorbed branch
};

/// A joint piece: one or several merged branching nodes.
struct ModelJoint {
  int id = -1;
  std::vector<int> nodes;  ///< skeleton node indices merged into this joint; nodes[0] = P_TJ of the first
  /// Port ids; ports[0] is the parent side (D1) unless the joint is the root. (A root with
  /// several children is a joint whose D1 is the virtual trunk stub, so ports[0] is always the
  /// parent side.) Then the children of each merged node, nodes in order, in input order.
  std::vector<int> ports;
  /// Active and dormant balls; one active ball per port: balls[i] (i < ports.size()) is the
  /// active ball of ports[i] (same centre and radius), the dormant balls follow.
  std::vector<Ball> balls;
  /// Non-branching skeleton nodes inside this joint: the nodes of branches swallowed by joint
  /// merging and of tip branches too short to carry a port (absorbed), in preorder.
  std::vector<int> absorbed_nodes;
};

/// A branch piece: a tube from its start port to its end port (or its tip).
///
/// Frames: the start port's u is core::any_perpendicular(axis); the end port's u is that u
/// parallel-transported (rotation-minimising) along `path`. Because each ring runs
/// counter-clockwise about its own axis and the two axes point into the branch from opposite
/// ends, end ring point (N - k) mod N is the transported image of start ring point k: a tube
/// swept along `path` with a rotation-minimising frame joins start[k] to end[(N - k) % N]
/// without twist.
struct ModelBranch {
  int id = -1;
  /// Skeleton nodes it covers, root side first: the nodes strictly between its two branching
  /// nodes, plus the root (trunk) and the tip node; empty for the virtual stub. Every skeleton
  /// node is in exactly one branch's `nodes`, one joint's `nodes` or one joint's
  /// `absorbed_nodes`.
  std::vector<int> nodes;
  /// Centre line of the tube, from the start port centre to the end port centre (or the tip
  /// node), with the radius at each point (the port radius at port ends).
  std::vector<Eigen::Vector3d> path;
  std::vector<double> path_radius;
  int segments = 0;       ///< points on both of its port rings (see segments_per_circumference)
  int start_port = -1;    ///< port at the root side (a joint's, or the ground port)
  int end_port = -1;      ///< port at the far side; -1 for a tip (closed with a cap)
  int parent_joint = -1;  ///< joint of start_port; -1 for the trunk
  int child_joint = -1;   ///< joint of end_port; -1 for a tip
  /// 0 for the trunk; at each joint the thickest child (radius at the joint; the first on
  /// ties) keeps its parent's order and the others get one more. Computed from the skeleton
  /// before merging (the Tree's own "branch_order" attribute is not used).
  int order = 0;
  bool is_trunk = false;  ///< the branch starting at the ground port
  /// The trunk is a virtual stub: the root has several children, so it is a joint and the
  /// trunk is a short straight tube below it, pointing away from the children (see
  /// build_tree_model). Its `nodes` is empty.
  bool is_virtual = false;
};

struct TreeModelOptions {
  /// Points on the ring of the thickest port of the tree (the paper's 1/30-of-the-circumference
  /// rule gives 30). This fixes the tree's edge length h = 2 pi r_max / N; every branch then
  /// gets N_b = clamp(ceil(2 pi r_b / h), min_segments, segments_per_circumference) points on
  /// both of its port rings, r_b its larger port radius (graded sizing: a twig on a trunk joint
  /// does not force the twig's density on the trunk, and twigs do not get trunk-sized counts).
  /// >= 6.
  int segments_per_circumference = 24;
  /// Fewest points on a port ring (thin twigs), in [6, segments_per_circumference]. Setting it
  /// equal to segments_per_circumference gives every port the same N.
  int min_segments = 8;
  /// Every ring count rounded up to a multiple of this (after the clamp, so a count may pass
  /// segments_per_circumference by less than the multiple). 1 leaves the counts as they are;
  /// the all-quad surface (quadpatch) needs even counts (a disk closed by quads has an even
  /// boundary). [1, 8].
  int segment_multiple = 1;
  /// Ball advance step as a multiple of the ball radius (paper: k_i += r_i, so 1). (0, 100].
  double ball_step = 1.0;
  /// Shortest tube between two ports, and from a port to a tip, as a multiple of the larger
  /// port radius. Two joints whose ports would be closer (or cross) are merged (paper §4.1.3);
  /// a tip branch with less room is absorbed into its joint. [0, 100].
  double min_tube_length = 0.5;
  /// Hard cap on ball advances per (merged) joint, so pathological inputs stay bounded; a
  /// joint that hits it keeps its last positions and gets a warning. >= 0.
  long max_ball_advances = 10000;
  /// Shrink factor s of the skin surface joints/ will build from the balls (paper §4.1.1:
  /// 0.25), in (0, 1]; 0 turns the skin-side test off and leaves the paper's ball/cylinder
  /// test alone. With it, a port is also kept out of every other ball's blend, so the skin is
  /// exactly the port ball's sphere along the port circle (see ball_disturbs_port_circle in
  /// skeleton/src/ball_placement.h). Ports then sit further out (a child as thick as the
  /// trunk leaving it at right angles: 2.6 r from the joint instead of r), so more joints
  /// merge. The value used is recorded in TreeModel::skin_shrink.
  double skin_shrink = 0.25;
  /// Largest turn of a branch at a port, in degrees, (0, 180]: the angle between the port axis
  /// (the branch tangent at the port) and the chord from the ball's previous position (the
  /// joint node, for the first position). A port past a sharper bend advances along its
  /// branch, so its plane does not cut obliquely through the tube it continues (zig-zagging
  /// QSM and measured skeletons do this). 180 turns the rule off.
  double max_port_bend = 25.0;
};

/// Figures of the decomposition (for reports and tests).
struct TreeModelStats {
  std::size_t joint_nodes = 0;      ///< branching nodes (>= 2 children, the root included)
  std::size_t merged_branches = 0;  ///< branches swallowed by merging: joints = joint_nodes - this
  std::size_t absorbed_tips = 0;    ///< tip branches too short for a port, absorbed into a joint
  std::size_t ball_advances = 0;    ///< k_i += r_i steps over all joints
  std::size_t capped_joints = 0;    ///< joints whose placement stopped at max_ball_advances
};

struct TreeModel {
  std::vector<ModelJoint> joints;
  std::vector<ModelBranch> branches;
  std::vector<core::Port> ports;  ///< ports[i].id == i
  /// The trunk base port. Its centre is the root node, except below a root with several
  /// children (virtual stub) or a trunk too short for its port, where it sits on the trunk's
  /// straight continuation below the root; its axis points up the trunk.
  int ground_port = -1;
  /// The shrink factor the ports were placed for (TreeModelOptions::skin_shrink); joints/ must
  /// build its skin with the same value for the port circles to lie on the skin.
  double skin_shrink = 0.25;
  TreeModelStats stats;
  /// Non-fatal notes (virtual stub, ground port moved, placement capped).
  std::vector<std::string> warnings;
};

/// Builds the model of one tree. The tree must be valid (check_tree_invariants).
/// Joints are the nodes with two or more children; balls start at P_TJ + r_i D_i along each
/// branch polyline and advance by ball_step r_i while obstructed (paper §4.1.1-4.1.2); joints
/// whose ports would leave less than min_tube_length between them merge (§4.1.3); tip
/// branches too short for a port are absorbed. The full list of rules is at the top of
/// skeleton/src/tree_model.cpp.
/// Deterministic: the same tree and options give the same model, bit for bit.
/// @throws core::InputError when the tree cannot be decomposed (a single node, all nodes at one
///         position) or an option is out of range
TreeModel build_tree_model(const Tree& tree, const TreeModelOptions& options = {});

}  // namespace arbormesh::skeleton
