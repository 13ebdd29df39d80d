#include "joint_factory.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "arbormesh/core/port.h"

namespace arbormesh::test {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct PlacedBall {
  Eigen::Vector3d centre;
  double radius;
  int branch;
};

/// Paper §4.1.1: does the ball meet the half-infinite solid cylinder leaving `base` along `axis`?
bool meets_half_cylinder(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double r,
                         const Eigen::Vector3d& centre, double radius) {
  const Eigen::Vector3d w = centre - base;
  const double a = w.dot(axis);
  const double q = (w - a * axis).norm();
  double d = 0.0;
  if (a >= 0.0)
    d = std::max(0.0, q - r);
  else if (q <= r)
    d = -a;
  else
    d = std::hypot(a, q - r);
  return d < radius - 1e-9 * std::max(r, radius);
}

/// The clearance rule (joints/src/opening.h), scaled by `lambda`: does ball j reach into the
/// part of ball i's power cell that its ring (or outer half-sphere), blown up by 1/s, needs?
bool blocks_skin(const Eigen::Vector3d& ci, const Eigen::Vector3d& di, double ri, const Eigen::Vector3d& cj,
                 double rj, double s, double lambda) {
  if (lambda <= 0.0) return false;
  const Eigen::Vector3d w = cj - ci;
  const double along = w.dot(di);
  const double perp = (w - along * di).norm();
  const double reach = along > 0.0 ? w.norm() : perp;  // in front: the whole half-sphere counts
  return w.squaredNorm() - 2.0 * lambda * (ri / s) * reach < (rj * rj - ri * ri) / s;
}

}  // namespace

skeleton::TreeModel make_joint_model(const JointSpec& spec, const PlacementRule& rule) {
  struct Branch {
    Eigen::Vector3d origin, dir;
    double radius;
    bool internode;
  };
  std::vector<Branch> branches;
  std::vector<int> first_of_point;
  for (const BranchingPoint& p : spec.points) {
    first_of_point.push_back(static_cast<int>(branches.size()));
    for (std::size_t b = 0; b < p.directions.size(); ++b)
      branches.push_back({p.centre, p.directions[b].normalized(), p.radii[b], false});
  }
  std::vector<PlacedBall> dormant;
  for (std::size_t k = 1; k < spec.points.size(); ++k) {
    Branch& a = branches[static_cast<std::size_t>(spec.attach[k - 1])];
    Branch& b = branches[static_cast<std::size_t>(first_of_point[k])];
    a.internode = b.internode = true;
    // Dormant balls along the internode, at the placement's spacing, both ends included.
    const double len = (b.origin - a.origin).norm();
    for (double t = 0.0; t <= len + 1e-12; t += a.radius)
      dormant.push_back({a.origin + t * a.dir, a.radius, spec.attach[k - 1]});
    dormant.push_back({b.origin, a.radius, spec.attach[k - 1]});
  }
  std::vector<int> active_branch;
  std::vector<double> k;
  std::vector<PlacedBall> active;
  for (std::size_t b = 0; b < branches.size(); ++b) {
    if (branches[b].internode) continue;
    active_branch.push_back(static_cast<int>(b));
    k.push_back(branches[b].radius);
    active.push_back({branches[b].origin + branches[b].radius * branches[b].dir, branches[b].radius, static_cast<int>(b)});
  }
  for (int sweep = 0; sweep < rule.max_advances; ++sweep) {
    std::vector<char> hit(active.size(), 0);
    bool any = false;
    for (std::size_t i = 0; i < active.size(); ++i) {
      const Branch& bi = branches[static_cast<std::size_t>(active[i].branch)];
      auto obstructs = [&](const PlacedBall& o) {
        if (o.branch == active[i].branch) return false;  // its own trail
        return meets_half_cylinder(active[i].centre, bi.dir, bi.radius, o.centre, o.radius) ||
               blocks_skin(active[i].centre, bi.dir, bi.radius, o.centre, o.radius, rule.shrink, rule.clearance);
      };
      for (std::size_t j = 0; j < active.size() && !hit[i]; ++j)
        if (j != i && obstructs(active[j])) hit[i] = 1;
      for (std::size_t j = 0; j < dormant.size() && !hit[i]; ++j)
        if (obstructs(dormant[j])) hit[i] = 1;
      any = any || hit[i];
    }
    if (!any) break;
    for (std::size_t i = 0; i < active.size(); ++i) {
      if (!hit[i]) continue;
      dormant.push_back(active[i]);
      const Branch& bi = branches[static_cast<std::size_t>(active[i].branch)];
      k[i] += bi.radius;
      active[i].centre = bi.origin + k[i] * bi.dir;
    }
  }

  double r_max = 0.0;
  for (const PlacedBall& a : active) r_max = std::max(r_max, a.radius);
  const double h = 2.0 * kPi * r_max / spec.max_segments;

  skeleton::TreeModel model;
  model.skin_shrink = rule.shrink;
  skeleton::ModelJoint joint;
  joint.id = 0;
  joint.nodes = {0};
  for (std::size_t i = 0; i < active.size(); ++i) {
    const Branch& b = branches[static_cast<std::size_t>(active[i].branch)];
    core::Port p;
    p.id = static_cast<int>(i);
    p.centre = active[i].centre;
    p.axis = b.dir;
    p.u = core::any_perpendicular(b.dir);
    p.v = b.dir.cross(p.u);
    p.radius = b.radius;
    p.joint = 0;
    p.branch = static_cast<int>(i);
    const int n = std::clamp(static_cast<int>(std::ceil(2.0 * kPi * b.radius / h - 1e-9)), spec.min_segments,
                             spec.max_segments);
    core::make_ring(p, n);
    model.ports.push_back(p);
    joint.ports.push_back(p.id);
    joint.balls.push_back({p.centre, p.radius, true, static_cast<int>(i)});
  }
  for (const PlacedBall& d : dormant) joint.balls.push_back({d.centre, d.radius, false, -1});
  model.joints.push_back(joint);
  return model;
}

JointSpec random_joint(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 12345);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto unit = [](double polar, double azimuth) {
    return Eigen::Vector3d(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar));
  };
  JointSpec spec;
  spec.name = "random joint " + std::to_string(seed);
  // The thickest port's ring: 24 points for a trunk joint, fewer for joints higher in a tree
  // (whose largest port is thinner than the tree's thickest).
  spec.max_segments = 8 + static_cast<int>(seed % 17);
  const double scale = std::pow(10.0, -3.0 + 5.0 * U(rng));  // twigs in m to trunks in mm
  const Eigen::Vector3d centre = scale * Eigen::Vector3d(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5) * 100.0;
  const double r_parent = scale * (0.5 + 1.5 * U(rng));
  const int kind = static_cast<int>(seed % 10);
  const int children = 2 + static_cast<int>(rng() % 7);

  BranchingPoint p;
  p.centre = centre;
  const Eigen::Vector3d down = unit(kPi - 0.35 * U(rng), 2.0 * kPi * U(rng));
  p.directions.push_back(down);
  p.radii.push_back(r_parent);
  const Eigen::Vector3d up = -down;
  const Eigen::Vector3d e1 = core::any_perpendicular(up), e2 = up.cross(e1);
  auto around_up = [&](double polar, double azimuth) {
    return Eigen::Vector3d(std::cos(polar) * up + std::sin(polar) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2));
  };
  auto child_radius = [&]() { return r_parent * std::pow(10.0, -1.0 + 0.95 * U(rng)); };  // 1:10 .. 1:1.1

  if (kind == 1) {  // symmetric star: equal radii, evenly spaced, one polar angle
    const double polar = 0.3 + 0.9 * U(rng), r = child_radius();
    for (int c = 0; c < children; ++c) {
      p.directions.push_back(around_up(polar, 2.0 * kPi * c / children));
      p.radii.push_back(r);
    }
  } else {
    const bool planar = kind == 0;
    const bool straight = kind == 2;
    if (straight) {  // the main axis continues through the joint, same radius
      p.directions.push_back(up);
      p.radii.push_back(r_parent);
    }
    int guard = 0;
    while (static_cast<int>(p.directions.size()) < children + 1 && guard++ < 5000) {
      Eigen::Vector3d d;
      const bool close_pair = p.directions.size() > 1 && U(rng) < 0.3;
      if (close_pair) {  // next to an existing child, 10-15 degrees away
        const Eigen::Vector3d& o = p.directions[1 + rng() % (p.directions.size() - 1)];
        const Eigen::Vector3d q = planar ? Eigen::Vector3d(e1.cross(e2).cross(o)) : core::any_perpendicular(o);
        const double a = (10.0 + 5.0 * U(rng)) * kPi / 180.0;
        d = (std::cos(a) * o + std::sin(a) * (U(rng) < 0.5 ? 1.0 : -1.0) * q.normalized()).normalized();
      } else if (planar) {
        d = around_up((U(rng) - 0.5) * 2.6, 0.0);  // in the plane of up and e1
      } else {
        d = around_up(1.3 * U(rng), 2.0 * kPi * U(rng));
      }
      bool ok = d.dot(down) < std::cos(50.0 * kPi / 180.0);
      for (std::size_t i = 1; i < p.directions.size() && ok; ++i)
        ok = d.dot(p.directions[i].normalized()) < std::cos(10.0 * kPi / 180.0 - 1e-9);
      if (!ok) continue;
      p.directions.push_back(d);
      p.radii.push_back(kind == 4 ? p.radii.back() : child_radius());  // kind 4: equal radii
    }
  }
  spec.points.push_back(p);

  if (kind == 3) {  // a second branching point on a short internode, merged into this joint
    const int along = 1 + static_cast<int>(rng() % (p.directions.size() - 1));
    const double r = p.radii[static_cast<std::size_t>(along)];
    BranchingPoint q;
    const Eigen::Vector3d d = p.directions[static_cast<std::size_t>(along)].normalized();
    q.centre = p.centre + (1.5 + 2.0 * U(rng)) * r * d;
    q.directions.push_back(-d);
    q.radii.push_back(r);
    const Eigen::Vector3d f1 = core::any_perpendicular(d), f2 = d.cross(f1);
    const int m = 2 + static_cast<int>(rng() % 2);
    for (int c = 0; c < m; ++c) {
      const double polar = 0.2 + 0.8 * U(rng), az = 2.0 * kPi * (c + 0.3 * U(rng)) / m;
      q.directions.push_back(std::cos(polar) * d + std::sin(polar) * (std::cos(az) * f1 + std::sin(az) * f2));
      q.radii.push_back(r * (0.3 + 0.6 * U(rng)));
    }
    spec.points.push_back(q);
    spec.attach.push_back(along);
  }
  return spec;
}

}  // namespace arbormesh::test
