#pragma once
/// @file read_tree.h
/// Reading any supported skeleton input. The format comes from the extension unless
/// ReadOptions::format names it.

#include <string>
#include <vector>

#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton {

enum class InputFormat { automatic, mtg, swc, treetools, treeqsm_txt, qsm_csv, treeqsm_mat, ply_graph, obj_graph };

/// Options shared by all readers.
struct ReadOptions {
  InputFormat format = InputFormat::automatic;
  /// MTG: feature holding the radius (overrides the usual names); PLY graphs: the vertex or
  /// edge property. Empty = search the usual ones.
  std::string radius_feature;
  /// MTG: feature holding a diameter (used as a top diameter); PLY graphs: the property.
  /// Empty = search the usual ones.
  std::string diameter_feature;
  /// Unit the file's coordinates are in ("" = as the file or its .drf says, else undeclared).
  std::string length_unit;
  /// Unit the file's radii/diameters are in ("" = same as length_unit). Radii are converted
  /// into the length unit, so a Tree always has one unit.
  std::string radius_unit;
  /// MTG: keep only entities of these classes (symbols, e.g. {"E", "B"}), or whose complex at a
  /// coarser scale is of one of them; the others are left out with everything that hangs on
  /// them. Empty = every class, except that at the geometric scale a class none of whose
  /// entities carries a diameter, beside classes that do (leaves and flowers beside measured
  /// stems), is left out with a warning naming it (unless a measured entity hangs on it).
  std::vector<std::string> symbols;
  /// MTG: leave out entities of these classes (or inside a complex of one), with everything
  /// that hangs on them. A symbol may not be in both lists.
  std::vector<std::string> drop_symbols;
  /// Merge consecutive nodes at the same position (with a warning). Off only for tests.
  bool merge_coincident = true;
};

/// Parses a format name ("mtg", "swc", "treetools", "treeqsm", "qsm-csv", "treeqsm-mat", "ply",
/// "obj").
/// @throws InputError for an unknown name
InputFormat parse_input_format(const std::string& name);
/// Guesses the format of `path` from its extension (.mtg, .swc, .mat, .ply, .obj) and, for .txt/.csv, its
/// first lines.
/// @throws InputError when it cannot tell
InputFormat detect_input_format(const std::string& path);

/// One entity class of an MTG file, as `arbormesh check` lists them.
struct MtgClassSummary {
  std::string symbol;
  int scale = 0;
  std::size_t entities = 0;
  std::size_t with_coordinates = 0;  ///< entities with XX, YY and ZZ
  std::size_t with_diameter = 0;     ///< entities with a value of the radius/diameter feature used
  bool left_out = false;             ///< at the geometric scale and left out (ReadOptions::symbols)
};

/// The entity classes of `path` when it is an MTG file (summarize_mtg_classes in formats.h);
/// empty for the other formats, which have no classes.
/// @throws InputError as read_trees
std::vector<MtgClassSummary> summarize_entity_classes(const std::string& path, const ReadOptions& options = {});

/// Reads every tree of `path`.
/// @throws InputError naming the file and line of the first problem
std::vector<Tree> read_trees(const std::string& path, const ReadOptions& options = {});

}  // namespace arbormesh::skeleton
