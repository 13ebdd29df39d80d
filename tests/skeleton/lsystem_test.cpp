// Property tests of the L-system tree generator (examples/lsystem_tree.h), and of the skeleton
// writers and readers on its trees: exact joint counts, da Vinci radii, determinism, and
// write -> read round trips through .swc and .mtg.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/validate.h"
#include "lsystem_tree.h"
#include "test_helpers.h"

namespace arbormesh::examples {
namespace {

using skeleton::Node;
using skeleton::Tree;

const int kJointCounts[] = {0, 1, 5, 50, 500};
constexpr unsigned kSeeds = 50;

LSystemOptions options_for(unsigned seed, int joints) {
  LSystemOptions o;
  o.seed = seed;
  o.joints = joints;
  return o;
}

std::size_t count_joints(const Tree& t) {
  return static_cast<std::size_t>(
      std::count_if(t.nodes.begin(), t.nodes.end(), [](const Node& n) { return n.children.size() >= 2; }));
}

double bbox_diagonal(const Tree& t) {
  Eigen::Vector3d lo = t.nodes.front().position, hi = lo;
  for (const Node& n : t.nodes) {
    lo = lo.cwiseMin(n.position);
    hi = hi.cwiseMax(n.position);
  }
  return (hi - lo).norm();
}

/// Compares two trees node by node, walking both from the root. Children are paired by nearest
/// position, since a writer may reorder siblings (MTG writes branches before the successor).
/// Returns "" when they match within `tol` (lengths) and `rtol` (relative, radii).
std::string compare_trees(const Tree& a, const Tree& b, double tol, double rtol) {
  if (a.nodes.size() != b.nodes.size())
    return "node count " + std::to_string(a.nodes.size()) + " vs " + std::to_string(b.nodes.size());
  std::vector<std::pair<int, int>> stack{{a.root, b.root}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const Node& na = a.nodes[static_cast<std::size_t>(i)];
    const Node& nb = b.nodes[static_cast<std::size_t>(j)];
    const double d = (na.position - nb.position).norm();
    if (!(d <= tol))
      return "node " + std::to_string(i) + " moved by " + std::to_string(d) + " (tolerance " + std::to_string(tol) + ")";
    if (!(std::abs(na.radius - nb.radius) <= rtol * na.radius))
      return "node " + std::to_string(i) + " radius " + std::to_string(na.radius) + " became " +
             std::to_string(nb.radius);
    if (na.children.size() != nb.children.size())
      return "node " + std::to_string(i) + " has " + std::to_string(na.children.size()) + " children, read back " +
             std::to_string(nb.children.size());
    std::vector<int> free(nb.children.begin(), nb.children.end());
    for (int ca : na.children) {
      const Eigen::Vector3d& p = a.nodes[static_cast<std::size_t>(ca)].position;
      auto best = std::min_element(free.begin(), free.end(), [&](int x, int y) {
        return (b.nodes[static_cast<std::size_t>(x)].position - p).norm() <
               (b.nodes[static_cast<std::size_t>(y)].position - p).norm();
      });
      stack.emplace_back(ca, *best);
      free.erase(best);
    }
  }
  return {};
}

TEST(LSystemTree, ExactJointsDaVinciAndDeterminism) {
  for (int joints : kJointCounts) {
    for (unsigned seed = 0; seed < kSeeds; ++seed) {
      SCOPED_TRACE("joints " + std::to_string(joints) + " seed " + std::to_string(seed));
      const LSystemOptions o = options_for(seed, joints);
      const Tree t = generate_lsystem_tree(o);
      ASSERT_NO_THROW(skeleton::check_tree_invariants(t));
      ASSERT_EQ(t.root, 0);
      EXPECT_EQ(t.nodes[0].position, Eigen::Vector3d::Zero());
      EXPECT_EQ(t.unit, "m");
      EXPECT_EQ(count_joints(t), static_cast<std::size_t>(joints));
      EXPECT_EQ(skeleton::compute_stats(t).joints, static_cast<std::size_t>(joints));
      ASSERT_GE(t.attribute_index("branch_order"), 0);
      ASSERT_GE(t.attribute_index("axis"), 0);
      for (std::size_t i = 0; i < t.nodes.size(); ++i) {
        const Node& n = t.nodes[i];
        ASSERT_TRUE(n.position.allFinite());
        ASSERT_GT(n.radius, 0.0);
        double sum_sq = 0.0;
        for (int c : n.children) {
          const double rc = t.nodes[static_cast<std::size_t>(c)].radius;
          EXPECT_LE(rc, n.radius) << "child " << c << " of node " << i << " is thicker";
          sum_sq += rc * rc;
        }
        if (n.children.size() >= 2) {
          EXPECT_GE(n.children.size(), static_cast<std::size_t>(o.children_min));
          EXPECT_LE(n.children.size(), static_cast<std::size_t>(o.children_max));
          EXPECT_NEAR(sum_sq, n.radius * n.radius, 1e-9 * n.radius * n.radius) << "da Vinci at node " << i;
        }
      }
      // Determinism: a second run is identical bit for bit.
      const Tree u = generate_lsystem_tree(o);
      ASSERT_EQ(t.nodes.size(), u.nodes.size());
      for (std::size_t i = 0; i < t.nodes.size(); ++i) {
        ASSERT_EQ(t.nodes[i].position, u.nodes[i].position) << "node " << i;
        ASSERT_EQ(t.nodes[i].radius, u.nodes[i].radius) << "node " << i;
        ASSERT_EQ(t.nodes[i].parent, u.nodes[i].parent) << "node " << i;
        ASSERT_EQ(t.nodes[i].children, u.nodes[i].children) << "node " << i;
        ASSERT_EQ(t.nodes[i].attributes, u.nodes[i].attributes) << "node " << i;
      }
    }
  }
}

TEST(LSystemTree, SeedsDiffer) {
  const Tree a = generate_lsystem_tree(options_for(1, 50));
  const Tree b = generate_lsystem_tree(options_for(2, 50));
  EXPECT_TRUE(a.nodes.size() != b.nodes.size() || a.nodes.back().position != b.nodes.back().position);
}

// Pins the generator's random stream: the node and tip counts depend only on the integer and
// [0, 1) draws (children per joint, which internodes are short), not on sin/cos, so they are
// the same with every standard and math library. If this changes, every seed gives another
// tree and the demos and benchmarks silently change with it.
TEST(LSystemTree, StableAcrossPlatforms) {
  const Tree t = generate_lsystem_tree(options_for(7, 50));
  EXPECT_EQ(t.nodes.size(), 494u);
  EXPECT_EQ(skeleton::compute_stats(t).tips, 77u);
}

TEST(LSystemTree, BigTree) {
  LSystemOptions o = options_for(3, 10000);
  o.children_max = 5;
  const Tree t = generate_lsystem_tree(o);
  ASSERT_NO_THROW(skeleton::check_tree_invariants(t));
  EXPECT_EQ(count_joints(t), 10000u);
}

TEST(LSystemTree, ChildrenPerJoint) {
  for (int k = 2; k <= 5; ++k) {
    LSystemOptions o = options_for(11, 40);
    o.children_min = o.children_max = k;
    const Tree t = generate_lsystem_tree(o);
    for (const Node& n : t.nodes) {
      if (n.children.size() >= 2) {
        EXPECT_EQ(n.children.size(), static_cast<std::size_t>(k));
      }
    }
  }
}

// Without random bends the geometry is exact: laterals leave at the branch angle, the apical
// child goes straight on, and a joint's children are the apical one first.
TEST(LSystemTree, BranchAngles) {
  LSystemOptions o = options_for(5, 30);
  o.curvature = 0;
  o.branch_angle_jitter = 0;
  o.branch_angle = 35;
  o.short_internode_fraction = 0;
  const Tree t = generate_lsystem_tree(o);
  const double pi = std::acos(-1.0);
  for (std::size_t i = 0; i < t.nodes.size(); ++i) {
    const Node& n = t.nodes[i];
    if (n.children.size() < 2) continue;
    const Eigen::Vector3d in = (n.position - t.nodes[static_cast<std::size_t>(n.parent)].position).normalized();
    for (std::size_t k = 0; k < n.children.size(); ++k) {
      const Eigen::Vector3d out = (t.nodes[static_cast<std::size_t>(n.children[k])].position - n.position).normalized();
      const double angle = std::acos(std::clamp(in.dot(out), -1.0, 1.0)) * 180.0 / pi;
      EXPECT_NEAR(angle, k == 0 ? 0.0 : 35.0, 1e-6) << "node " << i << " child " << k;
    }
    // The apical child keeps the axis and order; laterals start a new axis one order higher.
    const int order = t.attribute_index("branch_order"), axis = t.attribute_index("axis");
    const Node& apical = t.nodes[static_cast<std::size_t>(n.children[0])];
    EXPECT_EQ(apical.attributes[static_cast<std::size_t>(order)], n.attributes[static_cast<std::size_t>(order)]);
    EXPECT_EQ(apical.attributes[static_cast<std::size_t>(axis)], n.attributes[static_cast<std::size_t>(axis)]);
    const Node& lateral = t.nodes[static_cast<std::size_t>(n.children[1])];
    EXPECT_EQ(std::stoi(lateral.attributes[static_cast<std::size_t>(order)]),
              std::stoi(n.attributes[static_cast<std::size_t>(order)]) + 1);
    EXPECT_GE(apical.radius, lateral.radius) << "apical dominance at node " << i;
  }
}

// Every internode between two joints is short when asked for, none when not.
TEST(LSystemTree, ShortInternodes) {
  auto short_ones = [](const Tree& t, double factor) {
    int n_short = 0, n_between = 0;
    for (std::size_t i = 0; i < t.nodes.size(); ++i) {
      const Node& n = t.nodes[i];
      if (n.children.size() < 2 || n.parent < 0) continue;
      const Node& p = t.nodes[static_cast<std::size_t>(n.parent)];
      if (p.children.size() < 2) continue;  // a curved internode with intermediate nodes
      ++n_between;
      n_short += std::abs((n.position - p.position).norm() - factor * n.radius) < 1e-9;
    }
    return std::make_pair(n_short, n_between);
  };
  LSystemOptions o = options_for(9, 200);
  o.short_internode_fraction = 1.0;
  const auto [all_short, between] = short_ones(generate_lsystem_tree(o), o.short_internode_factor);
  EXPECT_GT(between, 100);
  EXPECT_EQ(all_short, between);
  o.short_internode_fraction = 0.0;
  EXPECT_EQ(short_ones(generate_lsystem_tree(o), o.short_internode_factor).second, 0);
  o.short_internode_fraction = 0.3;
  const auto [some, of] = short_ones(generate_lsystem_tree(o), o.short_internode_factor);
  EXPECT_GT(some, 0);
  EXPECT_EQ(some, of);  // the only joint-to-joint internodes without intermediate nodes
}

TEST(LSystemTree, Gravitropism) {
  auto mean_tip_z = [](const Tree& t) {
    double z = 0;
    int n = 0;
    for (const Node& node : t.nodes)
      if (node.children.empty()) z += node.position.z(), ++n;
    return z / n;
  };
  LSystemOptions o = options_for(4, 100);
  o.gravitropism = 0.3;
  const double up = mean_tip_z(generate_lsystem_tree(o));
  o.gravitropism = -0.3;
  const double down = mean_tip_z(generate_lsystem_tree(o));
  EXPECT_GT(up, down);
}

TEST(LSystemTree, RejectsBadOptions) {
  auto bad = [](auto change) {
    LSystemOptions o;
    change(o);
    EXPECT_THROW(generate_lsystem_tree(o), core::InputError);
  };
  bad([](LSystemOptions& o) { o.joints = -1; });
  bad([](LSystemOptions& o) { o.joints = 100001; });
  bad([](LSystemOptions& o) { o.children_min = 1; });
  bad([](LSystemOptions& o) { o.children_max = 6; });
  bad([](LSystemOptions& o) { o.children_min = 4, o.children_max = 3; });
  bad([](LSystemOptions& o) { o.trunk_radius = 0; });
  bad([](LSystemOptions& o) { o.trunk_length = -1; });
  bad([](LSystemOptions& o) { o.internode_length = std::numeric_limits<double>::infinity(); });
  bad([](LSystemOptions& o) { o.curvature = std::nan(""); });
  bad([](LSystemOptions& o) { o.apical_dominance = 1.0; });
  bad([](LSystemOptions& o) { o.short_internode_fraction = 1.5; });
  bad([](LSystemOptions& o) { o.nodes_per_internode = -1; });
  bad([](LSystemOptions& o) { o.unit = "parsec"; });
}

/// Writes every generated tree to `ext` and reads it back.
void round_trip(const std::string& ext) {
  const auto dir = test::scratch_dir("lsystem_round_trip");
  for (int joints : kJointCounts) {
    for (unsigned seed = 0; seed < kSeeds; ++seed) {
      SCOPED_TRACE("joints " + std::to_string(joints) + " seed " + std::to_string(seed) + " " + ext);
      const Tree t = generate_lsystem_tree(options_for(seed, joints));
      const std::string path = (dir / ("tree_" + std::to_string(joints) + "_" + std::to_string(seed) + ext)).string();
      std::vector<std::string> written;
      ASSERT_NO_THROW(written = skeleton::write_trees(path, {t}));
      ASSERT_EQ(written.size(), 1u);
      std::vector<Tree> back;
      ASSERT_NO_THROW(back = skeleton::read_trees(written.front())) << written.front();
      ASSERT_EQ(back.size(), 1u);
      // Positions to a millionth of the tree's size; radii to 1e-6 relative.
      const std::string diff = compare_trees(t, back.front(), 1e-6 * std::max(1.0, bbox_diagonal(t)), 1e-6);
      ASSERT_TRUE(diff.empty()) << diff << " (file kept: " << written.front() << ")";
      std::filesystem::remove(written.front());
    }
  }
}

TEST(LSystemTree, RoundTripSwc) { round_trip(".swc"); }
TEST(LSystemTree, RoundTripMtg) { round_trip(".mtg"); }

}  // namespace
}  // namespace arbormesh::examples
