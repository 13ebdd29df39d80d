#pragma once
/// @file load.h
/// Reading the trees of an input file as every front end does: format, radius feature, units,
/// which tree of a file holding several.

#include <string>
#include <vector>

#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree.h"

namespace arbormesh::pipeline {

struct InputOptions {
  std::string path;
  std::string input_format;  ///< "" = from the extension (skeleton::parse_input_format names)
  std::string radius_feature;
  std::string diameter_feature;
  std::string length_unit;
  std::string radius_unit;
  std::vector<std::string> symbols;       ///< MTG: keep only these entity classes (skeleton::ReadOptions)
  std::vector<std::string> drop_symbols;  ///< MTG: leave out these classes and what hangs on them
  std::string to_unit;  ///< convert all lengths to this unit after reading ("" = keep)
  int tree = -1;        ///< one tree (0-based) of a file holding several; -1 = every tree
};

/// The reader's options (skeleton::ReadOptions) the input options give.
/// @throws core::InputError for an unknown input format
skeleton::ReadOptions read_options(const InputOptions& options);

/// Reads the trees the options select (all, or the one `tree` names), converted to `to_unit`.
/// @throws core::InputError naming the file (and the line, where one applies)
std::vector<skeleton::Tree> load_trees(const InputOptions& options);

}  // namespace arbormesh::pipeline
