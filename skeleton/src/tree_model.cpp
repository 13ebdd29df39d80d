/// @file tree_model.cpp
/// Tree -> TreeModel: cut the skeleton at its branching nodes, place the joints' balls (paper
/// §4.1.1-4.1.2, in ball_placement.cpp), merge joints whose balls run into each other
/// (§4.1.3), and turn every remaining joint<->branch contact into a Port.
///
/// The decisions (joints and the virtual trunk stub, branches and their radii, the four tests
/// that obstruct a ball, termination, merging and absorbed tips, the ground port, the ports'
/// parallel-transported frames) are gathered in docs/architecture.md, "The tree model"; each
/// is documented again where it is implemented.

#include "arbormesh/core/math.h"
#include "arbormesh/skeleton/tree_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/core/frames.h"
#include "arbormesh/skeleton/validate.h"
#include "ball_placement.h"

namespace arbormesh::skeleton {

namespace {

using core::InputError;
using detail::BranchCurve;
using detail::BranchEnd;
using detail::PlacementBranch;

/// What the model needs to know about a branch beyond its curve.
struct TopoBranch {
  std::vector<int> nodes;  ///< ModelBranch::nodes: its skeleton nodes, joint nodes excluded
  int start_joint = -1;    ///< placement joint at s = 0 (-1: the ground)
  int end_joint = -1;      ///< placement joint at s = L (-1: a tip)
  int order = 0;
  bool is_virtual = false;
};

using core::kPi;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

void validate_options(const TreeModelOptions& o) {
  if (o.segments_per_circumference < 6 || o.segments_per_circumference > 100000)
    throw InputError("segments_per_circumference must be in [6, 100000], got " +
                     std::to_string(o.segments_per_circumference));
  if (!(o.ball_step > 0.0) || !std::isfinite(o.ball_step) || o.ball_step > 100.0)
    throw InputError("ball_step must be in (0, 100], got " + std::to_string(o.ball_step));
  if (!(o.min_tube_length >= 0.0) || o.min_tube_length > 100.0)
    throw InputError("min_tube_length must be in [0, 100], got " + std::to_string(o.min_tube_length));
  if (o.segment_multiple < 1 || o.segment_multiple > 8)
    throw InputError("segment_multiple must be in [1, 8], got " + std::to_string(o.segment_multiple));
  if (o.min_segments < 6 || o.min_segments > o.segments_per_circumference)
    throw InputError("min_segments must be in [6, segments_per_circumference = " +
                     std::to_string(o.segments_per_circumference) + "], got " + std::to_string(o.min_segments));
  if (o.max_ball_advances < 0) throw InputError("max_ball_advances must be >= 0");
  if (!(o.skin_shrink >= 0.0 && o.skin_shrink <= 1.0))
    throw InputError("skin_shrink must be in [0, 1], got " + std::to_string(o.skin_shrink));
  if (!(o.max_port_bend > 0.0 && o.max_port_bend <= 180.0))
    throw InputError("max_port_bend must be in (0, 180] degrees, got " + std::to_string(o.max_port_bend));
}

std::string node_name(const Tree& tree, int i) {
  const SourceLocation& s = tree.nodes[at(i)].source;
  std::string n = "node " + std::to_string(i);
  if (!s.label.empty())
    n += " (" + s.label + ")";
  else if (s.line > 0)
    n += " (line " + std::to_string(s.line) + ")";
  return n;
}

using core::orthonormal_to;
using core::transport;
namespace tolerance = core::tolerance;

/// Refuses a tree with nothing to mesh: options out of range, fewer than two nodes, broken
/// invariants, or all nodes at one position.
void check_input(const Tree& tree, const TreeModelOptions& options) {
  validate_options(options);
  const std::string who = tree.name.empty() ? std::string("tree") : "tree '" + tree.name + "'";
  if (tree.root < 0 || tree.nodes.size() < 2)
    throw InputError(tree.source_file, 0, who + " has fewer than two nodes: nothing to mesh");
  check_tree_invariants(tree);
  Eigen::Vector3d lo = tree.nodes[0].position, hi = lo;
  for (const Node& n : tree.nodes) {
    lo = lo.cwiseMin(n.position);
    hi = hi.cwiseMax(n.position);
  }
  if (!((hi - lo).norm() > 0.0))
    throw InputError(tree.source_file, 0, who + " has all its nodes at one position: nothing to mesh");
}

/// The state build_tree_model's steps share: the skeleton cut into placement joints and
/// branches, the balls placed on them, and the model being filled.
struct ModelBuilder {
  const Tree& tree;
  const TreeModelOptions& options;
  TreeModel model;

  std::vector<int> order;          // skeleton preorder
  std::vector<int> joint_of_node;  // skeleton node -> placement joint, -1 for none
  std::vector<int> joint_node;     // placement joint -> skeleton node, in preorder
  std::vector<TopoBranch> topo;
  std::vector<PlacementBranch> curves;
  std::vector<int> parent_branch;                // placement joint -> the branch arriving at it
  std::vector<std::vector<int>> child_branches;  // placement joint -> the branches leaving it
  detail::PlacementResult placed;
  std::vector<int> branch_id;  // placement branch -> model branch, -1 when merged or absorbed
  std::vector<std::array<double, 2>> port_arc;  // arc length of each port on its branch: [b][side]
  std::vector<std::array<int, 2>> port_of;      // port of each branch end: [b][side]
  std::vector<int> start_joint_of, end_joint_of;  // model joint at each end of a branch
  double edge = 0.0;  // the tree's ring edge length (see number_ring_segments)

  ModelBuilder(const Tree& t, const TreeModelOptions& o) : tree(t), options(o) {}

  const Node& node(int i) const { return tree.nodes[at(i)]; }
  bool is_joint(int i) const { return node(i).children.size() >= 2; }

  void number_joints();
  void make_branch(int start, int first_child, bool from_ground);
  void trace_branches();
  void add_virtual_trunk_stub();
  void assign_orders();
  void place_balls();
  void number_surviving_branches();
  int add_port(int b, int side, double s, int joint);
  void add_ground_port();
  void collect_absorbed_nodes();
  void build_joints();
  void number_ring_segments();
  int segments_for(double r) const;
  void trace_branch_path(std::size_t b, ModelBranch& mb) const;
  void frame_branch_ports(const BranchCurve& c, const ModelBranch& mb);
  void build_branches();
  void frame_unframed_ports();
  void fill_stats();
};

void ModelBuilder::number_joints() {
  order = skeleton::preorder(tree);
  joint_of_node.assign(tree.nodes.size(), -1);
  for (int i : order)
    if (is_joint(i)) {
      joint_of_node[at(i)] = static_cast<int>(joint_node.size());
      joint_node.push_back(i);
    }
  parent_branch.assign(joint_node.size(), -1);
  child_branches.assign(joint_node.size(), {});
}

void ModelBuilder::make_branch(int start, int first_child, bool from_ground) {
  TopoBranch t;
  std::vector<Eigen::Vector3d> pts{node(start).position};
  // A child branch's radius at its joint is its own first node's: a thin twig leaving a thick
  // limb must not start with the limb's radius.
  std::vector<double> rad{from_ground ? node(start).radius : node(first_child).radius};
  if (from_ground) t.nodes.push_back(start);
  t.start_joint = from_ground ? -1 : joint_of_node[at(start)];
  int cur = first_child;
  for (;;) {
    pts.push_back(node(cur).position);
    rad.push_back(node(cur).radius);
    if (is_joint(cur)) {
      t.end_joint = joint_of_node[at(cur)];
      break;
    }
    t.nodes.push_back(cur);
    if (node(cur).children.empty()) break;
    cur = node(cur).children.front();
  }
  PlacementBranch pb;
  pb.joint = {t.start_joint, t.end_joint};
  if (from_ground) {
    // The trunk continues straight below the root, in case its port needs the room.
    const BranchCurve plain(pts, rad);
    Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
    if (plain.length() > plain.zero_length()) down = -plain.tangent_at(0.0, 0);
    pb.curve = BranchCurve(std::move(pts), std::move(rad), down);
  } else {
    pb.curve = BranchCurve(std::move(pts), std::move(rad));
  }
  const int id = static_cast<int>(topo.size());
  if (t.end_joint >= 0) parent_branch[at(t.end_joint)] = id;
  if (t.start_joint >= 0) child_branches[at(t.start_joint)].push_back(id);
  topo.push_back(std::move(t));
  curves.push_back(std::move(pb));
}

/// Branches. Index 0 is the trunk (or the virtual stub), the others follow in preorder of
/// their first node, children in input order.
void ModelBuilder::trace_branches() {
  const int root = tree.root;
  if (is_joint(root)) {
    // Placeholder for the virtual stub; filled once the root's children are known.
    topo.emplace_back();
    curves.emplace_back();
  } else {
    make_branch(root, node(root).children.front(), true);
  }
  for (int i : order)
    if (is_joint(i))
      for (int c : node(i).children) make_branch(i, c, false);
}

/// The root has several children (QSM and treetools files do this): make it a joint whose
/// D1 is a virtual trunk stub pointing away from its children, so the tree still has a
/// trunk and a ground port to clamp.
void ModelBuilder::add_virtual_trunk_stub() {
  const int root = tree.root;
  if (!is_joint(root)) return;
  const int rj = joint_of_node[at(root)];
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (int b : child_branches[at(rj)]) {
    const BranchCurve& c = curves[at(b)].curve;
    const double r = c.radius_at(0.0);
    if (c.length() > c.zero_length()) mean += r * r * c.tangent_at(0.0, 0);
    weight += r * r;
  }
  const Eigen::Vector3d down = mean.norm() > tolerance::kContact * weight ? Eigen::Vector3d(-mean.normalized())
                                                           : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  TopoBranch& t = topo[0];
  t.is_virtual = true;
  t.start_joint = -1;
  t.end_joint = rj;
  curves[0].joint = {-1, rj};
  curves[0].curve = BranchCurve({node(root).position}, {node(root).radius}, down);
  parent_branch[at(rj)] = 0;
  model.warnings.push_back("root " + node_name(tree, root) + " has " +
                           std::to_string(node(root).children.size()) +
                           " children: it is a joint, and the trunk is a virtual stub below it");
}

/// Orders: the thickest child (by its radius at the joint; the first one on ties) continues
/// its parent's order, the others get one more. Parents come before children in `topo`.
void ModelBuilder::assign_orders() {
  for (std::size_t j = 0; j < joint_node.size(); ++j) {
    const int o = topo[at(parent_branch[j])].order;
    int thickest = -1;
    double best = -1.0;
    for (int b : child_branches[j]) {
      const double r = curves[at(b)].curve.radius_at(0.0);
      if (r > best) {
        best = r;
        thickest = b;
      }
    }
    for (int b : child_branches[j]) topo[at(b)].order = b == thickest ? o : o + 1;
  }
}

/// Ball placement and merging (paper §4.1, ball_placement.cpp) on every joint's branch ends.
void ModelBuilder::place_balls() {
  std::vector<std::vector<BranchEnd>> joint_ends(joint_node.size());
  for (std::size_t j = 0; j < joint_node.size(); ++j) {
    joint_ends[j].push_back(BranchEnd{parent_branch[j], 1});
    for (int b : child_branches[j]) joint_ends[j].push_back(BranchEnd{b, 0});
  }

  detail::PlacementOptions popts;
  popts.step = options.ball_step;
  popts.min_tube = options.min_tube_length;
  popts.max_advances = options.max_ball_advances;
  popts.shrink = options.skin_shrink;
  popts.max_port_bend = options.max_port_bend;
  model.skin_shrink = options.skin_shrink;
  placed = detail::place_balls(curves, joint_ends, popts);
}

/// The model's branches: those placement left a tube to (not swallowed, not absorbed).
void ModelBuilder::number_surviving_branches() {
  branch_id.assign(topo.size(), -1);
  for (std::size_t b = 0; b < topo.size(); ++b)
    if (!placed.internal[b] && !placed.absorbed[b]) {
      branch_id[b] = static_cast<int>(model.branches.size());
      model.branches.emplace_back();
    }
  AM_ASSERT(branch_id[0] == 0, "the trunk must survive placement");
  port_arc.assign(topo.size(), {0.0, 0.0});
  port_of.assign(topo.size(), {-1, -1});
}

int ModelBuilder::add_port(int b, int side, double s, int joint) {
  const BranchCurve& c = curves[at(b)].curve;
  core::Port p;
  p.id = static_cast<int>(model.ports.size());
  p.centre = c.point_at(s);
  p.radius = c.radius_at(s);
  const Eigen::Vector3d t = c.tangent_at(s, side);
  p.axis = side == 0 ? t : Eigen::Vector3d(-t);  // from the joint (or ground) into the branch
  p.joint = joint;
  p.branch = branch_id[at(b)];
  port_arc[at(b)][at(side)] = s;
  port_of[at(b)][at(side)] = p.id;
  model.ports.push_back(p);
  return p.id;
}

/// Ground port: at the root, unless the first joint's D1 port leaves no room for a tube above
/// it; then further down the trunk's straight extension (always for a virtual stub).
void ModelBuilder::add_ground_port() {
  const BranchCurve& c = curves[0].curve;
  double s = 0.0;
  if (topo[0].end_joint >= 0) {
    const double s_port = detail::ball_arc(c, 1, placed.k[0][1]);
    s = c.snap(std::min(0.0, s_port - detail::min_tube(options.min_tube_length, c.radius_at(s_port))));
    if (s < 0.0 && !topo[0].is_virtual)
      model.warnings.push_back("the trunk is too short for its port: the ground port sits " +
                               std::to_string(-s) + (tree.unit.empty() ? "" : " " + tree.unit) +
                               " below the root " + node_name(tree, tree.root));
  }
  model.ground_port = add_port(0, 0, s, -1);
}

/// Nodes of swallowed branches (between merged joints) and of absorbed tips join the joint.
void ModelBuilder::collect_absorbed_nodes() {
  for (std::size_t b = 0; b < topo.size(); ++b) {
    int g = -1;
    if (placed.internal[b]) g = placed.group_of_joint[at(topo[b].end_joint)];
    if (placed.absorbed[b]) g = placed.group_of_joint[at(topo[b].start_joint)];
    if (g < 0) continue;
    auto& absorbed = model.joints[at(g)].absorbed_nodes;
    absorbed.insert(absorbed.end(), topo[b].nodes.begin(), topo[b].nodes.end());
  }
}

/// One model joint per placed group: its nodes, its ports and active balls, its dormant balls.
void ModelBuilder::build_joints() {
  start_joint_of.assign(topo.size(), -1);
  end_joint_of.assign(topo.size(), -1);
  model.joints.resize(placed.groups.size());
  collect_absorbed_nodes();
  std::vector<int> preorder_index(tree.nodes.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) preorder_index[at(order[i])] = static_cast<int>(i);
  for (std::size_t g = 0; g < placed.groups.size(); ++g) {
    const detail::PlacedGroup& pg = placed.groups[g];
    ModelJoint& mj = model.joints[g];
    mj.id = static_cast<int>(g);
    std::vector<int> members = pg.joints;
    std::sort(members.begin(), members.end());  // placement joints are numbered in preorder
    for (int j : members) mj.nodes.push_back(joint_node[at(j)]);
    // Ports: the group's D1 (the parent branch of its root-most joint) first, then the
    // children of each merged joint in preorder, input order, that still carry a port.
    std::vector<BranchEnd> ends{BranchEnd{parent_branch[at(members.front())], 1}};
    for (int j : members)
      for (int b : child_branches[at(j)])
        if (branch_id[at(b)] >= 0) ends.push_back(BranchEnd{b, 0});
    AM_ASSERT(ends.size() == pg.active.size(), "merged joint: ports and active balls disagree");
    for (const BranchEnd& e : ends) {
      AM_ASSERT(std::any_of(pg.active.begin(), pg.active.end(),
                            [&](const BranchEnd& a) { return a.branch == e.branch && a.side == e.side; }),
                "merged joint: a port has no active ball");
      const BranchCurve& c = curves[at(e.branch)].curve;
      const int id =
          add_port(e.branch, e.side, detail::ball_arc(c, e.side, placed.k[at(e.branch)][at(e.side)]), mj.id);
      mj.ports.push_back(id);
      const core::Port& p = model.ports[at(id)];
      mj.balls.push_back(Ball{p.centre, p.radius, true, p.branch});
      (e.side == 0 ? start_joint_of : end_joint_of)[at(e.branch)] = mj.id;
    }
    for (const detail::PlacedBall& d : pg.dormant)
      mj.balls.push_back(Ball{d.centre, d.radius, false, branch_id[at(d.branch)]});
    std::sort(mj.absorbed_nodes.begin(), mj.absorbed_nodes.end(),
              [&](int a, int b) { return preorder_index[at(a)] < preorder_index[at(b)]; });
    if (pg.capped) {
      model.warnings.push_back("joint at " + node_name(tree, mj.nodes.front()) + " (" +
                               std::to_string(mj.nodes.size()) +
                               " branching node(s)): ball placement stopped after " +
                               std::to_string(pg.advances) + " advances; some of its ports may overlap");
      ++model.stats.capped_joints;
    }
  }
}

/// Graded ring counts: one edge length for the tree, from its thickest port.
void ModelBuilder::number_ring_segments() {
  double r_max = 0.0;
  for (const core::Port& p : model.ports) r_max = std::max(r_max, p.radius);
  edge = 2.0 * kPi * r_max / options.segments_per_circumference;
}

int ModelBuilder::segments_for(double r) const {
  const double n = edge > 0.0 ? std::ceil(2.0 * kPi * r / edge - tolerance::kOnGeometry) : options.segments_per_circumference;
  const int clamped = static_cast<int>(std::clamp(n, static_cast<double>(options.min_segments),
                                                  static_cast<double>(options.segments_per_circumference)));
  const int m = options.segment_multiple;
  return (clamped + m - 1) / m * m;
}

/// The path between a branch's two ports: skeleton nodes strictly between the two ends (port
/// arcs are snapped onto nodes, so a node within rounding of an end is that end), without
/// zero-length steps.
void ModelBuilder::trace_branch_path(std::size_t b, ModelBranch& mb) const {
  const BranchCurve& c = curves[b].curve;
  const double s0 = port_arc[b][0];
  const double s1 = mb.end_port >= 0 ? port_arc[b][1] : c.length();
  mb.path.push_back(c.point_at(s0));
  mb.path_radius.push_back(c.radius_at(s0));
  for (std::size_t i = 0; i < c.points().size(); ++i) {
    const double s = c.arc()[i];
    if (s <= s0 || s >= s1) continue;
    if ((c.points()[i] - mb.path.back()).norm() <= c.zero_length()) continue;
    mb.path.push_back(c.points()[i]);
    mb.path_radius.push_back(c.radii()[i]);
  }
  const Eigen::Vector3d last = c.point_at(s1);
  if (mb.path.size() > 1 && (last - mb.path.back()).norm() <= c.zero_length()) {
    mb.path.pop_back();
    mb.path_radius.pop_back();
  }
  mb.path.push_back(last);
  mb.path_radius.push_back(c.radius_at(s1));
}

/// Frames: u at the start from any_perpendicular, parallel-transported along the path to the
/// end; both rings get the branch's segment count.
void ModelBuilder::frame_branch_ports(const BranchCurve& c, const ModelBranch& mb) {
  core::Port& ps = model.ports[at(mb.start_port)];
  ps.u = core::any_perpendicular(ps.axis);
  ps.v = ps.axis.cross(ps.u);
  core::make_ring(ps, mb.segments);
  if (mb.end_port < 0) return;
  Eigen::Vector3d u = ps.u, dir = ps.axis;
  for (std::size_t i = 0; i + 1 < mb.path.size(); ++i) {
    const Eigen::Vector3d d = mb.path[i + 1] - mb.path[i];
    if (d.norm() <= c.zero_length()) continue;
    const Eigen::Vector3d next = d.normalized();
    u = orthonormal_to(transport(u, dir, next), next);
    dir = next;
  }
  core::Port& pe = model.ports[at(mb.end_port)];
  const Eigen::Vector3d forward = -pe.axis;  // the path arrives along -axis
  u = orthonormal_to(transport(u, dir, forward), pe.axis);
  pe.u = u;
  pe.v = pe.axis.cross(u);
  core::make_ring(pe, mb.segments);
}

/// Branches: path between the ports, and the frames of their two ports.
void ModelBuilder::build_branches() {
  for (std::size_t b = 0; b < topo.size(); ++b) {
    if (branch_id[b] < 0) continue;
    const TopoBranch& t = topo[b];
    ModelBranch& mb = model.branches[at(branch_id[b])];
    mb.id = branch_id[b];
    mb.nodes = t.nodes;
    mb.start_port = port_of[b][0];
    mb.end_port = port_of[b][1];
    mb.parent_joint = start_joint_of[b];
    mb.child_joint = end_joint_of[b];
    mb.order = t.order;
    mb.is_trunk = b == 0;
    mb.is_virtual = t.is_virtual;
    AM_ASSERT(mb.start_port >= 0 && (mb.end_port >= 0) == (t.end_joint >= 0), "branch without its ports");
    trace_branch_path(b, mb);
    const double r_branch = std::max(model.ports[at(mb.start_port)].radius,
                                     mb.end_port >= 0 ? model.ports[at(mb.end_port)].radius : 0.0);
    mb.segments = segments_for(r_branch);
    frame_branch_ports(curves[b].curve, mb);
  }
}

/// Ports no branch framed (none expected; kept total for robustness).
void ModelBuilder::frame_unframed_ports() {
  for (core::Port& p : model.ports)
    if (p.ring.empty()) {
      p.u = core::any_perpendicular(p.axis);
      p.v = p.axis.cross(p.u);
      core::make_ring(p, segments_for(p.radius));
    }
}

void ModelBuilder::fill_stats() {
  model.stats.joint_nodes = joint_node.size();
  for (std::size_t b = 0; b < topo.size(); ++b) {
    model.stats.merged_branches += placed.internal[b] ? 1 : 0;
    model.stats.absorbed_tips += placed.absorbed[b] ? 1 : 0;
  }
  model.stats.ball_advances = static_cast<std::size_t>(placed.total_advances);
}

}  // namespace

TreeModel build_tree_model(const Tree& tree, const TreeModelOptions& options) {
  check_input(tree, options);
  ModelBuilder m(tree, options);
  m.number_joints();
  m.trace_branches();
  m.add_virtual_trunk_stub();
  m.assign_orders();
  m.place_balls();
  // ---- Output: branches, joints, ports. ----
  m.number_surviving_branches();
  m.add_ground_port();
  m.build_joints();
  m.number_ring_segments();
  m.build_branches();
  m.frame_unframed_ports();
  m.fill_stats();
  return std::move(m.model);
}

}  // namespace arbormesh::skeleton
