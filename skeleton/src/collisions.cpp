/// @file collisions.cpp
/// Branch-branch and branch-joint collisions (see collisions.h). Every branch segment is a
/// capsule (its two path points swept by the larger of their radii), every joint ball a
/// sphere; candidate pairs come from a sweep over the x extents of their bounding boxes.
/// Branches meeting at a joint count only where they meet away from it (kNeighbourReach).

#include "arbormesh/skeleton/collisions.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "arbormesh/core/error.h"
#include "tree_edit.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::skeleton {

namespace tolerance = core::tolerance;
namespace {

using Vec = Eigen::Vector3d;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

/// A capsule (segment a-b swept by r) of branch `owner`, or a ball (a == b) of joint `joint`.
struct Shape {
  Vec a = Vec::Zero(), b = Vec::Zero();
  double r = 0.0;
  int branch = -1;
  int joint = -1;
  double start = 0.0;  ///< arc length of `a` along its branch's path
  Vec lo = Vec::Zero(), hi = Vec::Zero();
};

/// Branches that meet at a joint are tested against each other only away from it: a contact
/// counts where it lies farther than this many times the sum of their radii from that joint's
/// end of both paths (nearer, the joint's skin joins them).
constexpr double kNeighbourReach = 2.0;

/// A joint's skin reaches beyond its balls where it blends them (the crotches): other pieces
/// are kept this much further from them, x the ball radius.
constexpr double kSkinReach = 1.15;

/// Squared distance between segments p0-p1 and q0-q1, the midpoint of the closest pair and its
/// parameters along each segment (0 at p0 and q0, 1 at p1 and q1).
double segment_distance2(const Vec& p0, const Vec& p1, const Vec& q0, const Vec& q1, Vec& mid, double* sp = nullptr,
                         double* tq = nullptr) {
  const Vec d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= tolerance::kUnderflow && e <= tolerance::kUnderflow) {
    s = t = 0.0;
  } else if (a <= tolerance::kUnderflow) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= tolerance::kUnderflow) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const Vec cp = p0 + s * d1, cq = q0 + t * d2;
  mid = 0.5 * (cp + cq);
  if (sp) *sp = s;
  if (tq) *tq = t;
  return (cp - cq).squaredNorm();
}

std::string describe_branch(const TreeModel& m, int b) {
  const ModelBranch& br = m.branches[at(b)];
  std::string s = (br.is_trunk ? "the trunk (branch " : "branch ") + std::to_string(b);
  s += br.is_trunk ? ", skeleton nodes" : " (skeleton nodes";
  return s + core::node_list(br.nodes, 6) + ")";
}

double mean_radius(const ModelBranch& b) {
  double s = 0.0;
  for (double r : b.path_radius) s += r;
  return b.path_radius.empty() ? 0.0 : s / static_cast<double>(b.path_radius.size());
}

}  // namespace

std::vector<Collision> find_collisions(const TreeModel& model) {
  std::vector<Shape> shapes;
  std::vector<double> length(model.branches.size(), 0.0);
  for (const ModelBranch& b : model.branches)
    for (std::size_t i = 0; i + 1 < b.path.size(); ++i) {
      Shape s;
      s.a = b.path[i];
      s.b = b.path[i + 1];
      s.r = std::max(b.path_radius[i], b.path_radius[i + 1]);
      s.branch = b.id;
      s.start = length[at(b.id)];
      length[at(b.id)] += (s.b - s.a).norm();
      shapes.push_back(s);
    }
  for (const ModelJoint& j : model.joints)
    for (const Ball& ball : j.balls) {
      Shape s;
      s.a = s.b = ball.centre;
      s.r = kSkinReach * ball.radius;
      s.joint = j.id;
      shapes.push_back(s);
    }
  // Joints joined by a branch are neighbours (their skins meet that branch's tube, not each
  // other); a joint's parent branch is the one a joint-joint collision prunes.
  std::set<std::pair<int, int>> joined;
  std::vector<int> parent_branch(model.joints.size(), -1);
  for (const ModelBranch& b : model.branches)
    if (b.child_joint >= 0) {
      parent_branch[at(b.child_joint)] = b.id;
      if (b.parent_joint >= 0) joined.emplace(std::minmax(b.parent_joint, b.child_joint));
    }
  for (Shape& s : shapes) {
    s.lo = s.a.cwiseMin(s.b).array() - s.r;
    s.hi = s.a.cwiseMax(s.b).array() + s.r;
  }
  std::vector<std::size_t> order(shapes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return shapes[x].lo.x() < shapes[y].lo.x() || (shapes[x].lo.x() == shapes[y].lo.x() && x < y);
  });

  // Branch b's neighbours: the joints at its ends, and every branch attached to those joints.
  auto touches = [&](int branch, int joint) {
    const ModelBranch& b = model.branches[at(branch)];
    return b.parent_joint == joint || b.child_joint == joint;
  };
  auto neighbours = [&](int x, int y) {
    if (x == y) return true;
    const ModelBranch& a = model.branches[at(x)];
    return (a.parent_joint >= 0 && touches(y, a.parent_joint)) || (a.child_joint >= 0 && touches(y, a.child_joint));
  };
  // Distance along branch b's path from its end at `joint` to arc length s.
  auto from_joint = [&](int b, int joint, double s) {
    const ModelBranch& m = model.branches[at(b)];
    return m.parent_joint == joint ? s : length[at(b)] - s;
  };
  // Neighbours x, y whose segments come closest at arc lengths sx, sy: near a joint they share?
  auto near_shared_joint = [&](int x, int y, double sx, double sy, double reach) {
    const ModelBranch& a = model.branches[at(x)];
    for (const int j : {a.parent_joint, a.child_joint})
      if (j >= 0 && touches(y, j) &&
          (from_joint(x, j, sx) <= kNeighbourReach * reach || from_joint(y, j, sy) <= kNeighbourReach * reach))
        return true;
    return false;
  };

  std::map<std::pair<int, int>, Collision> found;  // (branch, other branch or -1 - joint)
  std::vector<std::size_t> active;
  for (std::size_t idx : order) {
    const Shape& s = shapes[idx];
    active.erase(std::remove_if(active.begin(), active.end(), [&](std::size_t k) { return shapes[k].hi.x() < s.lo.x(); }),
                 active.end());
    for (std::size_t k : active) {
      const Shape& t = shapes[k];
      if (t.lo.y() > s.hi.y() || s.lo.y() > t.hi.y() || t.lo.z() > s.hi.z() || s.lo.z() > t.hi.z()) continue;
      if (s.joint >= 0 && t.joint >= 0) {
        // Two joints' skins touching: the thinner of their parent branches goes.
        if (s.joint == t.joint || joined.count(std::minmax(s.joint, t.joint))) continue;
        const int bs = parent_branch[at(s.joint)], bt = parent_branch[at(t.joint)];
        if (bs < 0 || bt < 0 || bs == bt) continue;
        const std::pair<int, int> key{std::min(bs, bt), std::max(bs, bt)};
        if (found.count(key) || (s.a - t.a).squaredNorm() >= (s.r + t.r) * (s.r + t.r)) continue;
        Collision c;
        c.branch = key.first;
        c.other_branch = key.second;
        c.point = 0.5 * (s.a + t.a);
        found.emplace(key, c);
        continue;
      }
      const Shape& br = s.branch >= 0 ? s : t;
      const Shape& other = s.branch >= 0 ? t : s;
      std::pair<int, int> key;
      bool neighbour = false;
      if (other.joint >= 0) {
        if (touches(br.branch, other.joint)) continue;
        key = {br.branch, -1 - other.joint};
      } else {
        if (br.branch == other.branch) continue;
        neighbour = neighbours(br.branch, other.branch);
        key = {std::min(br.branch, other.branch), std::max(br.branch, other.branch)};
      }
      if (found.count(key)) continue;
      Vec mid;
      double u = 0.0, v = 0.0;
      const double d2 = segment_distance2(br.a, br.b, other.a, other.b, mid, &u, &v);
      const double reach = br.r + other.r;
      if (d2 < reach * reach &&
          !(neighbour && near_shared_joint(br.branch, other.branch, br.start + u * (br.b - br.a).norm(),
                                           other.start + v * (other.b - other.a).norm(), reach))) {
        Collision c;
        c.branch = key.first;
        c.other_branch = key.second >= 0 ? key.second : -1;
        c.joint = key.second < 0 ? -1 - key.second : -1;
        c.point = mid;
        found.emplace(key, c);
      }
    }
    active.push_back(idx);
  }
  std::vector<Collision> out;
  for (const auto& [key, c] : found) out.push_back(c);
  return out;
}

void resolve_collisions(Tree& tree, TreeModel& model, const TreeModelOptions& options, CollisionPolicy policy,
                        CollisionReport* report) {
  CollisionReport rep;
  for (int round = 0; round < 100; ++round) {
    const std::vector<Collision> found = find_collisions(model);
    if (found.empty()) break;
    std::set<int> prune_roots;
    for (const Collision& c : found) {
      const std::string what =
          describe_branch(model, c.branch) + (c.other_branch >= 0 ? " passes through " + describe_branch(model, c.other_branch)
                                                                   : " passes through joint " + std::to_string(c.joint));
      if (policy == CollisionPolicy::fail)
        throw core::MeshingError(what + " near (" + std::to_string(c.point.x()) + ", " + std::to_string(c.point.y()) +
                                 ", " + std::to_string(c.point.z()) + "); --on-collision prune removes the thinner one");
      int victim = c.branch;
      if (c.other_branch >= 0) {
        const ModelBranch& a = model.branches[at(c.branch)];
        const ModelBranch& b = model.branches[at(c.other_branch)];
        victim = a.is_trunk ? b.id : b.is_trunk ? a.id : (mean_radius(b) < mean_radius(a) ? b.id : a.id);
      }
      const ModelBranch& v = model.branches[at(victim)];
      if (v.is_trunk || (v.nodes.empty() && v.child_joint < 0))
        throw core::MeshingError(what + ": the trunk cannot be pruned; fix the input or raise --min-radius");
      // A branch between two joints with no node of its own starts at its child joint's node.
      prune_roots.insert(v.nodes.empty() ? model.joints[at(v.child_joint)].nodes.front() : v.nodes.front());
    }
    std::size_t removed = 0;
    tree = detail::remove_subtrees(tree, std::vector<int>(prune_roots.begin(), prune_roots.end()), &removed);
    rep.pruned_branches += prune_roots.size();
    rep.pruned_nodes += removed;
    model = build_tree_model(tree, options);
  }
  if (rep.pruned_branches > 0)
    rep.lines.push_back("pruned " + std::to_string(rep.pruned_branches) +
                        " branches passing through other branches or joints (" + std::to_string(rep.pruned_nodes) +
                        " nodes)");
  if (report) *report = std::move(rep);
}

}  // namespace arbormesh::skeleton
