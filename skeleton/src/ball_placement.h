#pragma once
/// @file ball_placement.h
/// Private to skeleton/: the ideal ball placement of paper §4.1.1-4.1.2 with joint merging
/// (§4.1.3), on the branches of a tree already cut at its branching nodes. tree_model.cpp turns
/// the result into ports; tests use the geometric predicates directly.
///
/// Vocabulary. A *placement branch* is one chain of skeleton nodes between two branching nodes
/// (or the ground, or a tip), parametrised by arc length s from its root-side end (s = 0) to its
/// far end (s = L). A *placement joint* is one branching node. Each joint has one ball per
/// branch end it touches; the ball of end `side` (0: the joint sits at s = 0, the branch is one
/// of its children D2..Dn; 1: the joint sits at s = L, the branch is its parent D1) lies at arc
/// length k from the joint, i.e. at s = k (side 0) or s = L - k (side 1).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>
#include "arbormesh/core/tolerance.h"

namespace arbormesh::skeleton::detail {

namespace tolerance = core::tolerance;

/// Centre line of one branch: a polyline with a radius at each vertex, walked by arc length.
/// Radii are interpolated linearly in arc length between vertices. The trunk may continue
/// below its first vertex along a straight ray (`extension`, used for s < 0) so that a trunk
/// too short for its port, and the virtual stub under a root with several children, still
/// have room for the ground port.
class BranchCurve {
 public:
  BranchCurve() = default;
  /// @param[in] points     vertices, root side first (at least one)
  /// @param[in] radii      radius at each vertex (> 0), same size as points
  /// @param[in] extension  unit direction of the ray continuing the curve beyond points[0], or
  ///                       zero for none
  BranchCurve(std::vector<Eigen::Vector3d> points, std::vector<double> radii,
              const Eigen::Vector3d& extension = Eigen::Vector3d::Zero());

  double length() const { return arc_.empty() ? 0.0 : arc_.back(); }
  bool has_extension() const { return has_extension_; }
  const Eigen::Vector3d& extension() const { return extension_; }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const std::vector<double>& radii() const { return radii_; }
  /// Cumulative arc length at each vertex (arc()[0] = 0).
  const std::vector<double>& arc() const { return arc_; }
  /// Segments not longer than this count as zero-length (relative to the curve's size).
  double zero_length() const { return zero_length_; }
  /// Arc lengths closer than this to a vertex are that vertex (see snap()).
  double snap_tolerance() const { return snap_tolerance_; }
  /// s moved onto the nearest vertex when within snap_tolerance() of it, so that a ball or
  /// port sitting on a node has that node's exact position and the tangent of the segment it
  /// leaves by, and the path through it has no sliver segment.
  double snap(double s) const;

  /// Point at arc length s; s is clamped to [0, L], or to (-inf, L] on the extension.
  Eigen::Vector3d point_at(double s) const;
  /// Radius at arc length s (clamped like point_at; the extension keeps radii[0]).
  double radius_at(double s) const;
  /// Unit tangent at s, oriented towards increasing s. At a vertex, and where segments have
  /// zero length, it is the direction of the first non-degenerate segment met when walking
  /// away from the joint of `side` (0: towards increasing s, 1: towards decreasing s), so that
  /// a port's axis is the direction of the path segment leaving it. Falls back to the other way,
  /// then to the extension (reversed), then to +z for a curve without any length.
  Eigen::Vector3d tangent_at(double s, int side) const;

 private:
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> radii_;
  std::vector<double> arc_;
  Eigen::Vector3d extension_ = Eigen::Vector3d::Zero();
  bool has_extension_ = false;
  double zero_length_ = 0.0;
  double snap_tolerance_ = 0.0;

  /// Index of the segment [i, i+1] holding s, with ties going to the side walked into.
  std::size_t segment_of(double s, int side) const;
  bool degenerate(std::size_t seg) const { return arc_[seg + 1] - arc_[seg] <= zero_length_; }
};

/// Arc length of the ball of end `side` at distance k from its joint (snapped to a vertex).
inline double ball_arc(const BranchCurve& curve, int side, double k) {
  return curve.snap(side == 0 ? k : curve.length() - k);
}

/// Shortest tube allowed between two ports (or a port and a tip): factor x radius, and never
/// zero, so that ports never coincide even with a factor of 0.
inline double min_tube(double factor, double radius) { return std::max(factor, tolerance::kContact) * radius; }

/// The intersection test of paper §4.1.1 (Fig. 4), in the 3D form used here: does the ball
/// (centre, radius) meet the half-infinite solid cylinder {base + t*axis + w : t >= 0,
/// |w| <= cylinder_radius, w perpendicular to axis}? The cylinder is the region the branch tube
/// leaves through; it contains the cap (half-sphere) of the port's ball facing along the
/// branch, so "no other ball meets it" is exactly "the half-sphere region of ball i is
/// unobstructed", and the port circle and the tube beyond it stay clear of every other ball.
/// A ball merely touching the cylinder (within 1e-6 of the larger radius) does not count, so
/// symmetric configurations that touch exactly do not depend on rounding.
/// @param[in] axis    unit vector
/// @param[in] margin  the ball must reach this far into the cylinder to count (>= 0; the
///                    own-trail test below uses a fraction of the port radius)
bool ball_meets_half_cylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis,
                              double cylinder_radius, const Eigen::Vector3d& centre, double radius,
                              double margin = 0.0);

/// The skin-surface side of the test. In the skin of shrink factor s built from grown balls
/// (CGAL's grow_balls, as joints/ does), the skin equals sphere i exactly inside ball i's
/// mixed cell, which is ball i's power cell of the grown balls shrunk towards P_i by s; the
/// power-cell side facing ball j (centres d apart, unit direction n from P_i to P_j) sits
/// (s d^2 + r_i^2 - r_j^2) / (2 d) from P_i after shrinking. The port circle (radius r_i
/// through P_i, perpendicular to the unit axis D_i) reaches r_i sqrt(1 - (n.D_i)^2) along n.
/// Returns true when the circle sticks out of that side, i.e. ball j (with its blends) pulls
/// the skin off the port ball's sphere there: the skin's section in the port plane would be
/// larger than the port ring and its tangent not parallel to the branch. The paper's
/// union-of-balls test alone misses this: a child ball of equal radius leaving a trunk at
/// right angles clears every ball at k = r, yet the s = 0.25 skin's fillet reaches beyond its
/// port circle until k ~ 2.6 r (checked numerically against the skin body
/// {x : min over convex combinations of sum l_i pow_i(x) - (1 - s) sum l_i l_j d_ij^2 <= 0}).
/// @param[in] shrink  s in (0, 1]
bool ball_disturbs_port_circle(const Eigen::Vector3d& port_centre, const Eigen::Vector3d& axis,
                               double port_radius, const Eigen::Vector3d& centre, double radius,
                               double shrink);

/// One branch as the placement sees it.
struct PlacementBranch {
  BranchCurve curve;
  /// Placement joint at s = 0 (index 0) and at s = L (index 1); -1 for the ground below the
  /// trunk (index 0) or for a tip (index 1).
  std::array<int, 2> joint{-1, -1};
};

/// Off-axis trail balls (see trail_reaches_port_plane): farther than this from the port axis,
/// x the port radius; they must stay this far behind the port plane, x the port radius.
constexpr double kTrailOffAxis = 0.5;
constexpr double kTrailClearance = 0.4;
/// Own-trail balls tested against a port: its last this many positions (a trail that comes
/// back further along is a collision, skeleton/collisions.h).
constexpr std::size_t kTrailTested = 8;

/// Does a ball of the port's own trail lie beside the port axis (more than kTrailOffAxis r_i
/// from it) and reach within kTrailClearance r_i of the port plane? Past a sharp corner the
/// trail runs sideways just behind the port ball, and the skin's tube along it crosses the
/// slab behind the port plane that joints/ cuts the opening in: the section there is webbed
/// to the trail, not the port circle. A straight or gently curved trail (radius of curvature
/// above ~2.3 r_i) stays on the axis or far enough behind.
bool trail_reaches_port_plane(const Eigen::Vector3d& port_centre, const Eigen::Vector3d& axis, double port_radius,
                              const Eigen::Vector3d& centre, double radius);

/// A branch end touching a joint.
struct BranchEnd {
  int branch = -1;
  int side = 0;
};

struct PlacementOptions {
  double step = 1.0;               ///< k_i += step * r_i (paper: 1)
  double min_tube = 0.5;           ///< shortest tube between two ports, times the larger port radius
  long max_advances = 10000;       ///< per joint group: stop advancing after this many steps
  long long max_tests = 50000000;  ///< per joint group: stop after this many ball/cylinder tests
  /// Shrink factor of the skin joints/ builds; > 0 adds ball_disturbs_port_circle to the test.
  double shrink = 0.25;
  /// Largest turn of a branch at its port (degrees): the angle between the port axis (the
  /// branch's tangent at the ball) and the chord from the ball's previous position (the joint
  /// node, for the first one). A ball sitting past a sharper bend advances, so the port plane
  /// does not cut obliquely through the ball's own trail (noisy QSM and measured skeletons
  /// zig-zag, and a skin section at an oblique plane is neither the port circle nor local).
  /// 180 disables the rule.
  double max_port_bend = 25.0;
  /// A ball of the port's own trail (its branch's dormant balls, which the other tests skip:
  /// the tube it continues) obstructs it when it reaches this far into the port's half
  /// cylinder, x the port radius. A straight trail of equal balls one step apart only touches
  /// the cylinder; past a bend (or a taper steeper than this per radius) the trail sticks
  /// through the port plane and the skin's section there is no longer the port circle.
  double trail_margin = 0.1;
  /// Room a port needs before a corner of its branch ahead of it, x r tan(turn / 2) (the
  /// distance at which the tube's rings on both sides of a mitred corner meet on the inner
  /// side); corners up to twice this far are looked at. 0 disables.
  double corner_room = 1.25;
};

/// A ball left behind (B_dormant) or an active ball, by position.
struct PlacedBall {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
  int branch = -1;  ///< placement branch it lies on
};

/// One joint piece after merging.
struct PlacedGroup {
  std::vector<int> joints;          ///< placement joints merged into it (unordered)
  std::vector<BranchEnd> active;    ///< ends carrying a port (unordered)
  std::vector<PlacedBall> dormant;  ///< B_dormant, in creation order
  long advances = 0;
  long long tests = 0;
  bool capped = false;  ///< placement stopped by a cap; some active ball may be obstructed
};

struct PlacementResult {
  /// Final k of each branch end (meaningful where that end touches a joint).
  std::vector<std::array<double, 2>> k;
  std::vector<char> internal;       ///< branch swallowed by a merged joint (no tube, no ports)
  std::vector<char> absorbed;       ///< tip branch too short for a port, absorbed into its joint
  std::vector<int> group_of_joint;  ///< index into groups
  /// The joint pieces, ordered by their smallest placement joint index.
  std::vector<PlacedGroup> groups;
  long total_advances = 0;
};

/// Places the balls of every joint and merges joints (see tree_model.cpp for the rules).
/// @param[in] branches    every branch of the tree
/// @param[in] joint_ends  for each placement joint, the branch ends touching it, parent first;
///                        joints are processed in index order (preorder from the root)
PlacementResult place_balls(const std::vector<PlacementBranch>& branches,
                            const std::vector<std::vector<BranchEnd>>& joint_ends,
                            const PlacementOptions& options);

}  // namespace arbormesh::skeleton::detail
