// QSM cylinder models: TreeQSM text files and QSM CSVs (SimpleForest/rTwig, TreeQSM exports).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "test_helpers.h"
#include "text_file.h"

namespace arbormesh::skeleton {
namespace {

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

std::vector<Tree> qsm_txt(const std::string& text) { return read_treeqsm_txt(text, "q.txt", ReadOptions{}); }
std::vector<Tree> qsm_csv(const std::string& text) { return read_qsm_csv(text, "q.csv", ReadOptions{}); }

template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "<no InputError thrown>";
}

std::size_t count_points(const Tree& t, const std::string& kind) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) n += t.attribute(static_cast<int>(i), "cylinder_point") == kind;
  return n;
}

// Index of the node of cylinder `id` of the given kind, or -1.
int node_of(const Tree& t, const std::string& id, const std::string& kind) {
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t.attribute(static_cast<int>(i), "cylinder") == id &&
        t.attribute(static_cast<int>(i), "cylinder_point") == kind)
      return static_cast<int>(i);
  return -1;
}

// One TreeQSM text row: radius length start axis parent (9 columns) plus extension.
std::string row(double r, double len, Eigen::Vector3d s, Eigen::Vector3d a, int parent, int extension) {
  return std::to_string(r) + "\t" + std::to_string(len) + "\t" + std::to_string(s.x()) + "\t" +
         std::to_string(s.y()) + "\t" + std::to_string(s.z()) + "\t" + std::to_string(a.x()) + "\t" +
         std::to_string(a.y()) + "\t" + std::to_string(a.z()) + "\t" + std::to_string(parent) + "\t" +
         std::to_string(extension) + "\n";
}

TEST(TreeQsmTxt, RealArchiTree) {
  AM_REQUIRE_DATA(path, "qsm/aRchi_Tree_1_TreeQSM.txt");
  const auto trees = read_treeqsm_txt(detail::read_text_file(path), path, ReadOptions{});
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  // 2271 cylinder ends + 1 root start + 147 branch points (where a branch leaves its parent
  // cylinder partway along; an independent script over the file finds the same 147).
  EXPECT_EQ(count_points(t, "end"), 2271u);
  EXPECT_EQ(count_points(t, "start"), 1u);
  EXPECT_EQ(count_points(t, "branch_point"), 147u);
  EXPECT_EQ(t.size(), 2271u + 1u + 147u);
  EXPECT_EQ(t.unit, "m");
  const TreeStats s = compute_stats(t);
  EXPECT_NEAR(s.height, 22.04, 0.01);  // the README's "22 m scanned tree"
  EXPECT_EQ(s.tips, 233u);             // one per TreeQSM branch (branch ids 1..233)
  // Root: the first cylinder's start.
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_NEAR((root.position - Eigen::Vector3d(4.251252, 19.55566, 0.6463551)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(root.radius, 0.2469613);
  EXPECT_EQ(root.source.line, 1);
  // First cylinder's end: start + length * axis, radius of the cylinder.
  const int e1 = node_of(t, "1", "end");
  ASSERT_GE(e1, 0);
  const Eigen::Vector3d axis(0.109323, -0.05540588, 0.9924609);
  EXPECT_NEAR((t.nodes[static_cast<std::size_t>(e1)].position -
               (Eigen::Vector3d(4.251252, 19.55566, 0.6463551) + 1.618988 * axis.normalized()))
                  .norm(),
              0.0, 1e-9);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(e1)].parent, t.root);
  EXPECT_EQ(t.attribute(e1, "branch"), "1");
  EXPECT_EQ(t.attribute(e1, "branch_order"), "0");
  EXPECT_EQ(t.attribute(e1, "position_in_branch"), "1");
  EXPECT_EQ(t.attribute(e1, "unmod_radius"), "0.2469613");
  EXPECT_EQ(t.attribute_names,
            (std::vector<std::string>{"cylinder", "cylinder_point", "extension", "added", "unmod_radius",
                                      "branch", "branch_order", "position_in_branch"}));
  EXPECT_TRUE(t.warnings.empty());
}

TEST(TreeQsmTxt, BranchPointsOnTheParentAxis) {
  const Eigen::Vector3d up(0, 0, 1), east(1, 0, 0);
  // 1: trunk 0..2 m, r 0.1, continued by 2 (2..4 m).
  // 3: leaves 1 at 1 m, from the surface (x = 0.1): branch point on the axis at z = 1.
  // 4: leaves 1 at 1.02 m: within r/2 of 3's branch point, so it shares it.
  // 5: leaves 1 at 1.97 m: within r/2 of 1's end, so it hangs from the end.
  // 6: projects below 1's start: hangs from the root start node.
  const std::string text =
      row(0.1, 2, {0, 0, 0}, up, 0, 2) + row(0.08, 2, {0, 0, 2}, up, 1, 0) +
      row(0.03, 1, {0.1, 0, 1}, east, 1, 0) + row(0.03, 1, {-0.1, 0, 1.02}, -east, 1, 0) +
      row(0.03, 1, {0.1, 0, 1.97}, east, 1, 0) + row(0.03, 1, {0.1, 0, -0.3}, east, 1, 0);
  const auto trees = qsm_txt(text);
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.size(), 6u + 1u + 1u);
  const int start = node_of(t, "1", "start"), bp = node_of(t, "1", "branch_point"),
            end1 = node_of(t, "1", "end");
  ASSERT_EQ(start, t.root);
  ASSERT_GE(bp, 0);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(bp)].position, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(bp)].radius, 0.1);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(bp)].parent, start);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end1)].parent, bp);  // the trunk stays straight
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "2", "end"))].parent, end1);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "3", "end"))].parent, bp);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "4", "end"))].parent, bp);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "5", "end"))].parent, end1);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "6", "end"))].parent, start);
  EXPECT_NEAR(
      (t.nodes[static_cast<std::size_t>(node_of(t, "3", "end"))].position - Eigen::Vector3d(1.1, 0, 1))
          .norm(),
      0, 1e-12);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "3", "end"))].radius, 0.03);
}

TEST(TreeQsmTxt, ExtensionColumnKeepsAGappedContinuationOnTheEnd) {
  // 2 continues 1 (extension = 2) although its start projects at 60% of 1: it still hangs from
  // 1's end. 3 starts at the same place but is a side branch: it gets a branch point.
  const Eigen::Vector3d up(0, 0, 1);
  const std::string text = row(0.1, 2, {0, 0, 0}, up, 0, 2) + row(0.1, 2, {0, 0, 1.2}, up, 1, 0) +
                           row(0.05, 1, {0.1, 0, 1.2}, {1, 0, 0}, 1, 0);
  const Tree t = qsm_txt(text).at(0);
  EXPECT_EQ(t.size(), 5u);
  const int end1 = node_of(t, "1", "end"), bp = node_of(t, "1", "branch_point");
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "2", "end"))].parent, end1);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "3", "end"))].parent, bp);
  EXPECT_NEAR(t.nodes[static_cast<std::size_t>(bp)].position.z(), 1.2, 1e-12);
}

TEST(TreeQsmTxt, SeveralRootCylindersGiveSeveralTrees) {
  const Eigen::Vector3d up(0, 0, 1);
  const auto trees = qsm_txt(row(0.1, 1, {0, 0, 0}, up, 0, 3) + row(0.1, 1, {5, 0, 0}, up, 0, 4) +
                             row(0.05, 1, {0, 0, 1}, up, 1, 0) + row(0.05, 1, {5, 0, 1}, up, 2, 0));
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees[0].size(), 3u);
  EXPECT_EQ(trees[1].size(), 3u);
  EXPECT_EQ(trees[1].nodes[static_cast<std::size_t>(trees[1].root)].position, Eigen::Vector3d(5, 0, 0));
}

TEST(TreeQsmTxt, NineColumnsCommentsAndSpaces) {
  const auto trees = qsm_txt("# cylinders\n0.1 1 0 0 0 0 0 1 0\n\n0.05 1 0 0 1 0 0 1 1\n");
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].size(), 3u);
  EXPECT_EQ(trees[0].attribute_names, (std::vector<std::string>{"cylinder", "cylinder_point"}));
  // Cylinders are numbered by data row, not by file line.
  EXPECT_EQ(trees[0].attribute(2, "cylinder"), "2");
  EXPECT_EQ(trees[0].nodes[2].source.line, 4);
}

TEST(TreeQsmTxtErrors, ColumnCounts) {
  EXPECT_EQ(
      input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1\n"); }),
      "q.txt:1: expected at least 9 columns (radius length start_x start_y start_z axis_x axis_y axis_z "
      "parent ...), found 8");
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1 0 0\n0.1 1 0 0 1 0 0 1 1\n"); }),
            "q.txt:2: expected 10 columns like line 1, found 9");
}

TEST(TreeQsmTxtErrors, NonNumberNamesTheColumn) {
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 zero 0 0 1 0\n"); }),
            "q.txt:1: start_z: expected a number, found 'zero'");
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1 0\n0.1 1 0 0 1 0 0 1 one\n"); }),
            "q.txt:2: parent: expected an integer, found 'one'");
}

TEST(TreeQsmTxtErrors, HeaderLineGetsAHint) {
  const std::string e =
      input_error([] { qsm_txt("radius length sx sy sz ax ay az parent\n0.1 1 0 0 0 0 0 1 0\n"); });
  EXPECT_CONTAINS(e, "q.txt:1: this line looks like a header");
  EXPECT_CONTAINS(e, "qsm-csv");
}

TEST(TreeQsmTxtErrors, NaNNegativeAndDegenerateValues) {
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 nan 0 0 0 0 1 0\n"); }),
            "q.txt:1: start_x: not a finite number ('nan')");
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1 0\n-0.05 1 0 0 1 0 0 1 1\n"); }),
            "q.txt:2: radius must be a positive number, found -0.05");
  EXPECT_EQ(input_error([] { qsm_txt("0 1 0 0 0 0 0 1 0\n"); }),
            "q.txt:1: radius must be a positive number, found 0");
  EXPECT_EQ(input_error([] { qsm_txt("0.1 -1 0 0 0 0 0 1 0\n"); }),
            "q.txt:1: length must not be negative, found -1");
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 0 0\n"); }),
            "q.txt:1: axis (axis_x, axis_y, axis_z) is the zero vector");
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1 -1\n"); }),
            "q.txt:1: parent: -1 is not a cylinder number (1-based, 0 for none)");
}

TEST(TreeQsmTxtErrors, UnknownParentCycleAndSelfParent) {
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1 0\n0.1 1 0 0 1 0 0 1 9\n"); }),
            "q.txt:2: cylinder 2: parent cylinder 9 does not exist");
  EXPECT_EQ(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1 0\n0.1 1 0 0 1 0 0 1 2\n"); }),
            "q.txt:2: cylinder 2 is its own parent");
  const std::string cycle = input_error([] {
    qsm_txt("0.1 1 0 0 0 0 0 1 0\n0.1 1 0 0 1 0 0 1 3\n0.1 1 0 0 2 0 0 1 2\n0.1 1 0 0 3 0 0 1 3\n");
  });
  EXPECT_CONTAINS(cycle, "q.txt:");
  EXPECT_CONTAINS(cycle, "is part of a parent cycle");
  // Only cycles: no root at all.
  EXPECT_CONTAINS(input_error([] { qsm_txt("0.1 1 0 0 0 0 0 1 2\n0.1 1 0 0 1 0 0 1 1\n"); }),
                  "part of a parent cycle");
}

TEST(TreeQsmTxtErrors, Empty) {
  EXPECT_EQ(input_error([] { qsm_txt("\n# nothing\n"); }), "q.txt: no cylinders found");
}

TEST(QsmCsv, RealRTwigModel) {
  AM_REQUIRE_DATA(path, "qsm/rTwig_QSM.csv");
  const auto trees = read_qsm_csv(detail::read_text_file(path), path, ReadOptions{});
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  // Every child starts exactly at its parent's end: 1149 ends + 1 root start, no branch points.
  EXPECT_EQ(count_points(t, "end"), 1149u);
  EXPECT_EQ(count_points(t, "start"), 1u);
  EXPECT_EQ(count_points(t, "branch_point"), 0u);
  EXPECT_EQ(t.size(), 1150u);
  EXPECT_EQ(t.unit, "m");
  const TreeStats s = compute_stats(t);
  EXPECT_NEAR(s.height, 3.702, 0.001);
  EXPECT_NEAR(s.radius_max, 0.047917, 1e-9);
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_EQ(root.position, Eigen::Vector3d(0.760564, -16.356802, 253.888632));
  EXPECT_EQ(root.source.line, 2);
  const int e0 = node_of(t, "0", "end");
  ASSERT_GE(e0, 0);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(e0)].position,
            Eigen::Vector3d(0.759141, -16.360725, 253.938184));
  EXPECT_EQ(t.attribute(e0, "branchOrder"), "0");
  EXPECT_EQ(t.attribute(e0, "branchID"), "0");
  EXPECT_EQ(t.attribute(e0, "growthLength"), "31.426363");
  EXPECT_EQ(t.attribute_index("startX"), -1);  // geometry columns are not repeated as attributes
}

TEST(QsmCsv, TreeQsmExportWithAxisAndLength) {
  const auto trees = qsm_csv(
      "radius,length,start_x,start_y,start_z,axis_x,axis_y,axis_z,parent,extension,BranchOrder\n"
      "0.1,2,0,0,0,0,0,1,0,2,0\n"
      "0.08,1,0,0,2,0,0,1,1,0,0\n"
      "0.03,0.5,0.1,0,1,1,0,0,1,0,1\n");
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.size(), 5u);  // 3 ends, the root start, one branch point
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "2", "end"))].position, Eigen::Vector3d(0, 0, 3));
  const int bp = node_of(t, "1", "branch_point");
  ASSERT_GE(bp, 0);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(bp)].position, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "3", "end"))].parent, bp);
  EXPECT_NEAR(
      (t.nodes[static_cast<std::size_t>(node_of(t, "3", "end"))].position - Eigen::Vector3d(0.6, 0, 1))
          .norm(),
      0, 1e-12);
  EXPECT_EQ(t.attribute(node_of(t, "3", "end"), "BranchOrder"), "1");
  EXPECT_EQ(t.unit, "m");
}

TEST(QsmCsv, NamesMatchIgnoringCaseSpacesAndQuotes) {
  const auto trees = qsm_csv(
      "\"Cylinder_ID\";\"Parent ID\";\"START X\";\"start y\";\"StartZ\";\"end_x\";\"END "
      "Y\";\"endZ\";\"Radius\"\n"
      "\"1\";\"0\";0;0;0;0;0;1;0.1\n"
      "2;1;0;0;1;0;0;2;0.05\n");
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].size(), 3u);  // no cylinder has id 0, so parent 0 means none
}

TEST(QsmCsv, SeveralRootsGiveSeveralTrees) {
  const auto trees = qsm_csv(
      "ID,parentID,startX,startY,startZ,endX,endY,endZ,radius\n"
      "0,-1,0,0,0,0,0,1,0.1\n"
      "1,0,0,0,1,0,0,2,0.1\n"
      "2,-1,5,0,0,5,0,1,0.1\n");
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees[0].size(), 3u);
  EXPECT_EQ(trees[1].size(), 2u);
}

TEST(QsmCsvErrors, MissingColumnsAreNamed) {
  const std::string e =
      input_error([] { qsm_csv("ID, parentID, startX, startY, endX, endY, endZ\n0,-1,0,0,0,0,1\n"); });
  EXPECT_CONTAINS(e,
                  "q.csv:1: QSM CSV header lacks required column(s) radius, startZ (the header has: ID, "
                  "parentID, startX");
  const std::string e2 =
      input_error([] { qsm_csv("radius,parent,start_x,start_y,start_z,axis_x,axis_y,axis_z\n"); });
  EXPECT_CONTAINS(e2, "lacks required column(s) length");
  const std::string e3 = input_error([] { qsm_csv("radius,parent,start_x,start_y,start_z\n"); });
  EXPECT_CONTAINS(e3, "lacks required column(s) endX, endY, endZ (or axisX/Y/Z with length)");
  EXPECT_CONTAINS(input_error([] { qsm_csv("radius,Radius,parent,startX,startY,startZ,endX,endY,endZ\n"); }),
                  "q.csv:1: columns 'radius' and 'Radius' both name the same quantity");
}

const char* const kCsvHeader = "ID, parentID, startX, startY, startZ, endX, endY, endZ, radius\n";

TEST(QsmCsvErrors, ValueProblems) {
  const std::string h = kCsvHeader;
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,-1,0,0,0,0,0,1\n"); }),
            "q.csv:2: expected 9 values like the header (line 1), found 8");
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,-1,0,0,abc,0,0,1,0.1\n"); }),
            "q.csv:2: startZ: expected a number, found 'abc'");
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,-1,0,0,0,0,NaN,1,0.1\n"); }),
            "q.csv:2: endY: not a finite number ('NaN')");
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,-1,0,0,0,0,0,1,0.1\n1,0,0,0,1,0,0,2,-0.1\n"); }),
            "q.csv:3: radius must be a positive number, found -0.1");
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,-1,0,0,0,0,0,1,0.1\n1,7,0,0,1,0,0,2,0.1\n"); }),
            "q.csv:3: cylinder 1: parent cylinder 7 does not exist");
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,-1,0,0,0,0,0,1,0.1\n0,0,0,0,1,0,0,2,0.1\n"); }),
            "q.csv:3: duplicate cylinder id 0 (first on line 2)");
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,-1,0,0,0,0,0,1,0.1\n1.5,0,0,0,1,0,0,2,0.1\n"); }),
            "q.csv:3: ID: expected an integer, found '1.5'");
  const std::string cycle =
      input_error([&] { qsm_csv(h + "0,-1,0,0,0,0,0,1,0.1\n1,2,0,0,1,0,0,2,0.1\n2,1,0,0,2,0,0,3,0.1\n"); });
  EXPECT_CONTAINS(cycle, "q.csv:");
  EXPECT_CONTAINS(cycle, "part of a parent cycle");
  EXPECT_EQ(input_error([&] { qsm_csv(h); }), "q.csv:1: header but no cylinders: no data line follows it");
  EXPECT_EQ(input_error([] { qsm_csv(""); }),
            "q.csv: no header line: the file is empty or has only comments");
}

}  // namespace
}  // namespace arbormesh::skeleton
