// `arbormesh params`, `--config FILE`, progress lines and the end-of-run summary, end to end.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "arbormesh/core/progress.h"
#include "cli_run.h"
#include "test_helpers.h"

namespace {

namespace fs = std::filesystem;

using arbormesh::test::RunResult;

/// `arbormesh ARGS`, stdout and stderr together (stdout alone with merge = false).
RunResult run(const std::string& args, bool merge = true) { return arbormesh::test::run_arbormesh(args, merge); }

/// A fresh scratch folder for one test.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = arbormesh::test::scratch_dir("config_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_text(path)); }

// A Y: a trunk of radius 0.2 m and two children of 0.1 (one joint, three tubes).
const std::string kYTree = arbormesh::test::test_data_text("y_tree.swc");

/// The most points on any port ring of a mesh's sidecar: --segments-per-circumference.
int most_ring_points(const fs::path& sidecar) {
  int most = 0;
  const nlohmann::json side = read_json(sidecar);
  for (const auto& piece : side["pieces"])
    for (const auto& port : piece["ports"]) most = std::max(most, port["segments"].get<int>());
  return most;
}

nlohmann::json params_json() {
  const auto r = run("params --json", false);
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(r.out);
}

nlohmann::json default_of(const std::string& key) {
  const nlohmann::json params = params_json();
  for (const auto& o : params["commands"]["mesh"])
    if (o["key"] == key) return o["default"];
  ADD_FAILURE() << "params has no " << key;
  return nullptr;
}

}  // namespace

// Every option `mesh --help` shows is in `params` with a default of its type and a unit; params
// lists nothing --help does not. An option added to mesh without a unit fails here.
TEST(Params, ListsEveryOptionOfMeshHelpWithDefaultAndUnit) {
  const auto help = run("mesh --help", false);
  ASSERT_EQ(help.status, 0);
  std::set<std::string> in_help;
  const std::regex flag(R"(^\s+(?:-\w,)?--([a-z][a-z0-9-]*))");
  std::istringstream lines(help.out);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, flag) && m[1] != "help") in_help.insert(m[1]);
  }
  ASSERT_GT(in_help.size(), 30u) << help.out;
  const nlohmann::json mesh = params_json()["commands"]["mesh"];
  std::set<std::string> in_params;
  for (const auto& o : mesh) {
    const std::string key = o["key"];
    in_params.insert(key);
    EXPECT_TRUE(o["unit"].is_string() && !o["unit"].get<std::string>().empty()) << key << ": no unit";
    ASSERT_TRUE(o.contains("default")) << key;
    const std::string type = o["type"];
    const nlohmann::json& d = o["default"];
    const bool of_its_type = type == "number"    ? d.is_number()
                             : type == "integer" ? d.is_number_integer()
                             : type == "string"  ? d.is_string()
                             : type == "boolean" ? d.is_boolean()
                             : type == "list"    ? d.is_array()
                                                 : false;
    EXPECT_TRUE(of_its_type) << key << ": type " << type << ", default " << d;
    EXPECT_FALSE(o["table"].get<std::string>().empty()) << key;
  }
  EXPECT_EQ(in_help, in_params);
  // The text form names each of them, and no unit is unknown.
  const auto text = run("params", false);
  ASSERT_EQ(text.status, 0);
  for (const auto& key : in_help) EXPECT_NE(text.out.find("--" + key), std::string::npos) << key;
  EXPECT_EQ(text.out.find("   ?"), std::string::npos) << text.out;
  // check and convert: their own options are listed too.
  EXPECT_NE(text.out.find("arbormesh check"), std::string::npos);
  EXPECT_NE(text.out.find("--json"), std::string::npos);
}

// The defaults params shows are the ones mesh uses: a default TOML read back changes nothing.
TEST(Params, DefaultTomlIsReadBackAsTheDefaults) {
  const fs::path d = fresh_dir("default_toml");
  const auto toml = run("params --toml", false);
  ASSERT_EQ(toml.status, 0);
  const std::string path = write_text(d / "defaults.toml", toml.out);
  const auto r = run("params --json --config " + path, false);
  ASSERT_EQ(r.status, 0) << run("params --json --config " + path).out;
  for (const auto& o : nlohmann::json::parse(r.out)["commands"]["mesh"])
    EXPECT_FALSE(o.contains("value")) << o["key"] << " read as set: " << o["value"];
}

// A TOML file sets options (seen in the mesh: the ring points); so does JSON, at the top level
// or in a group's table; the command line wins over the file.
TEST(Config, TomlAndJsonSetOptionsAndTheCommandLineWins) {
  const fs::path d = fresh_dir("sets");
  const std::string tree = write_text(d / "y.swc", kYTree);
  const int def = default_of("segments-per-circumference").get<int>();
  ASSERT_NE(def, 12);
  ASSERT_NE(def, 16);

  auto ring_points = [&](const std::string& name, const std::string& args) {
    const auto r = run("mesh " + tree + " -o " + (d / (name + ".msh")).string() + " -q " + args);
    EXPECT_EQ(r.status, 0) << r.out;
    return most_ring_points(d / (name + ".parts.json"));
  };
  EXPECT_EQ(ring_points("default", ""), def);
  const std::string toml =
      write_text(d / "c.toml", "# sizing\n[sizing]\nsegments-per-circumference = 12\n\n[volume]\nmesher = \"tetgen\"\n");
  EXPECT_EQ(ring_points("toml", "--config " + toml), 12);
  const std::string top = write_text(d / "top.toml", "segments_per_circumference = 12\n");
  EXPECT_EQ(ring_points("toml_top", "--config " + top), 12);
  const std::string json = write_text(d / "c.json", "{\n  \"sizing\": {\"segments-per-circumference\": 16}\n}\n");
  EXPECT_EQ(ring_points("json", "--config " + json), 16);
  const std::string json_top = write_text(d / "top.json", "{\"segments-per-circumference\": 16, \"taper\": true}\n");
  EXPECT_EQ(ring_points("json_top", "--config " + json_top), 16);
  EXPECT_EQ(ring_points("cli_wins", "--config " + toml + " --segments-per-circumference 16"), 16);
  EXPECT_EQ(ring_points("cli_wins_before", "--segments-per-circumference 16 --config " + toml), 16);
  // The report records what was used.
  const auto r = run("mesh " + tree + " -o " + (d / "rep.msh").string() + " -q --config " + toml +
                     " --shrink 0.3 --report " + (d / "rep.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json rep = read_json(d / "rep.json");
  EXPECT_EQ(rep["configuration"]["sizing"]["segments-per-circumference"], 12);
  EXPECT_EQ(rep["configuration"]["sizing"]["shrink"], 0.3);
  EXPECT_EQ(rep["configuration"]["volume"]["mesher"], "tetgen");
  EXPECT_FALSE(rep["configuration"].contains("options") && rep["configuration"]["options"].contains("report"));
}

// Bad config files: exit 1, `FILE:LINE: key` in the message, nothing written.
TEST(Config, BadFilesNameFileLineAndKey) {
  const fs::path d = fresh_dir("bad");
  const std::string tree = write_text(d / "y.swc", kYTree);
  struct Case {
    std::string name, text;
    int line;
    std::string key;
  };
  const std::vector<Case> cases = {
      {"unknown.toml", "[sizing]\nshrink = 0.3\nsegmnts-per-circumference = 12\n", 3, "segmnts-per-circumference"},
      {"type.toml", "shrink = \"a lot\"\n", 1, "shrink"},
      {"int.toml", "\n[sizing]\nmin-segments = 8.5\n", 3, "min-segments"},
      {"range.toml", "[sizing]\n\nshrink = 2.0\n", 3, "shrink"},
      {"choice.toml", "mesher = \"netgen\"\n", 1, "mesher"},
      {"table.toml", "[volume]\nshrink = 0.3\n", 2, "shrink"},
      {"no_table.toml", "[sizes]\nshrink = 0.3\n", 2, "sizes"},
      {"output.toml", "report = \"r.json\"\n", 1, "report"},
      {"twice.toml", "shrink = 0.3\n[sizing]\nshrink = 0.4\n", 3, "shrink"},
      {"syntax.toml", "[sizing]\nshrink = = 0.3\n", 2, ""},
      {"unknown.json", "{\n  \"sizing\": {\n    \"shrinkk\": 0.3\n  }\n}\n", 3, "shrinkk"},
      {"type.json", "{\n  \"taper\": 1\n}\n", 2, "taper"},
      {"range.json", "{\"volume\": {\n \"min-dihedral\": 40}}\n", 2, "min-dihedral"},
      {"twice.json", "{\n\"shrink\": 0.3,\n\"shrink\": 0.4\n}\n", 3, "shrink"},
      {"syntax.json", "{\n\"shrink\": 0.3,,\n}\n", 2, ""},
  };
  for (const auto& c : cases) {
    const std::string path = write_text(d / c.name, c.text);
    const fs::path out = d / (c.name + ".msh");
    const auto r = run("mesh " + tree + " -o " + out.string() + " --config " + path);
    EXPECT_EQ(r.status, 1) << c.name << ": " << r.out;
    const std::string where = "arbormesh: error: " + path + ":" + std::to_string(c.line) + ": ";
    EXPECT_NE(r.out.find(where), std::string::npos) << c.name << ": " << r.out;
    if (!c.key.empty()) {
      EXPECT_NE(r.out.find(c.key, r.out.find(where)), std::string::npos) << c.name << ": " << r.out;
    }
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  const auto missing = run("mesh " + tree + " -o " + (d / "m.msh").string() + " --config " + (d / "none.toml").string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.out.find((d / "none.toml").string() + ": cannot read"), std::string::npos) << missing.out;
  const auto ext = run("mesh " + tree + " -o " + (d / "m.msh").string() + " --config " + write_text(d / "c.ini", "a=1\n"));
  EXPECT_EQ(ext.status, 1);
  EXPECT_NE(ext.out.find("unknown config format"), std::string::npos) << ext.out;
}

// The effective configuration a run records makes the same mesh, byte for byte: through the
// sidecar itself, the report, and the TOML params writes from the sidecar.
TEST(Config, EffectiveConfigurationMakesTheSameMesh) {
  const fs::path d = fresh_dir("round_trip");
  const std::string tree = write_text(d / "y.swc", kYTree);
  const std::string toml = write_text(d / "c.toml",
                                      "[sizing]\nsegments-per-circumference = 14\ntip-cap-height = 0.7\n"
                                      "[skeleton-regularization]\nmerge-fraction = 0.3\n");
  const auto first = run("mesh " + tree + " -o " + (d / "a.msh").string() + " -q --config " + toml +
                         " --shrink 0.3 --min-dihedral 12.5 --order 2 --report " + (d / "a.json").string());
  ASSERT_EQ(first.status, 0) << first.out;
  const nlohmann::json side = read_json(d / "a.parts.json");
  const auto ver = run("--version", false);
  EXPECT_NE(ver.out.find(side["arbormesh_version"].get<std::string>()), std::string::npos) << ver.out;
  EXPECT_EQ(side["configuration"], read_json(d / "a.json")["configuration"]);
  EXPECT_EQ(side["configuration"]["sizing"]["segments-per-circumference"], 14);
  EXPECT_EQ(side["configuration"]["solver-export"]["order"], 2);

  const auto toml_out = run("params --config " + (d / "a.parts.json").string() + " --toml", false);
  ASSERT_EQ(toml_out.status, 0);
  const std::string effective = write_text(d / "effective.toml", toml_out.out);
  const std::string a = read_text(d / "a.msh");
  ASSERT_FALSE(a.empty());
  for (const std::string& config : {effective, (d / "a.parts.json").string(), (d / "a.json").string()}) {
    const fs::path b = d / "b.msh";
    fs::remove(b);
    const auto again = run("mesh " + tree + " -o " + b.string() + " -q --config " + config);
    ASSERT_EQ(again.status, 0) << config << ": " << again.out;
    EXPECT_TRUE(read_text(b) == a) << config << ": a different mesh";
    EXPECT_EQ(read_json(d / "b.parts.json")["configuration"], side["configuration"]) << config;
  }
  // And a different option is a different mesh (the comparison can fail).
  const auto other = run("mesh " + tree + " -o " + (d / "c.msh").string() + " -q --config " + effective + " --shrink 0.35");
  ASSERT_EQ(other.status, 0) << other.out;
  EXPECT_FALSE(read_text(d / "c.msh") == a);
}

// On a non-terminal: one line per stage, with the counts of the joints, tubes and pieces
// tetrahedralized, then the summary; -q prints nothing at all.
TEST(Progress, LinesPerStageAndSummaryOnANonTerminal) {
  const fs::path d = fresh_dir("progress");
  const std::string tree = write_text(d / "y.swc", kYTree);
  const std::string msh = (d / "y.msh").string();
  const auto r = run("mesh " + tree + " -o " + msh + " -o " + (d / "y.obj").string() + " --report " +
                     (d / "y.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* stage : {": read ", ": regularize\n", ": model\n", ": joints, 1 piece\n", ": tubes, 3 pieces\n",
                            ": surface\n", ": tetrahedralize, 4 pieces\n", ": quality\n", ": export\n"})
    EXPECT_NE(r.out.find(stage), std::string::npos) << stage << " in\n" << r.out;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(arbormesh: \d+\.\d s: joints)"))) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << "no bar drawn on a non-terminal";
  // The summary: trees, elements, quality, time, the files written.
  const nlohmann::json rep = read_json(d / "y.json");
  const auto tets = rep["trees"][0]["volume"]["tetrahedra"].get<std::size_t>();
  EXPECT_NE(r.out.find("arbormesh: meshed 1 tree in "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(std::to_string(tets) + " tetrahedra"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dihedral angles"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 joint, 3 branches"), std::string::npos) << r.out;
  std::size_t at = r.out.find("  wrote ");
  for (const fs::path& file : {d / "y.msh", d / "y.parts.json", d / "y.obj", d / "y.json"}) {
    at = r.out.find(file.string(), at);
    EXPECT_NE(at, std::string::npos) << file << " not listed in order after 'wrote':\n" << r.out;
  }
  const auto quiet = run("mesh " + tree + " -o " + msh + " -q");
  EXPECT_EQ(quiet.status, 0);
  EXPECT_EQ(quiet.out, "");
}

// On a terminal (a pseudo-terminal from script(1)): bars with done/total, cleared at the end.
TEST(Progress, BarOnATerminal) {
  if (std::system("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) (util-linux) not found";
  const fs::path d = fresh_dir("terminal");
  const std::string tree = write_text(d / "y.swc", kYTree);
  const std::string log = (d / "typescript").string();
  const std::string cmd = std::string("script -qec \"") + ARBORMESH_BINARY + " mesh " + tree + " -o " +
                          (d / "y.msh").string() + "\" " + log + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string out = read_text(log);
  EXPECT_NE(out.find("tetrahedralize"), std::string::npos) << out;
  EXPECT_NE(out.find("4/4"), std::string::npos) << out;
  EXPECT_NE(out.find("\r\033[K"), std::string::npos) << out;
  EXPECT_EQ(out.find(": tubes, 3 pieces\n"), std::string::npos) << "no stage lines on a terminal";
  EXPECT_NE(out.find("arbormesh: meshed 1 tree"), std::string::npos) << out;
}

TEST(Progress, DurationsAreMinutesAndSeconds) {
  EXPECT_EQ(arbormesh::core::format_duration(0.4), "0:00");
  EXPECT_EQ(arbormesh::core::format_duration(59.6), "1:00");
  EXPECT_EQ(arbormesh::core::format_duration(754), "12:34");
  EXPECT_EQ(arbormesh::core::format_duration(3725), "1:02:05");
}
