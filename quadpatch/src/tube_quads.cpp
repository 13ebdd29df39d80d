#include "arbormesh/quadpatch/tube_quads.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/core/math.h"

namespace arbormesh::quadpatch {
namespace {

using core::kPi;
using core::kTwoPi;
using Vec = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

std::string describe(const skeleton::ModelBranch& b) {
  return "branch " + std::to_string(b.id) + " (skeleton nodes" + core::node_list(b.nodes, 6) + ")";
}

int add_vertex(QuadMesh& mesh, const Vec& p) {
  mesh.positions.push_back(p);
  return static_cast<int>(mesh.positions.size()) - 1;
}

void add_quad(QuadMesh& mesh, std::array<int, 4> q, bool counter_clockwise, int tag, std::vector<int>* faces) {
  if (!counter_clockwise) std::swap(q[1], q[3]);
  if (faces) faces->push_back(static_cast<int>(mesh.quads.size()));
  mesh.quads.push_back(q);
  mesh.face_tags.push_back(tag);
}

/// The band of quads between two loops of the same length, both counter-clockwise about the
/// tube, `b` after `a` along it: quad k is a[k] a[k+1] b[k+1] b[k] (normal outward).
void add_band(QuadMesh& mesh, const std::vector<int>& a, const std::vector<int>& b, int tag) {
  const std::size_t n = a.size();
  for (std::size_t k = 0; k < n; ++k) add_quad(mesh, {a[k], a[(k + 1) % n], b[(k + 1) % n], b[k]}, true, tag, nullptr);
}

/// The tip cap's parameter disk: w at distance s from the centre lies on the half-spheroid at
/// arc length s M from the pole along its meridian, M the meridian's length (equidistant along
/// meridians: even rows from the equator to the pole however flat the cap, smooth at the pole).
struct CapMap {
  const branches::TubeGeometry& g;
  std::vector<double> arc;  // arc length from the pole at polar angle psi_k = pi/2 (1 - k / K)
  static constexpr int kSamples = 256;

  explicit CapMap(const branches::TubeGeometry& geometry) : g(geometry) {
    arc.push_back(0.0);
    auto at = [&](int k) {
      const double psi = 0.5 * kPi * (1.0 - static_cast<double>(k) / kSamples);
      return Vec2(g.cap_radius * std::cos(psi), g.cap_height * std::sin(psi));
    };
    for (int k = 1; k <= kSamples; ++k) arc.push_back(arc.back() + (at(k) - at(k - 1)).norm());
  }
  double meridian() const { return arc.back(); }
  /// Polar angle (from the equator) at arc length x from the pole.
  double psi(double x) const {
    const auto it = std::upper_bound(arc.begin(), arc.end(), x);
    const std::size_t k = std::clamp<std::size_t>(static_cast<std::size_t>(it - arc.begin()), 1, arc.size() - 1);
    const double span = arc[k] - arc[k - 1];
    const double f = span > 0 ? std::clamp((x - arc[k - 1]) / span, 0.0, 1.0) : 0.0;
    return 0.5 * kPi * (1.0 - (static_cast<double>(k - 1) + f) / kSamples);
  }
  Vec operator()(const Vec2& w) const {
    const double s = std::min(1.0, w.norm());
    const double theta = std::atan2(w.y(), w.x());
    const double p = s >= 1.0 ? 0.0 : psi(s * meridian());
    return g.cap_base + g.cap_radius * std::cos(p) * (std::cos(theta) * g.cap_u + std::sin(theta) * g.cap_v) +
           g.cap_height * std::sin(p) * g.cap_axis;
  }
};

}  // namespace

void close_disk_with_quads(QuadMesh& mesh, const std::vector<int>& boundary, const std::vector<double>& turns,
                           const std::function<Vec(const Vec2&)>& map, double radial_length, double centre_length,
                           double edge, bool counter_clockwise, int tag, std::vector<int>* faces) {
  const int n = static_cast<int>(boundary.size());
  AM_ASSERT(n >= 4 && n % 2 == 0, "a disk closed by quads needs an even boundary of 4 points or more");
  AM_ASSERT(turns.size() == boundary.size(), "one angle per boundary vertex");
  // The middle grid: p x q cells with 2 (p + q) = n, as square as the count allows, cells of
  // about the target size where the map is that of the centre (edges in units of w).
  const int p = n / 4, q = n / 2 - p;
  const double diagonal = std::hypot(static_cast<double>(p), static_cast<double>(q));
  const double e_centre = edge / centre_length, e_radial = edge / radial_length;
  double corner = std::clamp(0.9 * e_centre * diagonal / 2.0, 0.3, 0.72);
  // Polar layers between the loop and the grid's rim: about one target edge apart across the
  // gap (1 - corner at the rim's corners, 1 - corner / sqrt 2 at its sides), none at all when
  // the gap is under an edge (few points: the rim is then the loop itself).
  int layers = static_cast<int>(std::lround((1.0 - 0.85 * corner) / e_radial));
  if (layers > 0) {
    layers = std::max(layers, static_cast<int>(std::ceil((1.0 - corner / std::sqrt(2.0)) / (1.7 * e_radial))));
    corner = std::min(corner, 1.0 - 0.6 * e_radial * layers);  // the rim's corners an edge inside
  }
  const double g = 2.0 * corner / diagonal;
  // The grid's rim, counter-clockwise from its corner (0, 0), as grid indices.
  std::vector<std::array<int, 2>> rim;
  for (int i = 0; i < p; ++i) rim.push_back({i, 0});
  for (int j = 0; j < q; ++j) rim.push_back({p, j});
  for (int i = p; i > 0; --i) rim.push_back({i, q});
  for (int j = q; j > 0; --j) rim.push_back({0, j});
  auto grid_w = [&](int i, int j) { return Vec2((i - 0.5 * p) * g, (j - 0.5 * q) * g); };
  auto on_circle = [&](int k) {
    const double t = kTwoPi * turns[static_cast<std::size_t>(k)];
    return Vec2(std::cos(t), std::sin(t));
  };
  // Turn the grid so that rim point k faces loop point k (circular mean of the offsets).
  double sx = 0.0, sy = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec2 r = grid_w(rim[static_cast<std::size_t>(k)][0], rim[static_cast<std::size_t>(k)][1]);
    const Vec2 c = on_circle(k);
    const double d = std::atan2(c.y(), c.x()) - std::atan2(r.y(), r.x());
    sx += std::cos(d);
    sy += std::sin(d);
  }
  const Eigen::Rotation2Dd turn(std::atan2(sy, sx));
  std::vector<int> grid(static_cast<std::size_t>((p + 1) * (q + 1)), -1);
  std::vector<Vec2> grid_at(grid.size());  // each grid vertex's w
  auto at = [&](int i, int j) { return static_cast<std::size_t>(j * (p + 1) + i); };
  std::vector<int> outer = boundary;
  for (int k = 0; k < n; ++k) {
    const auto& ij = rim[static_cast<std::size_t>(k)];
    grid_at[at(ij[0], ij[1])] = layers > 0 ? Vec2(turn * grid_w(ij[0], ij[1])) : on_circle(k);
    if (layers == 0) grid[at(ij[0], ij[1])] = boundary[static_cast<std::size_t>(k)];
  }
  for (int l = 1; l <= layers; ++l) {
    const double lambda = static_cast<double>(l) / layers;
    std::vector<int> inner(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const auto& ij = rim[static_cast<std::size_t>(k)];
      const Vec2 w = (1.0 - lambda) * on_circle(k) + lambda * grid_at[at(ij[0], ij[1])];
      inner[static_cast<std::size_t>(k)] = add_vertex(mesh, map(w));
      if (l == layers) grid[at(ij[0], ij[1])] = inner[static_cast<std::size_t>(k)];
    }
    for (int k = 0; k < n; ++k) {
      const auto a = static_cast<std::size_t>(k), b = static_cast<std::size_t>((k + 1) % n);
      add_quad(mesh, {outer[a], outer[b], inner[b], inner[a]}, counter_clockwise, tag, faces);
    }
    outer = std::move(inner);
  }
  // Inside the rim: transfinite (Coons) interpolation of the rim's w, the plain grid when the
  // rim is the rectangle.
  for (int j = 1; j < q; ++j)
    for (int i = 1; i < p; ++i) {
      const double u = static_cast<double>(i) / p, v = static_cast<double>(j) / q;
      const Vec2 w = (1 - v) * grid_at[at(i, 0)] + v * grid_at[at(i, q)] + (1 - u) * grid_at[at(0, j)] +
                     u * grid_at[at(p, j)] -
                     ((1 - u) * (1 - v) * grid_at[at(0, 0)] + u * (1 - v) * grid_at[at(p, 0)] +
                      (1 - u) * v * grid_at[at(0, q)] + u * v * grid_at[at(p, q)]);
      grid[at(i, j)] = add_vertex(mesh, map(w));
    }
  for (int j = 0; j < q; ++j)
    for (int i = 0; i < p; ++i)
      add_quad(mesh, {grid[at(i, j)], grid[at(i + 1, j)], grid[at(i + 1, j + 1)], grid[at(i, j + 1)]},
               counter_clockwise, tag, faces);
}

TubeQuads build_tube_quads(const skeleton::TreeModel& model, int branch_id, const branches::BranchOptions& branch,
                           const TubeQuadOptions& options) {
  if (!(options.row_spacing > 0.25 && options.row_spacing <= 4.0))
    throw core::InputError("the quad tube's row spacing must be in (0.25, 4] ring edge lengths");
  branches::BranchOptions swept = branch;
  swept.ring_spacing = options.row_spacing;
  swept.edge_nodes = false;
  const branches::TubeGeometry g = branches::tube_geometry(model, branch_id, swept);
  const skeleton::ModelBranch& b = model.branches[static_cast<std::size_t>(branch_id)];
  const core::Port& ps = model.ports[static_cast<std::size_t>(b.start_port)];
  const int n = g.ring_points;
  if (n % 2 != 0 || n < 4)
    throw core::MeshingError(describe(b) + ": its rings have " + std::to_string(n) +
                             " points; an all-quad surface needs an even number (segment_multiple 2)");
  TubeQuads out;
  QuadMesh& mesh = out.mesh;
  const int tag = b.id;
  for (const Vec& p : ps.ring) out.start_ring.push_back(add_vertex(mesh, p));
  auto ring_turns = [&](double twist) {
    std::vector<double> t(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) t[static_cast<std::size_t>(k)] = g.start_phase + static_cast<double>(k) / n + twist;
    return t;
  };
  std::vector<int> prev = out.start_ring;
  for (double x : g.stations) {
    std::vector<int> ring;
    for (double t : ring_turns(g.twist_end * x / std::max(g.length, 1e-300))) ring.push_back(add_vertex(mesh, g.point(x, t)));
    add_band(mesh, prev, ring, tag);
    prev = std::move(ring);
  }
  if (b.end_port >= 0) {
    // Sweep angle index i meets end ring point (end_offset - i) mod N (tube_geometry).
    const core::Port& pe = model.ports[static_cast<std::size_t>(b.end_port)];
    out.end_ring.resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) out.end_ring[static_cast<std::size_t>(j)] = add_vertex(mesh, pe.ring[static_cast<std::size_t>(j)]);
    std::vector<int> ring(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) ring[static_cast<std::size_t>(i)] = out.end_ring[static_cast<std::size_t>(((g.end_offset - i) % n + n) % n)];
    add_band(mesh, prev, ring, tag);
  } else {
    // The cap's equator (its base circle) unless the last ring is already within 0.7 rows
    // of it, then the polar grid over the half-spheroid.
    const std::vector<double> turns = ring_turns(0.0);
    const CapMap cap(g);
    const double last_x = g.stations.empty() ? 0.0 : g.stations.back();
    const double edge = kTwoPi * g.cap_radius / n;
    if (g.sweep_end - last_x >= 0.7 * options.row_spacing * edge) {
      std::vector<int> equator;
      for (double t : turns) equator.push_back(add_vertex(mesh, cap(Vec2(std::cos(kTwoPi * t), std::sin(kTwoPi * t)))));
      add_band(mesh, prev, equator, tag);
      prev = std::move(equator);
    }
    close_disk_with_quads(mesh, prev, turns, cap, cap.meridian(), cap.meridian(), edge, true, tag);
  }
  if (b.start_port == model.ground_port) {
    // The flat base on the ground port's plane, facing down (out of the trunk): clockwise
    // about the port's axis.
    std::vector<double> turns(static_cast<std::size_t>(n));
    double last = 0.0;
    for (int k = 0; k < n; ++k) {
      const Vec d = ps.ring[static_cast<std::size_t>(k)] - ps.centre;
      double t = std::atan2(d.dot(ps.v), d.dot(ps.u)) / kTwoPi;
      while (k > 0 && t < last) t += 1.0;  // increasing, one turn in all
      turns[static_cast<std::size_t>(k)] = last = t;
    }
    auto plane = [&](const Vec2& w) { return Vec(ps.centre + ps.radius * (w.x() * ps.u + w.y() * ps.v)); };
    close_disk_with_quads(mesh, out.start_ring, turns, plane, ps.radius, ps.radius, kTwoPi * ps.radius / n, false, tag,
                          &out.base_faces);
  }
  return out;
}

}  // namespace arbormesh::quadpatch
