#include "ball_placement.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "arbormesh/core/math.h"
#include "arbormesh/core/error.h"
#include "arbormesh/core/polyline.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::skeleton::detail {

namespace tolerance = core::tolerance;

// ---------------------------------------------------------------------------------------------
// BranchCurve

BranchCurve::BranchCurve(std::vector<Eigen::Vector3d> points, std::vector<double> radii,
                         const Eigen::Vector3d& extension)
    : points_(std::move(points)), radii_(std::move(radii)) {
  AM_ASSERT(!points_.empty() && points_.size() == radii_.size(), "a branch curve needs points with radii");
  arc_ = core::arc_lengths(points_);
  double scale = 0.0;
  for (std::size_t i = 0; i < points_.size(); ++i)
    scale = std::max({scale, points_[i].cwiseAbs().maxCoeff(), radii_[i]});
  // Below ~1e-12 of the coordinates' magnitude a segment's direction is rounding noise.
  zero_length_ = tolerance::kRounding * std::max(scale, arc_.back());
  snap_tolerance_ =
      tolerance::kOnGeometry * std::max(arc_.back(), *std::max_element(radii_.begin(), radii_.end())) + zero_length_;
  const double e = extension.norm();
  if (e > 0.0 && std::isfinite(e)) {
    extension_ = extension / e;
    has_extension_ = true;
  }
}

std::size_t BranchCurve::segment_of(double s, int side) const {
  const std::size_t segments = points_.size() - 1;
  const auto it = side == 0 ? std::upper_bound(arc_.begin(), arc_.end(), s)
                            : std::lower_bound(arc_.begin(), arc_.end(), s);
  const long i = static_cast<long>(it - arc_.begin()) - 1;
  return static_cast<std::size_t>(std::clamp(i, 0L, static_cast<long>(segments) - 1));
}

double BranchCurve::snap(double s) const {
  const auto it = std::lower_bound(arc_.begin(), arc_.end(), s);
  if (it != arc_.end() && *it - s <= snap_tolerance_) return *it;
  if (it != arc_.begin() && s - *(it - 1) <= snap_tolerance_) return *(it - 1);
  return s;
}

Eigen::Vector3d BranchCurve::point_at(double s) const {
  if (s < 0.0) return has_extension_ ? Eigen::Vector3d(points_.front() - s * extension_) : points_.front();
  if (points_.size() == 1 || s >= length()) return points_.back();
  const std::size_t i = segment_of(s, 0);  // arc[i] <= s < arc[i+1], so the segment has length
  const double t = (s - arc_[i]) / (arc_[i + 1] - arc_[i]);
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

double BranchCurve::radius_at(double s) const {
  if (s <= 0.0) return radii_.front();
  if (points_.size() == 1 || s >= length()) return radii_.back();
  const std::size_t i = segment_of(s, 0);
  const double t = (s - arc_[i]) / (arc_[i + 1] - arc_[i]);
  return radii_[i] + t * (radii_[i + 1] - radii_[i]);
}

Eigen::Vector3d BranchCurve::tangent_at(double s, int side) const {
  const Eigen::Vector3d fallback = has_extension_ ? Eigen::Vector3d(-extension_) : Eigen::Vector3d::UnitZ();
  if (s < 0.0 && has_extension_) return -extension_;
  if (points_.size() == 1) return fallback;
  const long segments = static_cast<long>(points_.size()) - 1;
  const long first = static_cast<long>(segment_of(s, side));
  const long ahead = side == 0 ? 1 : -1;  // walking away from the ball's joint
  auto direction = [&](long i) -> Eigen::Vector3d {
    return (points_[static_cast<std::size_t>(i + 1)] - points_[static_cast<std::size_t>(i)]).normalized();
  };
  for (long i = first; i >= 0 && i < segments; i += ahead)
    if (!degenerate(static_cast<std::size_t>(i))) return direction(i);
  for (long i = first - ahead; i >= 0 && i < segments; i -= ahead)
    if (!degenerate(static_cast<std::size_t>(i))) return direction(i);
  return fallback;
}

// ---------------------------------------------------------------------------------------------
// The intersection test (§4.1.1, Fig. 4)

bool ball_meets_half_cylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis,
                              double cylinder_radius, const Eigen::Vector3d& centre, double radius,
                              double margin) {
  // Distance from the ball's centre to the (convex) solid half-cylinder, split by where the
  // centre projects: beside the cylinder (a >= 0) or behind its base disk (a < 0).
  const Eigen::Vector3d w = centre - base;
  const double a = w.dot(axis);
  const double q = (w - a * axis).norm();
  double distance = 0.0;
  if (a >= 0.0)
    distance = std::max(0.0, q - cylinder_radius);
  else if (q <= cylinder_radius)
    distance = -a;
  else
    distance = std::hypot(a, q - cylinder_radius);
  const double touching = tolerance::kContact * std::max(cylinder_radius, radius);
  return distance < radius - std::max(touching, margin);
}

bool ball_disturbs_port_circle(const Eigen::Vector3d& port_centre, const Eigen::Vector3d& axis,
                               double port_radius, const Eigen::Vector3d& centre, double radius,
                               double shrink) {
  const Eigen::Vector3d w = centre - port_centre;
  const double d = w.norm();
  const double tolerance = tolerance::kContact * std::max(port_radius, radius);
  // Concentric balls: the larger one's cell swallows the other's.
  if (d <= tolerance) return radius > port_radius - tolerance;
  // How far the port circle reaches along n. (Only the circle matters: the cap beyond it is
  // cut away and replaced by the tube, and the skin cannot cross the port disk, which lies
  // inside ball i. Requiring the whole cap would also reject harmless bumps on the cap from
  // small balls up to 7.5 r_i ahead, and merge whole axes of real trees into one joint.)
  const double c = std::clamp(w.dot(axis) / d, -1.0, 1.0);
  const double reach = port_radius * std::sqrt(1.0 - c * c);
  const double side = (shrink * d * d + port_radius * port_radius - radius * radius) / (2.0 * d);
  return reach > side + tolerance;
}

bool trail_reaches_port_plane(const Eigen::Vector3d& port_centre, const Eigen::Vector3d& axis, double port_radius,
                              const Eigen::Vector3d& centre, double radius) {
  const Eigen::Vector3d w = centre - port_centre;
  const double a = w.dot(axis);
  const double q = (w - a * axis).norm();
  return q > kTrailOffAxis * port_radius && a + radius > -kTrailClearance * port_radius;
}

// ---------------------------------------------------------------------------------------------
// Placement
//
// Rules (the "why" is in tree_model.cpp's file comment and in the report of issue 3):
// - every joint starts with one active ball per branch end, at k = r (the branch radius at the
//   joint): P_TJ + r_i D_i of §4.1.2, measured along the branch polyline;
// - a sweep tests every active ball's half-cylinder against every other ball of its joint
//   (active, and dormant ones on other branches: dormant balls are part of the skin too); all
//   obstructed balls advance at once (k += step * r, a dormant copy stays behind), which makes
//   the result independent of the order balls are listed in;
// - before each sweep, contacts are resolved: a ball whose tube to the next joint would be
//   shorter than min_tube (k_here + k_there + min_tube * r > L: the ports would touch or
//   cross) merges the two joints (§4.1.3: k_i > |P_TJ - P_BN| is the extreme case); a ball
//   whose tube to a tip would be too short absorbs the tip branch into the joint;
// - every advance moves a ball by at least step * r_min towards the end of a finite branch
//   (merge/absorb then removes it from the active set) or down the trunk's straight extension
//   (which leaves every other, bounded, ball behind), so placement terminates; the caps only
//   bound the work on pathological inputs.

namespace {

struct Active {
  BranchEnd end;
  double k = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius = 0.0;
  /// Indices into the group's dormant balls of the last kTrailTested positions this ball left
  /// behind (its own trail, newest last).
  std::vector<std::size_t> trail;
  /// Dormant balls [0, checked) are known not to obstruct this ball at its current position.
  std::size_t checked = 0;
};

struct Group {
  std::vector<int> joints;
  std::vector<Active> active;
  std::vector<PlacedBall> dormant;
  long advances = 0;
  long long tests = 0;
  bool capped = false;
  bool settled = false;
  std::size_t weight() const { return joints.size() + active.size() + dormant.size(); }
};

class Placer {
 public:
  Placer(const std::vector<PlacementBranch>& branches, const std::vector<std::vector<BranchEnd>>& joint_ends,
         const PlacementOptions& options)
      : branches_(branches), options_(options) {
    const std::size_t n = joint_ends.size();
    k_.assign(branches.size(), {0.0, 0.0});
    internal_.assign(branches.size(), 0);
    absorbed_.assign(branches.size(), 0);
    parent_.resize(n);
    groups_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      parent_[j] = static_cast<int>(j);
      Group& g = groups_[j];
      g.joints.push_back(static_cast<int>(j));
      for (const BranchEnd& e : joint_ends[j]) {
        const BranchCurve& c = curve(e.branch);
        AM_ASSERT(branches_[static_cast<std::size_t>(e.branch)].joint[static_cast<std::size_t>(e.side)] ==
                      static_cast<int>(j),
                  "branch end does not touch its joint");
        Active a;
        a.end = e;
        // §4.1.2: P_i starts at P_TJ + r_i D_i, r_i the branch radius at the joint.
        a.k = e.side == 0 ? c.radius_at(0.0) : c.radius_at(c.length());
        set_ball(a);
        g.active.push_back(a);
      }
    }
  }

  PlacementResult run() {
    for (std::size_t j = 0; j < groups_.size(); ++j) {
      const int g = find(static_cast<int>(j));
      if (!groups_[static_cast<std::size_t>(g)].settled) process(g);
    }
    PlacementResult r;
    r.k = k_;
    r.internal = internal_;
    r.absorbed = absorbed_;
    r.total_advances = total_advances_;
    r.group_of_joint.assign(groups_.size(), -1);
    std::vector<int> out_of_rep(groups_.size(), -1);
    for (std::size_t j = 0; j < groups_.size(); ++j) {
      const int rep = find(static_cast<int>(j));
      int& out = out_of_rep[static_cast<std::size_t>(rep)];
      if (out < 0) {
        out = static_cast<int>(r.groups.size());
        Group& g = groups_[static_cast<std::size_t>(rep)];
        PlacedGroup pg;
        pg.joints = std::move(g.joints);
        for (const Active& a : g.active) pg.active.push_back(a.end);
        pg.dormant = std::move(g.dormant);
        pg.advances = g.advances;
        pg.tests = g.tests;
        pg.capped = g.capped;
        r.groups.push_back(std::move(pg));
      }
      r.group_of_joint[j] = out;
    }
    return r;
  }

 private:
  const std::vector<PlacementBranch>& branches_;
  PlacementOptions options_;
  std::vector<std::array<double, 2>> k_;  // current k of every branch end, for contact tests
  std::vector<char> internal_, absorbed_;
  std::vector<int> parent_;    // union-find over joints
  std::vector<Group> groups_;  // indexed by the union-find representative
  long total_advances_ = 0;

  const BranchCurve& curve(int b) const { return branches_[static_cast<std::size_t>(b)].curve; }

  int find(int j) {
    int r = j;
    while (parent_[static_cast<std::size_t>(r)] != r) r = parent_[static_cast<std::size_t>(r)];
    while (parent_[static_cast<std::size_t>(j)] != r) {  // path compression, iterative
      const int next = parent_[static_cast<std::size_t>(j)];
      parent_[static_cast<std::size_t>(j)] = r;
      j = next;
    }
    return r;
  }

  void set_ball(Active& a) {
    const BranchCurve& c = curve(a.end.branch);
    const double s = ball_arc(c, a.end.side, a.k);
    a.centre = c.point_at(s);
    a.radius = c.radius_at(s);
    const Eigen::Vector3d t = c.tangent_at(s, a.end.side);
    a.axis = a.end.side == 0 ? t : Eigen::Vector3d(-t);
    k_[static_cast<std::size_t>(a.end.branch)][static_cast<std::size_t>(a.end.side)] = a.k;
  }

  bool obstructs(const Active& a, const Eigen::Vector3d& centre, double radius) const {
    return ball_meets_half_cylinder(a.centre, a.axis, a.radius, centre, radius) ||
           (options_.shrink > 0.0 &&
            ball_disturbs_port_circle(a.centre, a.axis, a.radius, centre, radius, options_.shrink));
  }

  /// The port bend rule (PlacementOptions::max_port_bend): the chord from where the ball was
  /// before its last advance (its newest trail ball; the joint node before the first advance).
  bool bends_at_port(const Active& a, const Group& g) const {
    if (options_.max_port_bend >= 180.0) return false;
    const BranchCurve& c = curve(a.end.branch);
    const Eigen::Vector3d previous = !a.trail.empty() ? g.dormant[a.trail.back()].centre
                                     : a.end.side == 0 ? c.point_at(0.0)
                                                       : c.point_at(c.length());
    const Eigen::Vector3d chord = a.centre - previous;
    const double length = chord.norm();
    if (length <= tolerance::kOnGeometry * a.radius) return false;
    return chord.dot(a.axis) < std::cos(options_.max_port_bend * core::kPi / 180.0) * length;
  }

  /// A corner of the branch just ahead of the port (PlacementOptions::corner_room): a tube
  /// leaving the port ring cannot turn by theta within less than r tan(theta / 2) without its
  /// rings crossing on the inner side, so the port moves on (past the corner, into the skin).
  bool corner_ahead(const Active& a) const {
    if (!(options_.corner_room > 0.0)) return false;
    const BranchCurve& c = curve(a.end.branch);
    const std::vector<Eigen::Vector3d>& p = c.points();
    const std::vector<double>& arc = c.arc();
    const double s = ball_arc(c, a.end.side, a.k);
    const double reach = 2.0 * options_.corner_room * a.radius;
    // Only the vertices within `reach` ahead (arc is sorted): long chains stay linear.
    const auto lo = std::lower_bound(arc.begin(), arc.end(), a.end.side == 0 ? s : s - reach);
    const auto hi = std::upper_bound(arc.begin(), arc.end(), a.end.side == 0 ? s + reach : s);
    const std::size_t first = std::max<std::size_t>(1, static_cast<std::size_t>(lo - arc.begin()));
    const std::size_t end = std::min(p.size() - 1, static_cast<std::size_t>(hi - arc.begin()));
    for (std::size_t v = first; v < end; ++v) {
      const double ahead = a.end.side == 0 ? arc[v] - s : s - arc[v];
      if (ahead <= c.zero_length() || ahead > reach) continue;
      const Eigen::Vector3d in = p[v] - p[v - 1], out = p[v + 1] - p[v];
      if (in.norm() <= c.zero_length() || out.norm() <= c.zero_length()) continue;
      const double turn = std::acos(std::clamp(in.normalized().dot(out.normalized()), -1.0, 1.0));
      if (ahead < options_.corner_room * a.radius * std::tan(std::min(0.5 * turn, 1.5))) return true;
    }
    return false;
  }

  static PlacedBall as_dormant(const Active& a) { return PlacedBall{a.centre, a.radius, a.end.branch}; }

  /// Dormant balls covering (s_from, s_to) of branch b at the placement's spacing, so that a
  /// swallowed stretch of branch stays inside the joint's skin.
  void fill(Group& g, int b, double s_from, double s_to) {
    const BranchCurve& c = curve(b);
    double s = s_from;
    for (int n = 0; n < 1000; ++n) {
      s += options_.step * c.radius_at(s);
      if (s >= s_to - tolerance::kOnGeometry * std::max(1.0, std::abs(s_to))) break;
      g.dormant.push_back(PlacedBall{c.point_at(s), c.radius_at(s), b});
    }
  }

  Active take_out(Group& g, int b) {
    const auto it =
        std::find_if(g.active.begin(), g.active.end(), [b](const Active& a) { return a.end.branch == b; });
    AM_ASSERT(it != g.active.end(), "joint has no active ball on the branch being merged");
    Active a = *it;
    g.active.erase(it);
    return a;
  }

  /// Merges group h into group g across branch b (§4.1.3); returns the surviving group.
  int merge(int g, int h, int b) {
    Group& gg = groups_[static_cast<std::size_t>(g)];
    Group& hh = groups_[static_cast<std::size_t>(h)];
    const Active a = take_out(gg, b);
    const Active o = take_out(hh, b);
    gg.dormant.push_back(as_dormant(a));
    hh.dormant.push_back(as_dormant(o));
    const BranchCurve& c = curve(b);
    const Active& lower = a.end.side == 0 ? a : o;
    const Active& upper = a.end.side == 0 ? o : a;
    fill(gg, b, ball_arc(c, 0, lower.k), ball_arc(c, 1, upper.k));
    internal_[static_cast<std::size_t>(b)] = 1;
    // Append the lighter group to the heavier one, so chains of merges stay linear.
    int keep = g, gone = h;
    if (hh.weight() > gg.weight()) std::swap(keep, gone);
    Group& k = groups_[static_cast<std::size_t>(keep)];
    Group& x = groups_[static_cast<std::size_t>(gone)];
    k.joints.insert(k.joints.end(), x.joints.begin(), x.joints.end());
    // The kept balls' `checked` stay valid (dormant balls are only appended); the newcomers
    // have not seen the kept group's dormant balls yet.
    const std::size_t first_new = k.active.size();
    k.active.insert(k.active.end(), x.active.begin(), x.active.end());
    // The newcomers' trails index x's dormant balls, which move behind k's.
    const std::size_t shift = k.dormant.size();
    for (std::size_t i = first_new; i < k.active.size(); ++i) {
      k.active[i].checked = 0;
      for (std::size_t& t : k.active[i].trail) t += shift;
    }
    k.dormant.insert(k.dormant.end(), x.dormant.begin(), x.dormant.end());
    k.advances += x.advances;
    k.tests += x.tests;
    k.capped = k.capped || x.capped;
    k.settled = false;
    x = Group();
    parent_[static_cast<std::size_t>(gone)] = keep;
    return keep;
  }

  void absorb(Group& g, std::size_t i) {
    const Active a = g.active[i];
    g.active.erase(g.active.begin() + static_cast<long>(i));
    const BranchCurve& c = curve(a.end.branch);
    g.dormant.push_back(as_dormant(a));
    const double s = ball_arc(c, a.end.side, a.k);
    fill(g, a.end.branch, s, c.length());
    // A last ball on the tip node, so the absorbed branch ends inside the skin.
    if ((c.points().back() - g.dormant.back().centre).norm() > c.zero_length())
      g.dormant.push_back(PlacedBall{c.points().back(), c.radii().back(), a.end.branch});
    absorbed_[static_cast<std::size_t>(a.end.branch)] = 1;
  }

  /// Merges and absorbs until no active ball of g is too close to its branch's far end.
  int resolve_contacts(int g) {
    for (;;) {
      Group& gg = groups_[static_cast<std::size_t>(g)];
      bool changed = false;
      for (std::size_t i = 0; i < gg.active.size() && !changed; ++i) {
        const Active& a = gg.active[i];
        const PlacementBranch& pb = branches_[static_cast<std::size_t>(a.end.branch)];
        const BranchCurve& c = pb.curve;
        const int other_side = 1 - a.end.side;
        const int other = pb.joint[static_cast<std::size_t>(other_side)];
        if (other < 0) {
          if (a.end.side == 0 && a.k + min_tube(options_.min_tube, a.radius) > c.length()) {
            absorb(gg, i);  // the tip is too close: no room for a tube and its cap
            changed = true;
          }
          continue;  // side 1 with no joint below: the ground, which moves out of the way
        }
        const double ko = k_[static_cast<std::size_t>(a.end.branch)][static_cast<std::size_t>(other_side)];
        const double ro = c.radius_at(ball_arc(c, other_side, ko));
        if (a.k + ko + min_tube(options_.min_tube, std::max(a.radius, ro)) > c.length()) {
          const int h = find(other);
          AM_ASSERT(h != g, "a branch joins a joint group to itself");
          g = merge(g, h, a.end.branch);
          changed = true;
        }
      }
      if (!changed) return g;
    }
  }

  void process(int g) {
    for (;;) {
      g = resolve_contacts(g);
      Group& gg = groups_[static_cast<std::size_t>(g)];
      std::vector<char> hit(gg.active.size(), 0);
      bool any = false;
      for (std::size_t i = 0; i < gg.active.size(); ++i) {
        Active& a = gg.active[i];
        hit[i] = bends_at_port(a, gg) || corner_ahead(a);
        for (std::size_t j = 0; j < gg.active.size() && !hit[i]; ++j) {
          if (j == i) continue;
          ++gg.tests;
          hit[i] = obstructs(a, gg.active[j].centre, gg.active[j].radius);
        }
        for (std::size_t d = a.checked; d < gg.dormant.size() && !hit[i]; ++d) {
          const PlacedBall& b = gg.dormant[d];
          if (b.branch == a.end.branch) continue;  // its own trail: tested below
          ++gg.tests;
          hit[i] = obstructs(a, b.centre, b.radius);
        }
        // The own trail (the tube it continues) obstructs only past a bend; its last few
        // positions are the ones that can (older ones lie further back along the branch).
        for (std::size_t t = 0; t < a.trail.size() && !hit[i]; ++t) {
          const PlacedBall& b = gg.dormant[a.trail[t]];
          ++gg.tests;
          hit[i] = ball_meets_half_cylinder(a.centre, a.axis, a.radius, b.centre, b.radius,
                                            options_.trail_margin * a.radius) ||
                   trail_reaches_port_plane(a.centre, a.axis, a.radius, b.centre, b.radius);
        }
        if (!hit[i]) a.checked = gg.dormant.size();
        any = any || hit[i];
      }
      if (!any) break;
      if (gg.advances >= options_.max_advances || gg.tests >= options_.max_tests) {
        gg.capped = true;
        break;
      }
      for (std::size_t i = 0; i < gg.active.size(); ++i) {
        if (!hit[i]) continue;
        Active& a = gg.active[i];
        gg.dormant.push_back(as_dormant(a));  // B_i duplicated into B_dormant (§4.1.2)
        a.trail.push_back(gg.dormant.size() - 1);
        if (a.trail.size() > kTrailTested) a.trail.erase(a.trail.begin());
        a.k += options_.step * a.radius;      // k_i = k_i + r_i
        set_ball(a);
        a.checked = 0;
        ++gg.advances;
        ++total_advances_;
      }
    }
    groups_[static_cast<std::size_t>(g)].settled = true;
  }
};

}  // namespace

PlacementResult place_balls(const std::vector<PlacementBranch>& branches,
                            const std::vector<std::vector<BranchEnd>>& joint_ends,
                            const PlacementOptions& options) {
  AM_ASSERT(options.step > 0.0 && options.min_tube >= 0.0, "bad placement options");
  Placer placer(branches, joint_ends, options);
  return placer.run();
}

}  // namespace arbormesh::skeleton::detail
