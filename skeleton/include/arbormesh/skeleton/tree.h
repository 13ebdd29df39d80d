#pragma once
/// @file tree.h
/// The skeleton model: one rooted tree of nodes with positions, radii and the input's attributes.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace arbormesh::skeleton {

/// Where a node came from in the input, so messages and the sidecar JSON can point back to it.
struct SourceLocation {
  long line = 0;      ///< 1-based line in the input file (0 when unknown)
  std::string label;  ///< entity label (MTG `E12`), node id (SWC `7`) or cylinder index
};

/// One skeleton node. A segment joins each node to its parent.
struct Node {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< in Tree::unit
  double radius = 0.0;                                 ///< in Tree::unit; > 0 once validated
  int parent = -1;                                     ///< index into Tree::nodes; -1 for the root
  std::vector<int> children;                           ///< indices into Tree::nodes, input order
  SourceLocation source;
  /// Values of Tree::attribute_names, same order; "" where the input had no value.
  std::vector<std::string> attributes;
};

/// One rooted tree. Node 0 is not necessarily the root: use `root`.
struct Tree {
  std::vector<Node> nodes;
  int root = -1;
  /// Unit of positions and radii ("m", "cm", ...; "" when the input did not declare it).
  std::string unit;
  /// Names of per-node attributes carried from the input (MTG features, QSM columns).
  std::vector<std::string> attribute_names;
  std::string source_file;  ///< path of the input, for messages
  std::string name;         ///< e.g. the MTG plant label `P1`, or "tree 0"
  /// Non-fatal problems found while reading and validating (shown by `check`).
  std::vector<std::string> warnings;

  std::size_t size() const { return nodes.size(); }
  /// Index of `name` in attribute_names, or -1.
  int attribute_index(const std::string& name) const;
  /// Value of attribute `name` at node `i`, or "" when absent.
  const std::string& attribute(int i, const std::string& name) const;
};

/// Summary figures of a tree, as printed by `arbormesh check`.
struct TreeStats {
  std::size_t nodes = 0;
  std::size_t joints = 0;    ///< nodes with two or more children
  std::size_t branches = 0;  ///< node chains between the root, joints and tips
  std::size_t tips = 0;      ///< nodes without children
  std::size_t max_children = 0;
  double height = 0.0;  ///< zmax - zmin
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  double radius_min = 0.0;
  double radius_max = 0.0;
  double length = 0.0;  ///< sum of segment lengths
};

/// Computes the summary figures. The tree must have a root.
TreeStats compute_stats(const Tree& tree);

/// The nodes reachable from the root in depth-first preorder, children in their order (parents
/// before children; each branch a contiguous run). Iterative: trees can be deeper than the
/// stack. The order every writer numbers nodes in.
/// @throws core::LogicError when the links form a cycle
std::vector<int> preorder(const Tree& tree);

/// Multiplies positions by `length_factor` and radii by `radius_factor`, and sets `unit`.
void scale_tree(Tree& tree, double length_factor, double radius_factor, const std::string& unit);

}  // namespace arbormesh::skeleton
