#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "arbormesh/skeleton/cloud_io.h"
#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree.h"
#include "cloud_options.h"
#include "commands.h"
#include "input_options.h"

namespace arbormesh::app {
namespace {

struct CheckOptions {
  InputOptions input;
  bool json = false;
};

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json stats_json(const skeleton::Tree& t) {
  const skeleton::TreeStats s = skeleton::compute_stats(t);
  return {{"name", t.name},
          {"unit", t.unit},
          {"nodes", s.nodes},
          {"joints", s.joints},
          {"branches", s.branches},
          {"tips", s.tips},
          {"max_children", s.max_children},
          {"height", s.height},
          {"bbox", {vec_json(s.bbox_min), vec_json(s.bbox_max)}},
          {"radius", {s.radius_min, s.radius_max}},
          {"length", s.length},
          {"warnings", t.warnings}};
}

/// The MTG entity classes of the input (none for other formats), read with the same options.
std::vector<skeleton::MtgClassSummary> entity_classes(const InputOptions& o) {
  return skeleton::summarize_entity_classes(o.path, pipeline::read_options(o));
}

nlohmann::json classes_json(const std::vector<skeleton::MtgClassSummary>& classes) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& c : classes)
    j.push_back({{"symbol", c.symbol},
                 {"scale", c.scale},
                 {"entities", c.entities},
                 {"with_coordinates", c.with_coordinates},
                 {"with_diameter", c.with_diameter},
                 {"left_out", c.left_out}});
  return j;
}

void print_text(std::ostream& out, const std::string& path, const std::vector<skeleton::Tree>& trees,
                const std::vector<skeleton::MtgClassSummary>& classes) {
  out << path << ": " << trees.size() << (trees.size() == 1 ? " tree\n" : " trees\n");
  if (!classes.empty()) {
    out << "entity classes (symbol, scale: entities, with coordinates, with diameters):\n";
    for (const auto& c : classes)
      out << "  " << std::left << std::setw(6) << c.symbol << std::right << " scale " << c.scale << ": "
          << c.entities << " entities, " << c.with_coordinates << " with coordinates, " << c.with_diameter
          << " with diameters" << (c.left_out ? " (left out)" : "") << "\n";
  }
  for (std::size_t k = 0; k < trees.size(); ++k) {
    const auto& t = trees[k];
    const auto s = skeleton::compute_stats(t);
    const std::string u = t.unit.empty() ? " (file units, undeclared)" : " " + t.unit;
    out << "tree " << k << (t.name.empty() || t.name == "tree " + std::to_string(k) ? "" : " (" + t.name + ")")
        << ":\n";
    out << std::setprecision(6);
    out << "  nodes         " << s.nodes << "\n"
        << "  joints        " << s.joints << "\n"
        << "  branches      " << s.branches << "\n"
        << "  tips          " << s.tips << "\n"
        << "  max children  " << s.max_children << "\n"
        << "  height        " << s.height << u << "\n"
        << "  bounding box  [" << s.bbox_min.x() << ", " << s.bbox_min.y() << ", " << s.bbox_min.z() << "] - ["
        << s.bbox_max.x() << ", " << s.bbox_max.y() << ", " << s.bbox_max.z() << "]\n"
        << "  radius        " << s.radius_min << " - " << s.radius_max << u << "\n"
        << "  total length  " << s.length << u << "\n";
    for (const auto& w : t.warnings) out << "  warning: " << w << "\n";
  }
}

/// A point cloud's statistics (check does not skeletonize it: `arbormesh skeleton --list-trees`
/// does): what was read, its points' bounds in the file's coordinates, the origin, the intensity.
nlohmann::json cloud_json(const skeleton::PointCloud& c) {
  Eigen::Vector3d lo = c.points.front(), hi = lo;
  for (const auto& p : c.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  nlohmann::json j = {{"format", c.format},
                      {"points", c.size()},
                      {"unit", c.unit},
                      {"origin", vec_json(c.origin)},
                      {"bbox", {vec_json(lo + c.origin), vec_json(hi + c.origin)}},
                      {"intensity", c.has_intensity() ? nlohmann::json(c.intensity_name) : nlohmann::json()},
                      {"warnings", c.warnings}};
  if (c.has_intensity()) {
    const auto [a, b] = std::minmax_element(c.intensity.begin(), c.intensity.end());
    j["intensity_range"] = {*a, *b};
  }
  return j;
}

void print_cloud(std::ostream& out, const std::string& path, const nlohmann::json& j) {
  const auto v = [](const nlohmann::json& p) {
    std::ostringstream s;
    s << std::setprecision(10) << "[" << p[0].get<double>() << ", " << p[1].get<double>() << ", "
      << p[2].get<double>() << "]";
    return s.str();
  };
  const std::string unit = j["unit"].get<std::string>().empty() ? " (file units, undeclared)" : " " + j["unit"].get<std::string>();
  out << path << ": a point cloud (" << j["format"].get<std::string>() << ")\n"
      << "  points        " << j["points"].get<std::size_t>() << "\n"
      << "  bounding box  " << v(j["bbox"][0]) << " - " << v(j["bbox"][1]) << unit << "\n"
      << "  local origin  " << v(j["origin"]) << " (outputs made from it are relative to this)\n"
      << "  intensity     ";
  if (j["intensity"].is_null())
    out << "none (the skeleton uses sparsity alone)\n";
  else
    out << j["intensity"].get<std::string>() << ", " << j["intensity_range"][0].get<double>() << " - "
        << j["intensity_range"][1].get<double>() << "\n";
  for (const auto& w : j["warnings"]) out << "  warning: " << w.get<std::string>() << "\n";
  out << "  (arbormesh skeleton " << path << " --list-trees finds its trees)\n";
}

}  // namespace

CommandRunner add_check_command(CLI::App& app) {
  auto opts = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand("check", "Read and validate a tree file and print its statistics");
  add_input_options(*cmd, opts->input);
  add_cloud_read_options(*cmd, opts->input);
  cmd->add_flag("--json", opts->json,
                "Print one JSON object {\"trees\": [{\"nodes\", \"joints\", \"branches\", \"tips\", "
                "\"max_children\", \"height\", \"bbox\", \"radius\", \"length\", \"warnings\"}]}, with \"classes\": "
                "[{\"symbol\", \"scale\", \"entities\", \"with_coordinates\", \"with_diameter\", \"left_out\"}] "
                "for an MTG file; for a point cloud {\"cloud\": {\"format\", \"points\", \"unit\", \"origin\", \"bbox\", "
                "\"intensity\", \"intensity_range\", \"warnings\"}}");
  cmd->footer(
      "Lengths are in the file's units unless a unit option is given.\n"
      "Examples:\n"
      "  arbormesh check walnut.mtg\n"
      "  arbormesh check agraf.mtg --json\n"
      "  arbormesh check scan.las            # a point cloud: points, bounds, origin, intensity\n"
      "  arbormesh check rose.mtg --symbols E,L   # keep stems and leaflets, leave out the rest\n"
      "  arbormesh check tree.mtg --length-unit cm --radius-unit mm --to-unit m");
  return [cmd, opts]() {
    if (!cmd->parsed()) return -1;
    if (pipeline::is_cloud_input(opts->input)) {
      const nlohmann::json cloud = cloud_json(skeleton::read_point_cloud(opts->input.path, opts->input.cloud_read));
      if (opts->json)
        std::cout << nlohmann::json{{"file", opts->input.path}, {"cloud", cloud}}.dump(2) << "\n";
      else
        print_cloud(std::cout, opts->input.path, cloud);
      return 0;
    }
    const auto trees = load_trees(opts->input);
    const auto classes = entity_classes(opts->input);
    if (opts->json) {
      nlohmann::json j;
      j["file"] = opts->input.path;
      if (!classes.empty()) j["classes"] = classes_json(classes);
      j["trees"] = nlohmann::json::array();
      for (const auto& t : trees) j["trees"].push_back(stats_json(t));
      std::cout << j.dump(2) << "\n";
    } else {
      print_text(std::cout, opts->input.path, trees, classes);
    }
    return 0;
  };
}

}  // namespace arbormesh::app
