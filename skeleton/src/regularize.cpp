/// @file regularize.cpp
/// Skeleton regularization (see regularize.h). The tree is edited as a child-list graph with
/// removed nodes marked dead, then compacted into a new Tree with the surviving nodes in their
/// input order. Steps, in order: twig pruning, merging of close nodes, pruning of branches that
/// turn back at a joint, bend smoothing, radius averaging, da Vinci's rule.

#include "arbormesh/core/math.h"
#include "arbormesh/skeleton/regularize.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "arbormesh/core/error.h"
#include "arbormesh/core/format_number.h"
#include "arbormesh/core/log.h"
#include "tree_edit.h"

namespace arbormesh::skeleton {
namespace {

constexpr double kDeg = core::kDegPerRad;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

struct Graph {
  std::vector<Eigen::Vector3d> x;
  std::vector<double> r;
  std::vector<int> parent;
  std::vector<std::vector<int>> kids;
  std::vector<char> alive;
  int root = -1;

  /// Removes n, giving its children to its parent in n's place (the order is kept).
  void dissolve(int n) {
    const int p = parent[at(n)];
    auto& pk = kids[at(p)];
    const auto it = std::find(pk.begin(), pk.end(), n);
    const auto pos = pk.erase(it);
    pk.insert(pos, kids[at(n)].begin(), kids[at(n)].end());
    for (int c : kids[at(n)]) parent[at(c)] = p;
    kids[at(n)].clear();
    alive[at(n)] = 0;
  }

  /// Removes n and everything it carries; returns the number of nodes removed.
  std::size_t prune(int n) {
    auto& pk = kids[at(parent[at(n)])];
    pk.erase(std::find(pk.begin(), pk.end(), n));
    std::size_t count = 0;
    std::vector<int> stack{n};
    while (!stack.empty()) {
      const int m = stack.back();
      stack.pop_back();
      alive[at(m)] = 0;
      ++count;
      for (int c : kids[at(m)]) stack.push_back(c);
      kids[at(m)].clear();
    }
    return count;
  }

  std::vector<int> preorder() const {
    std::vector<int> order, stack{root};
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      order.push_back(n);
      for (auto it = kids[at(n)].rbegin(); it != kids[at(n)].rend(); ++it) stack.push_back(*it);
    }
    return order;
  }

  /// Node chains between branching nodes: the root's chain starts at the root, every other
  /// chain at a child of a branching node; each runs down to the next branching node or tip,
  /// inclusive (the branching node's radius belongs to the chain that arrives at it).
  std::vector<std::vector<int>> chains() const {
    std::vector<std::vector<int>> out;
    std::vector<int> starts{root};
    while (!starts.empty()) {
      int n = starts.back();
      starts.pop_back();
      std::vector<int> chain{n};
      while (kids[at(n)].size() == 1) {
        n = kids[at(n)][0];
        chain.push_back(n);
      }
      for (auto it = kids[at(n)].rbegin(); it != kids[at(n)].rend(); ++it) starts.push_back(*it);
      out.push_back(std::move(chain));
    }
    return out;
  }

  double turn_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const double na = a.norm(), nb = b.norm();
    if (na == 0.0 || nb == 0.0) return 0.0;
    return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * kDeg;
  }
};

void validate(const RegularizeOptions& o) {
  auto bad = [](const std::string& what) { throw core::InputError("regularization: " + what); };
  if (!(o.min_radius >= 0.0) || !std::isfinite(o.min_radius)) bad("min_radius must be >= 0");
  if (!(o.merge_fraction >= 0.0 && o.merge_fraction <= 10.0)) bad("merge_fraction must be in [0, 10]");
  if (!(o.max_bend_deg > 0.0 && o.max_bend_deg <= 180.0)) bad("max_bend_deg must be in (0, 180]");
  if (!(o.max_joint_angle_deg > 0.0 && o.max_joint_angle_deg <= 180.0)) bad("max_joint_angle_deg must be in (0, 180]");
  if (!std::isfinite(o.da_vinci_tolerance)) bad("da_vinci_tolerance must be finite");
}

/// The tree as an editable graph: every node alive, child lists as in the input.
Graph graph_of(const Tree& tree) {
  Graph g;
  const std::size_t n = tree.nodes.size();
  g.x.resize(n);
  g.r.resize(n);
  g.parent.resize(n);
  g.kids.resize(n);
  g.alive.assign(n, 1);
  g.root = tree.root;
  for (std::size_t i = 0; i < n; ++i) {
    g.x[i] = tree.nodes[i].position;
    g.r[i] = tree.nodes[i].radius;
    g.parent[i] = tree.nodes[i].parent;
    g.kids[i] = tree.nodes[i].children;
  }
  return g;
}

/// 1. Twigs thinner than min_radius, with everything they carry (top-down, so a pruned
///    branch's sub-branches are not counted again).
void prune_thin_twigs(Graph& g, const RegularizeOptions& o, RegularizeReport& rep) {
  if (!(o.min_radius > 0.0)) return;
  for (const auto& chain : g.chains()) {
    if (chain.front() == g.root || !g.alive[at(chain.front())]) continue;
    double mean = 0.0;
    for (int m : chain) mean += g.r[at(m)];
    mean /= static_cast<double>(chain.size());
    if (mean < o.min_radius) {
      rep.pruned_twig_nodes += g.prune(chain.front());
      ++rep.pruned_twigs;
    }
  }
  if (rep.pruned_twigs > 0)
    rep.lines.push_back("pruned " + std::to_string(rep.pruned_twigs) + " branches thinner than --min-radius " +
                        core::format_number(o.min_radius) + " (" + std::to_string(rep.pruned_twig_nodes) + " nodes)");
}

/// 2. Nodes closer to their parent than merge_fraction x the larger radius.
void merge_close_nodes(Graph& g, const RegularizeOptions& o, RegularizeReport& rep) {
  if (!(o.merge_fraction > 0.0)) return;
  std::vector<int> stack(g.kids[at(g.root)].rbegin(), g.kids[at(g.root)].rend());
  while (!stack.empty()) {
    const int m = stack.back();
    stack.pop_back();
    const int p = g.parent[at(m)];
    const double d = (g.x[at(m)] - g.x[at(p)]).norm();
    const std::vector<int> kids = g.kids[at(m)];
    if (d < o.merge_fraction * std::max(g.r[at(m)], g.r[at(p)])) {
      g.dissolve(m);
      ++rep.merged_nodes;
    }
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back(*it);
  }
  if (rep.merged_nodes > 0)
    rep.lines.push_back("merged " + std::to_string(rep.merged_nodes) + " nodes closer to their parent than " +
                        core::format_number(o.merge_fraction) + " x their radius");
}

/// 3. Branches leaving a joint backwards (before smoothing: a pruned child can leave a bend).
void prune_backward_branches(Graph& g, const RegularizeOptions& o, RegularizeReport& rep) {
  if (!(o.max_joint_angle_deg < 180.0)) return;
  for (const int b : g.preorder()) {
    if (!g.alive[at(b)] || b == g.root || g.kids[at(b)].size() < 2) continue;
    const Eigen::Vector3d in = g.x[at(b)] - g.x[at(g.parent[at(b)])];
    const std::vector<int> kids = g.kids[at(b)];
    for (int c : kids)
      if (g.turn_deg(in, g.x[at(c)] - g.x[at(b)]) > o.max_joint_angle_deg) {
        rep.pruned_joint_nodes += g.prune(c);
        ++rep.pruned_joint_branches;
      }
  }
  if (rep.pruned_joint_branches > 0)
    rep.lines.push_back("pruned " + std::to_string(rep.pruned_joint_branches) +
                        " branches leaving their joint at more than " + core::format_number(o.max_joint_angle_deg) +
                        " degrees to the parent (" + std::to_string(rep.pruned_joint_nodes) + " nodes)");
}

/// 4. Zig-zags inside branches: drop a node where the centre line turns by more than
///    max_bend_deg, until none is left (each pass removes nodes, so this ends).
void smooth_bends(Graph& g, const RegularizeOptions& o, RegularizeReport& rep) {
  if (!(o.max_bend_deg < 180.0)) return;
  for (bool changed = true; changed;) {
    changed = false;
    for (const int m : g.preorder()) {
      if (m == g.root || g.kids[at(m)].size() != 1 || !g.alive[at(m)]) continue;
      const int p = g.parent[at(m)], c = g.kids[at(m)][0];
      if (g.turn_deg(g.x[at(m)] - g.x[at(p)], g.x[at(c)] - g.x[at(m)]) > o.max_bend_deg) {
        g.dissolve(m);
        ++rep.smoothed_bends;
        changed = true;
      }
    }
  }
  if (rep.smoothed_bends > 0)
    rep.lines.push_back("removed " + std::to_string(rep.smoothed_bends) + " nodes where a branch turned by more than " +
                        core::format_number(o.max_bend_deg) + " degrees");
}

/// 5. One radius per branch (paper §6.2), unless tapered radii are asked for.
void average_branch_radii(Graph& g, const RegularizeOptions& o, RegularizeReport& rep) {
  if (o.taper) return;
  for (const auto& chain : g.chains()) {
    double mean = 0.0;
    for (int m : chain) mean += g.r[at(m)];
    mean /= static_cast<double>(chain.size());
    bool changed = false;
    for (int m : chain) {
      if (g.r[at(m)] != mean) changed = true;
      rep.max_average_change = std::max(rep.max_average_change, std::abs(g.r[at(m)] - mean) / g.r[at(m)]);
      g.r[at(m)] = mean;
    }
    rep.averaged_branches += changed;
  }
  if (rep.averaged_branches > 0)
    rep.lines.push_back("averaged the radii of " + std::to_string(rep.averaged_branches) +
                        " branches (largest change " + core::format_number(100.0 * rep.max_average_change, "%.1f") + "%)");
}

/// 6. Da Vinci: children's summed cross-section at most (1 + tolerance) x the parent's, and no
///    child thicker than its parent. Scale factors are carried down the subtree in one pass.
void apply_da_vinci_rule(Graph& g, const RegularizeOptions& o, RegularizeReport& rep) {
  if (!(o.da_vinci_tolerance >= 0.0)) return;
  std::vector<double> factor(g.r.size(), 1.0);
  for (const int m : g.preorder()) {
    g.r[at(m)] *= factor[at(m)];
    const auto& kids = g.kids[at(m)];
    for (int c : kids) factor[at(c)] = factor[at(m)];
    if (kids.size() < 2) continue;
    const double rp = g.r[at(m)];
    double sum = 0.0;
    for (int c : kids) sum += std::pow(g.r[at(c)] * factor[at(c)], 2);
    bool scaled = false;
    if (sum > (1.0 + o.da_vinci_tolerance) * rp * rp) {
      const double s = std::sqrt(rp * rp / sum);
      for (int c : kids) factor[at(c)] *= s;
      rep.da_vinci_min_factor = std::min(rep.da_vinci_min_factor, s);
      scaled = true;
    }
    for (int c : kids) {
      const double rc = g.r[at(c)] * factor[at(c)];
      if (rc > rp) {
        factor[at(c)] *= rp / rc;
        rep.da_vinci_min_factor = std::min(rep.da_vinci_min_factor, rp / rc);
        scaled = true;
      }
    }
    rep.da_vinci_joints += scaled;
  }
  if (rep.da_vinci_joints > 0)
    rep.lines.push_back("da Vinci's rule: scaled the children at " + std::to_string(rep.da_vinci_joints) +
                        " joints (smallest factor " + core::format_number(rep.da_vinci_min_factor, "%.3g") + ")");
}

/// A regularization that removes more than a quarter of the tree says so, naming the option
/// behind each removal: a skeleton this noisy (or options this strict) deserves a look.
void warn_when_much_removed(const Tree& tree, const Graph& g, const RegularizeOptions& o, RegularizeReport& rep) {
  const std::size_t n = tree.nodes.size();
  std::size_t kept = 0;
  for (const char a : g.alive) kept += a != 0;
  const std::size_t removed = n - kept;
  if (removed * 4 <= n) return;
  std::vector<std::string> why;
  auto add = [&](std::size_t count, const std::string& option) {
    if (count > 0) why.push_back(std::to_string(count) + " by " + option);
  };
  add(rep.pruned_twig_nodes, "--min-radius " + core::format_number(o.min_radius));
  add(rep.merged_nodes, "--merge-fraction " + core::format_number(o.merge_fraction));
  add(rep.pruned_joint_nodes, "--max-joint-angle " + core::format_number(o.max_joint_angle_deg));
  add(rep.smoothed_bends, "--max-bend " + core::format_number(o.max_bend_deg));
  std::string list;
  for (std::size_t k = 0; k < why.size(); ++k) list += (k == 0 ? "" : ", ") + why[k];
  const std::string line = "regularization removed " + std::to_string(removed) + " of " + std::to_string(n) +
                           " nodes (" + core::format_number(100.0 * static_cast<double>(removed) / static_cast<double>(n), "%.0f") +
                           "%, more than a quarter): " + list +
                           "; loosen those options, or give --no-regularize, to keep more";
  rep.lines.push_back("warning: " + line);
  core::log_warning("skeleton", (tree.name.empty() ? std::string() : tree.name + ": ") + line);
}

}  // namespace

Tree regularize_tree(const Tree& tree, const RegularizeOptions& o, RegularizeReport* report) {
  validate(o);
  RegularizeReport rep;
  Graph g = graph_of(tree);
  prune_thin_twigs(g, o, rep);
  merge_close_nodes(g, o, rep);
  prune_backward_branches(g, o, rep);
  smooth_bends(g, o, rep);
  average_branch_radii(g, o, rep);
  apply_da_vinci_rule(g, o, rep);
  warn_when_much_removed(tree, g, o, rep);
  // Compact: surviving nodes in input order.
  Tree out = detail::compact_tree(tree, g.alive, g.parent, g.kids, &g.r);
  if (report) *report = std::move(rep);
  return out;
}

}  // namespace arbormesh::skeleton
