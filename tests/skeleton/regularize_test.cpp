// Skeleton regularization: each step does what it says, reports it, and leaves a valid tree;
// on real files no branch is left with a zig-zag a tube cannot follow.

#include "arbormesh/skeleton/regularize.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree_builder.h"
#include "arbormesh/skeleton/tree_model.h"
#include "arbormesh/skeleton/validate.h"
#include "lsystem_tree.h"
#include "sketch_tree.h"
#include "test_helpers.h"

using namespace arbormesh;
using skeleton::RegularizeOptions;
using skeleton::RegularizeReport;
using Vec = Eigen::Vector3d;

namespace {

using Sketch = test::SketchTree;

RegularizeOptions all_off() {
  RegularizeOptions o;
  o.merge_fraction = 0.0;
  o.max_bend_deg = 180.0;
  o.max_joint_angle_deg = 180.0;
  o.taper = true;
  o.da_vinci_tolerance = -1.0;
  return o;
}

double turn_deg(const Vec& a, const Vec& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

/// Largest turn at a node with one child.
double max_chain_turn(const skeleton::Tree& t) {
  double worst = 0.0;
  for (const auto& n : t.nodes)
    if (n.parent >= 0 && n.children.size() == 1)
      worst = std::max(worst, turn_deg(n.position - t.nodes[static_cast<std::size_t>(n.parent)].position,
                                       t.nodes[static_cast<std::size_t>(n.children[0])].position - n.position));
  return worst;
}

}  // namespace

TEST(Regularize, AllStepsOffKeepsTheTree) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.2);
  const auto a = s.add(r, {0, 0, 1}, 0.15);
  s.add(a, {0.5, 0, 2}, 0.1);
  s.add(a, {-0.5, 0, 2}, 0.1);
  const auto t = s.build();
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(t, all_off(), &rep);
  ASSERT_EQ(out.nodes.size(), t.nodes.size());
  for (std::size_t i = 0; i < t.nodes.size(); ++i) {
    EXPECT_EQ(out.nodes[i].position, t.nodes[i].position);
    EXPECT_EQ(out.nodes[i].radius, t.nodes[i].radius);
    EXPECT_EQ(out.nodes[i].children, t.nodes[i].children);
  }
  EXPECT_TRUE(rep.lines.empty());
}

TEST(Regularize, ZigZagsAreSmoothedAway) {
  Sketch s;
  long long p = s.add(-1, {0, 0, 0}, 0.05);
  for (int i = 1; i <= 10; ++i) p = s.add(p, {0.02 * (i % 2), 0, 0.3 * i * (i % 3 == 0 ? 0.5 : 1.0)}, 0.05);
  const auto t = s.build();
  ASSERT_GT(max_chain_turn(t), 150.0);
  RegularizeOptions o = all_off();
  o.max_bend_deg = 100.0;
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(t, o, &rep);
  skeleton::check_tree_invariants(out);
  EXPECT_LE(max_chain_turn(out), 100.0);
  EXPECT_GT(rep.smoothed_bends, 0u);
  EXPECT_EQ(out.nodes.size(), t.nodes.size() - rep.smoothed_bends);
  ASSERT_GE(rep.lines.size(), 1u);  // and the warning below when more than a quarter went
  EXPECT_NE(rep.lines[0].find("turned by more than 100"), std::string::npos) << rep.lines[0];
}

// Removing more than a quarter of the nodes is a warning naming the option behind each removal;
// a quarter or less is not.
TEST(Regularize, RemovingMoreThanAQuarterIsAWarningNamingTheOptions) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.2);
  const auto j = s.add(r, {0, 0, 1}, 0.2);
  const auto close = s.add(j, {0, 0, 1.01}, 0.2);  // merged: 0.01 < 0.25 x 0.2
  s.add(s.add(close, {0, 0, 2}, 0.15), {0, 0, 3}, 0.15);
  const auto twig = s.add(j, {0.5, 0, 1.5}, 0.01);
  s.add(s.add(twig, {0.8, 0, 1.8}, 0.01), {1.0, 0.2, 2.0}, 0.008);
  const auto t = s.build();  // 8 nodes
  RegularizeOptions o = all_off();
  o.min_radius = 0.02;
  o.merge_fraction = 0.25;
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(t, o, &rep);
  EXPECT_EQ(out.nodes.size(), 4u);
  ASSERT_FALSE(rep.lines.empty());
  const std::string& w = rep.lines.back();
  EXPECT_EQ(w.rfind("warning: regularization removed 4 of 8 nodes (50%, more than a quarter): ", 0), 0u) << w;
  EXPECT_NE(w.find("3 by --min-radius 0.02"), std::string::npos) << w;
  EXPECT_NE(w.find("1 by --merge-fraction 0.25"), std::string::npos) << w;
  EXPECT_NE(w.find("--no-regularize"), std::string::npos) << w;

  // One of four nodes merged: a quarter, no warning.
  Sketch q;
  const auto a = q.add(q.add(-1, {0, 0, 0}, 0.2), {0, 0, 1}, 0.2);
  q.add(q.add(a, {0, 0, 1.01}, 0.2), {0, 0, 2}, 0.2);
  RegularizeOptions m = all_off();
  m.merge_fraction = 0.25;
  RegularizeReport quarter;
  skeleton::regularize_tree(q.build(), m, &quarter);
  ASSERT_EQ(quarter.lines.size(), 1u);
  EXPECT_EQ(quarter.lines[0].find("warning"), std::string::npos) << quarter.lines[0];
}

TEST(Regularize, ThinTwigsArePrunedWithWhatTheyCarry) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.2);
  const auto j = s.add(r, {0, 0, 1}, 0.2);
  s.add(s.add(j, {0, 0, 2}, 0.15), {0, 0, 3}, 0.15);
  const auto twig = s.add(j, {0.5, 0, 1.5}, 0.01);
  const auto tj = s.add(twig, {0.8, 0, 1.8}, 0.01);
  s.add(tj, {1.0, 0.2, 2.0}, 0.008);
  s.add(tj, {1.0, -0.2, 2.0}, 0.008);
  const auto t = s.build();
  RegularizeOptions o = all_off();
  o.min_radius = 0.02;
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(t, o, &rep);
  skeleton::check_tree_invariants(out);
  EXPECT_EQ(out.nodes.size(), 4u);
  EXPECT_EQ(rep.pruned_twigs, 1u);
  EXPECT_EQ(rep.pruned_twig_nodes, 4u);
  for (const auto& n : out.nodes) EXPECT_GE(n.radius, 0.02);
}

TEST(Regularize, CloseNodesMergeIntoTheirParent) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.2);
  const auto a = s.add(r, {0, 0, 1}, 0.2);
  const auto b = s.add(a, {0, 0, 1.01}, 0.2);  // 0.01 < 0.25 x 0.2
  s.add(b, {0, 0, 2}, 0.2);
  RegularizeOptions o = all_off();
  o.merge_fraction = 0.25;
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(s.build(), o, &rep);
  skeleton::check_tree_invariants(out);
  EXPECT_EQ(out.nodes.size(), 3u);
  EXPECT_EQ(rep.merged_nodes, 1u);
  EXPECT_EQ(out.nodes[2].position, Vec(0, 0, 2));
}

TEST(Regularize, RadiiAreAveragedPerBranchUnlessTapered) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.3);
  const auto a = s.add(r, {0, 0, 1}, 0.2);  // joint: belongs to the trunk's chain
  const auto c1 = s.add(a, {0.5, 0, 2}, 0.12);
  s.add(c1, {0.8, 0, 3}, 0.08);
  s.add(a, {-0.5, 0, 2}, 0.1);
  const auto t = s.build();
  RegularizeOptions o = all_off();
  o.taper = false;
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(t, o, &rep);
  EXPECT_DOUBLE_EQ(out.nodes[0].radius, 0.25);
  EXPECT_DOUBLE_EQ(out.nodes[1].radius, 0.25);
  EXPECT_DOUBLE_EQ(out.nodes[2].radius, 0.1);
  EXPECT_DOUBLE_EQ(out.nodes[3].radius, 0.1);
  EXPECT_DOUBLE_EQ(out.nodes[4].radius, 0.1);
  EXPECT_EQ(rep.averaged_branches, 2u);
  o.taper = true;
  const auto kept = skeleton::regularize_tree(t, o);
  for (std::size_t i = 0; i < t.nodes.size(); ++i) EXPECT_EQ(kept.nodes[i].radius, t.nodes[i].radius);
}

TEST(Regularize, DaVinciScalesChildrenAndNoChildIsThickerThanItsParent) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.1);
  const auto j = s.add(r, {0, 0, 1}, 0.1);
  const auto c1 = s.add(j, {0.5, 0, 2}, 0.1);
  s.add(c1, {0.6, 0, 3}, 0.1);
  s.add(j, {-0.5, 0, 2}, 0.1);
  RegularizeOptions o = all_off();
  o.da_vinci_tolerance = 0.25;
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(s.build(), o, &rep);
  // Two children of the parent's radius: scaled by 1/sqrt(2), and so is what they carry.
  EXPECT_NEAR(out.nodes[2].radius, 0.1 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(out.nodes[3].radius, 0.1 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(out.nodes[4].radius, 0.1 / std::sqrt(2.0), 1e-15);
  EXPECT_EQ(rep.da_vinci_joints, 1u);

  Sketch thick;
  const auto tr = thick.add(-1, {0, 0, 0}, 0.1);
  const auto tj = thick.add(tr, {0, 0, 1}, 0.1);
  thick.add(tj, {0.5, 0, 2}, 0.3);
  thick.add(tj, {-0.5, 0, 2}, 0.01);
  o.da_vinci_tolerance = 100.0;  // only the "never thicker" rule can act
  const auto t2 = skeleton::regularize_tree(thick.build(), o);
  EXPECT_LE(t2.nodes[2].radius, t2.nodes[1].radius);
}

TEST(Regularize, BranchesTurningBackAtAJointArePruned) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.1);
  const auto j = s.add(r, {0, 0, 1}, 0.1);
  s.add(j, {0, 0, 2}, 0.08);
  s.add(j, {0.05, 0, 0.2}, 0.05);  // back down along the trunk: about 176 degrees
  RegularizeOptions o = all_off();
  o.max_joint_angle_deg = 150.0;
  RegularizeReport rep;
  const auto out = skeleton::regularize_tree(s.build(), o, &rep);
  EXPECT_EQ(out.nodes.size(), 3u);
  EXPECT_EQ(rep.pruned_joint_branches, 1u);
}

TEST(Regularize, BadOptionsAreInputErrors) {
  Sketch s;
  s.add(s.add(-1, {0, 0, 0}, 0.1), {0, 0, 1}, 0.1);
  const auto t = s.build();
  RegularizeOptions o;
  o.min_radius = -1;
  EXPECT_THROW(skeleton::regularize_tree(t, o), core::InputError);
  o = {};
  o.max_bend_deg = 0;
  EXPECT_THROW(skeleton::regularize_tree(t, o), core::InputError);
}

TEST(Regularize, DefaultsOnSyntheticTreesGiveValidModels) {
  for (unsigned seed = 0; seed < 10; ++seed) {
    examples::LSystemOptions lo;
    lo.joints = 40;
    lo.seed = seed;
    const auto t = examples::generate_lsystem_tree(lo);
    RegularizeReport rep;
    const auto out = skeleton::regularize_tree(t, {}, &rep);
    skeleton::check_tree_invariants(out);
    EXPECT_LE(max_chain_turn(out), 100.0);
    EXPECT_NO_THROW(skeleton::build_tree_model(out)) << "seed " << seed;
  }
}

TEST(RegularizeRealData, WalnutAndTreeQsmLoseTheirZigZags) {
  for (const char* rel : {"mtg/walnut.mtg", "qsm/aRchi_Tree_1_TreeQSM.txt", "mtg/mappleT_F_0.mtg"}) {
    AM_REQUIRE_DATA(path, rel);
    const auto trees = skeleton::read_trees(path);
    RegularizeReport rep;
    const auto out = skeleton::regularize_tree(trees.at(0), {}, &rep);
    skeleton::check_tree_invariants(out);
    EXPECT_LE(max_chain_turn(out), 100.0) << rel;
    // Regularization removes noise, not the tree.
    EXPECT_GT(out.nodes.size(), trees[0].nodes.size() / 2) << rel;
    std::cout << "[ regularize ] " << rel << ": " << trees[0].nodes.size() << " -> " << out.nodes.size() << " nodes\n";
    for (const auto& line : rep.lines) std::cout << "               " << line << "\n";
    EXPECT_NO_THROW(skeleton::build_tree_model(out)) << rel;
  }
}
