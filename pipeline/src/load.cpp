// Reading input trees (load.h).

#include "arbormesh/pipeline/load.h"

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/core/units.h"
#include "arbormesh/skeleton/formats.h"
#include "arbormesh/skeleton/read_tree.h"

namespace arbormesh::pipeline {

bool is_cloud_input(const InputOptions& o) {
  if (!o.input_format.empty()) return o.input_format == "cloud";
  return skeleton::is_point_cloud(o.path);
}

CloudInput skeletonize_input(const InputOptions& o) {
  CloudInput in;
  in.cloud = skeleton::read_point_cloud(o.path, o.cloud_read);
  if (!o.length_unit.empty()) {
    if (!core::metres_per_unit(o.length_unit))
      throw core::InputError("--length-unit: unknown unit '" + o.length_unit + "' (known: " + core::known_units_help() +
                             ")");
    in.cloud.unit = o.length_unit;
  }
  in.skeleton = skeleton::skeletonize_cloud(in.cloud, o.cloud_skeleton);
  // The skeletons are in the cloud's local origin: their names say which, so that every output
  // that names its tree (the SWC and MTG headers, reports, the parts sidecar) carries it.
  if (!in.cloud.origin.isZero())
    for (auto& t : in.skeleton.trees)
      t.name += " (local origin " + core::format_exact(in.cloud.origin.x()) + " " +
                core::format_exact(in.cloud.origin.y()) + " " + core::format_exact(in.cloud.origin.z()) +
                ": file coordinates = these + origin)";
  if (in.skeleton.trees.empty()) {
    std::string why;
    for (const auto& n : in.skeleton.notes) why += "; " + n;
    throw core::InputError(o.path, 0, "no tree found in the point cloud (" + std::to_string(in.cloud.size()) +
                                          " points" + why + ")");
  }
  return in;
}

skeleton::ReadOptions read_options(const InputOptions& o) {
  skeleton::ReadOptions ro;
  if (o.input_format == "cloud")
    throw core::InputError(o.path, 0, "a point cloud has no skeleton reader options (skeletonize_input reads it)");
  if (!o.input_format.empty()) ro.format = skeleton::parse_input_format(o.input_format);
  ro.radius_feature = o.radius_feature;
  ro.diameter_feature = o.diameter_feature;
  ro.length_unit = o.length_unit;
  ro.radius_unit = o.radius_unit;
  ro.symbols = o.symbols;
  ro.drop_symbols = o.drop_symbols;
  return ro;
}

std::vector<skeleton::Tree> load_trees(const InputOptions& o) {
  std::vector<skeleton::Tree> trees =
      is_cloud_input(o) ? skeletonize_input(o).skeleton.trees : skeleton::read_trees(o.path, read_options(o));
  if (o.tree >= 0) {
    if (static_cast<std::size_t>(o.tree) >= trees.size())
      throw core::InputError(o.path, 0,
                             "--tree " + std::to_string(o.tree) + ": the file holds " +
                                 std::to_string(trees.size()) + " tree(s), numbered from 0");
    skeleton::Tree one = std::move(trees[static_cast<std::size_t>(o.tree)]);
    trees.clear();
    trees.push_back(std::move(one));
  }
  if (!o.to_unit.empty()) {
    for (auto& t : trees) {
      if (t.unit.empty())
        throw core::InputError(o.path, 0,
                               "--to-unit " + o.to_unit +
                                   ": the file does not say which unit it is in; give --length-unit");
      const double f = core::unit_conversion_factor(t.unit, o.to_unit);
      skeleton::scale_tree(t, f, f, o.to_unit);
    }
  }
  return trees;
}

}  // namespace arbormesh::pipeline
