#include "lsystem_tree.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/units.h"

namespace arbormesh::examples {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

/// Uniform numbers in [0, 1) from a 64-bit Mersenne twister. The mapping (top 53 bits times
/// 2^-53) is ours, so the same seed gives the same numbers with every standard library.
class Random {
 public:
  explicit Random(unsigned seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [-1, 1).
  double symmetric() { return 2.0 * uniform() - 1.0; }
  /// Uniform integer in [lo, hi].
  int integer(int lo, int hi) {
    const int n = hi - lo + 1;
    return lo + std::min(n - 1, static_cast<int>(uniform() * n));
  }

 private:
  std::mt19937_64 engine_;
};

/// An apex module A with its parameters: the turtle state where its internode starts.
struct Apex {
  int start_node = 0;            ///< node the internode grows from
  Eigen::Vector3d heading;       ///< unit growth direction
  Eigen::Vector3d left;          ///< unit vector perpendicular to heading (roll reference)
  double radius = 0.0;           ///< radius of the internode it will grow
  double phase = 0.0;            ///< phyllotactic azimuth of the next lateral, radians
  int order = 0;                 ///< branch order: 0 trunk, +1 per lateral
  int axis = 0;                  ///< id of the apical lineage it belongs to
  bool trunk = false;            ///< the axiom's apex: its internode is the trunk
};

void require(bool ok, const std::string& what) {
  if (!ok) throw core::InputError(what);
}

/// Any unit vector perpendicular to the unit vector `h`.
Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& h) {
  const Eigen::Vector3d trial = std::abs(h.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (trial - trial.dot(h) * h).normalized();
}

class Grower {
 public:
  explicit Grower(const LSystemOptions& o) : o_(o), random_(o.seed) {
    tree_.unit = o.unit;
    tree_.attribute_names = {"branch_order", "axis"};
    tree_.name = "lsystem seed " + std::to_string(o.seed);
    // Reserve roughly what the grammar will produce so large trees do not reallocate often.
    const double per_internode = o.nodes_per_internode + 1.0;
    const double apices = 1.0 + o.joints * (0.5 * (o.children_min + o.children_max));
    tree_.nodes.reserve(static_cast<std::size_t>(1.0 + apices * per_internode));
  }

  skeleton::Tree run() {
    tree_.root = add_node(-1, Eigen::Vector3d::Zero(), o_.trunk_radius, 0, 0);
    Apex trunk;
    trunk.start_node = tree_.root;
    trunk.heading = Eigen::Vector3d::UnitZ();
    trunk.left = Eigen::Vector3d::UnitX();
    trunk.radius = o_.trunk_radius;
    trunk.phase = 0.0;
    trunk.trunk = true;
    std::vector<Apex> apices{trunk};  // the axiom
    long remaining = o_.joints;
    std::vector<Apex> next;
    std::vector<char> branches;
    // One derivation step per pass: every apex is rewritten in parallel.
    while (!apices.empty()) {
      next.clear();
      branches.assign(apices.size(), 0);
      if (remaining >= static_cast<long>(apices.size())) {
        std::fill(branches.begin(), branches.end(), 1);
      } else if (remaining > 0) {
        // Fewer joints left than apices: the most vigorous (thickest) apices branch, so the
        // last step does not favour one side of the string.
        std::vector<std::size_t> order(apices.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
          return apices[a].radius > apices[b].radius;
        });
        for (long k = 0; k < remaining; ++k) branches[order[static_cast<std::size_t>(k)]] = 1;
      }
      for (std::size_t i = 0; i < apices.size(); ++i) {
        if (branches[i]) {
          branch(apices[i], next);  // p1
          --remaining;
        } else {
          grow_internode(apices[i], plan_internode(apices[i], false));  // p2: ends in a tip
        }
      }
      apices.swap(next);
    }
    return std::move(tree_);
  }

 private:
  int add_node(int parent, const Eigen::Vector3d& position, double radius, int order, int axis) {
    const int index = static_cast<int>(tree_.nodes.size());
    skeleton::Node node;
    node.position = position;
    node.radius = radius;
    node.parent = parent;
    node.source.label = std::to_string(index);
    node.attributes = {std::to_string(order), std::to_string(axis)};
    tree_.nodes.push_back(std::move(node));
    if (parent >= 0) tree_.nodes[static_cast<std::size_t>(parent)].children.push_back(index);
    return index;
  }

  /// What an internode will be: its length, and whether it is one of the deliberately short
  /// ones (drawn as a single straight segment).
  struct Internode {
    double length;
    bool short_one;
  };

  /// Chooses the internode `a` grows; `ends_in_joint` allows a deliberately short one.
  Internode plan_internode(const Apex& a, bool ends_in_joint) {
    // Drawn for every internode, used or not, so that the random stream does not depend on
    // which internodes end in joints.
    const bool shorten = random_.uniform() < o_.short_internode_fraction;
    if (a.trunk) return {o_.trunk_length, false};
    if (ends_in_joint && shorten) return {o_.short_internode_factor * a.radius, true};
    const double l = o_.internode_length * std::pow(a.radius / o_.trunk_radius, o_.length_exponent);
    return {std::max(l, 2.0 * a.radius), false};
  }

  /// I(l): a polyline of nodes_per_internode + 1 segments from a.start_node, each turned by a
  /// random bend and the gravitropic pull. Updates the apex's heading and frame; returns the
  /// end node.
  int grow_internode(Apex& a, const Internode& internode) {
    const bool straight = internode.short_one;
    const int segments = straight ? 1 : o_.nodes_per_internode + 1;
    const double step = internode.length / segments;
    int node = a.start_node;
    Eigen::Vector3d position = tree_.nodes[static_cast<std::size_t>(node)].position;
    for (int s = 0; s < segments; ++s) {
      const double psi = 2.0 * kPi * random_.uniform();
      const double bend = o_.curvature * random_.uniform();
      if (!straight && bend > 0.0) {
        const Eigen::Vector3d axis = std::cos(psi) * a.left + std::sin(psi) * a.heading.cross(a.left);
        const Eigen::AngleAxisd rotation(bend, axis.normalized());
        a.heading = (rotation * a.heading).normalized();
        a.left = rotation * a.left;
      }
      if (!straight && o_.gravitropism != 0.0) {
        const Eigen::Vector3d pulled = a.heading + o_.gravitropism * Eigen::Vector3d::UnitZ();
        // A heading pointing straight against the pull has no preferred way to turn: keep it.
        if (pulled.norm() > 1e-6) a.heading = pulled.normalized();
      }
      // Keep the frame orthonormal after the rotations and the pull.
      a.left -= a.left.dot(a.heading) * a.heading;
      a.left = a.left.norm() > 1e-9 ? a.left.normalized() : any_perpendicular(a.heading);
      position += step * a.heading;
      node = add_node(node, position, a.radius, a.order, a.axis);
    }
    return node;
  }

  /// p1: A -> I(l) [&/A]...[&/A] A. Grows the internode, then splits its cross-section among
  /// one apical and k-1 lateral apices (parent r^2 = sum of child r^2).
  void branch(Apex a, std::vector<Apex>& next) {
    const int joint = grow_internode(a, plan_internode(a, true));
    const int k = random_.integer(o_.children_min, o_.children_max);
    const int laterals = k - 1;
    std::vector<double> weight(static_cast<std::size_t>(laterals));
    for (double& w : weight) w = 1.0 + o_.radius_jitter * random_.symmetric();
    const double total = std::accumulate(weight.begin(), weight.end(), 0.0);
    const double heaviest = *std::max_element(weight.begin(), weight.end());
    // Apical dominance: the apical child is at least as thick as the thickest lateral.
    const double apical_share = std::max(o_.apical_dominance, heaviest / (total + heaviest));
    const double r2 = a.radius * a.radius;

    Apex apical = a;
    apical.start_node = joint;
    apical.radius = std::sqrt(apical_share * r2);
    apical.trunk = false;
    apical.phase = a.phase + laterals * o_.divergence_angle * kDegree;
    next.push_back(apical);

    const Eigen::Vector3d side = a.heading.cross(a.left);
    for (int i = 0; i < laterals; ++i) {
      const double share = (1.0 - apical_share) * weight[static_cast<std::size_t>(i)] / total;
      // Successive laterals of one axis turn by the divergence angle around it (phyllotaxis).
      const double azimuth = a.phase + i * o_.divergence_angle * kDegree;
      const double pitch = std::max(0.0, o_.branch_angle + o_.branch_angle_jitter * random_.symmetric()) * kDegree;
      const Eigen::Vector3d hinge = std::cos(azimuth) * a.left + std::sin(azimuth) * side;
      const Eigen::AngleAxisd rotation(pitch, hinge.normalized());
      Apex lateral;
      lateral.start_node = joint;
      lateral.heading = (rotation * a.heading).normalized();
      lateral.left = rotation * a.left;
      lateral.left -= lateral.left.dot(lateral.heading) * lateral.heading;
      lateral.left = lateral.left.norm() > 1e-9 ? lateral.left.normalized() : any_perpendicular(lateral.heading);
      lateral.radius = std::sqrt(share * r2);
      lateral.phase = 2.0 * kPi * random_.uniform();
      lateral.order = a.order + 1;
      lateral.axis = ++last_axis_;
      next.push_back(lateral);
    }
  }

  const LSystemOptions& o_;
  Random random_;
  skeleton::Tree tree_;
  int last_axis_ = 0;
};

}  // namespace

void validate_lsystem_options(const LSystemOptions& o) {
  auto finite_in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  require(o.joints >= 0 && o.joints <= 100000, "--joints must be in 0..100000, got " + std::to_string(o.joints));
  require(o.children_min >= 2 && o.children_min <= 5, "--children-min must be in 2..5");
  require(o.children_max >= o.children_min && o.children_max <= 5, "--children-max must be in children-min..5");
  require(std::isfinite(o.trunk_radius) && o.trunk_radius > 0, "--trunk-radius must be a positive number");
  require(std::isfinite(o.trunk_length) && o.trunk_length > 0, "--trunk-length must be a positive number");
  require(std::isfinite(o.internode_length) && o.internode_length > 0,
          "--internode-length must be a positive number");
  require(finite_in(o.length_exponent, 0, 2), "--length-exponent must be in 0..2");
  require(finite_in(o.curvature, 0, 1), "--curvature must be in 0..1 radians");
  require(finite_in(o.branch_angle, 0, 120), "--branch-angle must be in 0..120 degrees");
  require(finite_in(o.branch_angle_jitter, 0, 60), "--branch-angle-jitter must be in 0..60 degrees");
  require(finite_in(o.divergence_angle, -360, 360), "--divergence must be in -360..360 degrees");
  require(std::isfinite(o.apical_dominance) && o.apical_dominance > 0 && o.apical_dominance <= 0.95,
          "--apical-dominance must be in (0, 0.95]");
  require(finite_in(o.radius_jitter, 0, 0.9), "--radius-jitter must be in 0..0.9");
  require(finite_in(o.short_internode_fraction, 0, 1), "--short-internodes must be in 0..1");
  require(std::isfinite(o.short_internode_factor) && o.short_internode_factor > 0 && o.short_internode_factor <= 10,
          "--short-length must be in (0, 10] radii");
  require(o.nodes_per_internode >= 0 && o.nodes_per_internode <= 50, "--nodes-per-internode must be in 0..50");
  require(finite_in(o.gravitropism, -1, 1), "--gravitropism must be in -1..1");
  require(core::metres_per_unit(o.unit).has_value(),
          "--unit: unknown unit '" + o.unit + "' (known: " + core::known_units_help() + ")");
}

skeleton::Tree generate_lsystem_tree(const LSystemOptions& options) {
  validate_lsystem_options(options);
  return Grower(options).run();
}

}  // namespace arbormesh::examples
