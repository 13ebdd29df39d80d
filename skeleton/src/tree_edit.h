#pragma once
// Private to skeleton/: rebuilding a Tree after nodes were removed or re-parented.

#include <vector>

#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton::detail {

/// The tree made of the nodes with alive[i] != 0, in input order, with the given parents and
/// child lists (old indices) and, when `radii` is given, those radii. Sources, attributes and
/// the tree's metadata are kept. The root must be alive.
Tree compact_tree(const Tree& tree, const std::vector<char>& alive, const std::vector<int>& parent,
                  const std::vector<std::vector<int>>& kids, const std::vector<double>* radii = nullptr);

/// The tree without the subtrees rooted at `roots` (which must not include the root).
Tree remove_subtrees(const Tree& tree, const std::vector<int>& roots, std::size_t* removed = nullptr);

}  // namespace arbormesh::skeleton::detail
