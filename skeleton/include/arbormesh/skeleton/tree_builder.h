#pragma once
/// @file tree_builder.h
/// Turns reader records (id, parent id, position, radius) into validated trees. Every reader
/// goes through it, so duplicate ids, missing parents, cycles and bad numbers are reported the
/// same way for every format: `FILE:LINE: what is wrong`.

#include <string>
#include <vector>

#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton {

/// One node as a reader saw it. `parent_id` refers to another record's `id`.
struct NodeRecord {
  long long id = 0;
  long long parent_id = -1;  ///< meaningful only when has_parent
  bool has_parent = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double radius = 0.0;
  SourceLocation source;
  std::vector<std::string> attributes;  ///< values for the builder's attribute names
};

/// Collects NodeRecords and builds one Tree per root.
class TreeBuilder {
 public:
  /// @param[in] file  input path for messages
  /// @param[in] unit  unit of positions and radii ("" if undeclared)
  /// @param[in] attribute_names  names matching NodeRecord::attributes
  TreeBuilder(std::string file, std::string unit, std::vector<std::string> attribute_names);

  /// Adds a record. @throws InputError on a duplicate id (names both lines).
  void add(NodeRecord record);
  std::size_t size() const { return records_.size(); }

  /// Builds the trees, one per root, in order of their roots' appearance. Children keep
  /// record order.
  /// @throws InputError for an unknown parent id, a cycle, a NaN/infinite coordinate or a
  ///         radius that is not a positive finite number, or an empty input
  std::vector<Tree> build();

 private:
  std::string file_;
  std::string unit_;
  std::vector<std::string> attribute_names_;
  std::vector<NodeRecord> records_;
};

}  // namespace arbormesh::skeleton
