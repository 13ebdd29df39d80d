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

/// Reads every tree of `path`.
/// @throws InputError naming the file and line of the first problem
std::vector<Tree> read_trees(const std::string& path, const ReadOptions& options = {});

}  // namespace arbormesh::skeleton
