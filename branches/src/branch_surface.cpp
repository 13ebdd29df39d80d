#include "arbormesh/branches/branch_surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/core/frames.h"
#include "arbormesh/core/math.h"
#include "arbormesh/core/piece.h"
#include "arbormesh/core/polyline.h"
#include "arbormesh/core/port_disk.h"

namespace arbormesh::branches {
namespace {

using core::kPi;
using core::kTwoPi;

using Vec = Eigen::Vector3d;

using core::orthonormal_to;
using core::transport;
namespace tolerance = core::tolerance;

/// Arc-length parametrised centre line with per-vertex tangents (bisectors at inner vertices,
/// so that rings at a bend lean half-way and neighbouring rings do not cross).
struct CentreLine {
  std::vector<Vec> p;
  std::vector<double> r, s;
  std::vector<Vec> tangent;

  double length() const { return s.back(); }
  std::size_t segment(double x) const {
    const auto it = std::upper_bound(s.begin(), s.end(), x);
    std::size_t k = it == s.begin() ? 0 : static_cast<std::size_t>(it - s.begin()) - 1;
    return std::min(k, s.size() - 2);
  }
  double local(std::size_t k, double x) const {
    const double d = s[k + 1] - s[k];
    return d > 0 ? std::clamp((x - s[k]) / d, 0.0, 1.0) : 0.0;
  }
  Vec point(double x) const {
    const auto k = segment(x);
    return p[k] + local(k, x) * (p[k + 1] - p[k]);
  }
  double radius(double x) const {
    const auto k = segment(x);
    return r[k] + local(k, x) * (r[k + 1] - r[k]);
  }
  Vec tangent_at(double x) const {
    const auto k = segment(x);
    const double t = local(k, x);
    const Vec v = (1 - t) * tangent[k] + t * tangent[k + 1];
    return v.norm() > tolerance::kRounding ? Vec(v.normalized()) : tangent[k];
  }
};

CentreLine make_centre_line(const skeleton::ModelBranch& b, const Vec& start_axis) {
  CentreLine c;
  for (std::size_t i = 0; i < b.path.size(); ++i) {
    // Drop repeated points: they carry no direction.
    if (!c.p.empty() && (b.path[i] - c.p.back()).norm() <= tolerance::kRounding * (1.0 + b.path[i].norm())) {
      c.r.back() = b.path_radius[i];
      continue;
    }
    c.p.push_back(b.path[i]);
    c.r.push_back(b.path_radius[i]);
  }
  if (c.p.size() == 1) {  // a zero-length branch: give it a tiny extent along the port axis
    c.p.push_back(c.p[0] + tolerance::kOnGeometry * c.r[0] * start_axis);
    c.r.push_back(c.r[0]);
  }
  c.s = core::arc_lengths(c.p);
  const std::size_t n = c.p.size();
  c.tangent.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec in = i > 0 ? Vec((c.p[i] - c.p[i - 1]).normalized()) : Vec::Zero();
    const Vec out = i + 1 < n ? Vec((c.p[i + 1] - c.p[i]).normalized()) : Vec::Zero();
    Vec t = in + out;
    c.tangent[i] = t.norm() > tolerance::kOnGeometry ? Vec(t.normalized()) : (out.norm() > 0 ? out : in);
  }
  return c;
}

std::string describe(const skeleton::ModelBranch& b) {
  return "branch " + std::to_string(b.id) + " (skeleton nodes" + core::node_list(b.nodes, 6) + ")";
}

/// Angular parameter (turns) of point q about centre c in the frame (u, v).
double turns(const Vec& q, const Vec& c, const Vec& u, const Vec& v) {
  const Vec d = q - c;
  return std::atan2(d.dot(v), d.dot(u)) / kTwoPi;
}

/// The state build_branch_surface's steps share: the branch, its two ports, its centre line,
/// the frames transported along it, and the surface being built (the last ring so far in
/// `prev`, `prev_t`).
struct TubeBuilder {
  const skeleton::TreeModel& model;
  const skeleton::ModelBranch& b;
  const BranchOptions& options;
  const core::Port& ps;
  const core::Port* pe;
  int n;  // points per ring
  CentreLine line;
  double length = 0.0;
  BranchSurface out;

  std::vector<int> prev;  // the last ring: vertex ids and their angles in turns
  std::vector<double> prev_t;
  double t_start = 0.0;  // angle of ring[0] in the port frame (its phase), in turns
  double cap_h = 0.0;    // height of the tip cap (0 with an end port)
  double sweep_end = 0.0;
  std::vector<double> stations;
  double twist_end = 0.0;  // extra rotation at the end so the rings meet the end port's points
  int end_offset = 0;      // sweep angle index that meets end ring point 0 (TubeGeometry)
  std::vector<Vec> frames, frame_tangents;
  Vec u_end = Vec::Zero();
  std::vector<int> end_ids;
  std::vector<double> end_t;
  std::vector<std::array<double, 2>> param;  // sweep parameters (x, t in turns) of each sweep vertex
  std::size_t sweep_faces = 0;  // faces of the sweep (with the end port's stitch)

  TubeBuilder(const skeleton::TreeModel& m, const skeleton::ModelBranch& branch, const BranchOptions& o)
      : model(m),
        b(branch),
        options(o),
        ps(m.ports[static_cast<std::size_t>(branch.start_port)]),
        pe(branch.end_port >= 0 ? &m.ports[static_cast<std::size_t>(branch.end_port)] : nullptr),
        n(static_cast<int>(ps.ring.size())) {}

  /// The steps both the triangle tube and tube_geometry take: the rings checked, the centre
  /// line, the start ring, the stations, the frames and the end ring's twist.
  void lay_out();
  void check_rings() const;
  void add_start_ring();
  void place_stations();
  void transport_frames();
  void match_end_ring();
  Vec sweep_point(double x, double t) const;
  void sweep_rings();
  void close_at_end_port();
  void add_tip_cap();
  void add_cap_edge_nodes(std::size_t cap_first, const Vec& base, const Vec& t_end, double a);
  void add_sweep_edge_nodes();
  void add_ground_base();
  void tag_faces();
};

void TubeBuilder::lay_out() {
  check_rings();
  line = make_centre_line(b, ps.axis);
  length = line.length();
  add_start_ring();
  place_stations();
  transport_frames();
  match_end_ring();
}

void TubeBuilder::check_rings() const {
  if (pe && static_cast<int>(pe->ring.size()) != n)
    throw core::MeshingError(describe(b) + ": its port rings have different point counts");
}

/// Start ring: the port's own points.
void TubeBuilder::add_start_ring() {
  auto& mesh = out.mesh;
  prev.resize(static_cast<std::size_t>(n));
  prev_t.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    prev[static_cast<std::size_t>(k)] = static_cast<int>(mesh.positions.size());
    mesh.positions.push_back(ps.ring[static_cast<std::size_t>(k)]);
    prev_t[static_cast<std::size_t>(k)] = turns(ps.ring[static_cast<std::size_t>(k)], ps.centre, ps.u, ps.v);
  }
  out.start_ring = prev;
  t_start = prev_t[0];
}

/// Where the sweep of full rings ends (the end port, or the start of the tip cap), and the
/// ring stations: step ~ ring_spacing * 2 pi r(s) / N, integrated along s.
void TubeBuilder::place_stations() {
  const double tip_r = line.r.back();
  cap_h = pe ? 0.0 : std::min(options.tip_cap_height * tip_r, 0.5 * length);
  sweep_end = length - cap_h;
  double x = 0.0;
  std::vector<double> raw;
  while (true) {
    const double step = options.ring_spacing * kTwoPi * line.radius(x) / n;
    x += std::max(step, tolerance::kRounding * (1.0 + length));
    if (x >= sweep_end - 0.5 * step) break;
    raw.push_back(x);
  }
  // Spread the stations evenly so the last gap is not a sliver.
  const std::size_t m = raw.size() + 1;
  for (std::size_t i = 1; i < m; ++i) stations.push_back(sweep_end * static_cast<double>(i) / m);
}

/// The tube is the sweep of circles sweep_point(x, .) for 0 <= x <= length: centre and radius
/// from the centre line, plane normal to its blended tangent, frame transported from the start
/// port (its u about its axis) through every centre-line vertex before x (frames[k]: the frame
/// past vertex k).
void TubeBuilder::transport_frames() {
  frames.resize(line.p.size());
  frame_tangents.resize(line.p.size());
  frames[0] = ps.u;
  frame_tangents[0] = ps.axis;
  for (std::size_t k = 1; k < line.p.size(); ++k) {
    frame_tangents[k] = line.tangent[k];
    frames[k] = orthonormal_to(transport(frames[k - 1], frame_tangents[k - 1], frame_tangents[k]), frame_tangents[k]);
  }
  // The frame transported to the far end tells the twist the end ring needs.
  u_end = frames.back();
}

/// The end port's ring as the sweep meets it, and the twist that lines the sweep up with it.
void TubeBuilder::match_end_ring() {
  if (!pe) return;
  // The end port's axis points back into this branch; seen along the tube its ring runs
  // clockwise, so it is taken in reverse order to run counter-clockwise about the tube.
  const Vec t_end = -pe->axis;
  const Vec ue = orthonormal_to(u_end, t_end), ve = t_end.cross(ue);
  end_ids.resize(static_cast<std::size_t>(n));
  end_t.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const int j = (n - k) % n;
    end_ids[static_cast<std::size_t>(k)] = -1 - j;  // placeholder; vertices added at the end
    end_t[static_cast<std::size_t>(k)] = turns(pe->ring[static_cast<std::size_t>(j)], pe->centre, ue, ve);
  }
  // Twist: the residual between the transported start angle and the end ring's angle,
  // wrapped into (-1/2N, 1/2N] turns so the tube turns as little as possible.
  const double d = end_t[0] - prev_t[0];
  const double step = 1.0 / n;
  twist_end = d - step * std::round(d / step);
  end_offset = static_cast<int>(((std::lround(d / step) % n) + n) % n);
}

Vec TubeBuilder::sweep_point(double x, double t) const {
  std::size_t seg = 0;
  while (seg + 1 < line.p.size() - 1 && line.s[seg + 1] <= x) ++seg;
  const Vec t_here = line.tangent_at(x);
  const Vec uh = orthonormal_to(transport(frames[seg], frame_tangents[seg], t_here), t_here);
  const Vec vh = t_here.cross(uh);
  return Vec(line.point(x) + line.radius(x) * (std::cos(kTwoPi * t) * uh + std::sin(kTwoPi * t) * vh));
}

/// Sweep: rings at the stations, each half a step out of phase with the previous one.
void TubeBuilder::sweep_rings() {
  auto& mesh = out.mesh;
  for (int k = 0; k < n; ++k) param.push_back({0.0, prev_t[static_cast<std::size_t>(k)]});
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const double x = stations[i];
    const double twist = twist_end * x / std::max(length, tolerance::kUnderflow);
    const double shift = (i % 2 == 0) ? 0.5 / n : 0.0;
    std::vector<int> ring(static_cast<std::size_t>(n));
    std::vector<double> ring_t(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      const double t = t_start + static_cast<double>(k) / n + twist + shift;
      ring[static_cast<std::size_t>(k)] = static_cast<int>(mesh.positions.size());
      ring_t[static_cast<std::size_t>(k)] = t;
      mesh.positions.push_back(sweep_point(x, t));
      param.push_back({x, t});
    }
    core::stitch_loops(prev, prev_t, ring, ring_t, mesh.triangles);
    prev = std::move(ring);
    prev_t = std::move(ring_t);
  }
  sweep_faces = mesh.triangles.size();
}

/// The last ring stitched to the end port's own points.
void TubeBuilder::close_at_end_port() {
  auto& mesh = out.mesh;
  for (int k = 0; k < n; ++k) {
    const int j = -1 - end_ids[static_cast<std::size_t>(k)];
    end_ids[static_cast<std::size_t>(k)] = static_cast<int>(mesh.positions.size());
    mesh.positions.push_back(pe->ring[static_cast<std::size_t>(j)]);
  }
  // end_t is measured in the transported frame, the same frame the sweep's parameters use.
  core::stitch_loops(prev, prev_t, end_ids, end_t, mesh.triangles);
  out.end_ring.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) out.end_ring[static_cast<std::size_t>((n - k) % n)] = end_ids[static_cast<std::size_t>(k)];
}

/// Rounded tip: an ellipsoidal cap over the last ring, with fewer points per ring towards
/// the pole so that its triangles keep the tube's edge length.
void TubeBuilder::add_tip_cap() {
  auto& mesh = out.mesh;
  const Vec t_end = line.tangent.back();
  const Vec ue = orthonormal_to(u_end, t_end), ve = t_end.cross(ue);
  const Vec base = line.point(sweep_end);
  const double a = line.radius(sweep_end);
  const double h = kTwoPi * a / n;
  const int levels = std::max(1, static_cast<int>(std::lround(0.5 * kPi * std::hypot(a, cap_h) / h * 0.8)));
  const std::size_t cap_first = mesh.triangles.size();
  double shift = 0.0;
  for (int lvl = 1; lvl < levels; ++lvl) {
    const double psi = 0.5 * kPi * lvl / levels;
    const double ri = a * std::cos(psi);
    const int ni = std::max(3, static_cast<int>(std::lround(n * std::cos(psi))));
    shift += 0.5 / ni;
    std::vector<int> ring(static_cast<std::size_t>(ni));
    std::vector<double> ring_t(static_cast<std::size_t>(ni));
    const Vec c = base + cap_h * std::sin(psi) * t_end;
    for (int k = 0; k < ni; ++k) {
      const double t = prev_t[0] + shift + static_cast<double>(k) / ni;
      ring[static_cast<std::size_t>(k)] = static_cast<int>(mesh.positions.size());
      ring_t[static_cast<std::size_t>(k)] = t;
      mesh.positions.push_back(c + ri * (std::cos(kTwoPi * t) * ue + std::sin(kTwoPi * t) * ve));
    }
    core::stitch_loops(prev, prev_t, ring, ring_t, mesh.triangles);
    prev = std::move(ring);
    prev_t = std::move(ring_t);
  }
  const int pole = static_cast<int>(mesh.positions.size());
  mesh.positions.push_back(base + cap_h * t_end);
  for (std::size_t k = 0; k < prev.size(); ++k) mesh.triangles.push_back({prev[k], prev[(k + 1) % prev.size()], pole});
  if (options.edge_nodes && cap_h > 0.0) add_cap_edge_nodes(cap_first, base, t_end, a);
}

/// The cap is the half-spheroid (rho / a)^2 + (z / cap_h)^2 = 1, z >= 0, about `base` along
/// t_end: each edge's midpoint is scaled from `base` onto it. Its first faces reach back to the
/// last ring, below the spheroid's equator: there the surface is the tube's last part, the
/// cylinder of radius a (the midpoint goes out radially onto it).
void TubeBuilder::add_cap_edge_nodes(std::size_t cap_first, const Vec& base, const Vec& t_end, double a) {
  const auto& mesh = out.mesh;
  out.edge_nodes.assign(mesh.triangles.size(), core::no_edge_nodes());
  for (std::size_t f = cap_first; f < mesh.triangles.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const Vec d = 0.5 * (mesh.positions[static_cast<std::size_t>(mesh.triangles[f][k])] +
                           mesh.positions[static_cast<std::size_t>(mesh.triangles[f][(k + 1) % 3])]) - base;
      const double z = d.dot(t_end), rho = (d - z * t_end).norm();
      if (z >= 0.0)
        out.edge_nodes[f][k] = base + d / std::hypot(rho / a, z / cap_h);
      else if (rho > 0.0)
        out.edge_nodes[f][k] = base + z * t_end + (a / rho) * (d - z * t_end);
    }
}

/// The sweep's edges: the node at the sweep's point half-way in both parameters (on the
/// circle of the ring for an edge of a ring), for edges whose ends lie on the sweep (the
/// port rings do where the port's axis is the centre line's end tangent).
void TubeBuilder::add_sweep_edge_nodes() {
  const auto& mesh = out.mesh;
  if (out.edge_nodes.empty()) out.edge_nodes.assign(mesh.triangles.size(), core::no_edge_nodes());
  std::vector<char> on_sweep(param.size());
  for (std::size_t v = 0; v < param.size(); ++v)
    on_sweep[v] = (sweep_point(param[v][0], param[v][1]) - mesh.positions[v]).norm() <= tolerance::kOnGeometry * (line.radius(param[v][0]) + (mesh.positions[v] - line.p[0]).norm()) ? 1 : 0;
  for (std::size_t f = 0; f < sweep_faces; ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const auto a = static_cast<std::size_t>(mesh.triangles[f][k]), b = static_cast<std::size_t>(mesh.triangles[f][(k + 1) % 3]);
      if (!on_sweep[a] || !on_sweep[b]) continue;
      const double tb = param[b][1] - std::round(param[b][1] - param[a][1]);  // the nearer turn
      const Vec node = sweep_point(0.5 * (param[a][0] + param[b][0]), 0.5 * (param[a][1] + tb));
      const Vec& pa = mesh.positions[a];
      const Vec& pb = mesh.positions[b];
      if ((node - 0.5 * (pa + pb)).norm() <= 0.25 * (pb - pa).norm()) out.edge_nodes[f][k] = node;
    }
}

/// Flat base: the ground port's disk, turned to face down (out of the trunk).
void TubeBuilder::add_ground_base() {
  auto& mesh = out.mesh;
  const core::PortDisk disk = core::make_port_disk(ps);
  const int offset = static_cast<int>(mesh.positions.size());
  for (const Vec& q : disk.interior) mesh.positions.push_back(q);
  auto vid = [&](int i) { return i < n ? out.start_ring[static_cast<std::size_t>(i)] : offset + (i - n); };
  for (const auto& t : disk.triangles) {
    out.base_faces.push_back(static_cast<int>(mesh.triangles.size()));
    mesh.triangles.push_back({vid(t[0]), vid(t[2]), vid(t[1])});
  }
}

void TubeBuilder::tag_faces() {
  auto& mesh = out.mesh;
  mesh.face_tags.assign(mesh.triangles.size(), b.id);
  if (!out.edge_nodes.empty())
    out.edge_nodes.resize(mesh.triangles.size(), core::no_edge_nodes());
}

const skeleton::ModelBranch& checked_branch(const skeleton::TreeModel& model, int branch_id) {
  AM_ASSERT(branch_id >= 0 && static_cast<std::size_t>(branch_id) < model.branches.size(), "branch id out of range");
  const skeleton::ModelBranch& b = model.branches[static_cast<std::size_t>(branch_id)];
  AM_ASSERT(b.start_port >= 0, "branch without a start port");
  AM_ASSERT(b.path.size() == b.path_radius.size() && !b.path.empty(), "branch path and radii differ");
  return b;
}

}  // namespace

BranchSurface build_branch_surface(const skeleton::TreeModel& model, int branch_id, const BranchOptions& options) {
  const skeleton::ModelBranch& b = checked_branch(model, branch_id);
  TubeBuilder tube(model, b, options);
  tube.lay_out();
  tube.sweep_rings();
  if (tube.pe)
    tube.close_at_end_port();
  else
    tube.add_tip_cap();
  if (options.edge_nodes) tube.add_sweep_edge_nodes();
  if (b.start_port == model.ground_port) tube.add_ground_base();
  tube.tag_faces();
  return std::move(tube.out);
}

TubeGeometry tube_geometry(const skeleton::TreeModel& model, int branch_id, const BranchOptions& options) {
  const skeleton::ModelBranch& b = checked_branch(model, branch_id);
  // The builder keeps a reference to its options: both live as long as the sweep function.
  struct Held {
    BranchOptions options;
    std::unique_ptr<TubeBuilder> tube;
  };
  auto held = std::make_shared<Held>();
  held->options = options;
  held->tube = std::make_unique<TubeBuilder>(model, b, held->options);
  TubeBuilder& tube = *held->tube;
  tube.lay_out();
  TubeGeometry g;
  g.ring_points = tube.n;
  g.length = tube.length;
  g.sweep_end = tube.sweep_end;
  g.stations = tube.stations;
  g.start_phase = tube.t_start;
  g.twist_end = tube.twist_end;
  g.end_offset = tube.end_offset;
  g.point = [held](double x, double t) { return held->tube->sweep_point(x, t); };
  if (!tube.pe) {  // as add_tip_cap
    g.cap_axis = tube.line.tangent.back();
    g.cap_u = orthonormal_to(tube.u_end, g.cap_axis);
    g.cap_v = g.cap_axis.cross(g.cap_u);
    g.cap_base = tube.line.point(tube.sweep_end);
    g.cap_radius = tube.line.radius(tube.sweep_end);
    g.cap_height = tube.cap_h;
  }
  return g;
}

}  // namespace arbormesh::branches
