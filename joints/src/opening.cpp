#include "opening.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <unordered_map>

#include "arbormesh/core/math.h"
#include "arbormesh/core/error.h"
#include "mesh_topology.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::joints::detail {

namespace tolerance = core::tolerance;

namespace {

using core::kPi;
constexpr int kSections = 72;  // angular samples of a port section (5 degrees)

std::size_t at(int i) { return static_cast<std::size_t>(i); }

double wrap_signed(double a) {  // to (-pi, pi]
  a = std::fmod(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  if (a > kPi) a -= 2.0 * kPi;
  return a;
}

double wrap_positive(double a) {  // to [0, 2 pi)
  a = std::fmod(a, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

std::string port_name(const PortFrame& p) { return "port " + std::to_string(p.port_id); }

/// The face where the port axis, walking out from the centre, leaves the skin: the seed of the
/// port's cap. Returns -1 when the axis ray hits nothing.
int axis_exit_face(const core::SurfaceMesh& m, const PortFrame& p) {
  int best = -1;
  double best_t = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d& o = p.centre;
  const Eigen::Vector3d& d = p.axis;
  // The axis can only meet a triangle whose shadow on the port plane covers the centre: a sign
  // test on the vertices' plane coordinates (read once per vertex) rejects almost every
  // triangle before the ray test, with a margin far wider than the ray test's own tolerance.
  std::vector<Eigen::Vector2d> plane(m.positions.size());
  for (std::size_t v = 0; v < plane.size(); ++v) {
    const Eigen::Vector3d w = m.positions[v] - o;
    plane[v] = Eigen::Vector2d(w.dot(p.u), w.dot(p.v));
  }
  const double margin = tolerance::kContact * p.radius;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const Eigen::Vector2d& q0 = plane[at(t[0])];
    const Eigen::Vector2d& q1 = plane[at(t[1])];
    const Eigen::Vector2d& q2 = plane[at(t[2])];
    if ((q0.x() > margin && q1.x() > margin && q2.x() > margin) ||
        (q0.x() < -margin && q1.x() < -margin && q2.x() < -margin) ||
        (q0.y() > margin && q1.y() > margin && q2.y() > margin) ||
        (q0.y() < -margin && q1.y() < -margin && q2.y() < -margin))
      continue;
    const Eigen::Vector3d& a = m.positions[at(t[0])];
    const Eigen::Vector3d e1 = m.positions[at(t[1])] - a;
    const Eigen::Vector3d e2 = m.positions[at(t[2])] - a;
    // Moller-Trumbore, with a slightly enlarged triangle so a ray through an edge still hits.
    const Eigen::Vector3d pv = d.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < tolerance::kUnderflow) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d tv = o - a;
    const double bu = tv.dot(pv) * inv;
    if (bu < -tolerance::kOnGeometry || bu > 1.0 + tolerance::kOnGeometry) continue;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double bv = d.dot(qv) * inv;
    if (bv < -tolerance::kOnGeometry || bu + bv > 1.0 + tolerance::kOnGeometry) continue;
    const double s = e2.dot(qv) * inv;
    if (s > 0.0 && s < best_t) {
      best_t = s;
      best = static_cast<int>(f);
    }
  }
  return best;
}

/// Faces connected to `seed` through faces that reach beyond t > t_min (some vertex) and stay
/// within `rho_limit` of the axis and `t_limit` beyond the plane (every vertex). `leaked` tells
/// whether a face reaching beyond t_min was refused by the limits.
std::vector<char> port_region(const core::SurfaceMesh& m, const FaceAdjacency& adj, const PortFrame& p, int seed,
                              double t_min, double rho_limit, double t_limit, bool* leaked) {
  std::vector<char> in(m.triangles.size(), 0);
  auto beyond = [&](std::size_t f) {
    for (int k = 0; k < 3; ++k)
      if (p.axial(m.positions[at(m.triangles[f][static_cast<std::size_t>(k)])]) > t_min) return true;
    return false;
  };
  auto inside_limits = [&](std::size_t f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& x = m.positions[at(m.triangles[f][static_cast<std::size_t>(k)])];
      if (p.radial(x).norm() >= rho_limit || p.axial(x) >= t_limit) return false;
    }
    return true;
  };
  if (leaked) *leaked = false;
  std::vector<int> stack{seed};
  in[at(seed)] = 1;
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    for (int k = 0; k < 3; ++k) {
      const int g = adj.neighbour(f, k);
      if (g < 0 || in[at(g)]) continue;
      if (!beyond(at(g))) continue;
      if (!inside_limits(at(g))) {
        if (leaked) *leaked = true;
        continue;
      }
      in[at(g)] = 1;
      stack.push_back(g);
    }
  }
  return in;
}

struct Segment {
  Eigen::Vector2d a, b;
  int face;
};

/// 2D segments (in the port's u, v coordinates) where the faces of `region` cross t = t0.
std::vector<Segment> section_segments(const core::SurfaceMesh& m, const PortFrame& p, const std::vector<char>& region,
                                      double t0) {
  std::vector<Segment> segs;
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    if (!region[f]) continue;
    Eigen::Vector2d pts[3];
    int n = 0;
    for (int k = 0; k < 3 && n < 3; ++k) {
      const Eigen::Vector3d& a = m.positions[at(m.triangles[f][static_cast<std::size_t>(k)])];
      const Eigen::Vector3d& b = m.positions[at(m.triangles[f][static_cast<std::size_t>((k + 1) % 3)])];
      const double ta = p.axial(a) - t0;
      const double tb = p.axial(b) - t0;
      if ((ta > 0.0) == (tb > 0.0)) continue;
      const Eigen::Vector3d x = a + (ta / (ta - tb)) * (b - a) - p.centre;
      pts[n++] = Eigen::Vector2d(x.dot(p.u), x.dot(p.v));
    }
    if (n == 2) segs.push_back({pts[0], pts[1], static_cast<int>(f)});
  }
  return segs;
}

/// Distance from the origin along unit direction `dir` to the nearest segment (+inf if none)
/// and the face of that segment.
std::pair<double, int> ray_hit(const std::vector<Segment>& segs, const Eigen::Vector2d& dir) {
  double best = std::numeric_limits<double>::infinity();
  int face = -1;
  for (const Segment& s : segs) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = dir.x() * e.y() - dir.y() * e.x();
    if (std::abs(den) < tolerance::kUnderflow) continue;
    // origin + t dir = a + q e
    const double t = (s.a.x() * e.y() - s.a.y() * e.x()) / den;
    const double q = (s.a.x() * dir.y() - s.a.y() * dir.x()) / den;
    if (q >= -tolerance::kRounding && q <= 1.0 + tolerance::kRounding && t > 0.0 && t < best) best = t, face = s.face;
  }
  return {best, face};
}

/// The exact crossing near the mesh's one; the mesh's value when the exact skin is not found
/// within a tenth of rho (the chordal error is a few percent of a radius).
double refine_on_ray(const MixedComplex& skin, int cell, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                     double rho) {
  const double exact = skin.snap_on_ray(origin, dir, rho, cell);
  return std::abs(exact - rho) < 0.1 * rho ? exact : rho;
}

/// The boundary loops of `mesh` made only of vertices marked in `on`, as boundary_loops gives
/// them (in the direction of the faces, from the loop's smallest vertex; a vertex with several
/// boundary out-edges follows the smallest), from the faces with a marked corner alone: every
/// edge into or out of a marked vertex lies in one. Loops that leave the marked vertices or do
/// not close are left out. Far cheaper than boundary_loops on a whole skin mesh per port.
std::vector<std::vector<int>> boundary_loops_within(const core::SurfaceMesh& mesh, const std::vector<char>& on) {
  std::vector<std::pair<int, int>> edges;  // directed edges (a, b) of the faces with a marked corner
  for (const auto& t : mesh.triangles) {
    if (!on[at(t[0])] && !on[at(t[1])] && !on[at(t[2])]) continue;
    for (std::size_t k = 0; k < 3; ++k) edges.emplace_back(t[k], t[(k + 1) % 3]);
  }
  std::sort(edges.begin(), edges.end());
  std::vector<int> next_of(mesh.positions.size(), -1);
  std::vector<int> starts;  // marked vertices with edges, increasing
  for (const auto& [a, b] : edges) {
    if (!on[at(a)]) continue;
    if (starts.empty() || starts.back() != a) starts.push_back(a);
    if (next_of[at(a)] >= 0 && next_of[at(a)] <= b) continue;
    if (!std::binary_search(edges.begin(), edges.end(), std::make_pair(b, a))) next_of[at(a)] = b;
  }
  std::vector<char> done(mesh.positions.size(), 0);
  std::vector<std::vector<int>> loops;
  for (const int s : starts) {
    if (next_of[at(s)] < 0 || done[at(s)]) continue;
    std::vector<int> loop;
    bool inside = true;
    for (int v = s; !done[at(v)];) {
      done[at(v)] = 1;
      loop.push_back(v);
      if (!on[at(v)]) {
        inside = false;
        break;
      }
      if (next_of[at(v)] < 0) break;
      v = next_of[at(v)];
    }
    if (inside && next_of[at(loop.back())] == loop.front()) loops.push_back(std::move(loop));
  }
  return loops;
}

}  // namespace

double PortFrame::angle(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d w = x - centre;
  return std::atan2(w.dot(v), w.dot(u));
}

double PortSection::at(const std::vector<double>& values, double phi) {
  const int n = static_cast<int>(values.size());
  const double x = wrap_positive(phi) / (2.0 * kPi) * n;
  const int i0 = std::min(static_cast<int>(x), n - 1);
  const double f = x - i0;
  return (1.0 - f) * values[static_cast<std::size_t>(i0)] + f * values[static_cast<std::size_t>((i0 + 1) % n)];
}

PortSection measure_section(const core::SurfaceMesh& mesh, const FaceAdjacency& adj,
                            const MixedComplex& skin, const std::vector<int>& face_cell, const PortFrame& port,
                            double collar_length) {
  const int seed = axis_exit_face(mesh, port);
  if (seed < 0) throw core::MeshingError(port_name(port) + ": the port axis does not leave the skin surface");
  const double r = port.radius;
  // The slope is measured over a quarter radius (or half the collar, if shorter): local, and
  // long enough for a stable difference.
  const double eta = std::min(0.25 * r, 0.5 * collar_length);
  bool leaked = false;
  const std::vector<char> region = port_region(mesh, adj, port, seed, -eta, 3.0 * r, 3.0 * r, &leaked);
  if (leaked)
    throw core::MeshingError(port_name(port) +
                             ": the skin around the port reaches more than 3 port radii from its axis "
                             "(the port is swallowed by a neighbouring ball or webbed to another branch)");
  const auto at_plane = section_segments(mesh, port, region, 0.0);
  const auto behind = section_segments(mesh, port, region, -eta);
  PortSection s;
  s.exit_face = seed;
  s.rho.resize(kSections);
  s.slope.resize(kSections);
  for (int k = 0; k < kSections; ++k) {
    const double phi = 2.0 * kPi * k / kSections;
    const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
    const Eigen::Vector3d dir3 = dir.x() * port.u + dir.y() * port.v;
    auto [r0, f0] = ray_hit(at_plane, dir);
    auto [r1, f1] = ray_hit(behind, dir);
    if (!std::isfinite(r0) || !std::isfinite(r1))
      throw core::MeshingError(port_name(port) +
                               ": the skin's section at the port plane does not surround the port centre");
    r0 = refine_on_ray(skin, face_cell[at(f0)], port.centre, dir3, r0);
    r1 = refine_on_ray(skin, face_cell[at(f1)], port.centre - eta * port.axis, dir3, r1);
    s.rho[static_cast<std::size_t>(k)] = r0;
    s.slope[static_cast<std::size_t>(k)] = (r0 - r1) / eta;
    s.max_deviation = std::max(s.max_deviation, std::abs(r0 - r) / r);
    s.max_slope = std::max(s.max_slope, std::abs(s.slope[static_cast<std::size_t>(k)]));
    s.outer_radius = std::max(s.outer_radius, r0);
  }
  return s;
}

Collar::Collar(const PortFrame& port, const PortSection& section, double length)
    : port_(port), section_(section), length_(length) {
  rho_full_ = section.outer_radius + 0.25 * port.radius;
  rho_none_ = rho_full_ + port.radius;
}

double Collar::shift(double t, double phi, double rho) const {
  if (t <= -length_ || rho >= rho_none_) return 0.0;
  const double weight = (t >= 0.0 ? 1.0 : smoothstep((t + length_) / length_)) *
                        (1.0 - smoothstep((rho - rho_full_) / (rho_none_ - rho_full_)));
  return weight * (port_.radius - PortSection::at(section_.rho, phi) - PortSection::at(section_.slope, phi) * t);
}

Eigen::Vector3d Collar::apply(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d w = port_.radial(x);
  const double rho = w.norm();
  if (rho < tolerance::kOnGeometry * port_.radius) return x;  // on the axis: only the cap's apex, clipped anyway
  return x + (shift(port_.axial(x), port_.angle(x), rho) / rho) * w;
}

Eigen::Vector3d Collar::invert(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d w = port_.radial(x);
  const double rho = w.norm();
  if (rho < tolerance::kOnGeometry * port_.radius) return x;
  const double t = port_.axial(x), phi = port_.angle(x);
  // rho = rho' + shift(t, phi, rho'): t and phi do not change under a radial move.
  double r0 = rho;
  for (int k = 0; k < 8; ++k) r0 = std::max(0.0, rho - shift(t, phi, r0));
  return x + ((r0 - rho) / rho) * w;
}

std::vector<int> collar_zones(const core::SurfaceMesh& mesh, const FaceAdjacency& adj,
                              const std::vector<PortFrame>& ports, const std::vector<Collar>& collars) {
  std::vector<int> zone(mesh.triangles.size(), -1);
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const int seed = collars[i].section().exit_face;
    AM_ASSERT(seed >= 0 && static_cast<std::size_t>(seed) < mesh.triangles.size(),
              "collar zone of a port whose section was not measured");
    const std::vector<char> region = port_region(mesh, adj, ports[i], seed, -collars[i].length(),
                                                 collars[i].rho_none(), 3.0 * ports[i].radius, nullptr);
    for (std::size_t f = 0; f < region.size(); ++f)
      if (region[f] && zone[f] < 0) zone[f] = static_cast<int>(i);
  }
  return zone;
}

std::vector<int> clip_port_cap(core::SurfaceMesh& mesh, const PortFrame& port, double offset) {
  const FaceAdjacency adj(mesh);
  const int seed = axis_exit_face(mesh, port);
  if (seed < 0) throw core::MeshingError(port_name(port) + ": the port axis does not leave the skin surface");
  const double r = port.radius;
  bool leaked = false;
  const std::vector<char> region = port_region(mesh, adj, port, seed, offset, 3.0 * r, 3.0 * r, &leaked);
  if (leaked)
    throw core::MeshingError(port_name(port) + ": the skin beyond the port plane is not a cap of the port");

  std::unordered_map<std::uint64_t, int> cut_vertex;  // crossing edge -> new vertex on the plane
  auto edge_point = [&](int a, int b) {
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
    const auto it = cut_vertex.find(key);
    if (it != cut_vertex.end()) return it->second;
    const Eigen::Vector3d& pa = mesh.positions[at(a)];
    const Eigen::Vector3d& pb = mesh.positions[at(b)];
    const double ta = port.axial(pa) - offset;
    const double tb = port.axial(pb) - offset;
    Eigen::Vector3d x = pa + (ta / (ta - tb)) * (pb - pa);
    x -= (port.axial(x) - offset) * port.axis;  // exactly on the plane (up to rounding)
    const int id = static_cast<int>(mesh.positions.size());
    mesh.positions.push_back(x);
    cut_vertex.emplace(key, id);
    return id;
  };

  std::vector<std::array<int, 3>> out;
  out.reserve(mesh.triangles.size() + 64);
  std::vector<char> on_plane(mesh.positions.size(), 0);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& tri = mesh.triangles[f];
    if (!region[f]) {
      out.push_back(tri);
      continue;
    }
    // Clip the triangle to the half-space t <= offset (Sutherland-Hodgman on one plane).
    int poly[4];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = tri[static_cast<std::size_t>(k)];
      const int b = tri[static_cast<std::size_t>((k + 1) % 3)];
      const bool keep_a = port.axial(mesh.positions[at(a)]) <= offset;
      const bool keep_b = port.axial(mesh.positions[at(b)]) <= offset;
      if (keep_a) poly[n++] = a;
      if (keep_a != keep_b && n < 4) poly[n++] = edge_point(a, b);
    }
    if (n == 3) {
      out.push_back({poly[0], poly[1], poly[2]});
    } else if (n == 4) {
      // Split the quad along its shorter diagonal.
      const double d02 = (mesh.positions[at(poly[0])] - mesh.positions[at(poly[2])]).squaredNorm();
      const double d13 = (mesh.positions[at(poly[1])] - mesh.positions[at(poly[3])]).squaredNorm();
      if (d02 <= d13) {
        out.push_back({poly[0], poly[1], poly[2]});
        out.push_back({poly[0], poly[2], poly[3]});
      } else {
        out.push_back({poly[0], poly[1], poly[3]});
        out.push_back({poly[1], poly[2], poly[3]});
      }
    }
  }
  mesh.triangles = std::move(out);

  // The new boundary: loops whose vertices all lie on this plane near the axis.
  auto on_this_plane = [&](int v) {
    const Eigen::Vector3d& x = mesh.positions[at(v)];
    return std::abs(port.axial(x) - offset) <= tolerance::kOnGeometry * (r + std::abs(offset)) && port.radial(x).norm() < 3.0 * r;
  };
  std::vector<char> on(mesh.positions.size(), 0);
  for (std::size_t v = 0; v < on.size(); ++v) on[v] = on_this_plane(static_cast<int>(v)) ? 1 : 0;
  std::vector<int> found;
  int count = 0;
  for (std::vector<int>& loop : boundary_loops_within(mesh, on)) {
    ++count;
    found = std::move(loop);
  }
  if (count != 1 || found.size() < 3)
    throw core::MeshingError(port_name(port) + ": clipping the port cap left " + std::to_string(count) +
                             " boundary loops at the port plane instead of one");
  // boundary_loops follows the faces' orientation, which runs clockwise about the axis on the
  // side behind the plane; check rather than assume, then return counter-clockwise.
  double winding = 0.0;
  for (std::size_t i = 0; i < found.size(); ++i)
    winding += wrap_signed(port.angle(mesh.positions[at(found[(i + 1) % found.size()])]) -
                           port.angle(mesh.positions[at(found[i])]));
  if (winding < 0.0) std::reverse(found.begin(), found.end());
  return found;
}

std::vector<int> zip_to_ring(core::SurfaceMesh& mesh, const PortFrame& port, const std::vector<int>& loop) {
  const int n = static_cast<int>(port.ring.size());
  const int m = static_cast<int>(loop.size());
  AM_ASSERT(n >= 3 && m >= 3, "zip_to_ring needs two loops");
  std::vector<int> ring(at(n));
  for (int i = 0; i < n; ++i) {
    ring[at(i)] = static_cast<int>(mesh.positions.size());
    mesh.positions.push_back(port.ring[at(i)]);
  }
  // Angles about the axis measured from ring[0], unwrapped so that both sequences increase.
  const double phi0 = port.angle(port.ring[0]);
  std::vector<double> a(at(n + 1));
  a[0] = 0.0;
  for (int i = 1; i < n; ++i) a[at(i)] = wrap_positive(port.angle(port.ring[at(i)]) - phi0);
  a[at(n)] = 2.0 * kPi;
  for (int i = 1; i <= n; ++i)
    if (!(a[at(i)] > a[at(i - 1)]))
      throw core::MeshingError(port_name(port) + ": port ring is not counter-clockwise about its axis");

  int start = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < m; ++j) {
    const double d = std::abs(wrap_signed(port.angle(mesh.positions[at(loop[at(j)])]) - phi0));
    if (d < best) {
      best = d;
      start = j;
    }
  }
  std::vector<int> h(at(m));
  for (int j = 0; j < m; ++j) h[at(j)] = loop[at((start + j) % m)];
  std::vector<double> b(at(m + 1));
  b[0] = wrap_signed(port.angle(mesh.positions[at(h[0])]) - phi0);
  for (int j = 1; j <= m; ++j) {
    const double step = wrap_signed(port.angle(mesh.positions[at(h[at(j % m)])]) -
                                    port.angle(mesh.positions[at(h[at(j - 1)])]));
    if (!(step > 0.0))
      throw core::MeshingError(port_name(port) + ": the skin's cut near the port is not star-shaped about its axis");
    b[at(j)] = b[at(j - 1)] + step;
  }
  if (std::abs(b[at(m)] - b[0] - 2.0 * kPi) > tolerance::kContact)
    throw core::MeshingError(port_name(port) + ": the skin's cut near the port does not wind once about its axis");

  // Merge the two loops by angle: each step advances the one whose next vertex comes first.
  int i = 0, j = 0;
  while (i < n || j < m) {
    const bool advance_ring = j == m || (i < n && a[at(i + 1)] <= b[at(j + 1)]);
    if (advance_ring) {
      mesh.triangles.push_back({ring[at((i + 1) % n)], ring[at(i)], h[at(j % m)]});
      ++i;
    } else {
      mesh.triangles.push_back({h[at(j)], h[at((j + 1) % m)], ring[at(i % n)]});
      ++j;
    }
  }
  return ring;
}

}  // namespace arbormesh::joints::detail
