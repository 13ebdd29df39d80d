#pragma once
// Input options shared by every subcommand that reads a tree: format, radius feature, units and
// which tree of a multi-tree file to use.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arbormesh/pipeline/load.h"

namespace arbormesh::app {

using pipeline::InputOptions;
using pipeline::load_trees;

/// Adds INPUT and the input options to a subcommand, in an "Input" group.
void add_input_options(CLI::App& cmd, InputOptions& options);

}  // namespace arbormesh::app
