#include "arbormesh/skeleton/tree_builder.h"

#include <cmath>
#include <sstream>
#include <unordered_map>

#include "arbormesh/core/error.h"

namespace arbormesh::skeleton {

using core::InputError;

TreeBuilder::TreeBuilder(std::string file, std::string unit, std::vector<std::string> attribute_names)
    : file_(std::move(file)), unit_(std::move(unit)), attribute_names_(std::move(attribute_names)) {}

void TreeBuilder::add(NodeRecord record) { records_.push_back(std::move(record)); }

namespace {
std::string describe(const NodeRecord& r) {
  return r.source.label.empty() ? "node " + std::to_string(r.id) : "node " + r.source.label;
}
}  // namespace

std::vector<Tree> TreeBuilder::build() {
  if (records_.empty()) throw InputError(file_, 0, "no nodes found");
  std::unordered_map<long long, std::size_t> index;
  index.reserve(records_.size() * 2);
  for (std::size_t i = 0; i < records_.size(); ++i) {
    const NodeRecord& r = records_[i];
    const auto [it, fresh] = index.emplace(r.id, i);
    if (!fresh)
      throw InputError(file_, r.source.line,
                       "duplicate id " + std::to_string(r.id) + " (first defined on line " +
                           std::to_string(records_[it->second].source.line) + ")");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(r.position[k]))
        throw InputError(file_, r.source.line, describe(r) + ": coordinate is not a finite number");
    if (!std::isfinite(r.radius) || !(r.radius > 0.0))
      throw InputError(file_, r.source.line,
                       describe(r) + ": radius must be a positive number, found " + [&] {
                         std::ostringstream ss;
                         ss << r.radius;
                         return ss.str();
                       }());
  }
  // Parent indices; roots are records without a parent.
  const std::size_t n = records_.size();
  std::vector<long long> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const NodeRecord& r = records_[i];
    if (!r.has_parent) continue;
    const auto it = index.find(r.parent_id);
    if (it == index.end())
      throw InputError(file_, r.source.line,
                       describe(r) + ": parent " + std::to_string(r.parent_id) + " does not exist");
    if (it->second == i) throw InputError(file_, r.source.line, describe(r) + " is its own parent");
    parent[i] = static_cast<long long>(it->second);
  }
  // Find the root of every record; a walk that never reaches a root is a cycle.
  std::vector<long long> root_of(n, -2);  // -2 unknown, -3 on the current path
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::size_t> path;
    long long cur = static_cast<long long>(i);
    while (cur >= 0 && root_of[static_cast<std::size_t>(cur)] == -2) {
      root_of[static_cast<std::size_t>(cur)] = -3;
      path.push_back(static_cast<std::size_t>(cur));
      if (parent[static_cast<std::size_t>(cur)] < 0) break;
      cur = parent[static_cast<std::size_t>(cur)];
    }
    long long root;
    if (root_of[static_cast<std::size_t>(cur)] == -3 && parent[static_cast<std::size_t>(cur)] >= 0) {
      const NodeRecord& r = records_[static_cast<std::size_t>(cur)];
      throw InputError(file_, r.source.line, describe(r) + " is part of a parent cycle");
    }
    root = root_of[static_cast<std::size_t>(cur)] >= 0 ? root_of[static_cast<std::size_t>(cur)] : cur;
    for (std::size_t p : path) root_of[p] = root;
  }
  // One tree per root, in order of appearance.
  std::unordered_map<long long, std::size_t> tree_of_root;
  std::vector<Tree> trees;
  std::vector<int> local(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (parent[i] >= 0) continue;
    tree_of_root[static_cast<long long>(i)] = trees.size();
    Tree t;
    t.unit = unit_;
    t.attribute_names = attribute_names_;
    t.source_file = file_;
    t.name = "tree " + std::to_string(trees.size());
    trees.push_back(std::move(t));
  }
  for (std::size_t i = 0; i < n; ++i) {
    Tree& t = trees[tree_of_root.at(root_of[i])];
    local[i] = static_cast<int>(t.nodes.size());
    Node node;
    node.position = records_[i].position;
    node.radius = records_[i].radius;
    node.source = records_[i].source;
    node.attributes = std::move(records_[i].attributes);
    node.attributes.resize(attribute_names_.size());
    t.nodes.push_back(std::move(node));
    if (parent[i] < 0) t.root = local[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (parent[i] < 0) continue;
    Tree& t = trees[tree_of_root.at(root_of[i])];
    const int p = local[static_cast<std::size_t>(parent[i])];
    t.nodes[static_cast<std::size_t>(local[i])].parent = p;
    t.nodes[static_cast<std::size_t>(p)].children.push_back(local[i]);
  }
  records_.clear();
  return trees;
}

}  // namespace arbormesh::skeleton
