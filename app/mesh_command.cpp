#include <sys/resource.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "arbormesh/core/thread_limit.h"
#include "arbormesh/skeleton/collisions.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/union_volume.h"
#include "arbormesh/volume/assemble.h"
#include "arbormesh/volume/materials.h"
#include "arbormesh/volume/quality.h"
#include "arbormesh/volume/tetrahedralize.h"
#include "arbormesh/volume/writers.h"
#include "commands.h"
#include "input_options.h"
#include "pipeline.h"
#include "regularize_options.h"
#include "sidecar.h"

namespace arbormesh::app {
namespace {

struct MeshOptions {
  InputOptions input;
  std::vector<std::string> outputs;
  std::string report;
  std::string parts = "all";
  std::string mesher = "tetgen";
  int msh_version = 41;
  bool binary = false;
  PipelineOptions pipeline;
  volume::VolumeOptions volume;
  RegularizeCli regularize;
  std::string on_collision = "prune";
  int order = 1;          ///< element order of volume outputs: 1 or 2
  std::string materials;  ///< material rule file; empty: the default green wood everywhere
  std::shared_ptr<const volume::MaterialRules> rules;  ///< read once, before any tree is meshed
};

/// Centre lines of the pieces (for second-order boundary nodes and material frames): the swept
/// path of a branch, a line along the fibre through the joint's first skeleton node.
void add_centre_lines(const skeleton::Tree& tree, const skeleton::TreeModel& model, const std::vector<core::Piece>& pieces,
                      std::vector<volume::PieceInfo>& infos) {
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const core::Piece& p = pieces[i];
    volume::PieceInfo& info = infos[i];
    if (p.kind == core::PieceKind::joint) {
      const auto& j = model.joints.at(static_cast<std::size_t>(p.id));
      if (j.nodes.empty()) continue;
      const Eigen::Vector3d c = tree.nodes.at(static_cast<std::size_t>(j.nodes[0])).position;
      const double reach = 10.0 * std::max(p.radius, 1e-12);
      info.centre_line = {c - reach * p.fibre, c + reach * p.fibre};
    } else {
      const auto& b = model.branches.at(static_cast<std::size_t>(p.id));
      info.centre_line = b.path;
      info.centre_radius = b.path_radius;
    }
  }
}

/// Kind, order, radius and input attributes of each piece, for the material rules.
std::vector<volume::PieceFacts> piece_facts(const skeleton::Tree& tree, const std::vector<core::Piece>& pieces) {
  std::vector<volume::PieceFacts> out;
  for (const auto& p : pieces) {
    volume::PieceFacts f;
    f.kind = p.kind;
    f.branch_order = p.branch_order;
    f.radius = p.radius;
    for (const auto& name : tree.attribute_names) {
      std::string value;
      for (int n : p.skeleton_nodes) {
        const std::string& v = tree.attribute(n, name);
        if (!v.empty()) {
          value = v;
          break;
        }
      }
      f.attributes.emplace_back(name, value);
    }
    out.push_back(std::move(f));
  }
  return out;
}

/// Handles of a joint piece (one edge-connected surface with one boundary loop per port):
/// V - E + F = 2 - 2 g - b. A handle is where the balls of two of its branches meet again away
/// from the joint (see joints/ README); the whole tree's surface has the sum of its joints'.
int joint_handles(const core::Piece& p) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * p.surface.triangles.size());
  std::vector<char> used(p.surface.positions.size(), 0);
  for (const auto& t : p.surface.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      edges.emplace_back(std::min(a, b), std::max(a, b));
      used[static_cast<std::size_t>(a)] = 1;
    }
  std::sort(edges.begin(), edges.end());
  const long e = std::unique(edges.begin(), edges.end()) - edges.begin();
  const long v = std::count(used.begin(), used.end(), 1);
  const long chi = v - e + static_cast<long>(p.surface.triangles.size());
  return static_cast<int>((2 - static_cast<long>(p.ports.size()) - chi) / 2);
}

double peak_memory_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Meshes one tree; returns its report entry and adds the writing of its outputs to `writes`
/// (run only once every tree has been meshed, so a failure leaves no file behind).
nlohmann::json mesh_tree(const skeleton::Tree& input, std::size_t k, std::size_t n_trees, const MeshOptions& o,
                         std::vector<std::function<void()>>& writes) {
  nlohmann::json rep;
  StageTimes times;
  auto t0 = std::chrono::steady_clock::now();
  skeleton::RegularizeReport reg;
  skeleton::Tree tree = o.regularize.off ? input : skeleton::regularize_tree(input, o.regularize.options, &reg);
  rep["regularization"] = reg.lines;
  rep["regularized_nodes"] = tree.nodes.size();
  for (const auto& line : reg.lines) core::log_info("regularize", line);
  times.add("regularize", seconds_since(t0));
  t0 = std::chrono::steady_clock::now();
  skeleton::TreeModel model = skeleton::build_tree_model(tree, o.pipeline.model);
  skeleton::CollisionReport collisions;
  skeleton::resolve_collisions(tree, model, o.pipeline.model,
                               o.on_collision == "fail" ? skeleton::CollisionPolicy::fail : skeleton::CollisionPolicy::prune,
                               &collisions);
  for (const auto& line : collisions.lines) core::log_info("collisions", line);
  rep["collisions"] = collisions.lines;
  times.add("model", seconds_since(t0));
  const std::vector<core::Piece> pieces = build_pieces(tree, model, o.pipeline, times);
  std::vector<volume::PieceInfo> piece_info = volume::piece_infos(pieces);
  add_centre_lines(tree, model, pieces, piece_info);
  const auto infos = std::make_shared<const std::vector<volume::PieceInfo>>(std::move(piece_info));
  volume::ExportOptions ex;
  ex.unit = tree.unit;
  ex.msh_version = o.msh_version;
  ex.binary = o.binary;

  bool want_surface = false, want_volume = false;
  for (const auto& out : o.outputs) {
    want_surface |= volume::is_surface_format(out);
    want_volume |= volume::is_volume_format(out);
  }
  std::size_t tri = 0;
  for (const auto& p : pieces) tri += p.surface.triangles.size();
  rep["pieces"] = {{"joints", std::count_if(pieces.begin(), pieces.end(), [](const core::Piece& p) { return p.kind == core::PieceKind::joint; })},
                   {"branches", std::count_if(pieces.begin(), pieces.end(), [](const core::Piece& p) { return p.kind != core::PieceKind::joint; })},
                   {"ports", model.ports.size()},
                   {"surface_triangles", tri}};
  int handles = 0;
  nlohmann::json with_handles = nlohmann::json::array();
  for (const auto& p : pieces)
    if (p.kind == core::PieceKind::joint)
      if (const int g = joint_handles(p); g > 0) {
        handles += g;
        with_handles.push_back(p.name);
      }
  rep["pieces"]["handles"] = handles;  // the whole surface's genus
  rep["pieces"]["joints_with_handles"] = with_handles;
  nlohmann::json raised = nlohmann::json::array();
  for (const auto& p : pieces)
    if (p.kind == core::PieceKind::joint && p.skin_shrink > o.pipeline.joint.shrink) raised.push_back(p.name);
  rep["pieces"]["joints_with_raised_shrink"] = raised;  // their skins would have bulged
  if (want_surface) {
    t0 = std::chrono::steady_clock::now();
    auto s = std::make_shared<volume::AssembledSurface>();
    if (o.pipeline.parts != Parts::all) {
      // Only some parts: write them as they are, open at their ports.
      for (std::size_t i = 0; i < pieces.size(); ++i) {
        const int off = static_cast<int>(s->mesh.positions.size());
        s->mesh.positions.insert(s->mesh.positions.end(), pieces[i].surface.positions.begin(),
                                 pieces[i].surface.positions.end());
        std::vector<char> base(pieces[i].surface.triangles.size(), 0);
        for (int f : pieces[i].base_faces) base[static_cast<std::size_t>(f)] = 1;
        for (std::size_t f = 0; f < pieces[i].surface.triangles.size(); ++f) {
          const auto& t = pieces[i].surface.triangles[f];
          s->mesh.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
          s->mesh.face_tags.push_back(static_cast<int>(i));
          s->face_kind.push_back(base[f] ? volume::SurfaceTag::base : volume::SurfaceTag::bark);
        }
      }
    } else {
      *s = volume::assemble_surface(pieces, model.ports);
    }
    rep["surface"] = {{"vertices", s->mesh.positions.size()}, {"triangles", s->mesh.triangles.size()}};
    if (o.pipeline.parts == Parts::all) {
      // The closed surface's volume against the skeleton's (union of capsules and balls).
      const double enclosed = core::enclosed_volume(s->mesh);
      const skeleton::UnionVolume uv = skeleton::skeleton_union_volume(model);
      rep["surface"]["enclosed_volume"] = enclosed;
      rep["surface"]["skeleton_union_volume"] = uv.volume;
      rep["surface"]["volume_ratio"] = uv.volume > 0 ? enclosed / uv.volume : 0.0;
    }
    times.add("surface", seconds_since(t0));
    for (const auto& out : o.outputs)
      if (volume::is_surface_format(out))
        writes.push_back([s, infos, ex, path = skeleton::per_tree_path(out, k, n_trees)] {
          volume::write_surface(path, *s, *infos, ex);
        });
  }
  if (want_volume) {
    if (o.pipeline.parts != Parts::all)
      throw core::InputError("--parts " + o.parts + " writes surfaces only (.obj, .ply, .stl, .off)");
    t0 = std::chrono::steady_clock::now();
    auto output = std::make_shared<volume::VolumeOutput>();
    std::vector<std::string> fallbacks;
    output->mesh = volume::mesh_volume(pieces, model.ports, o.volume, &fallbacks);
    const core::TetMesh* mesh = &output->mesh;
    times.add("tetrahedralize", seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    const volume::ConformityReport c = volume::check_conformity(*mesh);
    times.add("check", seconds_since(t0));
    if (!c.ok())
      throw core::MeshingError("the stitched mesh is not conforming: " + std::to_string(c.nonconforming_faces) +
                               " bad faces, " + std::to_string(c.inverted) + " inverted elements, " +
                               std::to_string(c.unused_nodes) + " unused nodes");
    rep["volume"] = {{"nodes", mesh->positions.size()},
                     {"tetrahedra", mesh->tets.size()},
                     {"boundary_faces", mesh->boundary.size()},
                     {"volume", c.volume},
                     {"pieces_meshed_after_a_failure", fallbacks}};
    t0 = std::chrono::steady_clock::now();
    const volume::QualityReport q = volume::measure_quality(*mesh);
    nlohmann::json per_piece = nlohmann::json::object();
    for (std::size_t i = 0; i < q.tets_per_tag.size() && i < pieces.size(); ++i) per_piece[pieces[i].name] = q.tets_per_tag[i];
    rep["quality"] = {{"min_dihedral_deg", q.min_dihedral_deg},
                      {"max_dihedral_deg", q.max_dihedral_deg},
                      {"min_dihedral_percentiles_deg", {{"p1", q.dihedral_p01}, {"p5", q.dihedral_p05}, {"p50", q.dihedral_p50}}},
                      {"max_radius_edge", q.max_radius_edge},
                      {"radius_edge_percentiles", {{"p50", q.radius_edge_p50}, {"p95", q.radius_edge_p95}, {"p99", q.radius_edge_p99}}},
                      {"tets_below_5deg", q.below_5deg},
                      {"tetrahedra_per_piece", per_piece}};
    times.add("quality", seconds_since(t0));
    if (q.below_5deg > 0)
      core::log_warning("mesh", std::to_string(q.below_5deg) + " tetrahedra have a dihedral angle below 5 degrees (min " +
                                    std::to_string(q.min_dihedral_deg) + ")");
    if (o.order == 2) {
      t0 = std::chrono::steady_clock::now();
      volume::SecondOrderReport so;
      output->quadratic = volume::make_second_order(output->mesh, *infos, &so, volume::boundary_edge_nodes(pieces));
      times.add("second_order", seconds_since(t0));
      rep["second_order"] = {{"nodes", mesh->positions.size() + output->quadratic.positions.size()},
                             {"mid_edge_nodes", so.edges},
                             {"boundary_on_tube", so.on_tube},
                             {"boundary_on_surface", so.given},
                             {"boundary_interpolated", so.interpolated},
                             {"boundary_straight", so.straight_boundary},
                             {"boundary_relaxed", so.relaxed},
                             {"interior_curved", so.interior_curved},
                             {"max_relaxed_offset_per_edge_length", so.max_relaxed_offset},
                             {"min_jacobian_ratio", so.min_jacobian_ratio}};
      if (so.relaxed > 0)
        core::log_info("mesh", std::to_string(so.relaxed) +
                                   " boundary mid-edge nodes were moved towards their edge to keep elements valid");
    }
    if (o.rules) {
      std::vector<std::string> names;
      for (const auto& p : pieces) names.push_back(p.name);
      output->materials = volume::assign_materials(*o.rules, piece_facts(tree, pieces), names);
    } else {
      output->materials = volume::default_materials(pieces.size());
      if (tree.unit != "m")
        core::log_warning("mesh", "the default material is in SI units (Pa, kg/m^3) but the mesh is in " +
                                      (tree.unit.empty() ? std::string("an undeclared unit") : tree.unit) +
                                      ": use --to-unit m, or give --materials in consistent units");
    }
    nlohmann::json mats = nlohmann::json::array();
    for (std::size_t m = 0; m < output->materials.materials.size(); ++m) {
      const auto& mt = output->materials.materials[m];
      const auto n = std::count(output->materials.piece_material.begin(), output->materials.piece_material.end(),
                                static_cast<int>(m));
      mats.push_back({{"id", m}, {"name", mt.name}, {"pieces", n}, {"E_L", mt.E_L}, {"density", mt.density}});
    }
    rep["materials"] = mats;
    rep["order"] = o.order;
    std::shared_ptr<const volume::VolumeOutput> done = output;
    for (const auto& out : o.outputs)
      if (volume::is_volume_format(out))
        writes.push_back([done, infos, ex, path = skeleton::per_tree_path(out, k, n_trees)] {
          volume::write_volume(path, *done, *infos, ex);
        });
    // One sidecar per tree beside its first volume output.
    for (const auto& out : o.outputs)
      if (volume::is_volume_format(out)) {
        auto side = std::make_shared<const nlohmann::json>(sidecar_json(tree, model, pieces));
        writes.push_back([side, path = sidecar_path(skeleton::per_tree_path(out, k, n_trees))] {
          write_json_atomically(path, *side);
        });
        break;
      }
  }
  nlohmann::json st;
  for (const auto& [name, s] : times.seconds) st[name] = s;
  rep["seconds"] = st;
  rep["unit"] = tree.unit;
  return rep;
}

}  // namespace

CommandRunner add_mesh_command(CLI::App& app) {
  auto o = std::make_shared<MeshOptions>();
  CLI::App* cmd = app.add_subcommand("mesh", "Mesh a tree: skin-surface joints, tube branches, tetrahedra");
  add_input_options(*cmd, o->input);
  cmd->add_option("-o,--output", o->outputs,
                  "Output file(s) by extension: .msh (Gmsh 4.1), .vtu, .inp (Abaqus/CalculiX); surface only: .obj, "
                  ".ply, .stl, .off. "
                  "Several trees give one file per tree named with _<K>")
      ->required();
  cmd->add_option("--report", o->report, "Write a JSON report: input statistics, per-stage seconds, counts, peak memory");
  cmd->add_option("--parts", o->parts, "Pieces to build: all, joints or branches (the last two: surfaces only)")
      ->check(CLI::IsMember({"all", "joints", "branches"}));
  const char* sizing = "Sizing";
  cmd->add_option("--segments-per-circumference", o->pipeline.model.segments_per_circumference,
                  "Points on the ring of the thickest branch; sets the edge length of the whole tree "
                  "(circumference / this; paper: 30). Thinner branches get fewer points, down to --min-segments")
      ->check(CLI::Range(6, 400))
      ->group(sizing);
  cmd->add_option("--min-segments", o->pipeline.model.min_segments, "Fewest points on a port ring (thin twigs)")
      ->check(CLI::Range(6, 400))
      ->group(sizing);
  cmd->add_option("--shrink", o->pipeline.joint.shrink, "Skin surface shrink factor (paper: 0.25)")
      ->check(CLI::Range(0.05, 0.95))
      ->group(sizing);
  cmd->add_option("--max-skin-excess", o->pipeline.joint.max_skin_excess,
                  "Largest excess of a joint's closed skin over its balls' union volume (0.2: 1.2 x) before "
                  "its shrink factor is raised in steps of 0.1 (crowded joints bulge at 0.25); 0 keeps --shrink")
      ->check(CLI::Range(0.0, 10.0))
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
  cmd->add_option("--max-radius-edge", o->volume.tet.max_radius_edge, "Quality bound: radius-edge ratio of tetrahedra")
      ->check(CLI::Range(1.1, 10.0))
      ->group(vol);
  cmd->add_option("--min-dihedral", o->volume.tet.min_dihedral_deg, "Quality bound: minimum dihedral angle, degrees")
      ->check(CLI::Range(0.0, 25.0))
      ->group(vol);
  cmd->add_option("--size-factor", o->volume.tet.size_factor,
                  "Interior element size relative to the one graded from the surface (< 1 refines the inside; "
                  "the surface is refined with --segments-per-circumference)")
      ->check(CLI::Range(0.05, 10.0))
      ->capture_default_str()
      ->group(vol);
  cmd->add_option(
         "--debug-dir", o->volume.diagnostics_dir,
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
  cmd->add_option("--order", o->order,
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
      "  arbormesh mesh tree.mtg -o tree.ply                  # surface only, no tetrahedra\n"
      "  arbormesh mesh tree.mtg -o tree.inp --order 2 --materials wood.json  # CalculiX deck, C3D10\n"
      "  arbormesh mesh tree.mtg -o joints.ply --parts joints # the joint pieces, open at their ports");
  return [cmd, o]() {
    if (!cmd->parsed()) return -1;
    for (const auto& out : o->outputs)
      if (!volume::is_surface_format(out) && !volume::is_volume_format(out))
        throw core::InputError(out, 0, "unknown output format (accepted: .msh, .vtu, .inp, .obj, .ply, .stl, .off)");
    if (o->binary && o->msh_version == 22)
      throw core::InputError("--binary is for MSH 4.1; MSH 2.2 is written as ASCII (omit --binary or --msh-version 2.2)");
    if (!o->materials.empty())
      o->rules = std::make_shared<const volume::MaterialRules>(volume::read_material_rules(o->materials));
    o->pipeline.joint.edge_nodes = o->pipeline.branch.edge_nodes = o->order == 2;
    o->pipeline.parts = o->parts == "joints" ? Parts::joints : o->parts == "branches" ? Parts::branches : Parts::all;
    o->volume.threads = o->pipeline.threads;
    o->pipeline.debug_dir = o->volume.diagnostics_dir;
    o->volume.tet.mesher = o->mesher == "gmsh" ? volume::Mesher::gmsh : volume::Mesher::tetgen;
    // Mesher workers are forked now, while this process is small (see start_mesher_workers).
    if (std::any_of(o->outputs.begin(), o->outputs.end(), [](const std::string& out) { return volume::is_volume_format(out); }))
      volume::start_mesher_workers(o->pipeline.threads);
    const auto t0 = std::chrono::steady_clock::now();
    const auto trees = load_trees(o->input);
    const double read_s = seconds_since(t0);
    nlohmann::json report;
    report["input"] = o->input.path;
    report["seconds_read"] = read_s;
    report["trees"] = nlohmann::json::array();
    std::vector<std::function<void()>> writes;
    for (std::size_t k = 0; k < trees.size(); ++k) {
      const auto s = skeleton::compute_stats(trees[k]);
      nlohmann::json t = mesh_tree(trees[k], k, trees.size(), *o, writes);
      t["input"] = {{"nodes", s.nodes}, {"joints", s.joints}, {"branches", s.branches}, {"tips", s.tips},
                    {"height", s.height}, {"warnings", trees[k].warnings}};
      report["trees"].push_back(t);
    }
    const auto tw = std::chrono::steady_clock::now();
    {
      // The .msh writer formats on all threads; --threads bounds it as it bounds the stages.
      const core::ThreadLimit limit(o->pipeline.threads);
      for (const auto& write : writes) write();
    }
    report["seconds_export"] = seconds_since(tw);
    report["seconds_total"] = seconds_since(t0);
    report["peak_memory_mib"] = peak_memory_mib();
    // TetGen and Gmsh run in processes of their own (one per worker at a time): their peak.
    report["peak_memory_mesher_mib"] = volume::mesher_peak_memory_mib();
    report["mesher_workers"] = volume::mesher_workers();
    if (!o->report.empty()) {
      std::ofstream out(o->report);
      if (!out) throw core::InputError(o->report, 0, "cannot write the report");
      out << report.dump(2) << "\n";
    }
    return 0;
  };
}

}  // namespace arbormesh::app
