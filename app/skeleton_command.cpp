// `arbormesh skeleton CLOUD -o tree.swc ...`: a laser scan's trees as skeletons (paper §3).

#include <cctype>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/core/log.h"
#include "arbormesh/core/units.h"
#include "arbormesh/skeleton/formats.h"
#include "cloud_options.h"
#include "commands.h"

namespace arbormesh::app {
namespace {

struct SkeletonOptions {
  pipeline::InputOptions input;
  std::vector<std::string> outputs;
  std::string classified;
  bool list_trees = false;
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

/// The trees the options select, with their summaries and numbers in the whole scan.
struct Selection {
  std::vector<skeleton::Tree> trees;
  std::vector<std::size_t> numbers;
};

Selection select_trees(const pipeline::CloudInput& in, int tree, const std::string& path) {
  Selection s;
  const std::size_t n = in.skeleton.trees.size();
  if (tree >= 0 && static_cast<std::size_t>(tree) >= n)
    throw core::InputError(path, 0,
                           "--tree " + std::to_string(tree) + ": the scan holds " + std::to_string(n) +
                               " tree(s), numbered from 0 (--list-trees lists them)");
  for (std::size_t k = 0; k < n; ++k)
    if (tree < 0 || static_cast<std::size_t>(tree) == k) {
      s.trees.push_back(in.skeleton.trees[k]);
      s.numbers.push_back(k);
    }
  return s;
}

std::string point_text(const Eigen::Vector3d& p) {
  return core::format_number(p.x(), "%.3f") + " " + core::format_number(p.y(), "%.3f") + " " +
         core::format_number(p.z(), "%.3f");
}

/// `--list-trees`: one line per tree, positions in the file's coordinates.
void print_tree_list(std::ostream& out, const pipeline::CloudInput& in) {
  const skeleton::PointCloud& c = in.cloud;
  const std::string unit = c.unit.empty() ? "file units" : c.unit;
  out << c.path << ": " << c.size() << " points, " << in.skeleton.trees.size() << " tree(s), "
      << in.skeleton.ground_points << " ground, " << in.skeleton.dropped_points << " dropped; lengths in " << unit
      << "\n";
  out << std::left << std::setw(6) << "tree" << std::setw(40) << "position (x y z at the ground)" << std::setw(10)
      << "height" << std::setw(16) << "trunk diameter" << std::setw(10) << "points" << "wood points\n";
  for (std::size_t k = 0; k < in.skeleton.summaries.size(); ++k) {
    const skeleton::CloudTreeSummary& s = in.skeleton.summaries[k];
    out << std::left << std::setw(6) << k << std::setw(40) << point_text(s.position + c.origin) << std::setw(10)
        << core::format_number(s.height, "%.3f") << std::setw(16) << core::format_number(s.trunk_diameter, "%.3f")
        << std::setw(10) << s.points << s.wood_points << "\n";
  }
}

/// What was done, on stderr (not with -q): the reader's warnings, the limits used per tree and
/// what was dropped (the skeleton's notes), the origin the outputs are in, each stage's time.
void print_run(std::ostream& err, const pipeline::CloudInput& in) {
  const skeleton::PointCloud& c = in.cloud;
  err << c.path << ": " << c.format << ", " << c.size() << " points"
      << (c.has_intensity() ? ", intensity from '" + c.intensity_name + "'" : ", no intensity (sparsity alone)")
      << "\n";
  for (const auto& w : c.warnings) err << "arbormesh: warning: " << w << "\n";
  for (const auto& n : in.skeleton.notes) err << "  " << n << "\n";
  err << "  outputs are in the local origin " << point_text(c.origin)
      << " (file coordinates = output + origin)\n  seconds:";
  for (const auto& [stage, seconds] : in.skeleton.stage_seconds) err << " " << stage << " " << core::format_number(seconds, "%.2f");
  err << "\n";
}

}  // namespace

CommandRunner add_skeleton_command(CLI::App& app) {
  auto o = std::make_shared<SkeletonOptions>();
  CLI::App* cmd = app.add_subcommand("skeleton", "Find the trees of a laser scan and write their skeletons");
  cmd->add_option("CLOUD", o->input.path,
                  "Point cloud: .las (1.0-1.4, uncompressed; .laz must be converted first), .xyz/.txt/.csv/.asc/.pts "
                  "('x y z [intensity ...]' lines), .ply (vertices only)")
      ->required();
  cmd->add_option("-o,--output", o->outputs,
                  "Skeleton file(s): .swc, .mtg (one per tree, named with _<K> when there are several) or .csv/.txt "
                  "(treetools, every tree in one file); in the cloud's local origin (printed)");
  cmd->add_option("--classified", o->classified,
                  "Write the cloud as binary PLY with per-point tree (-1: none), wood (1 wood, 0 leaf, -1 ground or "
                  "dropped) and cluster (the skeleton node it made, -1: none), for CloudCompare or ParaView; local "
                  "coordinates, the origin in a comment");
  cmd->add_flag("--list-trees", o->list_trees,
                "Print each tree's position, height, trunk diameter (at 1.3 m) and point count; -o is optional then");
  cmd->add_option("--tree", o->input.tree, "Write only tree K (0-based, as --list-trees numbers them)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--length-unit", o->input.length_unit,
                  std::string("Unit of the cloud's coordinates (") + core::known_units_help() +
                      "; default undeclared, the thresholds assume metres)");
  cmd->add_option("--input-format", o->input.input_format, "Read CLOUD as a point cloud even if its name says otherwise: cloud")
      ->check(CLI::IsMember({"cloud"}));
  add_cloud_options(*cmd, o->input);
  cmd->footer(
      "Lengths are in the cloud's unit (the defaults assume metres).\n"
      "Examples:\n"
      "  arbormesh skeleton scan.las --list-trees\n"
      "  arbormesh skeleton scan.las -o tree.swc -o tree.mtg --classified labels.ply\n"
      "  arbormesh skeleton scan.las --tree 2 -o tree2.swc --neighbours 10 --bin-size 0.02\n"
      "  arbormesh skeleton cloud.xyz -o tree.swc --intensity-field none   # sparsity alone\n"
      "  arbormesh mesh scan.las -o tree.msh   # the same skeletons, meshed (one tree_<K>.msh per tree)");
  return [cmd, o]() {
    if (!cmd->parsed()) return -1;
    if (o->outputs.empty() && o->classified.empty() && !o->list_trees)
      throw core::InputError("skeleton: give -o FILE (.swc, .mtg, .csv/.txt), --classified FILE.ply or --list-trees");
    for (const auto& out : o->outputs) {
      const std::string ext = lower_extension(out);
      if (ext != ".swc" && ext != ".mtg" && ext != ".csv" && ext != ".txt")
        throw core::InputError(out, 0, "unknown skeleton format (accepted: .swc, .mtg, .csv or .txt for treetools)");
    }
    if (!o->classified.empty() && lower_extension(o->classified) != ".ply")
      throw core::InputError("--classified " + o->classified + ": the labelled cloud is written as PLY (name it .ply)");
    pipeline::InputOptions input = o->input;
    input.input_format = "cloud";
    const pipeline::CloudInput in = pipeline::skeletonize_input(input);
    const bool talk = core::log_level() <= core::LogLevel::warning;  // not with -q
    if (talk) print_run(std::cerr, in);
    if (o->list_trees) print_tree_list(std::cout, in);
    const Selection chosen = select_trees(in, o->input.tree, o->input.path);
    // Every output or none.
    core::AtomicFileSet files;
    std::vector<std::string> written;
    for (const auto& out : o->outputs) {
      const std::string ext = lower_extension(out);
      if (ext == ".csv" || ext == ".txt") {
        files.add(out, [&](const std::string& tmp) { skeleton::write_trees(tmp, chosen.trees); });
        written.push_back(out);
        continue;
      }
      for (std::size_t k = 0; k < chosen.trees.size(); ++k) {
        const std::string target = skeleton::per_tree_path(out, k, chosen.trees.size());
        files.add(target, [&, k](const std::string& tmp) { skeleton::write_trees(tmp, {chosen.trees[k]}); });
        written.push_back(target);
      }
    }
    if (!o->classified.empty()) {
      const std::size_t n = in.cloud.size();
      std::vector<skeleton::PointProperty> labels = {{"tree", false, std::vector<double>(n)},
                                                      {"wood", false, std::vector<double>(n)},
                                                      {"cluster", false, std::vector<double>(n)}};
      for (std::size_t i = 0; i < n; ++i) {
        labels[0].values[i] = in.skeleton.tree_of_point[i];
        labels[1].values[i] = in.skeleton.label_of_point[i];
        labels[2].values[i] = in.skeleton.cluster_of_point[i];
      }
      files.add(o->classified, [&](const std::string& tmp) { skeleton::write_point_cloud_ply(tmp, in.cloud, labels); });
      written.push_back(o->classified);
    }
    files.commit();
    if (talk)
      for (const auto& w : written) std::cerr << "wrote " << w << "\n";
    return 0;
  };
}

}  // namespace arbormesh::app
