// Branch collisions: crossing branches are found, pruned (the thinner one) or reported; clean
// trees have none; real files are left without any.

#include "arbormesh/skeleton/collisions.h"

#include <gtest/gtest.h>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/regularize.h"
#include "arbormesh/skeleton/tree_builder.h"
#include "arbormesh/skeleton/validate.h"
#include "lsystem_tree.h"
#include "sketch_tree.h"
#include "test_helpers.h"

using namespace arbormesh;
using Vec = Eigen::Vector3d;

namespace {

using Sketch = test::SketchTree;

/// A trunk with joints at z = 1 and z = 4, far enough apart not to merge; the lower one's
/// branch rises across the upper one's, which falls: they cross near (1.75, 0, 2.7).
skeleton::Tree crossing_tree() {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.2);
  const auto j1 = s.add(r, {0, 0, 1}, 0.2);
  const auto j2 = s.add(s.add(j1, {0, 0, 2.5}, 0.18), {0, 0, 4}, 0.18);
  s.add(s.add(j2, {0, 0, 5}, 0.15), {0, 0, 6}, 0.15);
  s.add(s.add(j1, {1.0, 0, 1.6}, 0.08), {3.0, 0, 4.5}, 0.08);  // rising, thicker
  s.add(s.add(j2, {1.0, 0, 3.7}, 0.05), {3.0, 0, 1.0}, 0.05);  // falling, thinner
  return s.build();
}

}  // namespace

TEST(Collisions, CrossingBranchesAreFoundAndTheThinnerIsPruned) {
  skeleton::Tree tree = crossing_tree();
  skeleton::TreeModel model = skeleton::build_tree_model(tree);
  const auto found = skeleton::find_collisions(model);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_GE(found[0].other_branch, 0);
  EXPECT_NEAR(found[0].point.z(), 2.7, 0.3);
  skeleton::CollisionReport rep;
  skeleton::resolve_collisions(tree, model, {}, skeleton::CollisionPolicy::prune, &rep);
  skeleton::check_tree_invariants(tree);
  EXPECT_EQ(rep.pruned_branches, 1u);
  EXPECT_EQ(rep.pruned_nodes, 2u);
  EXPECT_TRUE(skeleton::find_collisions(model).empty());
  // The thick rising branch survives, the thin falling one is gone.
  bool thick = false, thin = false;
  for (const auto& n : tree.nodes) {
    thick |= n.position == Vec(3.0, 0, 4.5);
    thin |= n.position == Vec(3.0, 0, 1.0);
  }
  EXPECT_TRUE(thick);
  EXPECT_FALSE(thin);
}

TEST(Collisions, FailPolicyNamesBothBranches) {
  skeleton::Tree tree = crossing_tree();
  skeleton::TreeModel model = skeleton::build_tree_model(tree);
  try {
    skeleton::resolve_collisions(tree, model, {}, skeleton::CollisionPolicy::fail);
    FAIL() << "expected a MeshingError";
  } catch (const core::MeshingError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("passes through branch"), std::string::npos) << w;
    EXPECT_NE(w.find("skeleton nodes"), std::string::npos) << w;
  }
}

TEST(Collisions, CleanTreesHaveNone) {
  Sketch s;
  const auto r = s.add(-1, {0, 0, 0}, 0.2);
  const auto j = s.add(r, {0, 0, 1}, 0.2);
  s.add(s.add(j, {0.7, 0, 1.7}, 0.12), {1.4, 0, 2.6}, 0.1);
  s.add(s.add(j, {-0.7, 0, 1.7}, 0.12), {-1.4, 0, 2.6}, 0.1);
  EXPECT_TRUE(skeleton::find_collisions(skeleton::build_tree_model(s.build())).empty());
}

TEST(CollisionsRealData, PruningLeavesRealTreesWithoutCollisions) {
  for (const char* rel : {"mtg/walnut.mtg", "qsm/aRchi_Tree_1_TreeQSM.txt", "mtg/mappleT_F_0.mtg"}) {
    AM_REQUIRE_DATA(path, rel);
    skeleton::Tree tree = skeleton::regularize_tree(skeleton::read_trees(path).at(0), {});
    skeleton::TreeModel model = skeleton::build_tree_model(tree);
    const std::size_t before = skeleton::find_collisions(model).size();
    skeleton::CollisionReport rep;
    skeleton::resolve_collisions(tree, model, {}, skeleton::CollisionPolicy::prune, &rep);
    skeleton::check_tree_invariants(tree);
    EXPECT_TRUE(skeleton::find_collisions(model).empty()) << rel;
    std::cout << "[ collisions ] " << rel << ": " << before << " found, " << rep.pruned_branches << " branches ("
              << rep.pruned_nodes << " nodes) pruned, " << tree.nodes.size() << " nodes left\n";
  }
}

// Two branches of one joint: a twig leaving beside a limb and crossing it further out (walnut
// has two such pairs; their tubes cross) collides; siblings that only meet at their joint, even
// at a narrow angle, do not.
TEST(Collisions, SiblingsCrossingAwayFromTheirJointCollide) {
  auto fork = [](const Vec& twig_end) {
    Sketch s;
    const auto r = s.add(-1, {0, 0, 0}, 0.2);
    const auto j = s.add(r, {0, 0, 1}, 0.2);
    s.add(s.add(j, {0.5, 0, 3.0}, 0.15), {1.0, 0, 5.0}, 0.15);  // the limb
    s.add(s.add(j, {-0.4, 0, 2.5}, 0.04), twig_end, 0.04);      // the twig, thinner
    return s.build();
  };
  // The twig turns across the limb at z ~ 4, far from the joint (3 units, 20 radius sums).
  skeleton::Tree crossing = fork({1.6, 0, 4.2});
  skeleton::TreeModel model = skeleton::build_tree_model(crossing);
  const auto found = skeleton::find_collisions(model);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_GE(found[0].other_branch, 0);
  EXPECT_GT(found[0].point.z(), 3.0);
  skeleton::CollisionReport rep;
  skeleton::resolve_collisions(crossing, model, {}, skeleton::CollisionPolicy::prune, &rep);
  EXPECT_EQ(rep.pruned_branches, 1u);
  bool limb = false;
  for (const auto& n : crossing.nodes) limb |= n.position == Vec(1.0, 0, 5.0);
  EXPECT_TRUE(limb);
  // The same twig diverging instead: no collision, though it starts beside the limb.
  EXPECT_TRUE(skeleton::find_collisions(skeleton::build_tree_model(fork({-1.2, 0, 4.0}))).empty());
}
