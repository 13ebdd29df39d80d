// The skeleton's union volume: exact on a straight trunk (two capsules sharing an end ball),
// never above the sum of the shapes, deterministic.

#include "arbormesh/skeleton/union_volume.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <vector>

#include "lsystem_tree.h"
#include "sketch_tree.h"

using namespace arbormesh;

using test::chain_tree;

TEST(UnionVolume, StraightTrunkIsOneCapsule) {
  const double r = 0.15, len = 5.0;
  const auto model = skeleton::build_tree_model(chain_tree({{0, 0, 0}, {0, 0, 2.5}, {0, 0, 5}}, r));
  const auto v = skeleton::skeleton_union_volume(model, 4000);
  const double exact = M_PI * r * r * len + 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(v.volume, exact, 4.0 * v.std_error + 1e-3 * exact);
  EXPECT_GT(v.sum, v.volume);  // the middle ball is counted twice in the sum
  EXPECT_LT(v.std_error, 0.01 * exact);
}

TEST(UnionVolume, SyntheticTreesAreBoundedAndDeterministic) {
  for (unsigned seed = 0; seed < 3; ++seed) {
    examples::LSystemOptions o;
    o.joints = 20;
    o.seed = seed;
    const auto model = skeleton::build_tree_model(examples::generate_lsystem_tree(o));
    const auto a = skeleton::skeleton_union_volume(model);
    const auto b = skeleton::skeleton_union_volume(model);
    EXPECT_EQ(a.volume, b.volume);
    EXPECT_LE(a.volume, a.sum);
    EXPECT_GT(a.volume, 0.3 * a.sum);
  }
}

TEST(UnionVolume, SmallBallsInsideAThickCapsuleAddNothingOnAnyNumberOfThreads) {
  // One capsule 50 times wider than the balls inside it: the balls sit in the finest grid
  // level, the capsule several levels up; every sample of a ball must find the capsule.
  skeleton::TreeModel model;
  skeleton::ModelBranch trunk;
  const double r = 1.0, len = 20.0;
  trunk.path = {{0, 0, 0}, {0, 0, len}};
  trunk.path_radius = {r, r};
  model.branches.push_back(trunk);
  skeleton::ModelJoint joint;
  for (int i = 0; i < 200; ++i) {
    const double t = 0.1 + 0.8 * i / 199.0;
    joint.balls.push_back(skeleton::Ball{{0.5 * std::cos(7.0 * i), 0.5 * std::sin(7.0 * i), t * len}, 0.02, false, 0});
  }
  model.joints.push_back(joint);
  const double capsule = M_PI * r * r * len + 4.0 / 3.0 * M_PI * r * r * r;
  const auto all = skeleton::skeleton_union_volume(model, 512);
  EXPECT_NEAR(all.volume, capsule, 4.0 * all.std_error + 1e-3 * capsule);
  EXPECT_GT(all.sum, capsule);
  // The balls own none of their samples: the estimate is the capsule's alone, exactly.
  skeleton::TreeModel alone = model;
  alone.joints.clear();
  EXPECT_EQ(all.volume, skeleton::skeleton_union_volume(alone, 512).volume);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  EXPECT_EQ(all.volume, skeleton::skeleton_union_volume(model, 512).volume);
}

TEST(UnionVolume, TwoOverlappingBallsMatchTheLensFormula) {
  // Two unit balls d apart: 2 x (4/3 pi) minus the lens pi (4 + d)(2 - d)^2 / 12.
  const double d = 1.2;
  const std::vector<skeleton::Ball> balls{{{0, 0, 0}, 1.0, true, 0}, {{d, 0, 0}, 1.0, false, -1}};
  const auto v = skeleton::balls_union_volume(balls, 20000);
  const double exact = 8.0 / 3.0 * M_PI - M_PI * (4.0 + d) * (2.0 - d) * (2.0 - d) / 12.0;
  EXPECT_NEAR(v.volume, exact, 4.0 * v.std_error);
  EXPECT_NEAR(v.sum, 8.0 / 3.0 * M_PI, 1e-12);
  EXPECT_LT(v.std_error, 0.01 * exact);
}
