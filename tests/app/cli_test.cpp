// End-to-end tests of the arbormesh command line: exit statuses, messages, JSON output.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <utility>
#include <vector>
#include <nlohmann/json.hpp>

#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"
#include "checks.h"
#include "lsystem_tree.h"
#include "cli_run.h"
#include "off_file.h"
#include "test_helpers.h"

namespace {

using arbormesh::test::RunResult;

/// `arbormesh ARGS`, stdout and stderr together (stdout alone with merge = false).
RunResult run(const std::string& args, bool merge = true) { return arbormesh::test::run_arbormesh(args, merge); }

std::string write_file(const std::string& test, const std::string& name, const std::string& text) {
  const auto p = (arbormesh::test::scratch_dir(test) / name).string();
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// A Y: a trunk of radius 0.2 m and two children of 0.1 (one joint, three tubes).
const std::string kYTree = arbormesh::test::test_data_text("y_tree.swc");

/// An L-system tree of `joints` joints (examples/lsystem_tree.h), written as MTG to `path`.
void write_lsystem_mtg(const std::filesystem::path& path, int joints, unsigned seed) {
  arbormesh::examples::LSystemOptions lo;
  lo.joints = joints;
  lo.seed = seed;
  std::ofstream out(path);
  arbormesh::skeleton::write_mtg(out, arbormesh::examples::generate_lsystem_tree(lo));
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(Cli, HelpShowsCommandsAndExamples) {
  const auto r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("check"), std::string::npos);
  EXPECT_NE(r.out.find("convert"), std::string::npos);
  const auto c = run("check --help");
  EXPECT_EQ(c.status, 0);
  EXPECT_NE(c.out.find("--json"), std::string::npos);
  EXPECT_NE(c.out.find("--radius-unit"), std::string::npos);
  EXPECT_NE(c.out.find("Examples"), std::string::npos);
}

TEST(Cli, UsageErrorsExitOne) {
  EXPECT_EQ(run("").status, 1);
  EXPECT_EQ(run("frobnicate x").status, 1);
  EXPECT_EQ(run("check").status, 1);
}

TEST(Cli, CheckPrintsJsonStatistics) {
  const auto p = write_file("CliCheck", "y.swc", kYTree);
  const auto r = run("check " + p + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["trees"].size(), 1u);
  const auto& t = j["trees"][0];
  EXPECT_EQ(t["nodes"], 4);
  EXPECT_EQ(t["joints"], 1);
  EXPECT_EQ(t["branches"], 3);
  EXPECT_EQ(t["tips"], 2);
  EXPECT_EQ(t["max_children"], 2);
  EXPECT_DOUBLE_EQ(t["height"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(t["radius"][0].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(t["radius"][1].get<double>(), 0.2);
  EXPECT_NEAR(t["length"].get<double>(), 1.0 + 2.0 * std::sqrt(1.25), 1e-12);
  EXPECT_EQ(t["bbox"][0][1], -0.5);
  EXPECT_EQ(t["unit"], "m");
}

TEST(Cli, UnitOptionsConvertLengths) {
  const auto p = write_file("CliUnits", "y.swc",
                            "1 1 0 0 0 20 -1\n2 1 0 0 100 20 1\n");  // coordinates cm, radii mm
  const auto r = run("check " + p + " --json --length-unit cm --radius-unit mm --to-unit m");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto t = nlohmann::json::parse(r.out)["trees"][0];
  EXPECT_DOUBLE_EQ(t["height"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(t["radius"][0].get<double>(), 0.02);
  EXPECT_EQ(t["unit"], "m");
  EXPECT_EQ(run("check " + p + " --length-unit furlong").status, 1);
}

TEST(Cli, BadInputNamesFileAndLineAndExitsOne) {
  const auto p = write_file("CliBad", "bad.swc", "1 1 0 0 0 0.2 -1\n2 1 0 0 1 -0.5 1\n");
  const auto r = run("check " + p);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("arbormesh: error: " + p + ":2:"), std::string::npos) << r.out;
  const auto m = run("check /nonexistent/tree.mtg");
  EXPECT_EQ(m.status, 1);
  EXPECT_NE(m.out.find("arbormesh: error: /nonexistent/tree.mtg: no such file"), std::string::npos) << m.out;
}

TEST(Cli, ConvertRoundTripsThroughEveryWriter) {
  const auto p = write_file("CliConvert", "y.swc", kYTree);
  const auto dir = arbormesh::test::scratch_dir("CliConvert");
  for (const std::string ext : {".swc", ".csv", ".mtg"}) {
    const auto out = (dir / ("out" + ext)).string();
    const auto r = run("convert " + p + " -o " + out);
    ASSERT_EQ(r.status, 0) << ext << ": " << r.out;
    const auto back = arbormesh::skeleton::read_trees(out);
    ASSERT_EQ(back.size(), 1u) << ext;
    EXPECT_EQ(back[0].nodes.size(), 4u) << ext;
    const auto c = run("check " + out + " --json");
    ASSERT_EQ(c.status, 0) << c.out;
    EXPECT_EQ(nlohmann::json::parse(c.out)["trees"][0]["joints"], 1) << ext;
  }
  EXPECT_EQ(run("convert " + p + " -o " + (dir / "out.xyz").string()).status, 1);
}

TEST(Cli, SeveralTreesAndTreeSelection) {
  const auto p = write_file("CliTrees", "two.swc",
                            "1 1 0 0 0 0.2 -1\n2 1 0 0 1 0.2 1\n3 1 5 0 0 0.3 -1\n4 1 5 0 2 0.3 3\n");
  const auto all = run("check " + p + " --json");
  ASSERT_EQ(all.status, 0) << all.out;
  EXPECT_EQ(nlohmann::json::parse(all.out)["trees"].size(), 2u);
  const auto one = run("check " + p + " --json --tree 1");
  ASSERT_EQ(one.status, 0) << one.out;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(one.out)["trees"][0]["height"].get<double>(), 2.0);
  EXPECT_EQ(run("check " + p + " --tree 2").status, 1);
  const auto dir = arbormesh::test::scratch_dir("CliTrees");
  const auto conv = run("convert " + p + " -o " + (dir / "t.swc").string());
  ASSERT_EQ(conv.status, 0) << conv.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "t_0.swc"));
  EXPECT_TRUE(std::filesystem::exists(dir / "t_1.swc"));
}

TEST(Cli, CheckRealWalnut) {
  AM_REQUIRE_DATA(walnut, "mtg/walnut.mtg");
  const auto r = run("check " + walnut + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto t = nlohmann::json::parse(r.out)["trees"];
  ASSERT_EQ(t.size(), 1u);
  EXPECT_GT(t[0]["joints"].get<int>(), 1000);
  EXPECT_LE(t[0]["nodes"].get<int>(), 6427);
}

TEST(Cli, RejectsMtgWithoutCoordinates) {
  AM_REQUIRE_DATA(coffee, "mtg/coffee.mtg");
  const auto r = run("check " + coffee);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("arbormesh: error: " + coffee), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("XX"), std::string::npos) << r.out;
}

TEST(Cli, MeshStraightTrunkWritesEveryFormatAndAReport) {
  const std::string trunk = std::string(ARBORMESH_SOURCE_DIR) + "/examples/trees/straight_trunk.swc";
  const auto dir = arbormesh::test::scratch_dir("CliMeshTrunk");
  const std::string stem = (dir / "trunk").string();
  const auto r = run("mesh " + trunk + " -o " + stem + ".msh -o " + stem + ".vtu -o " + stem + ".obj -o " + stem +
                     ".stl -o " + stem + ".off -o " + stem + "_22.msh --report " + stem + ".json -q");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const std::string ext : {".msh", ".vtu", ".obj", ".stl", ".off"})
    EXPECT_GT(std::filesystem::file_size(stem + ext), 1000u) << ext;
  const auto rep = nlohmann::json::parse(std::ifstream(stem + ".json"));
  const auto& t = rep["trees"][0];
  EXPECT_EQ(t["unit"], "m");
  EXPECT_GT(t["volume"]["tetrahedra"].get<long>(), 1000);
  // A 5 m x 0.15 m cylinder with a rounded tip: volume within 3% of pi r^2 (L - r/3).
  const double v = t["volume"]["volume"].get<double>();
  EXPECT_NEAR(v / (M_PI * 0.15 * 0.15 * (5.0 - 0.05)), 1.0, 0.03);
  EXPECT_TRUE(t["seconds"].contains("tetrahedralize"));
  EXPECT_GT(rep["peak_memory_mib"].get<double>(), 0.0);
  // The sidecar traces the piece to the input's lines.
  const auto side = nlohmann::json::parse(std::ifstream(stem + ".parts.json"));
  ASSERT_EQ(side["pieces"].size(), 1u);
  EXPECT_EQ(side["pieces"][0]["name"], "trunk_0");
  EXPECT_EQ(side["pieces"][0]["physical_tag"], 1);
  ASSERT_EQ(side["pieces"][0]["skeleton_nodes"].size(), 3u);
  EXPECT_EQ(side["pieces"][0]["skeleton_nodes"][0]["line"], 4);
  EXPECT_EQ(side["unit"], "m");
}

TEST(Cli, MeshUsageAndInputErrorsExitOneAndWriteNothing) {
  const std::string trunk = std::string(ARBORMESH_SOURCE_DIR) + "/examples/trees/straight_trunk.swc";
  const auto dir = arbormesh::test::scratch_dir("CliMeshErrors");
  const auto bad_ext = run("mesh " + trunk + " -o " + (dir / "t.xyz").string());
  EXPECT_EQ(bad_ext.status, 1);
  EXPECT_NE(bad_ext.out.find("unknown output format"), std::string::npos) << bad_ext.out;
  const auto p = write_file("CliMeshErrors", "bad.swc", "1 1 0 0 0 0.2 -1\n2 1 0 0 1 0.2 7\n");
  const auto bad = run("mesh " + p + " -o " + (dir / "bad.msh").string());
  EXPECT_EQ(bad.status, 1) << bad.out;
  EXPECT_NE(bad.out.find(p + ":2:"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.msh"));
  EXPECT_EQ(run("mesh " + trunk + " -o " + (dir / "t.msh").string() + " --segments-per-circumference 3").status, 1);
  EXPECT_EQ(run("mesh " + trunk).status, 1);  // -o is required
}

TEST(Cli, MeshIsTheSameForAnyThreadCountAndSizeFactorRefines) {
  const std::string trunk = std::string(ARBORMESH_SOURCE_DIR) + "/examples/trees/straight_trunk.swc";
  const auto dir = arbormesh::test::scratch_dir("CliMeshDeterminism");
  auto slurp = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string a = (dir / "a.msh").string(), b = (dir / "b.msh").string(), c = (dir / "c.msh").string();
  ASSERT_EQ(run("mesh " + trunk + " -o " + a + " --threads 1 -q").status, 0);
  ASSERT_EQ(run("mesh " + trunk + " -o " + b + " --threads 2 -q").status, 0);
  EXPECT_TRUE(slurp(a) == slurp(b)) << "the mesh depends on the thread count";
  const auto rep = (dir / "c.json").string();
  const auto small = write_file("CliMeshDeterminism", "small.swc", "# unit: m\n1 1 0 0 0 0.1 -1\n2 1 0 0 1 0.1 1\n");
  ASSERT_EQ(run("mesh " + small + " -o " + c + " --size-factor 0.7 -q --report " + rep).status, 0);
  const auto fine = nlohmann::json::parse(std::ifstream(rep))["trees"][0]["volume"]["tetrahedra"].get<long>();
  ASSERT_EQ(run("mesh " + small + " -o " + c + " -q --report " + rep).status, 0);
  const auto coarse = nlohmann::json::parse(std::ifstream(rep))["trees"][0]["volume"]["tetrahedra"].get<long>();
  EXPECT_GT(fine, coarse * 3 / 2);
}

namespace {

using Off = arbormesh::core::SurfaceMesh;
using arbormesh::test::read_off;

/// Edges used by one face only (0 for a closed surface).
std::size_t open_edges(const Off& o) {
  std::map<std::pair<int, int>, int> count;
  for (const auto& t : o.triangles)
    for (int k = 0; k < 3; ++k) ++count[std::minmax(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)])];
  std::size_t n = 0;
  for (const auto& [e, c] : count) n += c == 1;
  return n;
}

}  // namespace

TEST(Cli, DebugDirShowsEveryJointStage) {
  const auto dir = arbormesh::test::scratch_dir("CliDebugDir");
  const auto tree = write_file("CliDebugDir", "y.swc", kYTree);
  const auto debug = dir / "debug";
  std::filesystem::create_directories(debug);
  const auto ply = (dir / "joints.ply").string();
  const auto r = run("mesh " + tree + " -o " + ply + " --parts joints -q --debug-dir " + debug.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string stem = (debug / "joint_0").string();
  // Balls: a header, then the three active balls (ports of the Y) first, then dormant ones.
  std::ifstream csv(stem + ".balls.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "ball,kind,x,y,z,radius,branch,port");
  std::size_t balls = 0, active = 0;
  while (std::getline(csv, line)) {
    ++balls;
    if (line.find(",active,") != std::string::npos) {
      ++active;
      EXPECT_EQ(balls, active) << "active balls come first: " << line;
    }
  }
  EXPECT_EQ(active, 3u);
  EXPECT_GE(balls, 3u);
  const Off spheres = read_off(stem + ".balls.off");
  EXPECT_EQ(spheres.positions.size(), 162 * balls);
  EXPECT_EQ(open_edges(spheres), 0u);
  // The skin is closed; cutting opens it (three openings); the final surface is open too and
  // is exactly the joint piece of the .ply.
  const Off skin = read_off(stem + ".skin.off");
  ASSERT_GT(skin.triangles.size(), 100u);
  EXPECT_EQ(open_edges(skin), 0u);
  const Off cut = read_off(stem + ".cut.off");
  ASSERT_GT(cut.triangles.size(), 100u);
  EXPECT_GT(open_edges(cut), 0u);
  const Off surface = read_off(stem + ".surface.off");
  ASSERT_GT(surface.triangles.size(), 100u);
  EXPECT_GT(open_edges(surface), 0u);
  std::ifstream in(ply);
  std::size_t faces = 0;
  while (std::getline(in, line) && line != "end_header")
    if (line.rfind("element face ", 0) == 0) faces = std::stoul(line.substr(13));
  EXPECT_EQ(faces, surface.triangles.size());
}

TEST(Cli, OneShrinkSetsTheBallsAndTheSkin) {
  // --shrink used to set the skin's factor but not the one ball placement keeps the ports on:
  // at 0.1 without the excess rule this 8-joint tree failed with "the skin's section at the
  // port plane is 0.503 port radii away from the port circle".
  const auto dir = arbormesh::test::scratch_dir("Cli.OneShrink");
  write_lsystem_mtg(dir / "t.mtg", 8, 3);
  const auto r = run("mesh " + (dir / "t.mtg").string() + " -o " + (dir / "t.off").string() +
                     " --shrink 0.1 --max-skin-excess 0 -q --report " + (dir / "r.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto rep = read_json(dir / "r.json");
  EXPECT_TRUE(rep["trees"][0]["pieces"]["joints_with_raised_shrink"].empty());
}

TEST(Cli, AnUnwritableOutputIsItsOwnErrorAndLeavesNothing) {
  const std::string in = write_file("Cli.Unwritable", "y.swc", kYTree);
  const auto dir = arbormesh::test::scratch_dir("Cli.Unwritable");
  const std::string ok = (dir / "written.vtu").string();
  std::filesystem::remove(ok);
  const auto r = run("mesh " + in + " -o " + ok + " -o " + (dir / "no_such_folder" / "t.msh").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("no_such_folder/t.msh: cannot write the file"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(ok)) << "all or nothing: the other output must not be written";
  for (const auto& f : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(f.path().filename().string().find(".partial"), std::string::npos) << f.path();
}

TEST(Cli, GmshReachesTheQualityOfTetGensPath) {
  // A 5-joint synthetic tree (seed 4) through Gmsh kept a tetrahedron of 1.3 degrees where
  // TetGen's path has none: now the same sliver rounds (points inside the slivers, embedded).
  const auto dir = arbormesh::test::scratch_dir("Cli.GmshQuality");
  write_lsystem_mtg(dir / "t.mtg", 5, 4);
  const auto r = run("mesh " + (dir / "t.mtg").string() + " -o " + (dir / "t.msh").string() +
                     " --mesher gmsh -q --report " + (dir / "r.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto rep = read_json(dir / "r.json")["trees"][0];
  EXPECT_EQ(rep["quality"]["tets_below_5deg"], 0) << rep["quality"].dump();
  EXPECT_TRUE(rep["volume"]["pieces_meshed_after_a_failure"].empty()) << rep["volume"].dump();
}

TEST(Cli, AJointBeyondItsWorkBoundFailsAtOnceNamingIt) {
  // A merged joint of more balls than --max-joint-balls fails before any joint is built, with
  // exit 2, naming the joint, its nodes and what to change; no output is left.
  const auto dir = arbormesh::test::scratch_dir("Cli.JointWorkBound");
  write_lsystem_mtg(dir / "t.mtg", 8, 3);
  std::filesystem::remove(dir / "t.msh");
  const auto r = run("mesh " + (dir / "t.mtg").string() + " -o " + (dir / "t.msh").string() + " --max-joint-balls 5");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("joint 0 (nodes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("balls (limit 5)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--max-joint-balls"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "t.msh"));
}

TEST(Cli, AJointPastItsMemoryBoundFailsBeforeItsComplexIsBuilt) {
  // The skin's mixed complex is estimated from the balls' regular triangulation before it is
  // built: past --max-joint-memory the joint fails naming itself, the figures and what to change,
  // and no finer skin or CGAL fallback is tried after it.
  const auto dir = arbormesh::test::scratch_dir("Cli.JointMemoryBound");
  write_lsystem_mtg(dir / "t.mtg", 8, 3);
  std::filesystem::remove(dir / "t.msh");
  const auto r = run("mesh " + (dir / "t.mtg").string() + " -o " + (dir / "t.msh").string() + " --max-joint-memory 1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("meshing failed: joint "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" (nodes "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("its skin's mixed complex would take about "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cells of the balls' regular triangulation; limit 1 MiB"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--max-joint-memory"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "t.msh"));
  // The same tree within the default bound meshes.
  const auto ok = run("mesh " + (dir / "t.mtg").string() + " -o " + (dir / "t.msh").string() + " -q");
  EXPECT_EQ(ok.status, 0) << ok.out;
}

TEST(Cli, MtgOrganClassesAreListedByCheckAndLeftOutOfTheMesh) {
  // tests/data/rose_organs.mtg: stems E with Diameter, leaflets L and flowers F at the same scale
  // without. check lists every class with its counts and says which are left out; mesh leaves
  // them out with the same warning on stderr and in the report; --symbols keeps them.
  const std::string rose = std::string(ARBORMESH_SOURCE_DIR) + "/tests/data/rose_organs.mtg";
  const auto listed = run("check " + rose);
  ASSERT_EQ(listed.status, 0) << listed.out;
  EXPECT_CONTAINS(listed.out, "entity classes (symbol, scale: entities, with coordinates, with diameters):");
  EXPECT_CONTAINS(listed.out, "  E      scale 3: 9 entities, 9 with coordinates, 9 with diameters\n");
  EXPECT_CONTAINS(listed.out, "  L      scale 3: 4 entities, 4 with coordinates, 0 with diameters (left out)\n");
  EXPECT_CONTAINS(listed.out, "  F      scale 3: 2 entities, 2 with coordinates, 0 with diameters (left out)\n");
  EXPECT_CONTAINS(listed.out, "  nodes         9\n");
  EXPECT_CONTAINS(listed.out, "give --symbols E,L,F");

  const auto dir = arbormesh::test::scratch_dir("Cli.MtgOrgans");
  const auto json = run("check " + rose + " --json > " + (dir / "c.json").string());
  ASSERT_EQ(json.status, 0) << json.out;
  std::map<std::string, std::pair<int, bool>> classes;
  const auto check_json = read_json(dir / "c.json");
  for (const auto& c : check_json["classes"])
    classes[c["symbol"].get<std::string>()] = {c["entities"].get<int>(), c["left_out"].get<bool>()};
  EXPECT_EQ(classes["E"], std::make_pair(9, false));
  EXPECT_EQ(classes["L"], std::make_pair(4, true));
  EXPECT_EQ(classes["F"], std::make_pair(2, true));

  const auto meshed = run("mesh " + rose + " -o " + (dir / "rose.msh").string() + " --report " +
                          (dir / "r.json").string());
  ASSERT_EQ(meshed.status, 0) << meshed.out;
  EXPECT_CONTAINS(meshed.out, "warning: [input] ");
  EXPECT_CONTAINS(meshed.out, "L (4), F (2) at scale 3 carry no diameter while E do: left out");
  const auto tree = read_json(dir / "r.json")["trees"][0];
  EXPECT_EQ(tree["input"]["nodes"], 9);
  EXPECT_EQ(tree["input"]["warnings"].size(), 1u);
  EXPECT_GT(tree["volume"]["tetrahedra"].get<int>(), 0);

  const auto kept = run("check " + rose + " --symbols E,L,F");
  ASSERT_EQ(kept.status, 0) << kept.out;
  EXPECT_CONTAINS(kept.out, "  nodes         15\n");
  const auto dropped = run("check " + rose + " --drop-symbols L,F");
  ASSERT_EQ(dropped.status, 0) << dropped.out;
  EXPECT_CONTAINS(dropped.out, "  nodes         9\n");
  EXPECT_EQ(dropped.out.find("carry no diameter"), std::string::npos) << dropped.out;
}
