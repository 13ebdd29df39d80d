#pragma once
/// @file load.h
/// Reading the trees of an input file as every front end does: format, radius feature, units,
/// which tree of a file holding several.

#include <string>
#include <vector>

#include "arbormesh/skeleton/cloud_io.h"
#include "arbormesh/skeleton/cloud_skeleton.h"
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
  /// Point clouds (input_format "cloud", or a file skeleton::is_point_cloud takes for one): how
  /// to read them and how to find their trees' skeletons (paper §3).
  skeleton::CloudReadOptions cloud_read;
  skeleton::CloudSkeletonOptions cloud_skeleton;
};

/// Whether `options.path` is read as a point cloud: input_format "cloud", or no input_format and
/// a file skeleton::point_cloud_format recognises.
bool is_cloud_input(const InputOptions& options);

/// A point cloud and the skeletons found in it.
struct CloudInput {
  skeleton::PointCloud cloud;
  skeleton::CloudSkeleton skeleton;
};

/// Reads the point cloud `options.path` (its unit from length_unit) and finds every tree's
/// skeleton in it (skeleton::skeletonize_cloud); `tree` and `to_unit` are not applied.
/// @throws core::InputError for a bad file or options, and when no tree is found (saying why)
CloudInput skeletonize_input(const InputOptions& options);

/// The reader's options (skeleton::ReadOptions) the input options give.
/// @throws core::InputError for an unknown input format
skeleton::ReadOptions read_options(const InputOptions& options);

/// Reads the trees the options select (all, or the one `tree` names), converted to `to_unit`.
/// A point cloud (is_cloud_input) is skeletonized first (skeletonize_input).
/// @throws core::InputError naming the file (and the line, where one applies)
std::vector<skeleton::Tree> load_trees(const InputOptions& options);

}  // namespace arbormesh::pipeline
