// The point-cloud command line end to end: `arbormesh check CLOUD`, `arbormesh skeleton CLOUD`
// (--list-trees, -o per tree, --classified, --tree, errors with their exact messages and no
// output left behind) and `arbormesh mesh CLOUD` (skeletons first, one output per tree), on a
// synthetic scan of two L-system trees (examples/synthetic_scan.h) written as a far-away LAS
// file and as text.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "arbormesh/skeleton/cloud_io.h"
#include "checks.h"
#include "cli_run.h"
#include "../skeleton/las_files.h"
#include "lsystem_tree.h"
#include "synthetic_scan.h"
#include "test_helpers.h"

namespace arbormesh {
namespace {

namespace fs = std::filesystem;
using test::run_arbormesh;

fs::path dir() { return test::scratch_dir("cloud_cli"); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Two small trees 6 m apart, scanned; written once per test run.
struct Scan {
  std::string las, xyz;
  std::size_t points = 0;
  Eigen::Vector3d las_origin;  ///< the LAS file's minimum corner, rounded down
};

const Scan& scan() {
  static const Scan s = [] {
    std::vector<skeleton::Tree> trees;
    std::vector<Eigen::Vector3d> at;
    for (int t = 0; t < 2; ++t) {
      examples::LSystemOptions o;
      o.joints = 4;
      o.seed = 3 + static_cast<unsigned>(t);
      trees.push_back(examples::generate_lsystem_tree(o));
      at.emplace_back(6.0 * t, 0, 0);
    }
    examples::ScanOptions so;
    so.wood_spacing = 0.02;
    so.leaf_points_per_length = 300;
    const examples::SyntheticScan sc = examples::scan_trees(trees, at, so);
    Scan out;
    out.points = sc.cloud.size();
    // LAS 1.4 point format 6, 512 km east and 5,400 km north, intensity scaled to 16 bits.
    test::LasSpec las;
    las.minor = 4;
    las.format = 6;
    las.offset = {512000, 5400000, 0};
    for (std::size_t i = 0; i < sc.cloud.size(); ++i) {
      las.points.push_back(sc.cloud.points[i] + Eigen::Vector3d(512345, 5412345, 812));
      las.intensity.push_back(static_cast<std::uint16_t>(std::clamp(sc.cloud.intensity[i], 0.0f, 1.0f) * 65535));
    }
    Eigen::Vector3d lo = las.points.front();
    for (const auto& p : las.points) lo = lo.cwiseMin(p);
    out.las_origin = lo.array().floor();
    out.las = (dir() / "scan.las").string();
    std::ofstream(out.las, std::ios::binary) << test::write_las(las);
    out.xyz = (dir() / "scan.xyz").string();
    std::ofstream text(out.xyz);
    text.precision(9);
    for (std::size_t i = 0; i < sc.cloud.size(); ++i)
      text << sc.cloud.points[i].x() << " " << sc.cloud.points[i].y() << " " << sc.cloud.points[i].z() << " "
           << sc.cloud.intensity[i] << "\n";
    return out;
  }();
  return s;
}

TEST(CloudCli, CheckPrintsTheCloud) {
  const auto r = run_arbormesh("check " + scan().las + " --json", false);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out)["cloud"];
  EXPECT_EQ(j["points"].get<std::size_t>(), scan().points);
  EXPECT_EQ(j["format"], "LAS 1.4 point format 6");
  EXPECT_EQ(j["intensity"], "intensity");
  const auto origin = j["origin"];
  EXPECT_EQ(origin[0].get<double>(), std::floor(j["bbox"][0][0].get<double>()));
  EXPECT_GT(origin[1].get<double>(), 5412000.0);
  const auto text = run_arbormesh("check " + scan().xyz);
  EXPECT_EQ(text.status, 0) << text.out;
  EXPECT_CONTAINS(text.out, scan().xyz + ": a point cloud (text)");
  EXPECT_CONTAINS(text.out, "points        " + std::to_string(scan().points));
  EXPECT_CONTAINS(text.out, "local origin  [0, 0, 0]");
}

TEST(CloudCli, SkeletonListsAndWritesEveryTree) {
  const fs::path out = dir() / "skel";
  fs::remove_all(out);
  fs::create_directories(out);
  const auto list = run_arbormesh("skeleton " + scan().las + " --list-trees", false);
  ASSERT_EQ(list.status, 0) << list.out;
  EXPECT_CONTAINS(list.out, "2 tree(s)");
  EXPECT_CONTAINS(list.out, "\n0     512345.");  // positions in the file's coordinates
  EXPECT_CONTAINS(list.out, "\n1     512351.");
  const auto r = run_arbormesh("skeleton " + scan().las + " -o " + (out / "t.swc").string() + " -o " +
                               (out / "t.csv").string() + " --classified " + (out / "labels.ply").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const Eigen::Vector3d o = scan().las_origin;
  char origin[100];
  std::snprintf(origin, sizeof origin, "outputs are in the local origin %.3f %.3f %.3f", o.x(), o.y(), o.z());
  EXPECT_CONTAINS(r.out, origin);
  for (const char* f : {"t_0.swc", "t_1.swc", "t.csv", "labels.ply"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "t.swc"));
  // The labelled cloud: every point, its tree among -1, 0, 1, and the same origin.
  skeleton::CloudReadOptions field;
  field.intensity_field = "tree";
  const skeleton::PointCloud labels = skeleton::read_point_cloud((out / "labels.ply").string(), field);
  EXPECT_EQ(labels.size(), scan().points);
  EXPECT_EQ(labels.origin, o);
  std::set<float> ids(labels.intensity.begin(), labels.intensity.end());
  EXPECT_EQ(ids, (std::set<float>{-1, 0, 1}));
  // The same input and options give the same bytes.
  const auto again = run_arbormesh("skeleton " + scan().las + " -o " + (out / "u.swc").string());
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_EQ(slurp(out / "u_0.swc"), slurp(out / "t_0.swc"));
  char named[120];
  std::snprintf(named, sizeof named, "# tree: tree 0 (local origin %.0f %.0f %.0f: file coordinates = these + origin)",
                o.x(), o.y(), o.z());
  EXPECT_CONTAINS(slurp(out / "t_0.swc"), named);
  EXPECT_EQ(slurp(out / "u_1.swc"), slurp(out / "t_1.swc"));
  // One tree.
  const auto one = run_arbormesh("skeleton " + scan().xyz + " --tree 1 -o " + (out / "one.swc").string());
  ASSERT_EQ(one.status, 0) << one.out;
  EXPECT_TRUE(fs::exists(out / "one.swc"));
}

TEST(CloudCli, BadInputAndUsageLeaveNothing) {
  const fs::path out = dir() / "bad";
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string target = (out / "t.swc").string();
  const auto tree = run_arbormesh("skeleton " + scan().xyz + " --tree 7 -o " + target);
  EXPECT_EQ(tree.status, 1);
  EXPECT_CONTAINS(tree.out, "arbormesh: error: " + scan().xyz +
                                ": --tree 7: the scan holds 2 tree(s), numbered from 0 (--list-trees lists them)");
  const std::string word = (out / "word.xyz").string();
  std::ofstream(word) << "1 2 3\n4 five 6\n";
  const auto bad = run_arbormesh("skeleton " + word + " -o " + target);
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.out, "arbormesh: error: " + word + ":2: y: expected a number, found 'five'\n");
  test::LasSpec las;
  las.points = {{0, 0, 0}, {1, 1, 1}};
  las.raw_format_bits = 0x80;
  const std::string laz = (out / "scan.laz").string();
  std::ofstream(laz, std::ios::binary) << test::write_las(las);
  for (const std::string command : {"skeleton", "mesh", "check"}) {
    const std::string output = command == "check" ? "" : command == "mesh" ? " -o " + (out / "t.msh").string() : " -o " + target;
    const auto r = run_arbormesh(command + " " + laz + output + " -q");
    EXPECT_EQ(r.status, 1) << command;
    EXPECT_EQ(r.out, "arbormesh: error: " + laz + ": LAZ (compressed LAS) cannot be read; convert it first: pdal translate " +
                         laz + " out.las  (or laszip -i " + laz + " -o out.las)\n")
        << command;
  }
  const auto usage = run_arbormesh("skeleton " + scan().xyz);
  EXPECT_EQ(usage.status, 1);
  EXPECT_CONTAINS(usage.out, "give -o FILE (.swc, .mtg, .csv/.txt), --classified FILE.ply or --list-trees");
  const auto ext = run_arbormesh("skeleton " + scan().xyz + " -o " + (out / "t.msh").string());
  EXPECT_EQ(ext.status, 1);
  EXPECT_CONTAINS(ext.out, "t.msh: unknown skeleton format");
  const auto range = run_arbormesh("skeleton " + scan().xyz + " --neighbours 3 -o " + target);
  EXPECT_EQ(range.status, 1);
  EXPECT_CONTAINS(range.out, "--neighbours");
  for (const char* f : {"t.swc", "t_0.swc", "t_1.swc", "t.msh"}) EXPECT_FALSE(fs::exists(out / f)) << f;
}

TEST(CloudCli, MeshRunsTheSkeletonFirst) {
  const fs::path out = dir() / "mesh";
  fs::remove_all(out);
  fs::create_directories(out);
  const auto r = run_arbormesh("mesh " + scan().xyz + " -o " + (out / "tree.ply").string() + " -q");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "tree_0.ply"));
  EXPECT_TRUE(fs::exists(out / "tree_1.ply"));
  const auto one = run_arbormesh("mesh " + scan().xyz + " --tree 0 --neighbours 10 -o " + (out / "one.ply").string() + " -q");
  ASSERT_EQ(one.status, 0) << one.out;
  EXPECT_TRUE(fs::exists(out / "one.ply"));
}

}  // namespace
}  // namespace arbormesh
