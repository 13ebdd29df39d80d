#pragma once
// Command-line options of skeleton regularization (skeleton/regularize.h), shared by the
// commands that mesh.

#include <CLI/CLI.hpp>

#include "arbormesh/skeleton/regularize.h"

namespace arbormesh::app {

struct RegularizeCli {
  skeleton::RegularizeOptions options;
  bool off = false;  ///< --no-regularize: mesh the skeleton exactly as read
};

void add_regularize_options(CLI::App& cmd, RegularizeCli& o);

}  // namespace arbormesh::app
