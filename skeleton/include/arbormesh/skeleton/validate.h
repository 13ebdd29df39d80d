#pragma once
/// @file validate.h
/// Checks and light clean-up every tree gets after reading.

#include "arbormesh/skeleton/tree.h"

namespace arbormesh::skeleton {

/// Merges each node that sits at its parent's position (distance <= 1e-9 x the tree's bounding
/// box diagonal) into the parent: its children move up, its radius is dropped. Adds one warning
/// to the tree saying how many were merged and naming the first few sources.
/// @returns the number of nodes removed
std::size_t merge_coincident_nodes(Tree& tree);

/// Checks structural invariants (one root, parent/child links consistent, acyclic, finite
/// positions, positive radii). @throws LogicError when broken (a reader bug, not user input).
void check_tree_invariants(const Tree& tree);

}  // namespace arbormesh::skeleton
