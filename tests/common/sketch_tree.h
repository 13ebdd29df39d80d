#pragma once
// Hand-built skeletons for tests: add nodes one by one (parent, position, radius), or a chain.

#include <Eigen/Core>
#include <vector>

#include "arbormesh/skeleton/tree_builder.h"

namespace arbormesh::test {

struct SketchTree {
  skeleton::TreeBuilder builder{"sketch", "m", {}};
  long long next = 0;
  /// Adds a node (parent -1 for the root) and returns its id.
  long long add(long long parent, const Eigen::Vector3d& position, double radius) {
    skeleton::NodeRecord rec;
    rec.id = next;
    rec.has_parent = parent >= 0;
    rec.parent_id = parent;
    rec.position = position;
    rec.radius = radius;
    builder.add(rec);
    return next++;
  }
  skeleton::Tree build() { return builder.build().at(0); }
};

/// An unbranched tree through `points`, every node of radius `radius`.
inline skeleton::Tree chain_tree(const std::vector<Eigen::Vector3d>& points, double radius) {
  SketchTree s;
  long long parent = -1;
  for (const auto& p : points) parent = s.add(parent, p, radius);
  return s.build();
}

}  // namespace arbormesh::test
