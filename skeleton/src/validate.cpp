#include "arbormesh/skeleton/validate.h"

#include <algorithm>
#include <cmath>

#include "arbormesh/core/error.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::skeleton {

namespace tolerance = core::tolerance;

std::size_t merge_coincident_nodes(Tree& tree) {
  if (tree.nodes.size() < 2 || tree.root < 0) return 0;
  Eigen::Vector3d lo = tree.nodes[0].position, hi = lo;
  for (const Node& n : tree.nodes) {
    lo = lo.cwiseMin(n.position);
    hi = hi.cwiseMax(n.position);
  }
  const double tol = std::max(tolerance::kOnGeometry * (hi - lo).norm(), tolerance::kUnderflow);
  const std::size_t n = tree.nodes.size();
  std::vector<int> target(n);  // node each one merges into (itself when kept)
  for (std::size_t i = 0; i < n; ++i) target[i] = static_cast<int>(i);
  std::vector<std::string> examples;
  std::size_t merged = 0;
  // Visit parents before children so chains of coincident nodes collapse onto the first.
  std::vector<int> order{tree.root};
  for (std::size_t k = 0; k < order.size(); ++k)
    for (int c : tree.nodes[static_cast<std::size_t>(order[k])].children) order.push_back(c);
  for (int i : order) {
    const Node& node = tree.nodes[static_cast<std::size_t>(i)];
    if (node.parent < 0) continue;
    const int p = target[static_cast<std::size_t>(node.parent)];
    if ((node.position - tree.nodes[static_cast<std::size_t>(p)].position).norm() <= tol) {
      target[static_cast<std::size_t>(i)] = p;
      ++merged;
      if (examples.size() < 3)
        examples.push_back(node.source.label.empty() ? "line " + std::to_string(node.source.line)
                                                     : node.source.label + " (line " +
                                                           std::to_string(node.source.line) + ")");
    }
  }
  if (merged == 0) return 0;
  std::vector<int> new_index(n, -1);
  std::vector<Node> kept;
  kept.reserve(n - merged);
  for (std::size_t i = 0; i < n; ++i)
    if (target[i] == static_cast<int>(i)) {
      new_index[i] = static_cast<int>(kept.size());
      kept.push_back(std::move(tree.nodes[i]));
    }
  for (Node& k : kept) k.children.clear();
  // Rebuild links in the original order of nodes so children keep their input order.
  for (std::size_t i = 0; i < n; ++i) {
    if (new_index[i] < 0) continue;
    Node& k = kept[static_cast<std::size_t>(new_index[i])];
    if (k.parent >= 0) {
      k.parent = new_index[static_cast<std::size_t>(target[static_cast<std::size_t>(k.parent)])];
      kept[static_cast<std::size_t>(k.parent)].children.push_back(new_index[i]);
    }
  }
  tree.root = new_index[static_cast<std::size_t>(tree.root)];
  tree.nodes = std::move(kept);
  std::string msg = "merged " + std::to_string(merged) + " node(s) at the same position as their parent (";
  for (std::size_t k = 0; k < examples.size(); ++k) msg += (k ? ", " : "") + examples[k];
  msg += merged > examples.size() ? ", ...)" : ")";
  tree.warnings.push_back(msg);
  return merged;
}

void check_tree_invariants(const Tree& tree) {
  AM_ASSERT(tree.root >= 0 && static_cast<std::size_t>(tree.root) < tree.nodes.size(), "tree has no root");
  AM_ASSERT(tree.nodes[static_cast<std::size_t>(tree.root)].parent == -1, "root has a parent");
  std::size_t reached = 0;
  std::vector<int> stack{tree.root};
  std::vector<char> seen(tree.nodes.size(), 0);
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    AM_ASSERT(!seen[static_cast<std::size_t>(i)], "node reached twice");
    seen[static_cast<std::size_t>(i)] = 1;
    ++reached;
    const Node& n = tree.nodes[static_cast<std::size_t>(i)];
    AM_ASSERT(n.position.allFinite(), "non-finite position");
    AM_ASSERT(std::isfinite(n.radius) && n.radius > 0, "non-positive radius");
    AM_ASSERT(n.attributes.size() == tree.attribute_names.size(), "attribute count mismatch");
    for (int c : n.children) {
      AM_ASSERT(c >= 0 && static_cast<std::size_t>(c) < tree.nodes.size(), "child index out of range");
      AM_ASSERT(tree.nodes[static_cast<std::size_t>(c)].parent == i, "child's parent link broken");
      stack.push_back(c);
    }
  }
  AM_ASSERT(reached == tree.nodes.size(), "nodes not reachable from the root");
}

}  // namespace arbormesh::skeleton
