// Every laser scan in ../shared/data/clouds either meshes into closed, oriented, manifold
// surfaces without self-intersections (one per tree found), or is refused with exit status 1,
// a message naming the file, and nothing written (issue 24: "every cloud in clouds/ either
// meshes watertight or is rejected with a clear message"). One ctest per file; a file missing
// here skips its own test, and a new file in the folder that no test names fails the listing test.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/joints/surface_checks.h"
#include "checks.h"
#include "cli_run.h"
#include "off_file.h"
#include "test_helpers.h"

namespace {

namespace fs = std::filesystem;
using arbormesh::core::SurfaceMesh;

const std::vector<std::string> kClouds = {
    "AdTree_tree1.xyz",        "TreeLS_pine.laz",   "aRchi_Tree_1_point_cloud.las",
    "arbor_slice_buttress.las", "rTwig_cloud.txt",   "rlas_example.las",
};

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

class CloudRealFiles : public ::testing::TestWithParam<std::string> {};

TEST_P(CloudRealFiles, MeshesWatertightOrIsRefusedCleanly) {
  AM_REQUIRE_DATA(cloud, "clouds/" + GetParam());
  std::string stem = GetParam();
  for (char& c : stem)
    if (c == '.') c = '_';
  const fs::path dir = arbormesh::test::scratch_dir("CloudRealFiles_" + stem);
  for (const fs::path& f : files_in(dir)) fs::remove_all(f);
  const auto r = arbormesh::test::run_arbormesh("mesh \"" + cloud + "\" -o \"" + (dir / "tree.off").string() + "\" -q");
  const std::vector<fs::path> written = files_in(dir);
  if (r.status != 0) {
    EXPECT_EQ(r.status, 1) << "a cloud arbormesh cannot mesh is bad input (exit 1), not a meshing failure:\n" << r.out;
    EXPECT_CONTAINS(r.out, "arbormesh: error: ");
    EXPECT_CONTAINS(r.out, GetParam());
    EXPECT_TRUE(written.empty()) << "a refused cloud left " << written.size() << " file(s), the first "
                                 << (written.empty() ? "" : written.front().string());
    std::cout << GetParam() << ": refused: " << r.out;
    return;
  }
  ASSERT_FALSE(written.empty()) << "exit 0 and no surface written";
  for (const fs::path& f : written) {
    ASSERT_EQ(f.extension(), ".off") << "unexpected output " << f;
    const SurfaceMesh m = arbormesh::test::read_off(f.string());
    ASSERT_GT(m.triangles.size(), 0u) << f;
    const auto check = arbormesh::joints::check_joint_surface(m, {});
    EXPECT_TRUE(check.manifold) << f;
    EXPECT_TRUE(check.oriented) << f;
    EXPECT_EQ(check.boundary_loops, 0) << f << ": not closed";
    EXPECT_FALSE(check.self_intersecting) << f;
    EXPECT_GT(arbormesh::core::enclosed_volume(m), 0.0) << f << ": not outward";
    std::cout << GetParam() << ": " << f.filename().string() << " " << m.triangles.size() << " triangles, genus "
              << check.genus << ", volume " << arbormesh::core::enclosed_volume(m) << '\n';
  }
}

INSTANTIATE_TEST_SUITE_P(Clouds, CloudRealFiles, ::testing::ValuesIn(kClouds),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// Every file of the folder is one of the clouds above (a new scan gets its own test).
TEST(CloudRealFilesListing, EveryCloudOfTheFolderHasItsTest) {
  AM_REQUIRE_DATA(readme, "README.md");
  const fs::path dir = fs::path(arbormesh::test::shared_data_dir()) / "clouds";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not found";
  for (const fs::path& f : files_in(dir))
    EXPECT_NE(std::find(kClouds.begin(), kClouds.end(), f.filename().string()), kClouds.end())
        << f.filename() << " is in clouds/ but no CloudRealFiles test names it";
}

}  // namespace
