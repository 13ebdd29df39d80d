#include "arbormesh/skeleton/tree_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/validate.h"

using namespace arbormesh;
using skeleton::NodeRecord;
using skeleton::TreeBuilder;

namespace {
NodeRecord rec(long long id, long long parent, double z, double r = 1.0, long line = 0) {
  NodeRecord n;
  n.id = id;
  n.has_parent = parent >= 0;
  n.parent_id = parent;
  n.position = {0, 0, z};
  n.radius = r;
  n.source.line = line ? line : id + 1;
  return n;
}
std::string build_error(std::vector<NodeRecord> records) {
  TreeBuilder b("t.swc", "", {});
  for (auto& r : records) b.add(r);
  try {
    b.build();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TreeBuilder, BuildsChildrenInRecordOrder) {
  TreeBuilder b("t.swc", "m", {"a"});
  b.add(rec(10, -1, 0));
  b.add(rec(11, 10, 1));
  b.add(rec(12, 10, 2));
  b.add(rec(13, 11, 3));
  auto trees = b.build();
  ASSERT_EQ(trees.size(), 1u);
  const auto& t = trees[0];
  EXPECT_EQ(t.root, 0);
  EXPECT_EQ(t.unit, "m");
  ASSERT_EQ(t.nodes[0].children.size(), 2u);
  EXPECT_EQ(t.nodes[0].children[0], 1);
  EXPECT_EQ(t.nodes[0].children[1], 2);
  EXPECT_EQ(t.nodes[3].parent, 1);
  EXPECT_EQ(t.nodes[3].attributes.size(), 1u);
  EXPECT_NO_THROW(skeleton::check_tree_invariants(t));
}

TEST(TreeBuilder, ParentMayComeAfterChild) {
  TreeBuilder b("t.swc", "", {});
  b.add(rec(2, 1, 1));
  b.add(rec(1, -1, 0));
  auto trees = b.build();
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].root, 1);
  EXPECT_NO_THROW(skeleton::check_tree_invariants(trees[0]));
}

TEST(TreeBuilder, SeveralRootsGiveSeveralTrees) {
  TreeBuilder b("t.swc", "", {});
  b.add(rec(1, -1, 0));
  b.add(rec(2, -1, 5));
  b.add(rec(3, 2, 6));
  b.add(rec(4, 1, 1));
  auto trees = b.build();
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees[0].nodes.size(), 2u);
  EXPECT_EQ(trees[1].nodes.size(), 2u);
  EXPECT_DOUBLE_EQ(trees[1].nodes[trees[1].root].position.z(), 5.0);
}

TEST(TreeBuilder, RejectsBadRecordsWithFileAndLine) {
  EXPECT_EQ(build_error({rec(1, -1, 0), rec(1, -1, 1, 1.0, 7)}), "t.swc:7: duplicate id 1 (first defined on line 2)");
  EXPECT_EQ(build_error({rec(1, -1, 0), rec(2, 5, 1, 1.0, 3)}), "t.swc:3: node 2: parent 5 does not exist");
  EXPECT_EQ(build_error({rec(1, -1, 0), rec(2, 3, 1), rec(3, 2, 2)}).find("parent cycle") != std::string::npos, true);
  EXPECT_EQ(build_error({rec(1, 1, 0, 1.0, 4)}), "t.swc:4: node 1 is its own parent");
  EXPECT_NE(build_error({rec(1, -1, 0, -2.0, 9)}).find("t.swc:9: node 1: radius must be a positive number, found -2"),
            std::string::npos);
  EXPECT_NE(build_error({rec(1, -1, 0, 0.0)}).find("radius must be a positive"), std::string::npos);
  EXPECT_NE(build_error({rec(1, -1, std::nan(""), 1.0, 5)}).find("t.swc:5: node 1: coordinate is not a finite"),
            std::string::npos);
  EXPECT_NE(build_error({rec(1, -1, 0, std::numeric_limits<double>::infinity())}).find("radius"), std::string::npos);
  EXPECT_EQ(build_error({}), "t.swc: no nodes found");
}

TEST(TreeBuilder, LongChainsDoNotRecurse) {
  TreeBuilder b("t.swc", "", {});
  const int n = 200000;
  for (int i = 0; i < n; ++i) b.add(rec(i, i - 1, i));
  auto trees = b.build();
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].nodes.size(), static_cast<std::size_t>(n));
  EXPECT_NO_THROW(skeleton::check_tree_invariants(trees[0]));
}

TEST(Validate, MergesCoincidentConsecutiveNodesWithAWarning) {
  TreeBuilder b("t.swc", "", {});
  b.add(rec(1, -1, 0));
  b.add(rec(2, 1, 1));
  b.add(rec(3, 2, 1));  // same position as 2
  b.add(rec(4, 3, 1));  // and again
  b.add(rec(5, 3, 2));
  b.add(rec(6, 4, 3));
  auto trees = b.build();
  auto& t = trees[0];
  EXPECT_EQ(skeleton::merge_coincident_nodes(t), 2u);
  EXPECT_EQ(t.nodes.size(), 4u);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("merged 2 node(s)"), std::string::npos);
  EXPECT_NO_THROW(skeleton::check_tree_invariants(t));
  // Node 2 (index 1) now carries both children 5 and 6.
  EXPECT_EQ(t.nodes[1].children.size(), 2u);
  EXPECT_EQ(skeleton::merge_coincident_nodes(t), 0u);
}
