// MTG writer: one tree as a single-scale OpenAlea MTG (FORM-A) that read_mtg reads back to the
// same nodes, positions and radii.
//
// Layout: class N at scale 1; node k is entity N<k+1>, so labels map back to node indices. Each
// node's branches are written right after it, one tab deeper, each starting with `+`; its axis
// continuation follows them at the node's own depth with `^<`. Only branches indent, so a chain
// of thousands of successors stays at one depth, and choosing as continuation the child whose
// subtree needs the deepest nesting keeps the depth at most log2(node count) (a Strahler
// number). Values sit in absolute tab columns right of the deepest code.

#include <algorithm>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/skeleton/formats.h"

namespace arbormesh::skeleton {
namespace {


/// Child of every node that continues its axis (-1 for a tip), and the nesting depth its
/// subtree needs; computed leaves-first without recursion.
struct Layout {
  std::vector<int> continuation;
  std::vector<int> need;
};

Layout plan(const Tree& tree) {
  const std::size_t n = tree.nodes.size();
  Layout layout{std::vector<int>(n, -1), std::vector<int>(n, 0)};
  std::vector<int> order;
  order.reserve(n);
  order.push_back(tree.root);
  for (std::size_t k = 0; k < order.size(); ++k) {
    AM_ASSERT(order.size() <= n, "write_mtg: the tree has a cycle");
    for (int c : tree.nodes[static_cast<std::size_t>(order[k])].children) {
      AM_ASSERT(c >= 0 && static_cast<std::size_t>(c) < n, "write_mtg: child index out of range");
      order.push_back(c);
    }
  }
  AM_ASSERT(order.size() == n, "write_mtg: nodes not reachable from the root");
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const auto i = static_cast<std::size_t>(*it);
    const auto& children = tree.nodes[i].children;
    if (children.empty()) continue;
    // Ties go to the last child: it is read back last, so the children keep their order.
    int best = -1;
    for (int c : children)
      if (best < 0 || layout.need[static_cast<std::size_t>(c)] >= layout.need[static_cast<std::size_t>(best)])
        best = c;
    int need = layout.need[static_cast<std::size_t>(best)];
    for (int c : children)
      if (c != best) need = std::max(need, layout.need[static_cast<std::size_t>(c)] + 1);
    layout.continuation[i] = best;
    layout.need[i] = need;
  }
  return layout;
}

}  // namespace

void write_mtg(std::ostream& out, const Tree& tree) {
  AM_ASSERT(tree.root >= 0 && static_cast<std::size_t>(tree.root) < tree.nodes.size(),
            "write_mtg: tree without a root");
  const Layout layout = plan(tree);
  // The code of a node at depth d sits in tab field d; values start right of the deepest.
  const int value_column = layout.need[static_cast<std::size_t>(tree.root)] + 1;

  // The unit comment as write_swc writes it and read_mtg/read_swc read it back.
  out << (tree.unit.empty() ? std::string("# unit undeclared") : "# unit: " + tree.unit) << "\n"
      << "# XX, YY, ZZ: position of each node; radius: its radius, in the same unit\n";
  if (!tree.name.empty()) out << "# tree: " << tree.name << "\n";
  if (!tree.source_file.empty()) out << "# from: " << tree.source_file << "\n";
  out << "# written by arbormesh\n\n"
         "CODE:\tFORM-A\n\n"
         "CLASSES:\n"
         "SYMBOL\tSCALE\tDECOMPOSITION\tINDEXATION\tDEFINITION\n"
         "$\t0\tFREE\tFREE\tIMPLICIT\n"
         "N\t1\tFREE\tFREE\tEXPLICIT\n\n"
         "DESCRIPTION:\n"
         "LEFT\tRIGHT\tRELTYPE\tMAX\n"
         "N\tN\t<\t1\n"
         "N\tN\t+\t?\n\n"
         "FEATURES:\n"
         "NAME\tTYPE\n"
         "XX\tREAL\n"
         "YY\tREAL\n"
         "ZZ\tREAL\n"
         "radius\tREAL\n\n"
         "MTG:\n"
      << "ENTITY-CODE" << std::string(static_cast<std::size_t>(value_column), '\t') << "XX\tYY\tZZ\tradius\n";

  struct Item {
    int node;
    int depth;
    const char* mark;
  };
  std::vector<Item> stack{{tree.root, 0, "/"}};
  std::vector<int> branches;
  std::string line;
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const Node& node = tree.nodes[static_cast<std::size_t>(item.node)];
    line.assign(static_cast<std::size_t>(item.depth), '\t');
    line += item.mark;
    line += "N" + std::to_string(item.node + 1);
    line.append(static_cast<std::size_t>(value_column - item.depth), '\t');
    line += core::format_exact(node.position.x()) + '\t' + core::format_exact(node.position.y()) + '\t' +
            core::format_exact(node.position.z()) + '\t' + core::format_exact(node.radius) + '\n';
    out << line;
    // Pushed in reverse: branches (in child order) come out first, then the continuation.
    const int next = layout.continuation[static_cast<std::size_t>(item.node)];
    if (next >= 0) stack.push_back({next, item.depth, "^<"});
    branches.clear();
    for (int c : node.children)
      if (c != next) branches.push_back(c);
    for (auto it = branches.rbegin(); it != branches.rend(); ++it)
      stack.push_back({*it, item.depth + 1, "+"});
  }
}

}  // namespace arbormesh::skeleton
