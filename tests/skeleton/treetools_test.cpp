// raycloudtools/treetools tree files: reader, writer, and write_trees() for .txt/.csv.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "checks.h"
#include "test_helpers.h"
#include "text_file.h"

namespace arbormesh::skeleton {
namespace {

using arbormesh::test::input_error;

namespace fs = std::filesystem;


std::vector<Tree> tt(const std::string& text) { return read_treetools(text, "t.txt", ReadOptions{}); }


const char* const kHeader = "# Tree file\nx,y,z,radius,parent_id\n";


// Same topology (in preorder), bit-identical positions and radii, same attribute values.
void expect_same_tree(const Tree& a, const Tree& b, bool attributes = false) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  const auto oa = preorder(a), ob = preorder(b);
  ASSERT_EQ(oa.size(), a.nodes.size());
  ASSERT_EQ(ob.size(), b.nodes.size());
  std::vector<int> ra(a.nodes.size()), rb(b.nodes.size());
  for (std::size_t k = 0; k < oa.size(); ++k) {
    ra[static_cast<std::size_t>(oa[k])] = static_cast<int>(k);
    rb[static_cast<std::size_t>(ob[k])] = static_cast<int>(k);
  }
  if (attributes) {
    ASSERT_EQ(a.attribute_names, b.attribute_names);
  }
  for (std::size_t k = 0; k < oa.size(); ++k) {
    const Node& na = a.nodes[static_cast<std::size_t>(oa[k])];
    const Node& nb = b.nodes[static_cast<std::size_t>(ob[k])];
    ASSERT_EQ(na.position, nb.position) << "node " << k;
    ASSERT_EQ(na.radius, nb.radius) << "node " << k;
    ASSERT_EQ(na.parent < 0 ? -1 : ra[static_cast<std::size_t>(na.parent)],
              nb.parent < 0 ? -1 : rb[static_cast<std::size_t>(nb.parent)])
        << "node " << k;
    if (attributes) {
      ASSERT_EQ(na.attributes, nb.attributes) << "node " << k;
    }
  }
}

TEST(TreetoolsRead, RealTreeFile) {
  AM_REQUIRE_DATA(path, "treetools/tree.txt");
  const auto trees = read_treetools(detail::read_text_file(path), path, ReadOptions{});
  std::size_t segments = 0;
  for (const Tree& t : trees) segments += t.size();
  EXPECT_EQ(segments, 18309u);
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.root, 0);
  EXPECT_EQ(t.nodes[0].position, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(t.nodes[0].radius, 0.6724);
  EXPECT_EQ(t.nodes[1].parent, 0);
  EXPECT_EQ(t.nodes[1].position, Eigen::Vector3d(0, 0, 12.7282));
  EXPECT_EQ(t.nodes[1].source.line, 3);
  EXPECT_EQ(t.unit, "");
  EXPECT_TRUE(t.attribute_names.empty());
  const TreeStats s = compute_stats(t);
  EXPECT_NEAR(s.height, 60.147, 1e-3);  // "60 m tall" per the data README
  EXPECT_EQ(s.tips, 6688u);
}

TEST(TreetoolsRead, ForestTrunksFileIsRejectedWithAReason) {
  AM_REQUIRE_DATA(path, "treetools/forest_trunks.txt");
  const std::string e =
      input_error([&] { read_treetools(detail::read_text_file(path), path, ReadOptions{}); });
  EXPECT_CONTAINS(e, path + ":2: trunks-only tree file");
  EXPECT_CONTAINS(e, "has no parent_id");
  EXPECT_CONTAINS(e, "each of its 20 line(s) holds one trunk position and radius");
  EXPECT_CONTAINS(e, "no branch structure");
}

TEST(TreetoolsRead, InlineTrunksFileIsRejected) {
  const std::string e = input_error([] { tt("# trunks\nx,y,z,radius\n0,0,0,0.2\n1,0,0,0.4\n"); });
  EXPECT_CONTAINS(e, "t.txt:2: trunks-only tree file");
  EXPECT_CONTAINS(e, "each of its 2 line(s)");
}

TEST(TreetoolsRead, ExtraColumnsBecomeAttributes) {
  const auto trees = tt("# t\nx,y,z,radius,parent_id,red,green\n0,0,0,1,-1,255,0, 0,0,1,0.5,0,128,7\n");
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.attribute_names, (std::vector<std::string>{"red", "green"}));
  EXPECT_EQ(t.attribute(0, "red"), "255");
  EXPECT_EQ(t.attribute(1, "red"), "128");
  EXPECT_EQ(t.attribute(1, "green"), "7");
  EXPECT_EQ(t.nodes[1].radius, 0.5);
}

TEST(TreetoolsRead, PerTreeAttributesBeforeTheSegments) {
  const auto trees = tt(
      "# Tree file. Optional per-tree attributes (e.g. 'height,crown_radius, ') followed by 'x,y,z,radius'\n"
      "height,crown_radius, x,y,z,radius,parent_id,radius_ratio\n"
      "12.5,3, 0,0,0,1,-1,1, 0,0,1,0.5,0,0.5\n"
      "8,2, 5,0,0,1,-1,1, 5,0,1,0.5,0,0.5, 5,1,1,0.25,1,0.25\n");
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees[0].name, "tree 0");
  EXPECT_EQ(trees[1].name, "tree 1");
  EXPECT_EQ(trees[0].attribute_names, (std::vector<std::string>{"radius_ratio", "height", "crown_radius"}));
  EXPECT_EQ(trees[0].attribute(0, "height"), "12.5");
  EXPECT_EQ(trees[0].attribute(1, "height"), "");  // per-tree values sit on the root only
  EXPECT_EQ(trees[1].attribute(0, "crown_radius"), "2");
  EXPECT_EQ(trees[1].size(), 3u);
  EXPECT_EQ(trees[1].attribute(2, "radius_ratio"), "0.25");
  EXPECT_EQ(trees[1].nodes[2].position, Eigen::Vector3d(5, 1, 1));
}

TEST(TreetoolsRead, TwoSectionHeaderOfRaycloudtools) {
  // raycloudtools writes the root segment's fields, then a space, then the other segments'.
  const auto trees =
      tt("# Tree file\nx,y,z,radius,height x,y,z,radius,parent_id,volume\n0,0,0,1,12, 0,0,1,0.5,0,3, "
         "0,0,2,0.25,1,1\n");
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.root, 0);
  EXPECT_EQ(t.nodes[2].parent, 1);
  EXPECT_EQ(t.attribute(0, "height"), "12");
  EXPECT_EQ(t.attribute(0, "volume"), "");
  EXPECT_EQ(t.attribute(2, "volume"), "1");
}

TEST(TreetoolsRead, UnitCommentAndTrailingComma) {
  const auto trees = tt("# Tree file\n# unit: cm\nx,y,z,radius,parent_id\n0,0,0,1,-1, 0,0,1,0.5,0,\n");
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].unit, "cm");
  EXPECT_EQ(trees[0].size(), 2u);
}

TEST(TreetoolsRead, SingleSegmentTreeIsKeptWithAWarning) {
  const auto trees = tt(std::string(kHeader) + "0,0,0,1,-1\n");
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].size(), 1u);
  ASSERT_EQ(trees[0].warnings.size(), 1u);
  EXPECT_CONTAINS(trees[0].warnings[0], "single segment");
}

TEST(TreetoolsErrors, WrongValueCount) {
  const std::string e = input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5\n"); });
  EXPECT_CONTAINS(e,
                  "t.txt:3: found 9 comma-separated values; expected 5 values for the first segment, then 5 "
                  "per further segment");
}

TEST(TreetoolsErrors, NonNumberNamesSegmentAndColumn) {
  EXPECT_EQ(input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,zz,0.5,0\n"); }),
            "t.txt:3: segment 1, z: expected a number, found 'zz'");
  EXPECT_EQ(input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,a\n"); }),
            "t.txt:3: segment 1, parent_id: expected a segment index, found 'a'");
  EXPECT_EQ(input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,,0\n"); }),
            "t.txt:3: segment 1, radius: expected a number, found ''");
}

TEST(TreetoolsErrors, NaNCoordinate) {
  const std::string e = input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, nan,0,1,0.5,0\n"); });
  EXPECT_CONTAINS(e, "t.txt:3:");
  EXPECT_CONTAINS(e, "node 1: coordinate is not a finite number");
}

TEST(TreetoolsErrors, NegativeRadius) {
  const std::string e = input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,-0.5,0\n"); });
  EXPECT_CONTAINS(e, "t.txt:3:");
  EXPECT_CONTAINS(e, "radius must be a positive number, found -0.5");
}

TEST(TreetoolsErrors, UnknownParent) {
  const std::string e = input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,7\n"); });
  EXPECT_CONTAINS(e, "t.txt:3:");
  EXPECT_CONTAINS(e, "node 1: parent 7 does not exist");
}

TEST(TreetoolsErrors, CycleAndSelfParent) {
  const std::string cycle =
      input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,2, 0,0,2,0.5,1\n"); });
  EXPECT_CONTAINS(cycle, "t.txt:3:");
  EXPECT_CONTAINS(cycle, "part of a parent cycle");
  const std::string self = input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,1\n"); });
  EXPECT_CONTAINS(self, "t.txt:3:");
  EXPECT_CONTAINS(self, "its own parent");
}

TEST(TreetoolsErrors, SeveralRootsOnOneLine) {
  const std::string e =
      input_error([] { tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,0, 3,0,0,1,-1\n"); });
  EXPECT_EQ(
      e,
      "t.txt:3: tree has 2 root segments (parent_id -1): segments 0, 2; a line holds one tree with one root");
}

TEST(TreetoolsErrors, HeaderProblems) {
  EXPECT_CONTAINS(input_error([] { tt("# only comments\n\n"); }), "t.txt: no header and no trees");
  EXPECT_CONTAINS(input_error([] { tt("# c\n0,0,0,1,-1\n"); }),
                  "t.txt:2: expected the tree file header naming the fields, 'x,y,z,radius'");
  EXPECT_CONTAINS(input_error([] { tt(kHeader); }), "t.txt:2: header but no trees");
  EXPECT_CONTAINS(input_error([] { tt("x,y,z,radius,parent_id,a,a\n0,0,0,1,-1,1,2\n"); }),
                  "t.txt:1: column 'a' appears twice in the header");
  EXPECT_CONTAINS(input_error([] { tt("x,y,z,radius x,y,z,radius x,y,z,radius,parent_id\n0,0,0,1\n"); }),
                  "t.txt:1: the header has 3 'x,y,z,radius' sections");
}

TEST(TreetoolsWrite, FormatOfTheOutput) {
  const auto trees =
      tt("# c\n# unit: m\nx,y,z,radius,parent_id,red,label\n0,0,0,1,-1,255,a, 0,0,1.5,0.5,0,128,b\n");
  std::ostringstream out;
  write_treetools(out, trees);
  const std::string text = out.str();
  // `label` is not numeric, so it cannot be a tree file column; `red` is kept.
  EXPECT_CONTAINS(text, "\n# unit: m\nx,y,z,radius,parent_id,red\n0,0,0,1,-1,255, 0,0,1.5,0.5,0,128\n");
  EXPECT_EQ(text.front(), '#');
}

TEST(TreetoolsWrite, RoundTripRealTreeIsBitExact) {
  AM_REQUIRE_DATA(path, "treetools/tree.txt");
  const auto trees = read_treetools(detail::read_text_file(path), path, ReadOptions{});
  std::ostringstream out;
  write_treetools(out, trees);
  const auto back = tt(out.str());
  ASSERT_EQ(back.size(), trees.size());
  for (std::size_t k = 0; k < trees.size(); ++k) expect_same_tree(trees[k], back[k], true);
  std::ostringstream again;
  write_treetools(again, back);
  EXPECT_EQ(out.str(), again.str());
}

TEST(TreetoolsWrite, RoundTripRealQsmWithAttributesAndUnit) {
  AM_REQUIRE_DATA(path, "qsm/aRchi_Tree_1_TreeQSM.txt");
  const auto trees = read_treeqsm_txt(detail::read_text_file(path), path, ReadOptions{});
  std::ostringstream out;
  write_treetools(out, trees);
  const auto back = tt(out.str());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].unit, "m");
  expect_same_tree(trees[0], back[0]);
  // Numeric attributes travel as extra columns; cylinder_point (start/end/...) cannot.
  EXPECT_GE(back[0].attribute_index("branch_order"), 0);
  EXPECT_EQ(back[0].attribute_index("cylinder_point"), -1);
  EXPECT_EQ(back[0].attribute(back[0].root, "cylinder"), "1");
}

TEST(TreetoolsWrite, SeveralTreesOneLineEach) {
  const auto trees =
      tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,0\n5,0,0,1,-1, 5,0,1,0.5,0, 5,0,2,0.2,1\n");
  std::ostringstream out;
  write_treetools(out, trees);
  const auto lines = detail::split_lines(out.str());
  ASSERT_EQ(lines.size(), 5u);  // two comments, header, two trees
  const auto back = tt(out.str());
  ASSERT_EQ(back.size(), 2u);
  expect_same_tree(trees[1], back[1]);
}

TEST(TreetoolsWrite, DifferentUnitsAreRefused) {
  auto trees = tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,0\n5,0,0,1,-1, 5,0,1,0.5,0\n");
  trees[0].unit = "m";
  trees[1].unit = "cm";
  std::ostringstream out;
  EXPECT_CONTAINS(input_error([&] { write_treetools(out, trees); }), "different units ('m' and 'cm')");
}

TEST(WriteTrees, TxtAndCsvHoldAllTreesInOneFile) {
  const auto trees = tt(std::string(kHeader) + "0,0,0,1,-1, 0,0,1,0.5,0\n5,0,0,1,-1, 5,0,1,0.5,0\n");
  const fs::path dir = test::scratch_dir("WriteTrees_Treetools");
  for (const char* name : {"forest.txt", "forest.csv"}) {
    const auto paths = write_trees((dir / name).string(), trees);
    ASSERT_EQ(paths, std::vector<std::string>{(dir / name).string()});
    const auto back = read_treetools(detail::read_text_file(paths[0]), paths[0], ReadOptions{});
    ASSERT_EQ(back.size(), 2u);
    expect_same_tree(trees[0], back[0]);
  }
}

}  // namespace
}  // namespace arbormesh::skeleton
