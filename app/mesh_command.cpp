#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"
#include "arbormesh/core/log.h"
#include "arbormesh/core/progress.h"
#include "arbormesh/core/thread_limit.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/pipeline/quad_outputs.h"
#include "arbormesh/pipeline/report_html.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/volume/materials.h"
#include "arbormesh/volume/tetrahedralize.h"
#include "arbormesh/volume/writers.h"
#include "cloud_options.h"
#include "commands.h"
#include "config.h"
#include "input_options.h"
#include "regularize_options.h"
#include "run_summary.h"

namespace arbormesh::app {
namespace {

/// What the command line sets; everything the pipeline takes is in `pipeline`, once.
struct MeshOptions {
  InputOptions input;
  std::vector<std::string> outputs;
  std::string report;
  std::string preview;  ///< --preview: a PNG of the front and side views
  std::string parts = "all";
  bool quads = false;  ///< --quads: the all-quad surface instead of triangles and tetrahedra
  std::string mesher = "tetgen";
  int msh_version = 41;
  bool binary = false;
  pipeline::MeshTreeOptions pipeline;
  RegularizeCli regularize;
  std::string on_collision = "prune";
  std::string materials;  ///< material rule file; empty: the default green wood everywhere
  std::string config;     ///< --config: a TOML or JSON file of these options
};

double peak_memory_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool has_extension(const std::string& path, const std::string& ext) {
  return path.size() >= ext.size() && std::equal(ext.rbegin(), ext.rend(), path.rbegin(), [](char a, char b) {
           return a == std::tolower(static_cast<unsigned char>(b));
         });
}

/// The HTML report (pipeline/report_html.h), with the run's figures taken from the JSON report.
void write_html_report(const std::string& path, const std::vector<skeleton::Tree>& trees,
                       const std::vector<pipeline::MeshTreeResult>& results, const nlohmann::json& report,
                       const std::vector<pipeline::Output>& outputs, const pipeline::MeshTreeOptions& options) {
  std::vector<pipeline::ReportTree> items;
  for (std::size_t k = 0; k < results.size(); ++k) items.push_back({&results[k], &trees[k]});
  pipeline::ReportRun run;
  run.input = report.at("input").get<std::string>();
  for (const auto& out : outputs) run.outputs.push_back(out.path);
  run.seconds_read = report.at("seconds_read").get<double>();
  run.seconds_export = report.at("seconds_export").get<double>();
  run.seconds_total = report.at("seconds_total").get<double>();
  run.peak_memory_mib = report.at("peak_memory_mib").get<double>();
  run.peak_memory_mesher_mib = report.at("peak_memory_mesher_mib").get<double>();
  run.options = pipeline::describe_options(options);
  run.json = report.dump();
  const std::string html = pipeline::report_html(items, run);
  core::write_file_atomically(path, [&](std::ostream& out) { out << html; });
}

}  // namespace

CommandRunner add_mesh_command(CLI::App& app) {
  auto o = std::make_shared<MeshOptions>();
  CLI::App* cmd = app.add_subcommand("mesh", "Mesh a tree: skin-surface joints, tube branches, tetrahedra");
  add_input_options(*cmd, o->input);
  add_cloud_options(*cmd, o->input);  // a point cloud is skeletonized first
  cmd->add_option("-o,--output", o->outputs,
                  "Output file(s) by extension: .msh (Gmsh 4.1), .vtu, .inp (Abaqus/CalculiX); surface only: .obj, "
                  ".ply, .stl, .off. "
                  "Several trees give one file per tree named with _<K>")
      ->required();
  cmd->add_option("--report", o->report,
                  "Write a JSON report: input statistics, per-stage seconds, counts, peak memory, the arbormesh "
                  "version and the effective configuration. A name ending in .html gives one self-contained "
                  "page instead: shaded views by part kind, branch order and element quality, the worst joint "
                  "close up, quality histograms, stage times and memory, regularization and warnings drawn on "
                  "the skeleton, the options");
  cmd->add_option("--config", o->config,
                  "Read options from this file: TOML or JSON, keys = option names without dashes, at the top level "
                  "or in the [table] of their group (arbormesh params lists them); or an earlier run's report or "
                  ".parts.json, to make its mesh again. Options on the command line win over the file");
  cmd->add_option("--preview", o->preview,
                  "Write a PNG of the tree's shaded front and side views, coloured by part kind (trunk, "
                  "branch, joint), for thumbnails; several trees give one file per tree named with _<K>");
  cmd->add_option("--parts", o->parts, "Pieces to build: all, joints or branches (the last two: surfaces only)")
      ->check(CLI::IsMember({"all", "joints", "branches"}));
  cmd->add_flag("--quads", o->quads,
                "Write the all-quad surface (paper section 5) instead: joints' quad patches and quad tubes, caps "
                "and base, welded at the port rings, one piece id per face; outputs .obj (f a b c d), .ply, .vtu "
                "(VTK_QUAD) or .msh (quadrangles, a physical surface per piece plus base); no tetrahedra. Ring "
                "counts are rounded up to even numbers. With --parts joints: the joints' patches alone, open at "
                "their rings");
  const char* sizing = "Sizing";
  cmd->add_option("--segments-per-circumference", o->pipeline.model.segments_per_circumference,
                  "Points on the ring of the thickest branch; sets the edge length of the whole tree "
                  "(circumference / this; paper: 30). Thinner branches get fewer points, down to --min-segments")
      ->check(CLI::Range(6, 400))
      ->group(sizing);
  cmd->add_option("--min-segments", o->pipeline.model.min_segments, "Fewest points on a port ring (thin twigs)")
      ->check(CLI::Range(6, 400))
      ->group(sizing);
  cmd->add_option("--shrink", o->pipeline.model.skin_shrink,
                  "Skin surface shrink factor (paper: 0.25); ball placement keeps the ports on the skin of this one")
      ->check(CLI::Range(0.05, 0.95))
      ->group(sizing);
  cmd->add_option("--max-skin-excess", o->pipeline.joint.max_skin_excess,
                  "Largest excess of a joint's closed skin over its balls' union volume (0.2: 1.2 x) before "
                  "its shrink factor is raised in steps of 0.1 (crowded joints bulge at 0.25); 0 keeps --shrink")
      ->check(CLI::Range(0.0, 10.0))
      ->group(sizing);
  cmd->add_option("--max-joint-balls", o->pipeline.joint.max_balls,
                  "Most balls one merged joint may have; a joint with more fails at once naming it (its work and "
                  "memory grow with them: a leafy MTG merges whole crowns into one joint)")
      ->check(CLI::Range(1, 1000000))
      ->group(sizing);
  cmd->add_option("--max-joint-memory", o->pipeline.joint.max_memory_mib,
                  "Most memory one joint's skin may take, MiB (estimated before it is built, counted while it "
                  "is); a joint past it fails at once naming it")
      ->check(CLI::Range(1.0, 1e7))
      ->group(sizing);
  cmd->add_option("--max-shrink", o->pipeline.joint.max_shrink,
                  "Largest shrink factor --max-skin-excess may raise a joint's to")
      ->check(CLI::Range(0.05, 0.95))
      ->group(sizing);
  add_regularize_options(*cmd, o->regularize);
  cmd->add_option("--on-collision", o->on_collision,
                  "Branches passing through other branches or joints: prune the thinner one (at its parent, "
                  "reported) or fail naming both")
      ->check(CLI::IsMember({"prune", "fail"}))
      ->capture_default_str();
  const char* vol = "Volume";
  cmd->add_option("--mesher", o->mesher, "Tetrahedral mesher: tetgen or gmsh")
      ->check(CLI::IsMember({"tetgen", "gmsh"}))
      ->group(vol);
  cmd->add_option("--max-radius-edge", o->pipeline.volume.tet.max_radius_edge, "Quality bound: radius-edge ratio of tetrahedra")
      ->check(CLI::Range(1.1, 10.0))
      ->group(vol);
  cmd->add_option("--min-dihedral", o->pipeline.volume.tet.min_dihedral_deg, "Quality bound: minimum dihedral angle, degrees")
      ->check(CLI::Range(0.0, 25.0))
      ->group(vol);
  cmd->add_option("--size-factor", o->pipeline.volume.tet.size_factor,
                  "Interior element size relative to the one graded from the surface (< 1 refines the inside; "
                  "the surface is refined with --segments-per-circumference)")
      ->check(CLI::Range(0.05, 10.0))
      ->capture_default_str()
      ->group(vol);
  cmd->add_option(
         "--debug-dir", o->pipeline.debug_dir,
         "Write diagnostics here: per joint its balls (joint_N.balls.csv, .balls.off) and its surface "
         "before cutting, before remeshing and at the end (joint_N.skin.off, .cut.off, .surface.off); "
         "every piece that fails to tetrahedralize or needs a fallback mesher, closed with its port disks "
         "(NAME.off)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--threads", o->pipeline.threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--msh-version", o->msh_version, "MSH format version: 41 (4.1) or 22 (2.2)")
      ->transform(CLI::Transformer(std::map<std::string, int>{{"4.1", 41}, {"2.2", 22}, {"41", 41}, {"22", 22}}));
  cmd->add_flag("--binary", o->binary, "Binary .msh (MSH 4.1 only; ASCII by default)");
  const char* solver = "Solver export";
  cmd->add_option("--order", o->pipeline.order,
                  "Element order of volume outputs: 1 (4-node tetrahedra) or 2 (10-node, mid-edge nodes on the "
                  "tube or skin)")
      ->check(CLI::IsMember({1, 2}))
      ->group(solver);
  cmd->add_option("--materials", o->materials,
                  "Material rule file (JSON): orthotropic wood constants per part kind, branch order, radius "
                  "range or input attribute; physical volumes become one per material. Default: green black "
                  "walnut (USDA Wood Handbook) everywhere")
      ->group(solver);
  cmd->add_option("--tip-cap-height", o->pipeline.branch.tip_cap_height,
                  "Height of the rounded cap closing each branch tip, in tip radii (1 = hemisphere, 0 = flat)")
      ->check(CLI::Range(0.0, 4.0))
      ->group(sizing);
  cmd->footer(
      "Lengths are in the input's units (see --length-unit / --to-unit); every output says its unit.\n"
      "Examples:\n"
      "  arbormesh mesh walnut.mtg -o walnut.msh -o walnut.vtu --report walnut.json\n"
      "  arbormesh mesh tree.mtg -o tree.msh --report tree.html --preview tree.png  # pictures\n"
      "  arbormesh mesh tree.mtg -o tree.ply                  # surface only, no tetrahedra\n"
      "  arbormesh mesh tree.mtg -o tree.inp --order 2 --materials wood.json  # CalculiX deck, C3D10\n"
      "  arbormesh mesh tree.mtg -o joints.ply --parts joints # the joint pieces, open at their ports\n"
      "  arbormesh mesh tree.mtg --quads -o tree.obj          # the all-quad surface (.obj .ply .vtu .msh)\n"
      "  arbormesh mesh tree.mtg -o tree.msh --config tree.toml --shrink 0.3  # options from a file, one overridden\n"
      "  arbormesh mesh tree.mtg -o again.msh --config tree.parts.json        # the same mesh as tree.msh\n"
      "  arbormesh mesh scan.las -o tree.msh     # a point cloud: skeletons first (arbormesh skeleton), tree_<K>.msh");
  return [cmd, o]() {
    if (!cmd->parsed()) return -1;
    // An error leaves the terminal's status line empty for its message.
    struct ClearStatusLine {
      ~ClearStatusLine() { core::progress_clear(); }
    } clear_status_line;
    if (!o->config.empty()) apply_config_file(*cmd, o->config);
    pipeline::MeshTreeOptions& po = o->pipeline;
    po.build_surface = po.build_volume = false;
    po.quads = o->quads;
    if (o->quads) {
      for (const auto& out : o->outputs)
        if (!pipeline::is_quad_format(out))
          throw core::InputError(out, 0, "--quads writes the all-quad surface: name it .obj, .ply, .vtu or .msh");
      // A disk closed by quads has an even boundary: every ring gets an even point count.
      po.model.segment_multiple = std::max(po.model.segment_multiple, 2);
      po.build_surface = true;  // the triangle surface: its volume for the report, the HTML pictures
    }
    for (const auto& out : o->outputs) {
      if (o->quads) break;
      if (!volume::is_surface_format(out) && !volume::is_volume_format(out))
        throw core::InputError(out, 0, "unknown output format (accepted: .msh, .vtu, .inp, .obj, .ply, .stl, .off)");
      po.build_surface |= volume::is_surface_format(out);
      po.build_volume |= volume::is_volume_format(out);
    }
    if (!o->preview.empty() && !has_extension(o->preview, ".png"))
      throw core::InputError("--preview " + o->preview + ": the preview is a PNG picture (name it .png)");
    if (o->binary && o->msh_version == 22)
      throw core::InputError("--binary is for MSH 4.1; MSH 2.2 is written as ASCII (omit --binary or --msh-version 2.2)");
    po.parts = o->parts == "joints" ? pipeline::Parts::joints : o->parts == "branches" ? pipeline::Parts::branches
                                                                                       : pipeline::Parts::all;
    if (po.build_volume && po.parts != pipeline::Parts::all)
      throw core::InputError("--parts " + o->parts + " writes surfaces only (.obj, .ply, .stl, .off)");
    if (!o->materials.empty())
      po.materials = std::make_shared<const volume::MaterialRules>(volume::read_material_rules(o->materials));
    po.regularize = !o->regularize.off;
    po.regularization = o->regularize.options;
    po.on_collision = o->on_collision == "fail" ? skeleton::CollisionPolicy::fail : skeleton::CollisionPolicy::prune;
    po.volume.tet.mesher = o->mesher == "gmsh" ? volume::Mesher::gmsh : volume::Mesher::tetgen;
    // Mesher workers are forked now, while this process is small (see start_mesher_workers).
    if (po.build_volume) volume::start_mesher_workers(po.threads);
    const auto t0 = std::chrono::steady_clock::now();
    core::progress_stage("read " + o->input.path);
    const auto trees = load_trees(o->input);
    const double read_s = seconds_since(t0);
    // What makes this mesh again (--config reads it back from the report or the sidecar).
    const nlohmann::json configuration = effective_configuration(*cmd);
    nlohmann::json report;
    report["arbormesh_version"] = version();
    report["configuration"] = configuration;
    report["input"] = o->input.path;
    report["seconds_read"] = read_s;
    report["trees"] = nlohmann::json::array();
    // Every tree is meshed before any file is written: a failure leaves no output behind.
    std::vector<pipeline::MeshTreeResult> results;
    results.reserve(trees.size());
    for (std::size_t k = 0; k < trees.size(); ++k) {
      if (trees.size() > 1) core::progress_stage("tree " + std::to_string(k) + " of " + std::to_string(trees.size()));
      results.push_back(pipeline::mesh_tree(trees[k], po));
      report["trees"].push_back(nlohmann::json::parse(pipeline::report_json(results.back().report)));
    }
    std::vector<pipeline::Output> outputs;
    for (std::size_t k = 0; k < results.size(); ++k)
      for (const auto& out : o->outputs) outputs.push_back({&results[k], skeleton::per_tree_path(out, k, results.size())});
    if (!o->preview.empty())
      for (std::size_t k = 0; k < results.size(); ++k)
        outputs.push_back({&results[k], skeleton::per_tree_path(o->preview, k, results.size())});
    volume::ExportOptions ex;
    ex.msh_version = o->msh_version;
    ex.binary = o->binary;
    const auto tw = std::chrono::steady_clock::now();
    core::progress_stage("export");
    {
      // The .msh writer formats on all threads; --threads bounds it as it bounds the stages.
      const core::ThreadLimit limit(po.threads);
      pipeline::write_outputs(outputs, ex, {version(), configuration.dump()});
    }
    // Every file written, in order, for the summary.
    std::vector<std::string> written;
    std::vector<const pipeline::MeshTreeResult*> with_sidecar;
    for (const auto& out : outputs) {
      written.push_back(out.path);
      if (volume::is_volume_format(out.path) &&
          std::find(with_sidecar.begin(), with_sidecar.end(), out.result) == with_sidecar.end()) {
        with_sidecar.push_back(out.result);
        written.push_back(pipeline::sidecar_path(out.path));
      }
    }
    report["seconds_export"] = seconds_since(tw);
    report["seconds_total"] = seconds_since(t0);
    report["peak_memory_mib"] = peak_memory_mib();
    // TetGen and Gmsh run in processes of their own (one per worker at a time): their peak.
    report["peak_memory_mesher_mib"] = volume::mesher_peak_memory_mib();
    report["mesher_workers"] = volume::mesher_workers();
    if (!o->report.empty()) {
      if (has_extension(o->report, ".html") || has_extension(o->report, ".htm"))
        write_html_report(o->report, trees, results, report, outputs, po);
      else
        core::write_file_atomically(o->report, [&](std::ostream& out) { out << report.dump(2) << "\n"; });
      written.push_back(o->report);
    }
    core::progress_clear();
    if (core::log_level() <= core::LogLevel::warning)  // not with -q
      std::cerr << run_summary(results, report["seconds_total"].get<double>(), report["peak_memory_mib"].get<double>(),
                               written);
    return 0;
  };
}

}  // namespace arbormesh::app
