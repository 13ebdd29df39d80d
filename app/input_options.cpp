#include "input_options.h"

#include "arbormesh/core/units.h"

namespace arbormesh::app {

void add_input_options(CLI::App& cmd, InputOptions& o) {
  cmd.add_option("INPUT", o.path,
                 "Input tree: .mtg (OpenAlea MTG), .swc, .txt/.csv (treetools tree file, TreeQSM "
                 "cylinder text, QSM cylinder CSV), .mat (TreeQSM MATLAB model), .ply/.obj (skeleton graph: "
                 "vertices with radii joined by edges or lines; one tree per component, largest first); or a point "
                 "cloud (.las, .xyz, .pts, .asc, 'x y z ...' .txt/.csv, vertex-only .ply), whose trees are "
                 "skeletonized first (arbormesh skeleton)")
      ->required();
  const char* group = "Input";
  cmd.add_option("--input-format", o.input_format,
                 "Override the format guessed from the extension: mtg, swc, treetools, treeqsm, qsm-csv, "
                 "treeqsm-mat, ply, obj; cloud (a point cloud)")
      ->group(group);
  cmd.add_option("--radius-feature", o.radius_feature,
                 "MTG feature (or PLY graph property) that holds the radius (default: the usual names, e.g. "
                 "radius)")
      ->group(group);
  cmd.add_option("--diameter-feature", o.diameter_feature,
                 "MTG feature (or PLY graph property) that holds the top diameter (default: TopDia, "
                 "topdiameter, Diameter, ...)")
      ->group(group);
  cmd.add_option("--symbols", o.symbols,
                 "MTG: keep only entities of these classes (e.g. --symbols E,B), or inside complexes of them, "
                 "leaving out the others with what hangs on them. Default: every class, except that classes "
                 "never carrying a diameter beside classes that do (leaves, flowers) are left out with a warning")
      ->delimiter(',')
      ->group(group);
  cmd.add_option("--drop-symbols", o.drop_symbols,
                 "MTG: leave out entities of these classes (e.g. --drop-symbols F,L) with everything that hangs "
                 "on them")
      ->delimiter(',')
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

}  // namespace arbormesh::app
