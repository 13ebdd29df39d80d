#include "input_options.h"

#include "arbormesh/core/error.h"
#include "arbormesh/core/units.h"

namespace arbormesh::app {

void add_input_options(CLI::App& cmd, InputOptions& o) {
  cmd.add_option("INPUT", o.path,
                 "Input tree: .mtg (OpenAlea MTG), .swc, .txt/.csv (treetools tree file, TreeQSM "
                 "cylinder text, QSM cylinder CSV), .mat (TreeQSM MATLAB model), .ply/.obj (skeleton graph: "
                 "vertices with radii joined by edges or lines; one tree per component, largest first)")
      ->required();
  const char* group = "Input";
  cmd.add_option("--input-format", o.input_format,
                 "Override the format guessed from the extension: mtg, swc, treetools, treeqsm, qsm-csv, "
                 "treeqsm-mat, ply, obj")
      ->group(group);
  cmd.add_option("--radius-feature", o.radius_feature,
                 "MTG feature (or PLY graph property) that holds the radius (default: the usual names, e.g. "
                 "radius)")
      ->group(group);
  cmd.add_option("--diameter-feature", o.diameter_feature,
                 "MTG feature (or PLY graph property) that holds the top diameter (default: TopDia, "
                 "topdiameter, Diameter, ...)")
      ->group(group);
  cmd.add_option("--length-unit", o.length_unit,
                 std::string("Unit the file's coordinates are in (") + core::known_units_help() +
                     "; default: as the file or its .drf says, else undeclared)")
      ->group(group);
  cmd.add_option("--radius-unit", o.radius_unit,
                 "Unit the file's radii/diameters are in, when it differs from --length-unit "
                 "(e.g. MTG diameters in mm beside coordinates in cm)")
      ->group(group);
  cmd.add_option("--to-unit", o.to_unit, "Convert all lengths to this unit after reading (default: keep)")
      ->group(group);
  cmd.add_option("--tree", o.tree,
                 "Use only tree K (0-based) of a file holding several; default: every tree, outputs "
                 "named with _<K> before the extension")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
}

std::vector<skeleton::Tree> load_trees(const InputOptions& o) {
  skeleton::ReadOptions ro;
  if (!o.input_format.empty()) ro.format = skeleton::parse_input_format(o.input_format);
  ro.radius_feature = o.radius_feature;
  ro.diameter_feature = o.diameter_feature;
  ro.length_unit = o.length_unit;
  ro.radius_unit = o.radius_unit;
  std::vector<skeleton::Tree> trees = skeleton::read_trees(o.path, ro);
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

}  // namespace arbormesh::app
