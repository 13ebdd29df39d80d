// QSM cylinder models: TreeQSM text files, QSM CSVs (SimpleForest/rTwig, TreeQSM exports,
// aRchi) and TreeQSM's MATLAB .mat files.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "checks.h"
#include "test_helpers.h"
#include "text_file.h"
#include "treeqsm_mat_files.h"

namespace arbormesh::skeleton {
namespace {

using arbormesh::test::input_error;


std::vector<Tree> qsm_txt(const std::string& text) { return read_treeqsm_txt(text, "q.txt", ReadOptions{}); }
std::vector<Tree> qsm_csv(const std::string& text) { return read_qsm_csv(text, "q.csv", ReadOptions{}); }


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
  // The message names what a QSM CSV needs and the synonyms it accepts for the missing ones.
  EXPECT_CONTAINS(e, "A QSM CSV needs parentID, startX/Y/Z, radius and endX/Y/Z or axisX/Y/Z with length");
  EXPECT_CONTAINS(e,
                  "Accepted names: radius = radius_cyl, cyl_radius, cylinder_radius; startZ = start_point_Z");
  EXPECT_CONTAINS(input_error([] { qsm_csv("cyl_ID,radius_cyl,startX,startY,startZ,endX,endY,endZ\n"); }),
                  "lacks required column(s) parentID (the header has: cyl_ID, radius_cyl");
  EXPECT_CONTAINS(input_error([] { qsm_csv("cyl_ID,radius_cyl,startX,startY,startZ,endX,endY,endZ\n"); }),
                  "parentID = parent, parent_ID, parent_cylinder, parent_cylinder_ID");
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

// aRchi's QSM table (tests/data/archi_qsm.csv, written by hand to aRchi's column names):
// cyl_ID, parent_ID (0 = root), extension_ID, radius_cyl, start and end points.
TEST(QsmCsv, ArchiTable) {
  const std::string path = std::string(ARBORMESH_SOURCE_DIR) + "/tests/data/archi_qsm.csv";
  const auto trees = read_trees(path);  // sniffed as a QSM CSV by its header
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  // Children start at their parent's end, as aRchi writes them: 5 ends + the root's start.
  EXPECT_EQ(t.size(), 6u);
  EXPECT_EQ(count_points(t, "branch_point"), 0u);
  EXPECT_EQ(t.unit, "m");
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_EQ(root.position, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(root.radius, 0.1);
  const int end2 = node_of(t, "2", "end");
  ASSERT_GE(end2, 0);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end2)].radius, 0.09);
  // Cylinders 3 (the trunk's extension) and 4 (the branch) fork from cylinder 2's end.
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "3", "end"))].parent, end2);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(node_of(t, "4", "end"))].parent, end2);
  const int end5 = node_of(t, "5", "end");
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end5)].parent, node_of(t, "4", "end"));
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end5)].position, Eigen::Vector3d(0.7, 0, 1.5));
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end5)].radius, 0.02);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end5)].source.line, 6);
  EXPECT_EQ(t.attribute(end5, "branching_order"), "1");
  EXPECT_EQ(t.attribute(end5, "axis_ID"), "2");
  EXPECT_EQ(t.attribute(end5, "volume"), "0.000453");
  EXPECT_EQ(t.attribute(end5, "extension_ID"), "0");
  EXPECT_EQ(t.attribute_index("radius_cyl"), -1);  // geometry columns are not repeated as attributes
  EXPECT_EQ(t.attribute_index("cyl_ID"), -1);
  EXPECT_TRUE(t.warnings.empty());
}

TEST(QsmCsv, ArchiColumnErrorsNameTheirColumn) {
  const std::string h =
      "startX,startY,startZ,endX,endY,endZ,cyl_ID,parent_ID,extension_ID,radius_cyl,length,volume,axis_ID,"
      "segment_ID,node_ID,branching_order\n";
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,0,0,0,0,0.5,1,0,0,-0.1,0.5,0,1,1,0,0\n"); }),
            "q.csv:2: radius_cyl must be a positive number, found -0.1");
  EXPECT_EQ(input_error([&] { qsm_csv(h + "0,0,0,0,0,0.5,1,x,0,0.1,0.5,0,1,1,0,0\n"); }),
            "q.csv:2: parent_ID: expected an integer, found 'x'");
  EXPECT_EQ(input_error([&] {
              qsm_csv(h + "0,0,0,0,0,0.5,1,0,0,0.1,0.5,0,1,1,0,0\n0,0,0.5,0,0,1,2,7,0,0.1,0.5,0,1,1,0,0\n");
            }),
            "q.csv:3: cylinder 2: parent cylinder 7 does not exist");
}

// ---------------------------------------------------------------------------------------------
// TreeQSM .mat files

std::string mat_path(const std::string& name) { return (test::scratch_dir("qsm_mat") / name).string(); }

std::vector<Tree> read_mat(const std::string& path) { return read_treeqsm_mat(path, ReadOptions{}); }

/// The checks every reading of test::small_model() passes.
void expect_small_model(const Tree& t, double x = 0.0) {
  // 4 ends, the root's start, one branch point on cylinder 1 where the branch leaves it.
  EXPECT_EQ(t.size(), 6u);
  EXPECT_EQ(count_points(t, "branch_point"), 1u);
  EXPECT_EQ(t.unit, "m");
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_EQ(root.position, Eigen::Vector3d(x, 0, 0));
  EXPECT_NEAR(root.radius, 0.1, 1e-7);  // single precision, as TreeQSM writes it
  const int bp = node_of(t, "1", "branch_point");
  ASSERT_GE(bp, 0);
  EXPECT_NEAR((t.nodes[static_cast<std::size_t>(bp)].position - Eigen::Vector3d(x, 0, 0.5)).norm(), 0, 1e-7);
  const int end1 = node_of(t, "1", "end"), end2 = node_of(t, "2", "end"), end3 = node_of(t, "3", "end"),
            end4 = node_of(t, "4", "end");
  ASSERT_TRUE(end1 >= 0 && end2 >= 0 && end3 >= 0 && end4 >= 0);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end1)].parent, bp);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end2)].parent, end1);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end3)].parent, bp);
  EXPECT_EQ(t.nodes[static_cast<std::size_t>(end4)].parent, end3);
  EXPECT_NEAR((t.nodes[static_cast<std::size_t>(end2)].position - Eigen::Vector3d(x, 0, 2)).norm(), 0, 1e-6);
  EXPECT_NEAR((t.nodes[static_cast<std::size_t>(end4)].position - Eigen::Vector3d(x + 0.85, 0, 0.5)).norm(),
              0, 1e-6);
  EXPECT_NEAR(t.nodes[static_cast<std::size_t>(end4)].radius, 0.02, 1e-7);
  EXPECT_EQ(t.attribute(end4, "BranchOrder"), "1");
  EXPECT_EQ(t.attribute(end1, "BranchOrder"), "0");
  EXPECT_EQ(t.attribute_index("radius"), -1);  // geometry is not repeated as attributes
  EXPECT_EQ(t.attribute_index("start_1"), -1);
}

TEST(TreeQsmMat, StructLayoutEveryEncoding) {
  struct Case {
    const char* name;
    test::MatOptions options;
  };
  test::MatOptions compressed, other_name;
  compressed.compress = true;
  compressed.struct_name = "OptQSM";
  other_name.struct_name = "tree_model_7";
  for (const Case& c :
       {Case{"v5.mat", {}}, Case{"v5_zlib.mat", compressed}, Case{"any_name.mat", other_name}}) {
    SCOPED_TRACE(c.name);
    const std::string path = mat_path(c.name);
    ASSERT_TRUE(test::write_treeqsm_mat(path, {test::small_model()}, c.options));
    std::vector<Tree> trees;
    ASSERT_NO_THROW(trees = read_trees(path));  // .mat is detected by its extension
    ASSERT_EQ(trees.size(), 1u);
    expect_small_model(trees[0]);
    EXPECT_EQ(trees[0].attribute_names, (std::vector<std::string>{"cylinder", "cylinder_point", "extension",
                                                                  "added", "branch", "BranchOrder"}));
    EXPECT_EQ(trees[0].attribute(node_of(trees[0], "1", "end"), "extension"), "2");
    EXPECT_TRUE(trees[0].warnings.empty()) << trees[0].warnings.front();
  }
}

TEST(TreeQsmMat, StructArrayGivesOneTreePerModel) {
  const std::string path = mat_path("models.mat");
  test::MatOptions o;
  o.struct_name = "QSM";
  ASSERT_TRUE(test::write_treeqsm_mat(path, {test::small_model(), test::small_model(5.0)}, o));
  const auto trees = read_mat(path);
  ASSERT_EQ(trees.size(), 2u);
  expect_small_model(trees[0]);
  expect_small_model(trees[1], 5.0);
  EXPECT_EQ(trees[0].name, "QSM(1)");
  EXPECT_EQ(trees[1].name, "QSM(2)");
  ASSERT_FALSE(trees[1].warnings.empty());
  EXPECT_CONTAINS(trees[1].warnings[0], "the file holds 2 models in the struct array QSM");
  EXPECT_CONTAINS(trees[1].warnings[0], "this one is QSM(2)");
}

TEST(TreeQsmMat, TreeQsm2_0Arrays) {
  for (const bool compress : {false, true}) {
    const std::string path = mat_path(compress ? "v2_0_zlib.mat" : "v2_0.mat");
    ASSERT_TRUE(test::write_treeqsm_2_0_mat(path, test::small_model(), compress));
    const auto trees = read_mat(path);
    ASSERT_EQ(trees.size(), 1u);
    expect_small_model(trees[0]);
    // BranchOrder comes from BOrd (each branch's order) through BoC (each cylinder's branch).
    EXPECT_EQ(trees[0].attribute_names, (std::vector<std::string>{"cylinder", "cylinder_point", "CExt",
                                                                  "Added", "BoC", "BranchOrder"}));
    EXPECT_EQ(trees[0].attribute(node_of(trees[0], "3", "end"), "BoC"), "2");
  }
}

TEST(TreeQsmMat, RealRTwigModel) {
  AM_REQUIRE_DATA(path, "qsm/rTwig_QSM.mat");
  std::vector<Tree> trees;
  ASSERT_NO_THROW(trees = read_trees(path));
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  // Values read from the file itself (OptQSM.cylinder, with a matio dump): 1136 cylinders, one
  // root; the first starts at (0.768414676, -16.3605614, 253.887238) with radius 0.0464679115.
  EXPECT_EQ(count_points(t, "end"), 1136u);
  EXPECT_EQ(count_points(t, "start"), 1u);
  EXPECT_EQ(t.size(), 1137u + count_points(t, "branch_point"));
  EXPECT_EQ(t.unit, "m");
  const Node& root = t.nodes[static_cast<std::size_t>(t.root)];
  EXPECT_NEAR((root.position - Eigen::Vector3d(0.768414676, -16.3605614, 253.887238)).norm(), 0, 1e-5);
  EXPECT_NEAR(root.radius, 0.0464679115, 1e-9);
  const int e1 = node_of(t, "1", "end");
  ASSERT_GE(e1, 0);
  const Eigen::Vector3d axis1(0.00994934607, 0.091164507, 0.99578613);
  EXPECT_NEAR(
      (t.nodes[static_cast<std::size_t>(e1)].position - (root.position + 0.0939188153 * axis1.normalized()))
          .norm(),
      0, 1e-5);
  EXPECT_EQ(t.attribute(e1, "BranchOrder"), "0");
  EXPECT_EQ(t.attribute(e1, "branch"), "1");
  EXPECT_EQ(t.attribute(e1, "PositionInBranch"), "1");
  // Extent: the bounding box of every cylinder's start and end is
  // (-0.290256, -16.879128, 253.887238) .. (2.228165, -14.825033, 257.604945); the nodes are
  // those points (a child's gap to its parent's end is absorbed), so the box is the same or inside.
  const TreeStats s = compute_stats(t);
  EXPECT_NEAR(s.height, 3.7177, 0.002);  // treedata.TreeHeight 3.7177124
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.bbox_min[k], Eigen::Vector3d(-0.290256, -16.879128, 253.887238)[k], 0.01);
    EXPECT_NEAR(s.bbox_max[k], Eigen::Vector3d(2.228165, -14.825033, 257.604945)[k], 0.01);
  }
  // Trunk (BranchOrder 0): 87 cylinders, 3.460732 m (treedata.TrunkLength 3.4607315).
  double trunk = 0.0;
  std::size_t trunk_ends = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Node& n = t.nodes[i];
    if (n.parent < 0 || t.attribute(static_cast<int>(i), "BranchOrder") != "0") continue;
    trunk += (n.position - t.nodes[static_cast<std::size_t>(n.parent)].position).norm();
    trunk_ends += t.attribute(static_cast<int>(i), "cylinder_point") == "end";
  }
  EXPECT_EQ(trunk_ends, 87u);
  EXPECT_NEAR(trunk, 3.460732, 0.01);
}

// The same tree in rTwig_QSM.csv (rTwig's edit of this TreeQSM model, 1149 cylinders): not the
// same cylinders, but the same extent and trunk.
TEST(TreeQsmMat, AgreesWithRTwigCsv) {
  AM_REQUIRE_DATA(mat, "qsm/rTwig_QSM.mat");
  AM_REQUIRE_DATA(csv, "qsm/rTwig_QSM.csv");
  const Tree a = read_trees(mat).at(0), b = read_trees(csv).at(0);
  const TreeStats sa = compute_stats(a), sb = compute_stats(b);
  // Extents agree within 2 cm (measured: 18 mm at most, in x), heights within 2 cm (3.718 / 3.702).
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(sa.bbox_min[k], sb.bbox_min[k], 0.02) << "axis " << k;
    EXPECT_NEAR(sa.bbox_max[k], sb.bbox_max[k], 0.02) << "axis " << k;
  }
  EXPECT_NEAR(sa.height, sb.height, 0.02);
  // Trunk: the same base (9 mm apart), the same radius at breast height (1.3 m above the base:
  // 0.0368 and 0.0393 m) and top (the highest trunk node, 257.26 and 257.17 m) within 10 cm.
  const Node& ra = a.nodes[static_cast<std::size_t>(a.root)];
  const Node& rb = b.nodes[static_cast<std::size_t>(b.root)];
  EXPECT_LT((ra.position - rb.position).norm(), 0.01);
  EXPECT_NEAR(ra.radius, rb.radius, 0.002);
  auto trunk = [](const Tree& t, const std::string& order_attribute, double& dbh_radius, double& top) {
    const double breast = t.nodes[static_cast<std::size_t>(t.root)].position.z() + 1.3;
    dbh_radius = 0.0;
    top = -1e300;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Node& n = t.nodes[i];
      if (n.parent < 0 || t.attribute(static_cast<int>(i), order_attribute) != "0") continue;
      top = std::max(top, n.position.z());
      if (t.nodes[static_cast<std::size_t>(n.parent)].position.z() <= breast && breast < n.position.z())
        dbh_radius = n.radius;
    }
  };
  double dbh_a = 0, top_a = 0, dbh_b = 0, top_b = 0;
  trunk(a, "BranchOrder", dbh_a, top_a);
  trunk(b, "branchOrder", dbh_b, top_b);
  EXPECT_NEAR(dbh_a, 0.0368, 0.0005);
  EXPECT_NEAR(dbh_b, 0.0393, 0.0005);
  EXPECT_LT(std::fabs(dbh_a - dbh_b) / dbh_b, 0.1);
  EXPECT_NEAR(top_a, top_b, 0.1);
}

TEST(TreeQsmMatErrors, MissingModelFieldsAndShapes) {
  {
    const std::string path = mat_path("no_model.mat");
    mat_t* m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(m, nullptr);
    std::vector<double> x{1, 2, 3};
    matvar_t* v = test::mat_detail::column("x", MAT_C_DOUBLE, MAT_T_DOUBLE, x);
    Mat_VarWrite(m, v, MAT_COMPRESSION_NONE);
    Mat_VarFree(v);
    Mat_Close(m);
    EXPECT_EQ(
        input_error([&] { read_mat(path); }),
        path +
            ": no TreeQSM model found: expected a struct with a cylinder struct field (TreeQSM 2.3+: qsm, "
            "QSM, OptQSM) or the arrays Rad, Len, Sta, Axe and CPar (TreeQSM 2.0); the file has x (double "
            "3x1)");
  }
  {
    const std::string path = mat_path("no_axis.mat");
    test::MatOptions o;
    o.omit_field = "axis";
    ASSERT_TRUE(test::write_treeqsm_mat(path, {test::small_model()}, o));
    EXPECT_EQ(
        input_error([&] { read_mat(path); }),
        path +
            ": qsm.cylinder lacks the field(s) axis (TreeQSM's cylinder struct has radius, length, start, "
            "axis, parent, extension, ...)");
  }
  {
    test::MatCylinders c = test::small_model();
    c.radius[1] = -0.1;
    const std::string path = mat_path("negative_radius.mat");
    ASSERT_TRUE(test::write_treeqsm_mat(path, {c}));
    EXPECT_CONTAINS(input_error([&] { read_mat(path); }),
                    path + ": qsm.cylinder.radius(2) must be a positive number, found -0.1");
  }
  {
    test::MatCylinders c = test::small_model();
    c.parent[3] = 9;
    const std::string path = mat_path("bad_parent.mat");
    ASSERT_TRUE(test::write_treeqsm_mat(path, {c}));
    EXPECT_EQ(input_error([&] { read_mat(path); }), path + ": cylinder 4: parent cylinder 9 does not exist");
  }
  {
    test::MatCylinders c = test::small_model();
    c.axis[0] = {0, 0, 0};
    const std::string path = mat_path("zero_axis.mat");
    ASSERT_TRUE(test::write_treeqsm_mat(path, {c}));
    EXPECT_EQ(input_error([&] { read_mat(path); }), path + ": qsm.cylinder.axis(1, :) is the zero vector");
  }
  {
    test::MatCylinders c = test::small_model();
    c.start.pop_back();  // 3 starts for 4 cylinders
    const std::string path = mat_path("short_start.mat");
    ASSERT_TRUE(test::write_treeqsm_mat(path, {c}));
    EXPECT_EQ(input_error([&] { read_mat(path); }),
              path + ": qsm.cylinder.start is 3x3; expected 4x3 (a start point x, y, z per cylinder)");
  }
  {
    test::MatCylinders c = test::small_model();
    c.parent = {0, 3, 2, 3};  // 2 and 3 are each other's parent
    const std::string path = mat_path("cycle.mat");
    ASSERT_TRUE(test::write_treeqsm_mat(path, {c}));
    EXPECT_CONTAINS(input_error([&] { read_mat(path); }), "is part of a parent cycle");
  }
}

TEST(TreeQsmMatErrors, NotAMatFile) {
  const std::string text = mat_path("text.mat");
  std::ofstream(text) << "radius length\n0.1 1\n";
  EXPECT_EQ(
      input_error([&] { read_trees(text); }),
      text + ": not a MATLAB .mat file of version 5 to 7 (no MAT-file header: the file has only 20 bytes)");
  const std::string empty = mat_path("empty.mat");
  std::ofstream(empty).flush();
  EXPECT_EQ(
      input_error([&] { read_trees(empty); }),
      empty + ": not a MATLAB .mat file of version 5 to 7 (no MAT-file header: the file has only 0 bytes)");
  // A file cut in the middle of its model.
  const std::string whole = mat_path("whole.mat"), cut = mat_path("cut.mat");
  ASSERT_TRUE(test::write_treeqsm_mat(whole, {test::small_model()}));
  std::ifstream in(whole, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
  const std::string cut_error = input_error([&] { read_trees(cut); });
  EXPECT_EQ(cut_error.rfind(cut + ": ", 0), 0u) << cut_error;
  std::cout << "[ cut .mat ] " << cut_error << "\n";
}

// MATLAB v7.3 files are HDF5, whose library crashes on damaged files: refused, saying what to do.
TEST(TreeQsmMatErrors, V73IsRefusedWithAWayOut) {
  const std::string path = mat_path("v73.mat");
  test::MatOptions o;
  o.v73 = true;
  if (!test::write_treeqsm_mat(path, {test::small_model()}, o))
    GTEST_SKIP() << "this matio has no HDF5 support to write a v7.3 file";
  EXPECT_EQ(input_error([&] { read_trees(path); }),
            path +
                ": a MATLAB v7.3 (HDF5) file, which is not read: the HDF5 library crashes on damaged files "
                "instead of reporting them. Save the model as a v7 file in MATLAB, e.g. save('tree.mat', "
                "'OptQSM', '-v7')");
}

// Damage matio itself would believe: a struct claiming a billion members (matio allocates a
// field for each, for minutes) and a numeric array with less data than its dimensions.
TEST(TreeQsmMatErrors, DamagedStructureIsFoundBeforeMatio) {
  const std::string whole = mat_path("for_damage.mat");
  test::MatOptions o;
  o.with_decoy = false;
  ASSERT_TRUE(test::write_treeqsm_mat(whole, {test::small_model()}, o));
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The uncompressed file: header (128), miMATRIX tag (8), array flags (16), dimensions tag
  // and 1x1 (16): the struct's second dimension is the int32 at byte 128 + 8 + 16 + 8 + 4.
  const std::size_t second_dim = 128 + 8 + 16 + 8 + 4;
  std::int32_t dim = 0;
  std::memcpy(&dim, bytes.data() + second_dim, 4);
  ASSERT_EQ(dim, 1);
  std::string damaged = bytes;
  dim = 1000000000;
  std::memcpy(&damaged[second_dim], &dim, 4);
  const std::string path = mat_path("billion_members.mat");
  std::ofstream(path, std::ios::binary) << damaged;
  EXPECT_EQ(
      input_error([&] { read_trees(path); }),
      path +
          ": damaged MATLAB file: variable 1 (at byte 128): 1000000000 members of 2 field(s) cannot fit in "
          "its " +
          std::to_string(bytes.size() - 128 - 8 - 16 - 16 - 16 - 8 - 24) + " bytes");
  const std::string cut = mat_path("cut_in_header.mat");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, 130);
  EXPECT_EQ(input_error([&] { read_trees(cut); }), cut +
                                                       ": damaged MATLAB file: variable 1 (at byte 128): the "
                                                       "file ends inside its header (a truncated file?)");
}

TEST(TreeQsmMat, FormatNames) {
  EXPECT_EQ(parse_input_format("treeqsm-mat"), InputFormat::treeqsm_mat);
  EXPECT_EQ(parse_input_format("mat"), InputFormat::treeqsm_mat);
  EXPECT_EQ(detect_input_format("tree.MAT"), InputFormat::treeqsm_mat);
}

}  // namespace
}  // namespace arbormesh::skeleton
