#include "joint_layout.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "arbormesh/core/error.h"
#include "arbormesh/core/math.h"

namespace arbormesh::quadpatch::detail {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

/// Whether x lies in the cap of ring r (the part of the closed skin the opening removes, with
/// a margin of a fifth of the radius behind the port plane).
bool in_cap(const RingFrame& r, const Eigen::Vector3d& x) {
  return r.axial(x) > -0.2 * r.radius && r.radial(x) < 1.5 * r.radius;
}

/// Delaunay triangles from the Voronoi regions: the label triples of skin faces whose three
/// corners lie in three regions (a discrete Voronoi vertex), oriented as the face. Valid when
/// they triangulate the sphere: every directed tip edge once, in one of 2n - 4 triangles, and
/// the triangles around each tip one fan.
bool voronoi_dual(const core::SurfaceMesh& skin, const std::vector<int>& label, int tips,
                  std::vector<std::array<int, 3>>& out, std::vector<Eigen::Vector3d>& centres) {
  std::map<std::array<int, 3>, std::pair<Eigen::Vector3d, int>> triples;
  for (const auto& t : skin.triangles) {
    std::array<int, 3> l{label[at(t[0])], label[at(t[1])], label[at(t[2])]};
    if (l[0] < 0 || l[1] < 0 || l[2] < 0 || l[0] == l[1] || l[1] == l[2] || l[0] == l[2]) continue;
    while (l[0] > l[1] || l[0] > l[2]) std::rotate(l.begin(), l.begin() + 1, l.end());
    auto& [sum, count] = triples.try_emplace(l, Eigen::Vector3d::Zero(), 0).first->second;
    sum += (skin.positions[at(t[0])] + skin.positions[at(t[1])] + skin.positions[at(t[2])]) / 3.0;
    ++count;
  }
  out.clear();
  centres.clear();
  for (const auto& [l, c] : triples) out.push_back(l), centres.push_back(c.first / c.second);
  if (static_cast<int>(out.size()) != 2 * tips - 4) return false;
  std::set<std::pair<int, int>> directed;
  for (const auto& t : out)
    for (int k = 0; k < 3; ++k)
      if (!directed.insert({t[at(k)], t[at((k + 1) % 3)]}).second) return false;
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a})) return false;
  return static_cast<int>(directed.size()) == 2 * (3 * tips - 6);
}

/// The convex hull of the tips' unit directions from the joint centre (their spherical
/// Delaunay triangulation), faces outward. Directions are moved by a deterministic 1e-9 so
/// that cocircular tips (a symmetric star) get one triangulation.
bool hull_triangles(const std::vector<Eigen::Vector3d>& dirs, std::vector<std::array<int, 3>>& out) {
  const int n = static_cast<int>(dirs.size());
  std::vector<Eigen::Vector3d> d = dirs;
  for (int i = 0; i < n; ++i) {
    const double s = 1e-9 * (i + 1);
    d[at(i)] = (d[at(i)] + s * Eigen::Vector3d(std::sin(1.3 * i + 0.7), std::sin(2.1 * i + 0.3), std::sin(0.9 * i + 1.1)))
                   .normalized();
  }
  out.clear();
  if (n == 3) {
    const Eigen::Vector3d nrm = (d[1] - d[0]).cross(d[2] - d[0]);
    const bool ccw = nrm.dot(d[0] + d[1] + d[2]) >= 0.0;
    out.push_back(ccw ? std::array<int, 3>{0, 1, 2} : std::array<int, 3>{0, 2, 1});
    out.push_back(ccw ? std::array<int, 3>{0, 2, 1} : std::array<int, 3>{0, 1, 2});
    return true;
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        const Eigen::Vector3d nrm = (d[at(j)] - d[at(i)]).cross(d[at(k)] - d[at(i)]);
        int above = 0, below = 0;
        for (int m = 0; m < n; ++m) {
          if (m == i || m == j || m == k) continue;
          const double s = nrm.dot(d[at(m)] - d[at(i)]);
          (s > 0.0 ? above : below) += 1;
        }
        if (above == 0) out.push_back({i, j, k});
        else if (below == 0) out.push_back({i, k, j});
      }
  return static_cast<int>(out.size()) == 2 * n - 4;
}

/// Where the polyline leaves ring r's cap, walking from its start: the crossing of the port
/// plane, interpolated; `index` the first point behind the plane.
Eigen::Vector3d leave_cap(const RingFrame& r, const std::vector<Eigen::Vector3d>& path, std::size_t& index) {
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double a0 = r.axial(path[k - 1]), a1 = r.axial(path[k]);
    if (a1 <= 0.0 && a0 > 0.0) {
      index = k;
      const double s = a0 / (a0 - a1);
      return path[k - 1] + s * (path[k] - path[k - 1]);
    }
  }
  index = 0;
  return path.front();
}

/// Integer crossings on one ring: the edges around the tip in fan order with fractional ring
/// positions q; integer positions strictly increasing (mod n) with gaps as near the fractional
/// ones as largest-remainder rounding gives, every gap at least one segment.
std::vector<int> snap_crossings(const std::vector<double>& q, int n, const std::string& who) {
  const int d = static_cast<int>(q.size());
  if (d > n) throw core::MeshingError(who + ": more paths end on a ring than it has points");
  std::vector<double> gap(at(d));
  double sum = 0.0;
  for (int m = 0; m < d; ++m) {
    double g = std::fmod(q[at((m + 1) % d)] - q[at(m)] + 2.0 * n, static_cast<double>(n));
    if (d == 1) g = n;
    gap[at(m)] = g;
    sum += g;
  }
  if (std::abs(sum - n) > 1e-6 * n)  // the paths leave in another order than the fan's
    std::fill(gap.begin(), gap.end(), static_cast<double>(n) / d);
  std::vector<int> g(at(d));
  int total = 0;
  for (int m = 0; m < d; ++m) total += g[at(m)] = std::max(1, static_cast<int>(std::floor(gap[at(m)])));
  while (total != n) {
    // Largest remainder: add where the gap is furthest below its target (remove where above).
    int best = -1;
    double best_r = 0.0;
    for (int m = 0; m < d; ++m) {
      const double r = gap[at(m)] - g[at(m)];
      if (total < n ? (best < 0 || r > best_r) : (g[at(m)] > 1 && (best < 0 || r < best_r))) best = m, best_r = r;
    }
    g[at(best)] += total < n ? 1 : -1;
    total += total < n ? 1 : -1;
  }
  std::vector<int> k(at(d));
  k[0] = static_cast<int>(std::lround(q[0])) % n;
  for (int m = 1; m < d; ++m) k[at(m)] = (k[at(m - 1)] + g[at(m - 1)]) % n;
  return k;
}

}  // namespace

double RingFrame::edge() const {
  double sum = 0.0;
  for (std::size_t k = 0; k < ring.size(); ++k) sum += (ring[(k + 1) % ring.size()] - ring[k]).norm();
  return sum / static_cast<double>(ring.size());
}

double RingFrame::radial(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d w = x - centre;
  return (w - w.dot(axis) * axis).norm();
}

double RingFrame::ring_position(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d w = x - centre;
  const double phi = std::atan2(w.dot(v), w.dot(u));
  const double q = (phi - phase) * n() / core::kTwoPi;
  return std::fmod(std::fmod(q, static_cast<double>(n())) + n(), static_cast<double>(n()));
}

double JointLayout::length(int edge) const {
  double s = 0.0;
  const auto& p = trimmed[at(edge)];
  for (std::size_t k = 1; k < p.size(); ++k) s += (p[k] - p[k - 1]).norm();
  return s;
}

JointLayout build_joint_layout(const joints::JointSkin& skin, const std::vector<RingFrame>& rings,
                               const Eigen::Vector3d& centre, double h, const std::string& who) {
  JointLayout L;
  const core::SurfaceMesh& mesh = skin.mesh();
  const int n = static_cast<int>(rings.size());
  // --- tips: P_TJ + (k_i + r_i) D_i, the outer pole of each active ball, on the skin
  for (const RingFrame& r : rings) {
    const Eigen::Vector3d tip = skin.project(r.centre + r.radius * r.axis).point;
    L.tips.push_back(tip);
    int best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      const double dd = (mesh.positions[v] - tip).squaredNorm();
      if (dd < best_d) best_d = dd, best = static_cast<int>(v);
    }
    L.tip_vertex.push_back(best);
  }
  // --- geodesic Voronoi regions and their dual
  const EdgeGraph graph(mesh);
  L.voronoi = geodesic_voronoi(graph, L.tip_vertex);
  if (voronoi_dual(mesh, L.voronoi.label, n, L.triangles, L.triangle_centre)) {
    L.source = "voronoi";
    for (Eigen::Vector3d& c : L.triangle_centre) c = skin.project(c).point;
  } else {
    std::vector<Eigen::Vector3d> dirs;
    for (const Eigen::Vector3d& t : L.tips) dirs.push_back((t - centre).normalized());
    if (!hull_triangles(dirs, L.triangles))
      throw core::MeshingError(who + ": the tips' Delaunay triangulation is not a sphere's");
    L.source = "hull";
    L.triangle_centre.assign(L.triangles.size(), Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  for (const auto& t : L.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = std::min(t[at(k)], t[at((k + 1) % 3)]), b = std::max(t[at(k)], t[at((k + 1) % 3)]);
      if (L.edge_of.emplace(std::make_pair(a, b), static_cast<int>(L.edges.size())).second) L.edges.push_back({a, b});
    }
  // --- geodesic paths between connected tips, kept out of the other ports' caps, within the
  // two tips' regions where that connects them
  std::vector<std::vector<char>> cap(at(n), std::vector<char>(mesh.positions.size(), 0));
  for (int i = 0; i < n; ++i)
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) cap[at(i)][v] = in_cap(rings[at(i)], mesh.positions[v]);
  std::vector<std::vector<double>> position(at(n));  // per ring, fractional crossing per edge
  for (const auto& [a, b] : L.edges) {
    auto outside_others = [&](int w) {
      for (int c = 0; c < n; ++c)
        if (c != a && c != b && cap[at(c)][at(w)]) return false;
      return true;
    };
    std::vector<int> p = shortest_path(graph, L.tip_vertex[at(a)], L.tip_vertex[at(b)], [&](int w) {
      const int l = L.voronoi.label[at(w)];
      return (l == a || l == b) && outside_others(w);
    });
    if (p.empty()) p = shortest_path(graph, L.tip_vertex[at(a)], L.tip_vertex[at(b)], outside_others);
    if (p.empty())
      throw core::MeshingError(who + ": no path between the tips of ports " + std::to_string(a) + " and " +
                               std::to_string(b) + " outside the other openings");
    std::vector<Eigen::Vector3d> pts;
    for (int v : p) pts.push_back(mesh.positions[at(v)]);
    L.paths.push_back(pts);
    std::size_t first = 0, last = 0;
    const Eigen::Vector3d xa = leave_cap(rings[at(a)], pts, first);
    std::vector<Eigen::Vector3d> rev(pts.rbegin(), pts.rend());
    const Eigen::Vector3d xb = leave_cap(rings[at(b)], rev, last);
    if (first == 0 || last == 0 || first > pts.size() - last)
      throw core::MeshingError(who + ": the path between the tips of ports " + std::to_string(a) + " and " +
                               std::to_string(b) + " does not leave both openings");
    std::vector<Eigen::Vector3d> interior(pts.begin() + static_cast<long>(first),
                                          pts.begin() + static_cast<long>(pts.size() - last + 1));
    L.trimmed.push_back(interior);  // ring vertices put at both ends below
    L.ring_vertex.push_back({-1, -1});
    position[at(a)].push_back(rings[at(a)].ring_position(xa));
    position[at(b)].push_back(rings[at(b)].ring_position(xb));
  }
  // --- snap the crossings to ring vertices, fan by fan: integer arcs between them
  std::vector<int> seen(at(n), 0);
  std::vector<std::vector<int>> edge_slot(L.edges.size());  // (a's slot, b's slot) in position[]
  for (std::size_t e = 0; e < L.edges.size(); ++e) {
    edge_slot[e] = {seen[at(L.edges[e][0])]++, seen[at(L.edges[e][1])]++};
  }
  for (int i = 0; i < n; ++i) {
    // Fan of tip i: the neighbour after j counter-clockwise (seen from outside) is k for each
    // triangle (i, j, k).
    std::map<int, int> next;
    for (auto t : L.triangles) {
      while (t[0] != i && (t[1] == i || t[2] == i)) std::rotate(t.begin(), t.begin() + 1, t.end());
      if (t[0] == i) next[t[1]] = t[2];
    }
    if (next.empty()) throw core::MeshingError(who + ": a tip in no Delaunay triangle");
    std::vector<int> fan{next.begin()->first};
    while (static_cast<int>(fan.size()) <= static_cast<int>(next.size())) {
      const auto it = next.find(fan.back());
      if (it == next.end()) throw core::MeshingError(who + ": the Delaunay triangles around a tip are not one fan");
      if (it->second == fan.front()) break;
      fan.push_back(it->second);
    }
    if (fan.size() != next.size()) throw core::MeshingError(who + ": the Delaunay triangles around a tip are not one fan");
    std::vector<double> q;
    std::vector<int> edges;
    for (int j : fan) {
      const int e = L.edge_of.at({std::min(i, j), std::max(i, j)});
      edges.push_back(e);
      const int side = L.edges[at(e)][0] == i ? 0 : 1;
      q.push_back(position[at(i)][at(edge_slot[at(e)][at(side)])]);
    }
    const std::vector<int> k = snap_crossings(q, rings[at(i)].n(), who);
    for (std::size_t m = 0; m < edges.size(); ++m) {
      const int e = edges[m];
      L.ring_vertex[at(e)][L.edges[at(e)][0] == i ? 0 : 1] = k[m];
    }
  }
  for (std::size_t e = 0; e < L.edges.size(); ++e) {
    auto& p = L.trimmed[e];
    const Eigen::Vector3d ra = rings[at(L.edges[e][0])].ring[at(L.ring_vertex[e][0])];
    const Eigen::Vector3d rb = rings[at(L.edges[e][1])].ring[at(L.ring_vertex[e][1])];
    // Interior points closer than a third of h to a ring vertex would make a needle.
    std::vector<Eigen::Vector3d> kept{ra};
    for (const Eigen::Vector3d& x : p)
      if ((x - ra).norm() > h / 3.0 && (x - rb).norm() > h / 3.0) kept.push_back(x);
    kept.push_back(rb);
    p = std::move(kept);
    L.count.push_back(std::max(1, static_cast<int>(std::lround(L.length(static_cast<int>(e)) / h))));
  }
  return L;
}

}  // namespace arbormesh::quadpatch::detail
