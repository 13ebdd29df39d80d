// Every real file in ../shared/data/{mtg,qsm,treetools} either loads through read_trees into
// valid trees or is rejected with a precise message. The table says which, and why.

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "arbormesh/core/error.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/validate.h"
#include "test_helpers.h"

using namespace arbormesh;

namespace {

struct Expectation {
  const char* file;
  bool loads;
  std::size_t trees;      ///< when it loads
  std::size_t min_nodes;  ///< of the largest tree, when it loads
  const char* message;    ///< substring of the error, when it is rejected
};

// clang-format off
const Expectation kExpected[] = {
  {"mtg/walnut.mtg",                 true, 1, 6000, ""},
  {"mtg/mappleT_F_0.mtg",            true, 1, 4500, ""},
  {"mtg/mappleT_1995_06_11.mtg",     true, 1, 150,  ""},
  {"mtg/agraf.mtg",                  true, 1, 800,  ""},
  {"mtg/coffee.mtg",                 false, 0, 0, "no coordinates"},
  {"mtg/wij10.mtg",                  false, 0, 0, "no coordinates"},
  {"mtg/reconstructed_appletree.mtg", false, 0, 0, "no diameters"},
  {"mtg/code_file2.mtg",             false, 0, 0, "no coordinates"},
  {"mtg/monopodial_plant.mtg",       false, 0, 0, "no coordinates"},
  {"mtg/mtg1.mtg",                   false, 0, 0, "no coordinates"},
  {"mtg/mtg2.mtg",                   false, 0, 0, "no coordinates"},
  {"mtg/mtg3.mtg",                   false, 0, 0, "no coordinates"},
  {"mtg/mtg4.mtg",                   false, 0, 0, "no coordinates"},
  {"mtg/mtg5.mtg",                   false, 0, 0, "no coordinates"},
  {"mtg/simple_plant.mtg",           false, 0, 0, "no coordinates"},
  {"mtg/code_file.mtg",              false, 0, 0, ""},
  {"mtg/mtg_fig32.mtg",              false, 0, 0, ""},
  {"mtg/palm.mtg",                   false, 0, 0, ""},
  {"qsm/aRchi_Tree_1_TreeQSM.txt",   true, 1, 2271, ""},
  {"qsm/rTwig_QSM.csv",              true, 1, 1149, ""},
  {"qsm/rTwig_QSM.mat",              true, 1, 1137, ""},
  {"treetools/tree.txt",             true, 1, 18000, ""},
  {"treetools/forest_trunks.txt",    false, 0, 0, "no parent_id"},
};
// clang-format on

}  // namespace

TEST(RealFiles, EachLoadsOrIsRejectedPrecisely) {
  const std::string dir = test::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data not found (checkout outside the project's machines)";
  for (const auto& e : kExpected) {
    SCOPED_TRACE(e.file);
    const std::string path = (std::filesystem::path(dir) / e.file).string();
    ASSERT_TRUE(std::filesystem::exists(path));
    if (e.loads) {
      std::vector<skeleton::Tree> trees;
      ASSERT_NO_THROW(trees = skeleton::read_trees(path));
      if (e.trees) {
        EXPECT_EQ(trees.size(), e.trees);
      }
      std::size_t largest = 0;
      for (const auto& t : trees) {
        EXPECT_NO_THROW(skeleton::check_tree_invariants(t));
        largest = std::max(largest, t.nodes.size());
      }
      EXPECT_GE(largest, e.min_nodes);
    } else {
      try {
        skeleton::read_trees(path);
        ADD_FAILURE() << "expected a rejection";
      } catch (const core::InputError& err) {
        const std::string what = err.what();
        EXPECT_EQ(what.rfind(path, 0), 0u) << "message must start with the path: " << what;
        EXPECT_NE(what.find(e.message), std::string::npos) << what;
        EXPECT_GT(what.size(), path.size() + 20) << "message too vague: " << what;
      }
    }
  }
}

TEST(RealFiles, TableCoversEveryFile) {
  const std::string dir = test::shared_data_dir();
  if (dir.empty()) GTEST_SKIP() << "../shared/data not found (checkout outside the project's machines)";
  std::set<std::string> listed;
  for (const auto& e : kExpected) listed.insert(e.file);
  for (const char* sub : {"mtg", "qsm", "treetools"})
    for (const auto& f : std::filesystem::directory_iterator(std::filesystem::path(dir) / sub)) {
      if (f.path().extension() == ".drf") continue;  // dressing files belong to their .mtg
      EXPECT_TRUE(listed.count(std::string(sub) + "/" + f.path().filename().string()))
          << f.path() << " is not in the expectation table";
    }
}
