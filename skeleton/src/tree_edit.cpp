#include "tree_edit.h"

#include <algorithm>

namespace arbormesh::skeleton::detail {

Tree compact_tree(const Tree& tree, const std::vector<char>& alive, const std::vector<int>& parent,
                  const std::vector<std::vector<int>>& kids, const std::vector<double>* radii) {
  const std::size_t n = tree.nodes.size();
  std::vector<int> index(n, -1);
  Tree out;
  out.unit = tree.unit;
  out.attribute_names = tree.attribute_names;
  out.source_file = tree.source_file;
  out.name = tree.name;
  out.warnings = tree.warnings;
  for (std::size_t i = 0; i < n; ++i)
    if (alive[i]) {
      index[i] = static_cast<int>(out.nodes.size());
      Node node = tree.nodes[i];
      if (radii) node.radius = (*radii)[i];
      out.nodes.push_back(std::move(node));
    }
  for (std::size_t i = 0; i < n; ++i) {
    if (!alive[i]) continue;
    Node& node = out.nodes[static_cast<std::size_t>(index[i])];
    node.parent = parent[i] >= 0 ? index[static_cast<std::size_t>(parent[i])] : -1;
    node.children.clear();
    for (int c : kids[i]) node.children.push_back(index[static_cast<std::size_t>(c)]);
  }
  out.root = index[static_cast<std::size_t>(tree.root)];
  return out;
}

Tree remove_subtrees(const Tree& tree, const std::vector<int>& roots, std::size_t* removed) {
  const std::size_t n = tree.nodes.size();
  std::vector<char> alive(n, 1);
  std::vector<int> stack(roots.begin(), roots.end());
  std::size_t count = 0;
  while (!stack.empty()) {
    const int m = stack.back();
    stack.pop_back();
    if (!alive[static_cast<std::size_t>(m)]) continue;
    alive[static_cast<std::size_t>(m)] = 0;
    ++count;
    for (int c : tree.nodes[static_cast<std::size_t>(m)].children) stack.push_back(c);
  }
  std::vector<int> parent(n);
  std::vector<std::vector<int>> kids(n);
  for (std::size_t i = 0; i < n; ++i) {
    parent[i] = tree.nodes[i].parent;
    for (int c : tree.nodes[i].children)
      if (alive[static_cast<std::size_t>(c)]) kids[i].push_back(c);
  }
  if (removed) *removed = count;
  return compact_tree(tree, alive, parent, kids);
}

}  // namespace arbormesh::skeleton::detail
