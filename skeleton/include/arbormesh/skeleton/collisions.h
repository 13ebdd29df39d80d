#pragma once
/// @file collisions.h
/// Branches that pass through each other or through a joint that is not theirs (noisy QSMs and
/// measured trees have them). Each branch is its centre line swept by its radius; each joint
/// the union of its balls. Branches meeting at a joint are neighbours there: they are not
/// tested against that joint, and against each other only away from it (beyond twice the sum
/// of their radii from it along both: a twig crossing its sibling further out collides).

#include <string>
#include <vector>

#include "arbormesh/skeleton/tree.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::skeleton {

struct Collision {
  int branch = -1;        ///< a ModelBranch id
  int other_branch = -1;  ///< the other branch, or -1 when it runs into a joint
  int joint = -1;         ///< the joint it runs into, or -1
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< a point near the contact
};

/// All colliding pairs, each once, in a deterministic order.
std::vector<Collision> find_collisions(const TreeModel& model);

enum class CollisionPolicy { prune, fail };

struct CollisionReport {
  std::size_t pruned_branches = 0, pruned_nodes = 0;
  std::vector<std::string> lines;
};

/// Finds collisions in the model of `tree`; with `prune`, removes the thinner branch of each
/// pair (with everything it carries) at its parent and rebuilds the model, until none is left.
/// The trunk is never pruned. Updates `tree` and `model`.
/// @throws core::MeshingError with `fail` (naming both branches and their skeleton nodes) or
///         when a collision cannot be pruned (the trunk runs through a joint)
void resolve_collisions(Tree& tree, TreeModel& model, const TreeModelOptions& options, CollisionPolicy policy,
                        CollisionReport* report = nullptr);

}  // namespace arbormesh::skeleton
