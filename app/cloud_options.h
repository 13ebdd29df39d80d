#pragma once
// Point-cloud options shared by `skeleton`, `mesh` and `check`: how to read a scan and how to
// find its trees' skeletons (pipeline::InputOptions::cloud_read, cloud_skeleton).

#include <CLI/CLI.hpp>

#include "arbormesh/pipeline/load.h"

namespace arbormesh::app {

/// Adds the reading options of a point cloud (--intensity-field, --tolerate-bad-bounds) to
/// `cmd`, in a "Point cloud" group.
void add_cloud_read_options(CLI::App& cmd, pipeline::InputOptions& options);

/// Adds the reading options and the skeletonization ones (--neighbours, --bin-size, ...).
void add_cloud_options(CLI::App& cmd, pipeline::InputOptions& options);

}  // namespace arbormesh::app
