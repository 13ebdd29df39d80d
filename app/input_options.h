#pragma once
// Input options shared by every subcommand that reads a tree: format, radius feature, units and
// which tree of a multi-tree file to use.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arbormesh/skeleton/read_tree.h"
#include "arbormesh/skeleton/tree.h"

namespace arbormesh::app {

struct InputOptions {
  std::string path;
  std::string input_format;  ///< "" = from the extension
  std::string radius_feature;
  std::string diameter_feature;
  std::string length_unit;
  std::string radius_unit;
  std::string to_unit;  ///< convert all lengths to this unit after reading ("" = keep)
  int tree = -1;        ///< --tree K (0-based); -1 = every tree
};

/// Adds INPUT and the input options to a subcommand, in an "Input" group.
void add_input_options(CLI::App& cmd, InputOptions& options);

/// Reads the trees the options select (all, or the one --tree names).
/// @throws core::InputError
std::vector<skeleton::Tree> load_trees(const InputOptions& options);

}  // namespace arbormesh::app
