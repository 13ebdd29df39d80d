// The skeleton's union volume: exact on a straight trunk (two capsules sharing an end ball),
// never above the sum of the shapes, deterministic.

#include "arbormesh/skeleton/union_volume.h"

#include <gtest/gtest.h>

#include <cmath>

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
