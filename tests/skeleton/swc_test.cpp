// SWC reader and writer, and write_trees().

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "checks.h"
#include "test_helpers.h"
#include "text_file.h"

namespace arbormesh::skeleton {
namespace {

using arbormesh::test::input_error;

namespace fs = std::filesystem;


std::vector<Tree> swc(const std::string& text) { return read_swc(text, "t.swc", ReadOptions{}); }



// Same topology (in preorder), bit-identical positions and radii.
void expect_same_tree(const Tree& a, const Tree& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  const auto oa = preorder(a), ob = preorder(b);
  ASSERT_EQ(oa.size(), a.nodes.size());
  ASSERT_EQ(ob.size(), b.nodes.size());
  std::vector<int> ra(a.nodes.size()), rb(b.nodes.size());  // node -> preorder rank
  for (std::size_t k = 0; k < oa.size(); ++k) {
    ra[static_cast<std::size_t>(oa[k])] = static_cast<int>(k);
    rb[static_cast<std::size_t>(ob[k])] = static_cast<int>(k);
  }
  for (std::size_t k = 0; k < oa.size(); ++k) {
    const Node& na = a.nodes[static_cast<std::size_t>(oa[k])];
    const Node& nb = b.nodes[static_cast<std::size_t>(ob[k])];
    ASSERT_EQ(na.position, nb.position) << "node " << k;
    ASSERT_EQ(na.radius, nb.radius) << "node " << k;
    ASSERT_EQ(na.parent < 0 ? -1 : ra[static_cast<std::size_t>(na.parent)],
              nb.parent < 0 ? -1 : rb[static_cast<std::size_t>(nb.parent)])
        << "node " << k;
    ASSERT_EQ(na.children.size(), nb.children.size()) << "node " << k;
  }
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SwcRead, MinimalTreeWithTypesAndUnit) {
  const auto trees =
      swc("# a small tree\n"
          "# unit: cm\n"
          "1 1 0 0 0 2.5 -1\n"
          "2 3 0 0 10 2 1\n"
          "3 3 5 0 15 1 2\n"
          "4 3 -5 0 15 1 2\n");
  ASSERT_EQ(trees.size(), 1u);
  const Tree& t = trees[0];
  EXPECT_EQ(t.unit, "cm");
  EXPECT_EQ(t.source_file, "t.swc");
  ASSERT_EQ(t.size(), 4u);
  ASSERT_EQ(t.root, 0);
  EXPECT_EQ(t.nodes[0].radius, 2.5);
  EXPECT_EQ(t.nodes[1].position, Eigen::Vector3d(0, 0, 10));
  EXPECT_EQ(t.nodes[1].parent, 0);
  EXPECT_EQ(t.nodes[1].children, (std::vector<int>{2, 3}));
  EXPECT_EQ(t.attribute(0, "swc_type"), "1");
  EXPECT_EQ(t.attribute(3, "swc_type"), "3");
  EXPECT_EQ(t.nodes[2].source.line, 5);
  EXPECT_EQ(t.nodes[2].source.label, "3");
  EXPECT_TRUE(t.warnings.empty());
}

TEST(SwcRead, SeveralRootsGiveSeveralTrees) {
  const auto trees =
      swc("1 0 0 0 0 1 -1\n"
          "2 0 0 0 1 1 1\n"
          "10 0 5 0 0 1 -1\n"
          "11 0 5 0 1 1 10\n"
          "12 0 5 0 2 1 -5\n");  // any negative parent is a root
  ASSERT_EQ(trees.size(), 3u);
  EXPECT_EQ(trees[0].size(), 2u);
  EXPECT_EQ(trees[1].size(), 2u);
  EXPECT_EQ(trees[2].size(), 1u);
  EXPECT_EQ(trees[1].nodes[static_cast<std::size_t>(trees[1].root)].position.x(), 5.0);
  EXPECT_EQ(trees[0].unit, "");
}

TEST(SwcRead, CommentsBlankLinesCrlfAndFloatIds) {
  const auto trees =
      swc("#header\r\n"
          "\r\n"
          "  1.0 0 0 0 0 1 -1.0   # soma\r\n"
          "\t2 0\t0 0 1 0.5 1\r\n");
  ASSERT_EQ(trees.size(), 1u);
  ASSERT_EQ(trees[0].size(), 2u);
  EXPECT_EQ(trees[0].nodes[1].parent, 0);
  EXPECT_EQ(trees[0].nodes[1].source.line, 4);
}

TEST(SwcRead, UnknownUnitIsAWarning) {
  const auto trees = swc("# unit: furlong\n1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n");
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees[0].unit, "");
  ASSERT_EQ(trees[0].warnings.size(), 1u);
  EXPECT_CONTAINS(trees[0].warnings[0], "line 1: unknown unit 'furlong'");
}

TEST(SwcRead, OtherCommentsMentioningUnitsAreIgnored) {
  const auto trees = swc("# units are micrometres here\n# unitary\n1 0 0 0 0 1 -1\n");
  EXPECT_EQ(trees[0].unit, "");
  EXPECT_TRUE(trees[0].warnings.empty());
}

TEST(SwcErrors, WrongColumnCount) {
  EXPECT_EQ(input_error([] { swc("1 0 0 0 0 1 -1\n2 0 0 1 1\n"); }),
            "t.swc:2: expected 7 columns (id type x y z radius parent), found 5");
  EXPECT_EQ(input_error([] { swc("1 0 0 0 0 1 -1 7\n"); }),
            "t.swc:1: expected 7 columns (id type x y z radius parent), found 8");
}

TEST(SwcErrors, NonNumberNamesTheColumn) {
  EXPECT_EQ(input_error([] { swc("1 0 0 0 0 1 -1\n2 0 0 abc 1 1 1\n"); }),
            "t.swc:2: y: expected a number, found 'abc'");
  EXPECT_EQ(input_error([] { swc("1 0 0 0 0 1x -1\n"); }), "t.swc:1: radius: expected a number, found '1x'");
  EXPECT_EQ(input_error([] { swc("a 0 0 0 0 1 -1\n"); }), "t.swc:1: id: expected an integer, found 'a'");
  EXPECT_EQ(input_error([] { swc("1 0 0 0 0 1 0.5\n"); }),
            "t.swc:1: parent: expected an integer, found '0.5'");
  EXPECT_EQ(input_error([] { swc("1 dendrite 0 0 0 1 -1\n"); }),
            "t.swc:1: type: expected an integer, found 'dendrite'");
}

TEST(SwcErrors, NaNAndInfinity) {
  const std::string nan = input_error([] { swc("1 0 0 0 0 1 -1\n2 0 nan 0 1 1 1\n"); });
  EXPECT_CONTAINS(nan, "t.swc:2:");
  EXPECT_CONTAINS(nan, "not a finite number");
  const std::string inf = input_error([] { swc("1 0 0 0 0 inf -1\n"); });
  EXPECT_CONTAINS(inf, "t.swc:1:");
  EXPECT_CONTAINS(inf, "radius must be a positive number");
}

TEST(SwcErrors, NegativeAndZeroRadius) {
  const std::string neg = input_error([] { swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n3 0 0 0 2 -0.5 2\n"); });
  EXPECT_CONTAINS(neg, "t.swc:3:");
  EXPECT_CONTAINS(neg, "radius must be a positive number, found -0.5");
  EXPECT_CONTAINS(input_error([] { swc("1 0 0 0 0 0 -1\n"); }), "t.swc:1:");
}

TEST(SwcErrors, UnknownParent) {
  const std::string e = input_error([] { swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n3 0 0 0 2 1 9\n"); });
  EXPECT_CONTAINS(e, "t.swc:3:");
  EXPECT_CONTAINS(e, "parent 9 does not exist");
}

TEST(SwcErrors, DuplicateId) {
  const std::string e = input_error([] { swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n2 0 0 0 2 1 1\n"); });
  EXPECT_CONTAINS(e, "t.swc:3:");
  EXPECT_CONTAINS(e, "duplicate id 2 (first defined on line 2)");
}

TEST(SwcErrors, CycleAndSelfParent) {
  const std::string cycle =
      input_error([] { swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 3\n3 0 0 0 2 1 4\n4 0 0 0 3 1 2\n"); });
  EXPECT_CONTAINS(cycle, "t.swc:");
  EXPECT_CONTAINS(cycle, "part of a parent cycle");
  const std::string self = input_error([] { swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 2\n"); });
  EXPECT_CONTAINS(self, "t.swc:2:");
  EXPECT_CONTAINS(self, "its own parent");
}

TEST(SwcErrors, NoNodes) {
  EXPECT_CONTAINS(input_error([] { swc("# only a comment\n\n"); }), "no nodes found");
  EXPECT_CONTAINS(input_error([] { swc(""); }), "no nodes found");
}

TEST(SwcWrite, HeaderAndParentFirstNumbering) {
  // Node 0 is a leaf here and the root is last: the writer renumbers parent-first.
  Tree t;
  t.unit = "mm";
  t.name = "tree\n0";
  t.attribute_names = {"swc_type", "other"};
  t.nodes.resize(3);
  t.nodes[0].position = {1, 2, 3};
  t.nodes[0].radius = 0.25;
  t.nodes[0].parent = 1;
  t.nodes[0].attributes = {"2", "x"};
  t.nodes[1].position = {0, 0, 1};
  t.nodes[1].radius = 0.5;
  t.nodes[1].parent = 2;
  t.nodes[1].children = {0};
  t.nodes[1].attributes = {"not a number", ""};
  t.nodes[2].radius = 1.0;
  t.nodes[2].children = {1};
  t.root = 2;
  std::ostringstream out;
  write_swc(out, t);
  const std::string text = out.str();
  EXPECT_EQ(text,
            "# arbormesh SWC\n"
            "# tree: tree 0\n"
            "# unit: mm\n"
            "# id type x y z radius parent\n"
            "1 0 0 0 0 1 -1\n"
            "2 0 0 0 1 0.5 1\n"
            "3 2 1 2 3 0.25 2\n");
  const auto back = swc(text);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].unit, "mm");
  expect_same_tree(t, back[0]);
}

TEST(SwcWrite, RoundTripIsBitExact) {
  Tree t;
  t.nodes.resize(4);
  const double awkward[] = {0.1, 1.0 / 3.0, -1e-300, 123456789.123456789, 2.2250738585072014e-308, -0.0};
  for (std::size_t i = 0; i < 4; ++i) {
    t.nodes[i].position = {awkward[i], awkward[i + 1], awkward[i + 2]};
    t.nodes[i].radius = 1e-7 + awkward[i] * awkward[i];
    if (i > 0) {
      t.nodes[i].parent = i == 3 ? 1 : static_cast<int>(i) - 1;
      t.nodes[static_cast<std::size_t>(t.nodes[i].parent)].children.push_back(static_cast<int>(i));
    }
  }
  t.root = 0;
  std::ostringstream out;
  write_swc(out, t);
  EXPECT_CONTAINS(out.str(), "# unit undeclared\n");
  const auto back = swc(out.str());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].unit, "");
  expect_same_tree(t, back[0]);
}

TEST(SwcWrite, RoundTripRealTreeQsm) {
  AM_REQUIRE_DATA(path, "qsm/aRchi_Tree_1_TreeQSM.txt");
  const auto trees = read_treeqsm_txt(detail::read_text_file(path), path, ReadOptions{});
  ASSERT_EQ(trees.size(), 1u);
  std::ostringstream out;
  write_swc(out, trees[0]);
  const auto back = swc(out.str());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].unit, "m");
  expect_same_tree(trees[0], back[0]);
}

TEST(SwcWrite, RoundTripRealTreetoolsFile) {
  // 18,309 nodes, deep chains: also exercises the iterative traversal.
  AM_REQUIRE_DATA(path, "treetools/tree.txt");
  const auto trees = read_treetools(detail::read_text_file(path), path, ReadOptions{});
  ASSERT_EQ(trees.size(), 1u);
  std::ostringstream out;
  write_swc(out, trees[0]);
  const auto back = swc(out.str());
  ASSERT_EQ(back.size(), 1u);
  expect_same_tree(trees[0], back[0]);
  // Written twice, the same bytes: the SWC form is a fixed point.
  std::ostringstream again;
  write_swc(again, back[0]);
  EXPECT_EQ(out.str(), again.str());
}

TEST(SwcWrite, TypeIsKeptThroughARoundTrip) {
  const std::string text = "1 1 0 0 0 1 -1\n2 3 0 0 1 1 1\n3 7 0 0 2 1 2\n";
  const auto trees = swc(text);
  std::ostringstream out;
  write_swc(out, trees[0]);
  const auto back = swc(out.str());
  EXPECT_EQ(back[0].attribute(0, "swc_type"), "1");
  EXPECT_EQ(back[0].attribute(2, "swc_type"), "7");
}

TEST(WriteTrees, SwcWithSeveralTreesWritesOneFileEach) {
  const auto trees = swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n3 0 5 0 0 1 -1\n4 0 5 0 1 1 3\n5 0 9 0 0 1 -1\n");
  ASSERT_EQ(trees.size(), 3u);
  const fs::path dir = test::scratch_dir("WriteTrees_SwcSeveral");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto paths = write_trees((dir / "forest.swc").string(), trees);
  ASSERT_EQ(paths.size(), 3u);
  EXPECT_EQ(fs::path(paths[0]).filename(), "forest_0.swc");
  EXPECT_EQ(fs::path(paths[2]).filename(), "forest_2.swc");
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 3u);  // no temporary file left behind
  for (std::size_t k = 0; k < 3; ++k) {
    const auto back = read_swc(read_file(paths[k]), paths[k], ReadOptions{});
    ASSERT_EQ(back.size(), 1u);
    expect_same_tree(trees[k], back[0]);
  }
}

TEST(WriteTrees, SingleSwcKeepsTheNameAndReadsBackThroughReadTrees) {
  AM_REQUIRE_DATA(path, "qsm/rTwig_QSM.csv");
  const auto trees = read_qsm_csv(detail::read_text_file(path), path, ReadOptions{});
  const fs::path dir = test::scratch_dir("WriteTrees_SingleSwc");
  const fs::path out = dir / "rtwig.swc";
  const auto paths = write_trees(out.string(), trees);
  ASSERT_EQ(paths, std::vector<std::string>{out.string()});
  ReadOptions options;
  options.merge_coincident = false;
  const auto back = read_trees(out.string(), options);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].unit, "m");
  expect_same_tree(trees[0], back[0]);
}

TEST(WriteTrees, MtgWithSeveralTreesWritesOneFileEach) {
  const auto trees = swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n3 0 5 0 0 1 -1\n4 0 5 0 1 1 3\n");
  const fs::path dir = test::scratch_dir("WriteTrees_Mtg");
  const auto paths = write_trees((dir / "plants.MTG").string(), trees);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(fs::path(paths[0]).filename(), "plants_0.MTG");
  EXPECT_EQ(fs::path(paths[1]).filename(), "plants_1.MTG");
  for (const auto& p : paths) EXPECT_GT(fs::file_size(p), 0u);
}

TEST(WriteTrees, UnknownExtensionListsTheAcceptedOnes) {
  const auto trees = swc("1 0 0 0 0 1 -1\n");
  const std::string e = input_error([&] { write_trees("/tmp/out.obj", trees); });
  EXPECT_CONTAINS(e, "unknown output extension '.obj'");
  EXPECT_CONTAINS(e, ".swc");
  EXPECT_CONTAINS(e, ".mtg");
  EXPECT_CONTAINS(e, ".txt");
  EXPECT_CONTAINS(e, ".csv");
  EXPECT_CONTAINS(input_error([&] { write_trees("/tmp/noextension", trees); }),
                  "unknown output extension ''");
}

TEST(WriteTrees, NoTreesIsAnError) {
  EXPECT_CONTAINS(input_error([] { write_trees("/tmp/x.swc", {}); }), "no trees to write");
}

TEST(WriteTrees, FailureLeavesNoFile) {
  const auto trees = swc("1 0 0 0 0 1 -1\n2 0 0 0 1 1 1\n");
  const fs::path dir = test::scratch_dir("WriteTrees_Failure");
  const fs::path missing = dir / "no_such_dir" / "t.swc";
  const std::string e = input_error([&] { write_trees(missing.string(), trees); });
  EXPECT_CONTAINS(e, missing.string());
  EXPECT_CONTAINS(e, "cannot create the output file");
  EXPECT_FALSE(fs::exists(missing));
  // A writer that throws halfway (trees with different units cannot share a tree file) leaves
  // neither the file nor its temporary.
  fs::remove_all(dir / "mixed");
  fs::create_directories(dir / "mixed");
  auto mixed = trees;
  mixed.push_back(trees[0]);
  mixed[1].unit = "cm";
  EXPECT_CONTAINS(input_error([&] { write_trees((dir / "mixed" / "t.txt").string(), mixed); }),
                  "different units");
  EXPECT_TRUE(fs::is_empty(dir / "mixed"));
}

TEST(WriteTrees, ReplacesAnExistingFile) {
  const fs::path dir = test::scratch_dir("WriteTrees_Replace");
  const fs::path out = dir / "t.swc";
  { std::ofstream(out) << "old content that is much longer than the new one will be, surely\n"; }
  write_trees(out.string(), swc("1 0 0 0 0 1 -1\n"));
  EXPECT_EQ(read_file(out).rfind("# arbormesh SWC\n", 0), 0u);
  EXPECT_EQ(swc(read_file(out))[0].size(), 1u);
}

}  // namespace
}  // namespace arbormesh::skeleton
