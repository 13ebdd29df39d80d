#include "arbormesh/skeleton/tree.h"

#include <algorithm>

#include "arbormesh/core/error.h"

namespace arbormesh::skeleton {

int Tree::attribute_index(const std::string& n) const {
  const auto it = std::find(attribute_names.begin(), attribute_names.end(), n);
  return it == attribute_names.end() ? -1 : static_cast<int>(it - attribute_names.begin());
}

const std::string& Tree::attribute(int i, const std::string& n) const {
  static const std::string empty;
  const int k = attribute_index(n);
  if (k < 0) return empty;
  const auto& values = nodes.at(static_cast<std::size_t>(i)).attributes;
  return static_cast<std::size_t>(k) < values.size() ? values[static_cast<std::size_t>(k)] : empty;
}

std::vector<int> preorder(const Tree& tree) {
  std::vector<int> order;
  order.reserve(tree.nodes.size());
  std::vector<int> stack{tree.root};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    order.push_back(i);
    const auto& ch = tree.nodes[static_cast<std::size_t>(i)].children;
    for (auto it = ch.rbegin(); it != ch.rend(); ++it) stack.push_back(*it);
    AM_ASSERT(order.size() <= tree.nodes.size(), "preorder: tree links form a cycle");
  }
  return order;
}

TreeStats compute_stats(const Tree& tree) {
  AM_ASSERT(tree.root >= 0 && !tree.nodes.empty(), "compute_stats on a tree without a root");
  TreeStats s;
  s.nodes = tree.nodes.size();
  s.bbox_min = s.bbox_max = tree.nodes.front().position;
  s.radius_min = s.radius_max = tree.nodes.front().radius;
  for (const Node& n : tree.nodes) {
    s.bbox_min = s.bbox_min.cwiseMin(n.position);
    s.bbox_max = s.bbox_max.cwiseMax(n.position);
    s.radius_min = std::min(s.radius_min, n.radius);
    s.radius_max = std::max(s.radius_max, n.radius);
    s.max_children = std::max(s.max_children, n.children.size());
    if (n.children.empty()) ++s.tips;
    if (n.children.size() >= 2) ++s.joints;
    if (n.parent >= 0)
      s.length += (n.position - tree.nodes[static_cast<std::size_t>(n.parent)].position).norm();
  }
  // A branch starts at every child of the root, of a joint, and of a node... precisely: a
  // branch is a maximal chain whose interior nodes have exactly one child. Each one begins at a
  // segment leaving the root or a joint.
  const auto& root = tree.nodes[static_cast<std::size_t>(tree.root)];
  s.branches = root.children.size() == 1 ? 1 : 0;
  if (root.children.size() >= 2) s.branches += root.children.size();
  for (std::size_t i = 0; i < tree.nodes.size(); ++i)
    if (static_cast<int>(i) != tree.root && tree.nodes[i].children.size() >= 2)
      s.branches += tree.nodes[i].children.size();
  s.height = s.bbox_max.z() - s.bbox_min.z();
  return s;
}

void scale_tree(Tree& tree, double length_factor, double radius_factor, const std::string& unit) {
  for (Node& n : tree.nodes) {
    n.position *= length_factor;
    n.radius *= radius_factor;
  }
  tree.unit = unit;
}

}  // namespace arbormesh::skeleton
