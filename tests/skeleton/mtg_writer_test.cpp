// MTG writer: what it writes, and that read_mtg reads it back to the same tree.

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree_builder.h"
#include "arbormesh/skeleton/validate.h"
#include "test_helpers.h"
#include "text_file.h"

namespace arbormesh::skeleton {
namespace {

ReadOptions no_merge() {
  ReadOptions o;
  o.merge_coincident = false;
  return o;
}

std::string write(const Tree& tree) {
  std::ostringstream out;
  write_mtg(out, tree);
  return out.str();
}

Tree read_back(const std::string& text) {
  auto trees = read_mtg(text, "written.mtg", no_merge());
  EXPECT_EQ(trees.size(), 1u);
  if (trees.empty()) return {};
  check_tree_invariants(trees[0]);
  return trees[0];
}

// Builds a tree from (parent, x, y, z, radius) rows; row i is node i.
struct Row {
  int parent;
  double x, y, z, r;
};
Tree build(const std::vector<Row>& rows, const std::string& unit = "cm") {
  TreeBuilder b("built", unit, {});
  for (std::size_t i = 0; i < rows.size(); ++i) {
    NodeRecord r;
    r.id = static_cast<long long>(i);
    r.parent_id = rows[i].parent;
    r.has_parent = rows[i].parent >= 0;
    r.position = {rows[i].x, rows[i].y, rows[i].z};
    r.radius = rows[i].r;
    b.add(r);
  }
  auto trees = b.build();
  EXPECT_EQ(trees.size(), 1u);
  return trees.at(0);
}

// The writer labels node k `N<k+1>`: read-back nodes map to the original ones by label, and
// must have the same parent, bit-identical positions and radii.
void expect_round_trip(const Tree& original, const Tree& back) {
  ASSERT_EQ(back.size(), original.size());
  std::vector<int> original_of(back.size(), -1);
  for (std::size_t j = 0; j < back.size(); ++j) {
    const std::string& label = back.nodes[j].source.label;
    ASSERT_EQ(label[0], 'N');
    original_of[j] = std::stoi(label.substr(1)) - 1;
  }
  std::vector<int> sorted = original_of;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], static_cast<int>(k));
  EXPECT_EQ(original_of[static_cast<std::size_t>(back.root)], original.root);
  for (std::size_t j = 0; j < back.size(); ++j) {
    const Node& b = back.nodes[j];
    const Node& a = original.nodes[static_cast<std::size_t>(original_of[j])];
    EXPECT_EQ(b.position.x(), a.position.x());
    EXPECT_EQ(b.position.y(), a.position.y());
    EXPECT_EQ(b.position.z(), a.position.z());
    EXPECT_EQ(b.radius, a.radius);
    EXPECT_EQ(b.parent < 0 ? -1 : original_of[static_cast<std::size_t>(b.parent)], a.parent);
  }
}

// The deepest indentation of the code lines.
std::size_t max_indentation(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  bool code = false;
  std::size_t deepest = 0;
  while (std::getline(in, line)) {
    if (line.rfind("ENTITY-CODE", 0) == 0) {
      code = true;
      continue;
    }
    if (!code) continue;
    deepest = std::max(deepest, line.find_first_not_of('\t'));
  }
  return deepest;
}

TEST(MtgWriter, WritesASingleScaleMtgWithItsUnit) {
  const Tree t = build({{-1, 0, 0, 0, 1}, {0, 0, 0, 1, 0.5}, {0, 1, 0, 1, 0.25}});
  const std::string text = write(t);
  EXPECT_EQ(text.rfind("# unit: cm\n", 0), 0u) << text;
  EXPECT_NE(text.find("CODE:\tFORM-A\n"), std::string::npos);
  EXPECT_NE(text.find("$\t0\tFREE\tFREE\tIMPLICIT\nN\t1\tFREE\tFREE\tEXPLICIT\n"), std::string::npos);
  EXPECT_NE(text.find("XX\tREAL\nYY\tREAL\nZZ\tREAL\nradius\tREAL\n"), std::string::npos);
  // Node 1 (a leaf, tie) continues the axis; node 2 is a branch one tab deeper.
  EXPECT_NE(text.find("ENTITY-CODE\t\tXX\tYY\tZZ\tradius\n/N1\t\t0\t0\t0\t1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\t+N2\t0\t0\t1\t0.5\n^<N3\t\t1\t0\t1\t0.25\n"), std::string::npos) << text;
  const Tree back = read_back(text);
  EXPECT_EQ(back.unit, "cm");
  expect_round_trip(t, back);
  // The children keep their order when nesting does not need another one.
  EXPECT_EQ(back.nodes[static_cast<std::size_t>(back.root)].children.size(), 2u);
  EXPECT_EQ(back.nodes[static_cast<std::size_t>(back.nodes[static_cast<std::size_t>(back.root)].children[0])]
                .source.label,
            "N2");
}

TEST(MtgWriter, UndeclaredUnitStaysUndeclared) {
  const Tree t = build({{-1, 0, 0, 0, 1}, {0, 0, 0, 1, 1}}, "");
  const std::string text = write(t);
  EXPECT_EQ(text.rfind("# unit undeclared\n", 0), 0u);
  EXPECT_EQ(read_back(text).unit, "");
}

TEST(MtgWriter, HandBuiltTreeRoundTripsToFullPrecision) {
  // Branches on branches, several children, values that need all 17 digits.
  const Tree t = build({{-1, 0.1, 0.2, 0.3, 1.0 / 3},
                        {0, 0.1, 0.2, 1.3, 0.3},
                        {1, 1e-300, -2.5e17, 2.3, 0.2},
                        {1, -0.7, 0.2, 2.0000000000000004, 0.1},
                        {3, -1.7, 0.2, 2.5, 0.05},
                        {3, -0.7, 1.2, 2.5, 0.05},
                        {2, 0.1, 0.2, 3.3, 0.15},
                        {1, 0.6, 0.6, 2.1, 0.11},
                        {7, 0.9, 0.9, 2.4, 0.07}});
  expect_round_trip(t, read_back(write(t)));
}

TEST(MtgWriter, LongAxesStayAtOneDepth) {
  // 20000 successive nodes with a short branch every 100: only branches indent.
  std::vector<Row> rows{{-1, 0, 0, 0, 2}};
  int axis = 0;
  for (int i = 1; i < 20000; ++i) {
    rows.push_back({axis, 0, 0, static_cast<double>(i), 1});
    axis = static_cast<int>(rows.size()) - 1;
    if (i % 100 == 0) rows.push_back({axis, 1, 0, static_cast<double>(i), 0.5});
  }
  const Tree t = build(rows);
  const std::string text = write(t);
  EXPECT_LE(max_indentation(text), 1u);
  expect_round_trip(t, read_back(text));
}

TEST(MtgWriter, NestingDepthGrowsOnlyLogarithmically) {
  // A complete binary tree of 8191 nodes needs 12 levels at most.
  std::vector<Row> rows;
  for (int i = 0; i < 8191; ++i)
    rows.push_back({i == 0 ? -1 : (i - 1) / 2, static_cast<double>(i % 7), static_cast<double>(i % 13),
                    static_cast<double>(i), 1});
  const Tree t = build(rows);
  const std::string text = write(t);
  EXPECT_LE(max_indentation(text), 12u);
  expect_round_trip(t, read_back(text));
}

TEST(MtgWriter, WalnutRoundTrips) {
  AM_REQUIRE_DATA(path, "mtg/walnut.mtg");
  const auto trees = read_mtg(detail::read_text_file(path), path, no_merge());
  ASSERT_EQ(trees.size(), 1u);
  const std::string text = write(trees[0]);
  const Tree back = read_back(text);
  EXPECT_EQ(back.size(), 6427u);
  expect_round_trip(trees[0], back);
}

}  // namespace
}  // namespace arbormesh::skeleton
