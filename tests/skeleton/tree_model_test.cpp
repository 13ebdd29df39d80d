// Tests of the tree model: joints, branches and ports, ideal ball placement (paper
// §4.1.1-4.1.2) and joint merging (§4.1.3).

#include "arbormesh/skeleton/tree_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/read_tree.h"
#include "ball_placement.h"
#include "lsystem_tree.h"
#include "test_helpers.h"

using namespace arbormesh;
using Eigen::Vector3d;
using skeleton::TreeModel;
using skeleton::TreeModelOptions;

namespace {

const double kPi = std::acos(-1.0);

/// A hand-built tree: add nodes parent first.
struct Sketch {
  skeleton::Tree tree;
  int add(int parent, const Vector3d& p, double r) {
    skeleton::Node n;
    n.position = p;
    n.radius = r;
    n.parent = parent;
    n.source.label = "n" + std::to_string(tree.nodes.size());
    const int id = static_cast<int>(tree.nodes.size());
    tree.nodes.push_back(n);
    if (parent >= 0)
      tree.nodes[static_cast<std::size_t>(parent)].children.push_back(id);
    else
      tree.root = id;
    return id;
  }
  /// A straight chain of `segments` segments from `from` to `to`, all of radius r; returns the last node.
  int chain(int from, const Vector3d& to, int segments, double r) {
    const Vector3d a = tree.nodes[static_cast<std::size_t>(from)].position;
    int last = from;
    for (int i = 1; i <= segments; ++i) last = add(last, a + (to - a) * (double(i) / segments), r);
    return last;
  }
};

/// Independent form of the test of §4.1.1: distance from the ball's centre to the nearest point
/// of the half-infinite solid cylinder of port p, found by clamping.
bool obstructs(const core::Port& p, const skeleton::Ball& b) {
  const Vector3d w = b.centre - p.centre;
  const double t = std::max(0.0, w.dot(p.axis));
  Vector3d radial = w - w.dot(p.axis) * p.axis;
  if (radial.norm() > p.radius) radial *= p.radius / radial.norm();
  const Vector3d nearest = p.centre + t * p.axis + radial;
  return (b.centre - nearest).norm() < b.radius * (1.0 - 1e-5);
}

/// Independent, sampled form of the skin-side test: every sampled point x of port p's circle
/// lies in p's mixed cell against ball b, i.e. c + (x - c) / s is at least as close (in power
/// distance to the balls grown by 1 / sqrt(s)) to p's ball as to b.
bool disturbs_skin(const core::Port& p, const skeleton::Ball& b, double s) {
  // Beyond this distance b cannot reach the circle (s d^2 - 2 r d - r_b^2 >= 0).
  if ((b.centre - p.centre).norm() >= 2.0 * (p.radius + b.radius) / s) return false;
  const double scale = p.radius * p.radius / s;
  for (std::size_t k = 0; k < p.ring.size(); ++k) {
    const Vector3d y = p.centre + (p.ring[k] - p.centre) / s;
    const double own = (y - p.centre).squaredNorm() - p.radius * p.radius / s;
    const double other = (y - b.centre).squaredNorm() - b.radius * b.radius / s;
    if (own > other + 1e-5 * scale) return true;
  }
  return false;
}

double polyline_length(const std::vector<Vector3d>& path) {
  double l = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

/// Discrete parallel transport by double reflection (a different formula from the model's).
Vector3d reflect_transport(const std::vector<Vector3d>& path, Vector3d u, Vector3d t) {
  auto reflect = [](const Vector3d& x, const Vector3d& n) {
    return Vector3d(x - 2.0 * x.dot(n) / n.squaredNorm() * n);
  };
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vector3d d = path[i + 1] - path[i];
    if (d.norm() == 0.0) continue;
    const Vector3d next = d.normalized();
    if ((t + next).norm() > 1e-9) u = reflect(reflect(u, t), t + next);
    t = next;
  }
  return u;
}

struct Counts {
  std::size_t joint_nodes = 0, joints = 0, ports = 0, branches = 0, tip_branches = 0, merged = 0,
              absorbed = 0;
  std::size_t advances = 0;
  std::string str() const {
    std::ostringstream s;
    s << "joint nodes " << joint_nodes << ", joints after merging " << joints << " (" << merged
      << " branches swallowed), ports " << ports << ", branches " << branches << " (" << tip_branches
      << " to tips), absorbed tips " << absorbed << ", ball advances " << advances;
    return s.str();
  }
};

/// Every property the model promises, checked on `model` built from `tree`.
/// (void so that ASSERT_* can stop it; the figures come back in `c`.)
void expect_valid_model(const skeleton::Tree& tree, const TreeModel& model, const TreeModelOptions& options,
                        Counts& c) {
  const auto& nodes = tree.nodes;
  // Graded ring counts: both ports of a branch carry its count, which follows the branch's
  // larger port radius relative to the thickest port, within [min_segments, N].
  double r_max = 0.0;
  for (const core::Port& p : model.ports) r_max = std::max(r_max, p.radius);
  for (const auto& b : model.branches) {
    EXPECT_GE(b.segments, options.min_segments);
    EXPECT_LE(b.segments, options.segments_per_circumference + options.segment_multiple - 1);
    EXPECT_EQ(b.segments % options.segment_multiple, 0) << "branch " << b.id;
    const double rb = std::max(model.ports[static_cast<std::size_t>(b.start_port)].radius,
                               b.end_port >= 0 ? model.ports[static_cast<std::size_t>(b.end_port)].radius : 0.0);
    const double ideal = options.segments_per_circumference * rb / r_max;
    EXPECT_LE(std::abs(std::clamp(ideal, double(options.min_segments), double(options.segments_per_circumference)) -
                       b.segments), options.segment_multiple + 1e-6)
        << "branch " << b.id;
    EXPECT_EQ(model.ports[static_cast<std::size_t>(b.start_port)].ring.size(), static_cast<std::size_t>(b.segments));
    if (b.end_port >= 0) {
      EXPECT_EQ(model.ports[static_cast<std::size_t>(b.end_port)].ring.size(), static_cast<std::size_t>(b.segments));
    }
  }

  // Ports: frame, ring.
  for (std::size_t i = 0; i < model.ports.size(); ++i) {
    const core::Port& p = model.ports[i];
    EXPECT_EQ(p.id, static_cast<int>(i));
    EXPECT_NEAR(p.axis.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.u.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.u.dot(p.axis), 0.0, 1e-12);
    EXPECT_LT((p.v - p.axis.cross(p.u)).norm(), 1e-12);
    EXPECT_GT(p.radius, 0.0);
    const std::size_t n_ring = p.ring.size();
    ASSERT_GE(n_ring, static_cast<std::size_t>(options.min_segments));
    core::Port again = p;
    core::make_ring(again, static_cast<int>(n_ring));
    EXPECT_EQ(again.ring, p.ring) << "port " << i << ": ring not from make_ring";
    for (std::size_t k = 0; k < n_ring; k += n_ring / 4) {
      const double t = 2.0 * kPi * double(k) / double(n_ring) + p.phase;
      const Vector3d expect = p.centre + p.radius * (std::cos(t) * p.u + std::sin(t) * p.v);
      EXPECT_LT((p.ring[k] - expect).norm(), 1e-12 * (1.0 + p.centre.norm()));
    }
  }
  // Ownership: each port in exactly one joint, or the ground port.
  std::vector<int> owner_count(model.ports.size(), 0);
  for (const auto& j : model.joints)
    for (int p : j.ports) {
      ASSERT_GE(p, 0);
      ASSERT_LT(static_cast<std::size_t>(p), model.ports.size());
      ++owner_count[static_cast<std::size_t>(p)];
      EXPECT_EQ(model.ports[static_cast<std::size_t>(p)].joint, j.id);
    }
  ASSERT_GE(model.ground_port, 0);
  EXPECT_EQ(model.ports[static_cast<std::size_t>(model.ground_port)].joint, -1);
  for (std::size_t i = 0; i < model.ports.size(); ++i)
    EXPECT_EQ(owner_count[i], static_cast<int>(i) == model.ground_port ? 0 : 1) << "port " << i;

  // Branches.
  int trunks = 0;
  std::vector<int> covered(nodes.size(), 0);
  for (std::size_t b = 0; b < model.branches.size(); ++b) {
    const auto& br = model.branches[b];
    EXPECT_EQ(br.id, static_cast<int>(b));
    ASSERT_GE(br.start_port, 0);
    const core::Port& ps = model.ports[static_cast<std::size_t>(br.start_port)];
    EXPECT_EQ(ps.branch, br.id);
    EXPECT_EQ(ps.joint, br.parent_joint);
    trunks += br.is_trunk ? 1 : 0;
    if (br.is_trunk) {
      EXPECT_EQ(br.start_port, model.ground_port);
      EXPECT_EQ(br.order, 0);
    }
    ASSERT_GE(br.path.size(), 2u);
    ASSERT_EQ(br.path.size(), br.path_radius.size());
    for (double r : br.path_radius) EXPECT_GT(r, 0.0);
    for (std::size_t i = 1; i < br.path.size(); ++i) EXPECT_GT((br.path[i] - br.path[i - 1]).norm(), 0.0);
    EXPECT_EQ(br.path.front(), ps.centre);
    EXPECT_EQ(br.path_radius.front(), ps.radius);
    // The port's axis is the direction of the path leaving it.
    EXPECT_GT((br.path[1] - br.path[0]).normalized().dot(ps.axis), 1.0 - 1e-9);
    double end_radius = 0.0;
    if (br.end_port >= 0) {
      const core::Port& pe = model.ports[static_cast<std::size_t>(br.end_port)];
      EXPECT_EQ(pe.branch, br.id);
      EXPECT_EQ(pe.joint, br.child_joint);
      EXPECT_GE(br.child_joint, 0);
      EXPECT_EQ(br.path.back(), pe.centre);
      EXPECT_EQ(br.path_radius.back(), pe.radius);
      const std::size_t m = br.path.size();
      EXPECT_GT((br.path[m - 1] - br.path[m - 2]).normalized().dot(-pe.axis), 1.0 - 1e-9);
      end_radius = pe.radius;
      // Twist-free frames: the end u is the start u transported along the path.
      const Vector3d u = reflect_transport(br.path, ps.u, ps.axis);
      EXPECT_LT((u - pe.u).norm(), 1e-8) << "branch " << b;
    } else {
      ++c.tip_branches;
      EXPECT_EQ(br.child_joint, -1);
      ASSERT_FALSE(br.nodes.empty());
      const auto& tip = nodes[static_cast<std::size_t>(br.nodes.back())];
      EXPECT_TRUE(tip.children.empty());
      EXPECT_EQ(br.path.back(), tip.position);
    }
    // Room for a tube: options.min_tube_length x the larger port radius.
    // (Ports snapped onto a node may sit up to 1e-9 of the branch length closer.)
    const double need = options.min_tube_length * std::max(ps.radius, end_radius);
    const double length = polyline_length(br.path);
    EXPECT_GE(length, need - 1e-8 * (length + ps.radius)) << "branch " << b;
    if (br.is_virtual) {
      EXPECT_TRUE(br.nodes.empty());
    }
    for (int n : br.nodes) ++covered[static_cast<std::size_t>(n)];
  }
  EXPECT_EQ(trunks, 1);
  EXPECT_TRUE(model.branches.at(0).is_trunk);

  // Joints.
  std::size_t joint_ports = 0, merged_nodes = 0;
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const auto& jt = model.joints[j];
    EXPECT_EQ(jt.id, static_cast<int>(j));
    ASSERT_FALSE(jt.nodes.empty());
    ASSERT_FALSE(jt.ports.empty());
    joint_ports += jt.ports.size();
    merged_nodes += jt.nodes.size();
    for (int n : jt.nodes) {
      EXPECT_GE(nodes[static_cast<std::size_t>(n)].children.size(), 2u);
      ++covered[static_cast<std::size_t>(n)];
    }
    for (int n : jt.absorbed_nodes) ++covered[static_cast<std::size_t>(n)];
    // ports[0] is the parent side: the branch ending at this joint.
    const core::Port& p0 = model.ports[static_cast<std::size_t>(jt.ports[0])];
    EXPECT_EQ(model.branches[static_cast<std::size_t>(p0.branch)].end_port, p0.id);
    for (std::size_t i = 1; i < jt.ports.size(); ++i) {
      const core::Port& p = model.ports[static_cast<std::size_t>(jt.ports[i])];
      EXPECT_EQ(model.branches[static_cast<std::size_t>(p.branch)].start_port, p.id);
    }
    ASSERT_GE(jt.balls.size(), jt.ports.size());
    for (std::size_t i = 0; i < jt.balls.size(); ++i) {
      const auto& ball = jt.balls[i];
      EXPECT_EQ(ball.active, i < jt.ports.size());
      EXPECT_GT(ball.radius, 0.0);
      if (i < jt.ports.size()) {
        const core::Port& p = model.ports[static_cast<std::size_t>(jt.ports[i])];
        EXPECT_EQ(ball.centre, p.centre);
        EXPECT_EQ(ball.radius, p.radius);
        EXPECT_EQ(ball.branch, p.branch);
      }
    }
    // Ports disjoint (§4.1.1): no other ball of the joint meets a port's half-cylinder; a
    // port's own dormant trail lies behind it and is skipped.
    if (model.stats.capped_joints == 0) {
      for (std::size_t i = 0; i < jt.ports.size(); ++i) {
        const core::Port& p = model.ports[static_cast<std::size_t>(jt.ports[i])];
        for (std::size_t k = 0; k < jt.balls.size(); ++k) {
          const auto& ball = jt.balls[k];
          if (k == i || (!ball.active && ball.branch == p.branch)) continue;
          EXPECT_FALSE(obstructs(p, ball))
              << "joint " << j << " port " << p.id << " obstructed by ball " << k;
          if (model.skin_shrink > 0.0) {
            EXPECT_FALSE(disturbs_skin(p, ball, model.skin_shrink))
                << "joint " << j << " port " << p.id << ": skin pulled off by ball " << k;
          }
        }
      }
    }
  }
  for (std::size_t n = 0; n < nodes.size(); ++n) EXPECT_EQ(covered[n], 1) << "node " << n;

  // Counting identities. Every branch has one start port and, unless it ends in a tip, one end
  // port; only the trunk's start port (the ground port) belongs to no joint:
  //   sum_J |ports_J| = 2 B - B_tip - 1,  |ports| = sum_J |ports_J| + 1.
  // Before merging, a branching node with c children has c + 1 ports (the root's D1 being the
  // virtual stub), and the skeleton has 1 + sum c branches; each swallowed branch removes two
  // ports and one branch, joins two joints into one; each absorbed tip removes one port, one branch.
  std::size_t degree_sum = 0, joint_nodes = 0;
  for (const auto& n : nodes)
    if (n.children.size() >= 2) {
      ++joint_nodes;
      degree_sum += n.children.size() + 1;
    }
  const std::size_t children_sum = degree_sum - joint_nodes;
  const auto& st = model.stats;
  EXPECT_EQ(joint_ports, 2 * model.branches.size() - c.tip_branches - 1);
  EXPECT_EQ(model.ports.size(), joint_ports + 1);
  EXPECT_EQ(st.joint_nodes, joint_nodes);
  EXPECT_EQ(merged_nodes, joint_nodes);
  EXPECT_EQ(model.joints.size(), joint_nodes - st.merged_branches);
  EXPECT_EQ(joint_ports, degree_sum - 2 * st.merged_branches - st.absorbed_tips);
  EXPECT_EQ(model.branches.size(), 1 + children_sum - st.merged_branches - st.absorbed_tips);

  c.joint_nodes = joint_nodes;
  c.joints = model.joints.size();
  c.ports = model.ports.size();
  c.branches = model.branches.size();
  c.merged = st.merged_branches;
  c.absorbed = st.absorbed_tips;
  c.advances = st.ball_advances;
}

/// Builds, checks, and checks that a second build is identical (determinism).
TreeModel build_checked(const skeleton::Tree& tree, const TreeModelOptions& options = {}) {
  TreeModel m = skeleton::build_tree_model(tree, options);
  Counts c;
  expect_valid_model(tree, m, options, c);
  const TreeModel again = skeleton::build_tree_model(tree, options);
  EXPECT_EQ(again.ports.size(), m.ports.size());
  for (std::size_t i = 0; i < std::min(m.ports.size(), again.ports.size()); ++i)
    EXPECT_EQ(again.ports[i].ring, m.ports[i].ring);
  return m;
}

Vector3d dir(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * kPi / 180.0, e = elevation_deg * kPi / 180.0;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

/// Trunk from the origin to (0,0,2) (radius r), returns the joint node at its top.
int trunk(Sketch& s, double r = 0.2) {
  const int root = s.add(-1, {0, 0, 0}, r);
  return s.chain(root, {0, 0, 2}, 2, r);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The intersection test itself.

TEST(BallPlacement, HalfCylinderTest) {
  using skeleton::detail::ball_meets_half_cylinder;
  const Vector3d o = Vector3d::Zero(), z = Vector3d::UnitZ();
  EXPECT_TRUE(ball_meets_half_cylinder(o, z, 1.0, {0, 0, 5}, 0.1));     // inside, far up
  EXPECT_TRUE(ball_meets_half_cylinder(o, z, 1.0, {1.5, 0, 3}, 0.6));   // beside, overlapping
  EXPECT_FALSE(ball_meets_half_cylinder(o, z, 1.0, {1.5, 0, 3}, 0.4));  // beside, clear
  EXPECT_FALSE(ball_meets_half_cylinder(o, z, 1.0, {0, 0, -1}, 0.9));   // behind the base disk
  EXPECT_TRUE(ball_meets_half_cylinder(o, z, 1.0, {0, 0, -1}, 1.1));
  EXPECT_FALSE(ball_meets_half_cylinder(o, z, 1.0, {1.5, 0, -0.5}, 0.7));  // off the rim: 0.707
  EXPECT_TRUE(ball_meets_half_cylinder(o, z, 1.0, {1.5, 0, -0.5}, 0.72));
  EXPECT_FALSE(ball_meets_half_cylinder(o, z, 1.0, {2, 0, 5}, 1.0));  // touching only
  // With a margin the ball must reach that far in: a trail ball one radius behind, bent by
  // 20 degrees, reaches 1 - cos 20 = 0.06 in; bent by 40 degrees, 0.23.
  const auto bent = [](double deg) { return Vector3d(std::sin(deg * kPi / 180), 0, -std::cos(deg * kPi / 180)); };
  EXPECT_TRUE(ball_meets_half_cylinder(o, z, 1.0, bent(20), 1.0));
  EXPECT_FALSE(ball_meets_half_cylinder(o, z, 1.0, bent(20), 1.0, 0.1));
  EXPECT_TRUE(ball_meets_half_cylinder(o, z, 1.0, bent(40), 1.0, 0.1));
}

TEST(BallPlacement, SkinSideTest) {
  using skeleton::detail::ball_disturbs_port_circle;
  // An equal child leaving a trunk ball (centre r below the joint) at right angles: clear of
  // every ball at k = r, but inside the s = 0.25 skin's fillet until k^2 >= 7 r^2.
  const Vector3d x = Vector3d::UnitX(), below(0, 0, -1);
  EXPECT_TRUE(ball_disturbs_port_circle({1, 0, 0}, x, 1.0, below, 1.0, 0.25));
  EXPECT_TRUE(ball_disturbs_port_circle({2.6, 0, 0}, x, 1.0, below, 1.0, 0.25));
  EXPECT_FALSE(ball_disturbs_port_circle({2.7, 0, 0}, x, 1.0, below, 1.0, 0.25));
  // With s = 1 (the union of balls) the mixed cell is the power cell: touching balls are fine.
  EXPECT_FALSE(ball_disturbs_port_circle({1, 0, 0}, x, 1.0, below, 1.0, 1.0));
  // The trail a ball leaves straight behind it never disturbs it.
  EXPECT_FALSE(ball_disturbs_port_circle({0, 0, 1}, Vector3d::UnitZ(), 1.0, {0, 0, 0}, 1.0, 0.25));
  // Concentric: the bigger ball wins.
  EXPECT_TRUE(ball_disturbs_port_circle({0, 0, 0}, x, 1.0, {0, 0, 0}, 1.5, 0.25));
  EXPECT_FALSE(ball_disturbs_port_circle({0, 0, 0}, x, 1.0, {0, 0, 0}, 0.5, 0.25));
}

TEST(BallPlacement, CurveWalksArcLength) {
  using skeleton::detail::BranchCurve;
  const BranchCurve c({{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 2, 0}}, {1.0, 1.0, 2.0, 3.0}, {-1, 0, 0});
  EXPECT_DOUBLE_EQ(c.length(), 3.0);
  EXPECT_LT((c.point_at(2.0) - Vector3d(1, 1, 0)).norm(), 1e-15);
  EXPECT_LT((c.point_at(-2.0) - Vector3d(-2, 0, 0)).norm(), 1e-15);  // the extension
  EXPECT_DOUBLE_EQ(c.radius_at(2.0), 2.5);
  // At the corner (and its zero-length segment) the tangent is the one walked into.
  EXPECT_LT((c.tangent_at(1.0, 0) - Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((c.tangent_at(1.0, 1) - Vector3d(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((c.tangent_at(-1.0, 0) - Vector3d(1, 0, 0)).norm(), 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Hand-built joints.

TEST(TreeModel, YJoint) {
  Sketch s;
  const int j = trunk(s);
  s.chain(j, Vector3d(0, 0, 2) + 2.0 * dir(0, 45), 2, 0.12);
  s.chain(j, Vector3d(0, 0, 2) + 2.0 * dir(180, 45), 2, 0.12);
  TreeModelOptions o;
  o.segments_per_circumference = 30;
  const TreeModel m = build_checked(s.tree, o);
  ASSERT_EQ(m.joints.size(), 1u);
  EXPECT_EQ(m.joints[0].nodes, std::vector<int>{j});
  EXPECT_EQ(m.joints[0].ports.size(), 3u);
  EXPECT_EQ(m.ports.size(), 4u);
  EXPECT_EQ(m.branches.size(), 3u);
  EXPECT_TRUE(m.warnings.empty());
  // Ground port at the root, pointing up the trunk.
  const core::Port& g = m.ports[static_cast<std::size_t>(m.ground_port)];
  EXPECT_EQ(g.centre, Vector3d(0, 0, 0));
  EXPECT_LT((g.axis - Vector3d::UnitZ()).norm(), 1e-12);
  // D1 points down the trunk, its ball one trunk radius below the joint (§4.1.2).
  const core::Port& d1 = m.ports[static_cast<std::size_t>(m.joints[0].ports[0])];
  EXPECT_LT((d1.axis + Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LE(d1.centre.z(), 2.0 - 0.2 + 1e-12);
  EXPECT_NEAR(d1.radius, 0.2, 1e-12);
  // Children: along their branch, at least r from the joint, with the child radius.
  for (int i = 1; i <= 2; ++i) {
    const core::Port& p = m.ports[static_cast<std::size_t>(m.joints[0].ports[static_cast<std::size_t>(i)])];
    EXPECT_NEAR(p.radius, 0.12, 1e-12);
    EXPECT_GE((p.centre - Vector3d(0, 0, 2)).norm(), 0.12 - 1e-12);
    EXPECT_NEAR(p.axis.dot(i == 1 ? dir(0, 45) : dir(180, 45)), 1.0, 1e-12);
  }
  // Orders: equal children, the first one continues the trunk's order.
  EXPECT_EQ(m.branches[0].order, 0);
  EXPECT_EQ(m.branches[1].order, 0);
  EXPECT_EQ(m.branches[2].order, 1);
  EXPECT_EQ(m.branches[0].path.front(), Vector3d(0, 0, 0));
  EXPECT_EQ(m.branches[0].nodes, (std::vector<int>{0, 1}));
}

// Ring counts for the all-quad surface: a multiple of segment_multiple on every port (a disk
// closed by quads needs an even boundary), each the smallest such count at or above the graded one.
TEST(TreeModel, RingCountsRoundUpToTheSegmentMultiple) {
  Sketch s;
  const int j = trunk(s);
  s.chain(j, Vector3d(0, 0, 2) + 2.0 * dir(0, 45), 2, 0.07);
  s.chain(j, Vector3d(0, 0, 2) + 2.0 * dir(180, 45), 2, 0.13);
  TreeModelOptions o;
  o.segments_per_circumference = 25;
  o.min_segments = 7;
  const TreeModel graded = build_checked(s.tree, o);
  bool some_odd = false;
  for (const auto& b : graded.branches) some_odd |= b.segments % 2 == 1;
  EXPECT_TRUE(some_odd) << "the test needs an odd graded count";
  for (int multiple : {2, 4}) {
    o.segment_multiple = multiple;
    const TreeModel rounded = build_checked(s.tree, o);
    ASSERT_EQ(rounded.branches.size(), graded.branches.size());
    for (std::size_t i = 0; i < graded.branches.size(); ++i) {
      const int n = graded.branches[i].segments;
      EXPECT_EQ(rounded.branches[i].segments, (n + multiple - 1) / multiple * multiple) << "branch " << i;
    }
    for (const core::Port& p : rounded.ports) EXPECT_EQ(p.ring.size() % static_cast<std::size_t>(multiple), 0u);
  }
  o.segment_multiple = 9;
  EXPECT_THROW(skeleton::build_tree_model(s.tree, o), core::InputError);
}

/// A child that turns sharply a little past its joint (QSM and measured skeletons zig-zag):
/// its port must sit past the bend, where neither the chord from its previous ball position
/// nor its own trail cuts the port plane obliquely, or far enough before it for the tube to
/// turn without its rings crossing.
TEST(TreeModel, PortsSitPastSharpBends) {
  for (double leg : {0.1, 0.3, 0.4, 0.45, 0.5})
    for (double bend : {30.0, 60.0, 85.0, 93.0}) {
      SCOPED_TRACE("leg " + std::to_string(leg) + ", bend " + std::to_string(bend));
      Sketch s;
      const int j = trunk(s);
      s.chain(j, Vector3d(0, 0, 2) + 2.0 * dir(180, 45), 2, 0.12);
      // Out at 45 degrees for `leg`, then turning by `bend` in the same plane.
      const Vector3d d0 = dir(0, 45);
      const Vector3d corner = Vector3d(0, 0, 2) + leg * d0;
      const int c = s.chain(j, corner, 1, 0.12);
      // Sideways, away from the trunk and the other child.
      const Vector3d d1 = Eigen::AngleAxisd(bend * kPi / 180, d0.cross(Vector3d::UnitY()).normalized()) * d0;
      s.chain(c, corner + 2.0 * d1, 4, 0.12);
      const TreeModel m = build_checked(s.tree);
      ASSERT_EQ(m.joints.size(), 1u);
      // Ports: the parent side, then the children in input order (the bent one second).
      const int pid = m.joints[0].ports[2];
      const core::Port& p = m.ports[static_cast<std::size_t>(pid)];
      int branch = -1;
      for (const auto& b : m.branches)
        if (b.start_port == pid) branch = b.id;
      ASSERT_GE(branch, 0);
      const double past = (p.centre - corner).dot(d1);
      if (leg < 0.12) {
        // The first ball (one radius out) lies past the corner: it must move on until the
        // chord from its previous position follows the new direction.
        EXPECT_NEAR(p.axis.dot(d1), 1.0, 1e-9);
        EXPECT_GE(past, 0.12 - 1e-9);
      }
      // Before the corner, the tube must have room to turn: 1.25 r tan(bend / 2) at least.
      const double before = (corner - p.centre).dot(d0);
      if (p.axis.dot(d0) > 1.0 - 1e-9 && before > 0.0) {
        EXPECT_GE(before, 1.25 * 0.12 * std::tan(0.5 * bend * kPi / 180) - 1e-9);
      }
      // Whichever leg it sits on, the port plane does not cut into its own trail.
      for (const skeleton::Ball& b : m.joints[0].balls)
        if (b.branch == branch && !b.active) {
          EXPECT_FALSE(skeleton::detail::ball_meets_half_cylinder(p.centre, p.axis, p.radius, b.centre, b.radius,
                                                                  0.1 * p.radius + 1e-9));
        }
    }
}

TEST(TreeModel, ThreeChildJointWithNarrowAngle) {
  for (double shrink : {0.0, 0.25}) {
    Sketch s;
    const int j = trunk(s, 0.2);
    s.chain(j, Vector3d(0, 0, 2) + 6.0 * dir(0, 85), 3, 0.14);
    s.chain(j, Vector3d(0, 0, 2) + 6.0 * dir(0, 75), 3, 0.1);  // 10 degrees from the first
    s.chain(j, Vector3d(0, 0, 2) + 4.0 * dir(200, 30), 2, 0.08);
    TreeModelOptions o;
    o.skin_shrink = shrink;
    const TreeModel m = build_checked(s.tree, o);
    ASSERT_EQ(m.joints.size(), 1u);
    ASSERT_EQ(m.joints[0].ports.size(), 4u);
    EXPECT_EQ(m.ports.size(), 5u);
    EXPECT_GT(m.stats.ball_advances, 0u);
    EXPECT_GT(m.joints[0].balls.size(), 4u);  // dormant balls left behind
    // The narrow pair had to move out well beyond r (§4.1.2): at 10 degrees, beyond
    // (r_a + r_b) / sin(10 deg) ~ 1.4 from the joint for the balls to clear.
    const core::Port& pb = m.ports[static_cast<std::size_t>(m.joints[0].ports[2])];
    EXPECT_GT((pb.centre - Vector3d(0, 0, 2)).norm(), 0.6) << "s = " << shrink;
  }
}

TEST(TreeModel, MergesJointsCloserThanTheirBalls) {
  // Two branching nodes 0.3 r apart on the trunk (§4.1.3): one joint piece, four ports.
  for (double shrink : {0.25, 0.0}) {
    SCOPED_TRACE("skin_shrink " + std::to_string(shrink));
    TreeModelOptions o;
    o.skin_shrink = shrink;
    const double r = 0.1;
    Sketch s;
    const int root = s.add(-1, {0, 0, 0}, r);
    const int j1 = s.chain(root, {0, 0, 1}, 2, r);
    s.chain(j1, Vector3d(0, 0, 1) + dir(0, 30), 2, 0.05);
    const int j2 = s.add(j1, {0, 0, 1 + 0.3 * r}, r);
    s.chain(j2, Vector3d(0, 0, 1 + 0.3 * r) + dir(180, 30), 2, 0.05);
    s.chain(j2, {0, 0, 2.5}, 3, 0.08);
    const TreeModel m = build_checked(s.tree, o);
    ASSERT_EQ(m.joints.size(), 1u);
    EXPECT_EQ(m.joints[0].nodes, (std::vector<int>{j1, j2}));
    EXPECT_EQ(m.joints[0].ports.size(), 4u);
    EXPECT_EQ(m.branches.size(), 4u);
    EXPECT_EQ(m.stats.merged_branches, 1u);
    EXPECT_TRUE(m.joints[0].absorbed_nodes.empty());  // the swallowed branch had no inner node
    // The dormant balls cover the swallowed branch up to the second node.
    bool near_j2 = false;
    for (const auto& b : m.joints[0].balls)
      near_j2 =
          near_j2 || (!b.active && b.branch == -1 && (b.centre - Vector3d(0, 0, 1 + 0.3 * r)).norm() < r);
    EXPECT_TRUE(near_j2);
  }
}

TEST(TreeModel, MergesChainsOfManyJoints) {
  // 200 branching nodes 0.1 r apart, each with a thin twig: one joint, built quickly.
  const double r = 0.2;
  Sketch s;
  int cur = trunk(s, r);
  for (int i = 0; i < 200; ++i) {
    const Vector3d p = s.tree.nodes[static_cast<std::size_t>(cur)].position;
    s.chain(cur, p + 1.5 * dir(137.5 * i, 20), 2, 0.02);
    cur = s.add(cur, p + Vector3d(0, 0, 0.1 * r), r);
  }
  s.chain(cur, s.tree.nodes[static_cast<std::size_t>(cur)].position + Vector3d(0, 0, 2), 2, r);
  const auto t0 = std::chrono::steady_clock::now();
  skeleton::build_tree_model(s.tree);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 5.0);  // ~0.1 s in a release build; generous for sanitizers and busy machines
  const TreeModel m = build_checked(s.tree);
  EXPECT_LE(m.joints.size(), 3u);
  EXPECT_GE(m.joints[0].nodes.size(), 190u);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
}

TEST(TreeModel, AbsorbsATipTooCloseToItsJoint) {
  for (double shrink : {0.25, 0.0}) {
    SCOPED_TRACE("skin_shrink " + std::to_string(shrink));
    TreeModelOptions o;
    o.skin_shrink = shrink;
    Sketch s;
    const int j = trunk(s, 0.1);
    s.chain(j, {0, 0, 3}, 2, 0.08);
    const int tip = s.add(j, {0.03, 0, 2.01}, 0.05);  // shorter than its ball radius
    const TreeModel m = build_checked(s.tree, o);
    ASSERT_EQ(m.joints.size(), 1u);
    EXPECT_EQ(m.joints[0].ports.size(), 2u);
    EXPECT_EQ(m.joints[0].absorbed_nodes, std::vector<int>{tip});
    EXPECT_EQ(m.stats.absorbed_tips, 1u);
    EXPECT_EQ(m.branches.size(), 2u);
  }
}

TEST(TreeModel, RootWithSeveralChildrenGetsAVirtualStub) {
  Sketch s;
  const int root = s.add(-1, {0, 0, 0}, 0.15);
  s.chain(root, 2.0 * dir(0, 60), 2, 0.1);
  s.chain(root, 2.0 * dir(120, 60), 2, 0.1);
  s.chain(root, 2.0 * dir(240, 70), 2, 0.08);
  const TreeModel m = build_checked(s.tree);
  ASSERT_EQ(m.joints.size(), 1u);
  EXPECT_EQ(m.joints[0].nodes, std::vector<int>{root});
  EXPECT_EQ(m.joints[0].ports.size(), 4u);
  const auto& stub = m.branches[0];
  EXPECT_TRUE(stub.is_trunk);
  EXPECT_TRUE(stub.is_virtual);
  EXPECT_TRUE(stub.nodes.empty());
  const core::Port& g = m.ports[static_cast<std::size_t>(m.ground_port)];
  EXPECT_LT(g.centre.z(), -0.15);  // below the root, under the D1 port
  EXPECT_GT(g.axis.z(), 0.9);      // up into the stub
  EXPECT_EQ(m.joints[0].ports[0], stub.end_port);
  EXPECT_FALSE(m.warnings.empty());
}

TEST(TreeModel, RootWithTwoOpposedChildren) {
  // The children's mean direction vanishes: the stub points down (-z).
  Sketch s;
  const int root = s.add(-1, {0, 0, 0}, 0.1);
  s.chain(root, {2, 0, 0}, 2, 0.1);
  s.chain(root, {-2, 0, 0}, 2, 0.1);
  const TreeModel m = build_checked(s.tree);
  ASSERT_EQ(m.joints.size(), 1u);
  EXPECT_EQ(m.joints[0].ports.size(), 3u);
  EXPECT_LT((m.ports[static_cast<std::size_t>(m.ground_port)].axis - Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(TreeModel, ShortTrunkMovesTheGroundPortDown) {
  Sketch s;
  const int root = s.add(-1, {0, 0, 0}, 0.3);
  const int j = s.add(root, {0, 0, 0.1}, 0.3);  // trunk shorter than the trunk radius
  s.chain(j, {1, 0, 2}, 2, 0.15);
  s.chain(j, {-1, 0, 2}, 2, 0.15);
  const TreeModel m = build_checked(s.tree);
  const core::Port& g = m.ports[static_cast<std::size_t>(m.ground_port)];
  EXPECT_LT(g.centre.z(), 0.0);
  EXPECT_LT((g.axis - Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_FALSE(m.warnings.empty());
  EXPECT_FALSE(m.branches[0].is_virtual);
  EXPECT_EQ(m.branches[0].nodes, std::vector<int>{root});
}

TEST(TreeModel, BareTrunkAndTwoNodes) {
  Sketch s;
  const int root = s.add(-1, {0, 0, 0}, 0.1);
  s.add(root, {0, 0, 1}, 0.05);
  const TreeModel m = build_checked(s.tree);
  EXPECT_TRUE(m.joints.empty());
  ASSERT_EQ(m.branches.size(), 1u);
  EXPECT_EQ(m.ports.size(), 1u);
  EXPECT_EQ(m.branches[0].end_port, -1);
}

TEST(TreeModel, FramesAreTransportedWithoutTwist) {
  // A straight branch between two joints keeps u; a bend in the xz plane keeps u's y part.
  Sketch s;
  const int j1 = trunk(s, 0.2);
  const int j2 = s.chain(j1, {0, 0, 4}, 2, 0.15);
  s.chain(j1, Vector3d(0, 0, 2) + 2.0 * dir(90, 20), 2, 0.1);
  const int bend1 = s.add(j2, {0.5, 0, 4.5}, 0.1);
  const int bend2 = s.add(bend1, {1.5, 0, 4.8}, 0.1);
  const int j3 = s.add(bend2, {2.5, 0, 4.8}, 0.1);
  s.chain(j3, {3.5, 0.5, 5.5}, 2, 0.06);
  s.chain(j3, {3.5, -0.5, 4.0}, 2, 0.06);
  s.chain(j2, {0, 0, 6}, 2, 0.1);
  const int n = 24;
  TreeModelOptions o;
  o.segments_per_circumference = n;
  o.min_segments = n;
  const TreeModel m = build_checked(s.tree, o);
  ASSERT_EQ(m.joints.size(), 3u);
  int checked = 0;
  for (const auto& b : m.branches) {
    if (b.end_port < 0 || b.is_trunk) continue;
    const core::Port& ps = m.ports[static_cast<std::size_t>(b.start_port)];
    const core::Port& pe = m.ports[static_cast<std::size_t>(b.end_port)];
    if (b.parent_joint == 0 && b.child_joint == 1) {  // straight, along +z
      EXPECT_LT((pe.u - ps.u).norm(), 1e-12);
      for (int k = 0; k < n; ++k) {
        const Vector3d a = (ps.ring[static_cast<std::size_t>(k)] - ps.centre) / ps.radius;
        const Vector3d e = (pe.ring[static_cast<std::size_t>((n - k) % n)] - pe.centre) / pe.radius;
        EXPECT_LT((a - e).norm(), 1e-12);
      }
      ++checked;
    }
    if (b.parent_joint == 1 && b.child_joint == 2) {  // bends in the xz plane
      EXPECT_NEAR(pe.u.y(), ps.u.y(), 1e-12);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2);
}

TEST(TreeModel, DegenerateGeometryNeverLoops) {
  std::vector<TreeModelOptions> variants(4);
  variants[1].skin_shrink = 0.0;      // the paper's test alone
  variants[2].min_tube_length = 0.0;  // ports may come as close as they like, never coincide
  variants[3].ball_step = 0.25;
  for (const TreeModelOptions& o : variants) {
    SCOPED_TRACE("skin_shrink " + std::to_string(o.skin_shrink) + ", min_tube_length " +
                 std::to_string(o.min_tube_length) + ", ball_step " + std::to_string(o.ball_step));
    {  // zero-length segments: a duplicated node on the trunk, a child on top of its joint
      Sketch s;
      const int root = s.add(-1, {0, 0, 0}, 0.1);
      const int a = s.add(root, {0, 0, 1}, 0.1);
      const int b = s.add(a, {0, 0, 1}, 0.1);
      const int j = s.add(b, {0, 0, 2}, 0.1);
      const int c = s.add(j, {0, 0, 2}, 0.08);
      s.chain(c, {1, 0, 3}, 2, 0.08);
      s.chain(j, {-1, 0, 3}, 2, 0.08);
      build_checked(s.tree, o);
    }
    {  // collinear children, one exactly on top of the other
      Sketch s;
      const int j = trunk(s);
      s.chain(j, {0, 1, 3}, 3, 0.1);
      s.chain(j, {0, 1, 3}, 2, 0.1);
      s.chain(j, {0, 2, 4}, 2, 0.1);
      build_checked(s.tree, o);
    }
    {  // a child pointing back down into its parent
      Sketch s;
      const int j = trunk(s);
      s.chain(j, {0, 0, 0.5}, 3, 0.1);
      s.chain(j, {0, 0, 3}, 2, 0.15);
      build_checked(s.tree, o);
    }
    {  // equal balls in a symmetric star, children as thick as the trunk
      Sketch s;
      const int j = trunk(s, 0.2);
      for (int k = 0; k < 5; ++k) s.chain(j, Vector3d(0, 0, 2) + 2.0 * dir(72 * k, 10), 2, 0.2);
      build_checked(s.tree, o);
    }
    {  // a joint-to-joint branch shorter than the ball radius, and children all at the joint
      Sketch s;
      const int j1 = trunk(s, 0.2);
      const int j2 = s.add(j1, {0.05, 0, 2.05}, 0.2);
      s.chain(j1, {-1, 0, 3}, 2, 0.1);
      const int j3 = s.add(j2, {0.05, 0, 2.05}, 0.1);
      s.add(j2, {0.05, 0, 2.05}, 0.1);
      s.add(j3, {0.05, 0, 2.05}, 0.1);
      s.add(j3, {0.05, 0, 2.05}, 0.1);
      build_checked(s.tree, o);
    }
    {  // a twig of radius 1/1000 of the trunk's leaves the joint sideways
      Sketch s;
      const int j = trunk(s, 0.5);
      s.chain(j, {0, 0, 5}, 3, 0.5);
      s.chain(j, {3, 0, 2}, 3, 0.0005);
      const TreeModel m = build_checked(s.tree, o);
      EXPECT_GT(m.stats.ball_advances, 40u);  // 44 with the paper's test alone, ~1700 with the skin's
    }
  }
}

TEST(TreeModel, CapStopsDeterministically) {
  Sketch s;
  const int j = trunk(s, 0.5);
  s.chain(j, {0, 0, 5}, 3, 0.5);
  s.chain(j, {3, 0, 2}, 3, 0.0005);
  TreeModelOptions o;
  o.max_ball_advances = 10;
  const TreeModel m = skeleton::build_tree_model(s.tree, o);
  EXPECT_EQ(m.stats.capped_joints, 1u);
  EXPECT_FALSE(m.warnings.empty());
  EXPECT_EQ(m.ports.size(), 4u);
}

TEST(TreeModel, LongChainsDoNotRecurse) {
  Sketch s;
  const int root = s.add(-1, {0, 0, 0}, 0.1);
  const int j = s.chain(root, {0, 0, 100}, 100000, 0.1);
  s.chain(j, {1, 0, 101}, 2, 0.05);
  s.chain(j, {-1, 0, 101}, 2, 0.05);
  const TreeModel m = skeleton::build_tree_model(s.tree);
  EXPECT_EQ(m.joints.size(), 1u);
  EXPECT_EQ(m.branches[0].nodes.size(), 100000u);
}

TEST(TreeModel, RejectsBadInputAndOptions) {
  Sketch one;
  one.add(-1, {0, 0, 0}, 0.1);
  EXPECT_THROW(skeleton::build_tree_model(one.tree), core::InputError);
  Sketch flat;
  const int r = flat.add(-1, {1, 1, 1}, 0.1);
  flat.add(r, {1, 1, 1}, 0.1);
  EXPECT_THROW(skeleton::build_tree_model(flat.tree), core::InputError);
  Sketch ok;
  ok.add(ok.add(-1, {0, 0, 0}, 0.1), {0, 0, 1}, 0.1);
  TreeModelOptions o;
  o.segments_per_circumference = 5;
  EXPECT_THROW(skeleton::build_tree_model(ok.tree, o), core::InputError);
  o = {};
  o.ball_step = 0.0;
  EXPECT_THROW(skeleton::build_tree_model(ok.tree, o), core::InputError);
  o = {};
  o.min_tube_length = -1.0;
  EXPECT_THROW(skeleton::build_tree_model(ok.tree, o), core::InputError);
}

TEST(TreeModel, LSystemTreesWithShortInternodes) {
  for (unsigned seed : {1u, 2u}) {
    examples::LSystemOptions lo;
    lo.joints = 120;
    lo.children_max = 4;
    lo.short_internode_fraction = 0.3;
    lo.seed = seed;
    const skeleton::Tree tree = examples::generate_lsystem_tree(lo);
    const TreeModel m = build_checked(tree);
    EXPECT_GT(m.stats.merged_branches, 0u) << "seed " << seed;
    EXPECT_EQ(m.stats.capped_joints, 0u);
  }
}

// ---------------------------------------------------------------------------------------------
// Real trees (../shared/data).

namespace {
void check_real_file(const std::string& path) {
  // A reader error is a failure here, never a skip: these files are known to load.
  const std::vector<skeleton::Tree> trees = skeleton::read_trees(path);
  ASSERT_FALSE(trees.empty());
  for (const skeleton::Tree& tree : trees) {
    if (tree.nodes.size() < 2) continue;
    // The default (skin-side test for s = 0.25) and the paper's ball/cylinder test alone.
    for (double shrink : {0.25, 0.0}) {
      TreeModelOptions o;
      o.skin_shrink = shrink;
      const auto t0 = std::chrono::steady_clock::now();
      const TreeModel m = skeleton::build_tree_model(tree, o);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      Counts c;
      expect_valid_model(tree, m, o, c);
      EXPECT_EQ(m.stats.capped_joints, 0u);
      std::cout << "[ model    ] " << path.substr(path.find_last_of('/') + 1) << " " << tree.name
                << " (skin_shrink " << shrink << "): " << tree.nodes.size() << " nodes; " << c.str() << "; "
                << seconds << " s\n";
      for (const auto& w : m.warnings) std::cout << "[ warning  ] " << w << "\n";
    }
  }
}
}  // namespace

TEST(TreeModelRealData, Walnut) {
  AM_REQUIRE_DATA(path, "mtg/walnut.mtg");
  check_real_file(path);
}

TEST(TreeModelRealData, MappleT) {
  AM_REQUIRE_DATA(path, "mtg/mappleT_F_0.mtg");
  check_real_file(path);
}

TEST(TreeModelRealData, TreeQsmCylinders) {
  AM_REQUIRE_DATA(path, "qsm/aRchi_Tree_1_TreeQSM.txt");
  check_real_file(path);
}
