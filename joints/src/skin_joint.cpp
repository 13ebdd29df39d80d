/// @file skin_joint.cpp
/// Joint surface pipeline: normalise -> CGAL skin (skin_surface.cpp) -> port sections and
/// collars -> clip caps, zip strips to the exact rings (opening.cpp) -> graded size field
/// (size_field.cpp) -> remesh with fixed rings (remesh.cpp) -> back to model coordinates.
///
/// Why normalise: CGAL's skin code works with absolute tolerances (its bisection onto the
/// surface stops at a squared segment length of 1e-8), so a twig in metres (r = 1e-3) would be
/// meshed with 10% errors while a trunk in millimetres would waste time. The joint is moved to
/// the centroid of its balls and scaled by a power of two that brings the smallest ball radius
/// into [0.7, 1.4]; the power of two keeps the scaling itself exact.

#include "arbormesh/joints/skin_joint.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "arbormesh/core/piece.h"
#include "arbormesh/joints/surface_checks.h"
#include "arbormesh/skeleton/union_volume.h"
#include "mesh_topology.h"
#include "opening.h"
#include "remesh.h"
#include "size_field.h"
#include "skin_surface.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::joints {

namespace tolerance = core::tolerance;

namespace {

using detail::PortFrame;

/// Depth of the band between each port ring and the first row of the remeshed surface, x the
/// ring's edge length. The band's triangles are right triangles with legs 1 and kBandDepth
/// (smallest angle 27 degrees at 0.5).
constexpr double kBandDepth = 0.5;
/// Largest tilt of the band's triangles against the tube (radians): the row is kept within
/// depth * tan(kBandTilt) of the ring's radius, so the joint meets the tube within this angle
/// even where the skin curves away faster (a port ball with no dormant ball behind it).
constexpr double kBandTilt = 7.0 * 3.14159265358979323846 / 180.0;
/// Depths of the strip between a row and the cut of the initial mesh, x the ring's edge length
/// (the remesher rebuilds it), in the order tried.
constexpr double kStripDepths[] = {0.3, 0.2, 0.45, 0.12, 0.6, 0.8};
using Clock = std::chrono::steady_clock;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void check_options(const JointOptions& o) {
  auto bad = [](const std::string& what) { throw core::InputError("joint options: " + what); };
  if (!(o.max_skin_excess >= 0.0 && o.max_skin_excess <= 10.0)) bad("max_skin_excess must be in [0, 10]");
  if (!(o.max_shrink > 0.0 && o.max_shrink < 1.0)) bad("max_shrink must be in (0, 1)");
  if (o.subdivisions < 0 || o.subdivisions > 4) bad("subdivisions must be in [0, 4]");
  if (!(o.size_gradation > 0.0 && o.size_gradation <= 1.0)) bad("size_gradation must be in (0, 1]");
  if (!(o.max_edge_ratio >= 0.1 && o.max_edge_ratio <= 10.0)) bad("max_edge_ratio must be in [0.1, 10]");
  if (!(o.curvature_ratio >= 0.0 && o.curvature_ratio <= 10.0)) bad("curvature_ratio must be in [0, 10]");
  if (o.remesh_iterations < 1 || o.remesh_iterations > 50) bad("remesh_iterations must be in [1, 50]");
  if (o.max_balls < 1 || o.max_balls > 1000000) bad("max_balls must be in [1, 10^6]");
  if (!(o.max_memory_mib >= 1.0 && o.max_memory_mib <= 1e7)) bad("max_memory_mib must be in [1, 10^7]");
  if (!(o.collar_length > 0.0 && o.collar_length <= 1.0)) bad("collar_length must be in (0, 1]");
  if (!(o.max_port_deviation >= 0.0 && o.max_port_deviation <= 2.0)) bad("max_port_deviation must be in [0, 2]");
}

/// Step of the shrink factor where a joint's skin bulges (JointOptions::max_skin_excess).
constexpr double kShrinkStep = 0.1;

/// Three significant digits, for log lines.
std::string format_ratio(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

std::string joint_name(const skeleton::ModelJoint& j) {
  return "joint " + std::to_string(j.id) + " (nodes" + core::node_list(j.nodes, 8) + ")";
}

/// The joint's normalised frame: x_n = (x - origin) * scale.
struct Frame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Vector3d to_local(const Eigen::Vector3d& x) const { return (x - origin) * scale; }
  Eigen::Vector3d to_model(const Eigen::Vector3d& x) const { return x / scale + origin; }
};

/// Keeps the component of `m` that the ports' axes leave by and drops the rest (with the
/// matching entries of `per_face`, when given).
void keep_component_of_ports(core::SurfaceMesh& m, const std::vector<PortFrame>& ports, const std::string& who,
                             std::vector<int>* per_face = nullptr) {
  int count = 0;
  const std::vector<int> comp = detail::face_components(m, &count);
  if (count <= 1) return;
  // The component whose faces surround the first port's centre: the one the axis leaves by.
  // Components are closed surfaces, so the first one hit by every port's axis must agree.
  std::vector<int> hits;
  for (const PortFrame& p : ports) {
    int best = -1;
    double best_t = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const auto& t = m.triangles[f];
      const Eigen::Vector3d a = m.positions[at(t[0])];
      const Eigen::Vector3d e1 = m.positions[at(t[1])] - a, e2 = m.positions[at(t[2])] - a;
      const Eigen::Vector3d pv = p.axis.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < tolerance::kUnderflow) continue;
      const Eigen::Vector3d tv = p.centre - a;
      const double u = tv.dot(pv) / det;
      const Eigen::Vector3d qv = tv.cross(e1);
      const double v = p.axis.dot(qv) / det;
      const double s = e2.dot(qv) / det;
      if (u >= 0 && v >= 0 && u + v <= 1 && s > 0 && s < best_t) best_t = s, best = comp[f];
    }
    hits.push_back(best);
  }
  const int keep = hits.front();
  for (std::size_t i = 0; i < hits.size(); ++i)
    if (hits[i] < 0 || hits[i] != keep)
      throw core::MeshingError(who + ": the skin surface falls apart; port " + std::to_string(ports[i].port_id) +
                               " is not on the same piece as port " + std::to_string(ports[0].port_id));
  std::vector<std::array<int, 3>> kept;
  std::vector<int> kept_data;
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    if (comp[f] == keep) {
      kept.push_back(m.triangles[f]);
      if (per_face) kept_data.push_back((*per_face)[f]);
    }
  m.triangles = std::move(kept);
  if (per_face) *per_face = std::move(kept_data);
  detail::remove_unused_vertices(m);
}

/// A second-order node farther than this from its edge's midpoint, x the edge's length, means
/// the edge does not resolve the surface there (a sphere's chord of 1/4 its radius is 0.008
/// of it off).
constexpr double kMaxNodeOffset = 0.25;


/// A point is on the exact skin when its exact projection moves it by less than this, x the
/// port radius (normalised frame: radii are about 1).
constexpr double kOnSkin = 1e-9;
/// Fixed-point steps that put a band row point on the skin along its ray.
constexpr int kRowSteps = 8;

bool on_exact_skin(const detail::SkinProjector& surface, const Eigen::Vector3d& x, double tolerance) {
  bool exact = false;
  const Eigen::Vector3d y = surface.project_exact(x, -1, &exact).point;
  return exact && (y - x).norm() <= tolerance;
}

/// The band behind a port ring (see kBandDepth): the row of the remeshed surface's boundary
/// at the ring points' angles, and which row and ring points lie on the exact (collared)
/// skin; a row point is not where kBandTilt clamps it.
struct Band {
  std::vector<Eigen::Vector3d> row;
  std::vector<char> row_on_skin, ring_on_skin;
};

/// A joint surface built by one route, before it is checked.
struct Candidate {
  core::SurfaceMesh mesh;
  std::vector<std::array<Eigen::Vector3d, 3>> edge_nodes;  ///< JointSurfaceInfo::edge_nodes
  int exact_vertices = 0, inexact_vertices = 0;
  /// Per vertex: 1 snapped onto the exact skin, 0 left on the reference mesh, 2 a row or ring
  /// point (kept where it is, not counted).
  std::vector<char> snapped;
  /// The same surface with its vertices where the remesher left them (on the reference mesh):
  /// the fallback when snapping onto the exact skin makes it fail its check.
  std::vector<Eigen::Vector3d> unsnapped;
  /// Per port (in the joint's order): the mesh vertex of each ring point.
  std::vector<std::vector<int>> port_rings;
};

/// Snapped vertices closer than this x the mesh's mean edge length are one point to the meshers.
constexpr double kMinSnappedGap = 1e-3;

/// Per vertex of `mesh`: whether another vertex lies within `gap` of it (a uniform grid of
/// that cell size).
std::vector<char> close_vertices(const core::SurfaceMesh& mesh, double gap) {
  auto cell = [&](const Eigen::Vector3d& x) { return Eigen::Array3i((x.array() / gap).floor().cast<int>()); };
  auto key = [](const Eigen::Array3i& q) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(q[0]) & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(q[1]) & 0x1fffff) << 21) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(q[2]) & 0x1fffff));
  };
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) grid[key(cell(mesh.positions[v]))].push_back(static_cast<int>(v));
  std::vector<char> close(mesh.positions.size(), 0);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Eigen::Array3i q = cell(mesh.positions[v]);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(q + Eigen::Array3i(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (const int w : it->second)
            if (at(w) != v && (mesh.positions[at(w)] - mesh.positions[v]).norm() < gap) close[v] = 1;
        }
  }
  return close;
}

/// Replaces the three faces around vertex v by one when they are a closed fan (v, a, b),
/// (v, b, c), (v, c, a) and (a, b, c) is not a face yet; v is left unused. Faces are looked up
/// in `faces_of` (per vertex, its faces) and removed faces become {-1, -1, -1}.
bool remove_tent(core::SurfaceMesh& mesh, int v, std::vector<std::vector<int>>& faces_of) {
  std::vector<int> fs;
  for (const int f : faces_of[at(v)])
    if (mesh.triangles[at(f)][0] >= 0) fs.push_back(f);
  if (fs.size() != 3) return false;
  std::array<std::array<int, 2>, 3> rim;  // (x, y) of each face (v, x, y)
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& t = mesh.triangles[at(fs[i])];
    const std::size_t k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
    rim[i] = {t[(k + 1) % 3], t[(k + 2) % 3]};
  }
  // Chain a -> b -> c -> a.
  const int a = rim[0][0], b = rim[0][1];
  int c = -1;
  for (std::size_t i = 1; i < 3; ++i)
    if (rim[i][0] == b) c = rim[i][1];
  if (c < 0 || c == a) return false;
  bool closes = false;
  for (std::size_t i = 1; i < 3; ++i) closes = closes || (rim[i][0] == c && rim[i][1] == a);
  if (!closes) return false;
  for (const int f : faces_of[at(a)]) {
    const auto& t = mesh.triangles[at(f)];
    if (t[0] >= 0 && std::count(t.begin(), t.end(), b) && std::count(t.begin(), t.end(), c)) return false;
  }
  mesh.triangles[at(fs[0])] = {a, b, c};
  for (const int w : {a, b, c})
    if (std::find(faces_of[at(w)].begin(), faces_of[at(w)].end(), fs[0]) == faces_of[at(w)].end()) faces_of[at(w)].push_back(fs[0]);
  mesh.triangles[at(fs[1])] = {-1, -1, -1};
  mesh.triangles[at(fs[2])] = {-1, -1, -1};
  return true;
}

/// Puts the snapped vertices of faces meeting at more than detail::kFoldTurn back where the
/// remesher left them, up to three rounds while such creases remain.
void revert_sharp_turns(core::SurfaceMesh& mesh, const std::vector<Eigen::Vector3d>& unsnapped,
                        std::vector<char>& on_skin, Candidate& c) {
  const double limit = std::cos(detail::kFoldTurn);
  std::vector<std::pair<std::uint64_t, int>> edges;  // (edge key, face)
  edges.reserve(3 * mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint64_t>(mesh.triangles[f][k]);
      const auto b = static_cast<std::uint64_t>(mesh.triangles[f][(k + 1) % 3]);
      edges.emplace_back(a < b ? (a << 32) | b : (b << 32) | a, static_cast<int>(f));
    }
  std::sort(edges.begin(), edges.end());
  for (int round = 0; round < 3; ++round) {
    auto normal = [&](int f) {
      const auto& t = mesh.triangles[at(f)];
      const Eigen::Vector3d& p = mesh.positions[at(t[0])];
      return Eigen::Vector3d((mesh.positions[at(t[1])] - p).cross(mesh.positions[at(t[2])] - p));
    };
    std::vector<int> back;
    for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
      if (edges[i].first != edges[i + 1].first) continue;
      const Eigen::Vector3d nf = normal(edges[i].second), ng = normal(edges[i + 1].second);
      if (!(nf.dot(ng) < limit * nf.norm() * ng.norm())) continue;
      for (const int f : {edges[i].second, edges[i + 1].second})
        for (const int v : mesh.triangles[at(f)])
          if (mesh.positions[at(v)] != unsnapped[at(v)]) back.push_back(v);
    }
    if (back.empty()) return;
    for (const int v : back) {
      if (mesh.positions[at(v)] == unsnapped[at(v)]) continue;
      mesh.positions[at(v)] = unsnapped[at(v)];
      if (on_skin[at(v)]) {
        on_skin[at(v)] = 0;
        --c.exact_vertices;
        ++c.inexact_vertices;
      }
    }
  }
}

/// Two vertices can snap onto nearly one point (Newton from both sides of a fold the edges
/// do not resolve, ending at the same place), or the remesher can leave a three-face tent on
/// the other side of a thin fold: the surface touches itself there, which the
/// self-intersection test does not see but TetGen does (it merges the points). The snapped
/// ones of such vertices (closer than kMinSnappedGap x the mean edge length to another) go back
/// where the remesher left them; a tent vertex still that close is removed (its three faces
/// become one; the vertex is left unused).
/// @returns whether a vertex was removed
bool separate_coincident(core::SurfaceMesh& mesh, const std::vector<Eigen::Vector3d>& unsnapped,
                         std::vector<char>& on_skin, const std::vector<char>& keep, Candidate& c) {
  double sum = 0.0;
  for (const auto& t : mesh.triangles)
    for (std::size_t k = 0; k < 3; ++k) sum += (mesh.positions[at(t[k])] - mesh.positions[at(t[(k + 1) % 3])]).norm();
  if (mesh.triangles.empty() || !(sum > 0.0)) return false;
  const double gap = kMinSnappedGap * sum / (3.0 * static_cast<double>(mesh.triangles.size()));
  std::vector<char> close = close_vertices(mesh, gap);
  if (std::find(close.begin(), close.end(), 1) == close.end()) return false;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (close[v] && on_skin[v] && mesh.positions[v] != unsnapped[v]) {
      mesh.positions[v] = unsnapped[v];
      on_skin[v] = 0;
      --c.exact_vertices;
      ++c.inexact_vertices;
    }
  close = close_vertices(mesh, gap);
  std::vector<std::vector<int>> faces_of(mesh.positions.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    for (const int v : mesh.triangles[f]) faces_of[at(v)].push_back(static_cast<int>(f));
  bool removed = false;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    if (!close[v] || keep[v] || !remove_tent(mesh, static_cast<int>(v), faces_of)) continue;
    removed = true;
    if (on_skin[v]) --c.exact_vertices;
    else --c.inexact_vertices;
    on_skin[v] = 0;
  }
  if (removed) {
    std::vector<std::array<int, 3>> kept;
    for (const auto& t : mesh.triangles)
      if (t[0] >= 0) kept.push_back(t);
    mesh.triangles = std::move(kept);
  }
  return removed;
}

/// The remesher's statistics added to the joint's.
void add_stats(const detail::RemeshStats& stats, JointSurfaceInfo& inf) {
  inf.splits += stats.splits;
  inf.collapses += stats.collapses;
  inf.flips += stats.flips;
}

/// Step 1: the initial mesh's vertices onto the reference mesh (`hints`: each vertex's
/// reference face, the hint of its next projection), and with `remesh_closed_first` the
/// closed skin remeshed with half the iterations.
void project_and_remesh_closed(core::SurfaceMesh& initial, std::vector<int>& hints, bool remesh_closed_first,
                               const detail::SkinProjector& surface, const JointOptions& options,
                               std::size_t max_faces, JointSurfaceInfo& inf) {
  detail::RemeshStats stats;
  hints = surface.vertex_hints(initial);
  for (std::size_t v = 0; v < initial.positions.size(); ++v) {
    if (surface.is_own_projection(initial.positions[v], hints[v])) continue;  // the skin's own mesh: most
    const detail::SkinProjector::Hit hit = surface.project(initial.positions[v], hints[v]);
    initial.positions[v] = hit.point;
    hints[v] = hit.face;
  }
  if (!remesh_closed_first) return;
  std::vector<int> unused;
  // Half the iterations here and half after the opening (below): as many as route 0's.
  initial = detail::remesh_graded(initial, std::vector<char>(initial.positions.size(), 0), surface,
                                  std::max(2, (options.remesh_iterations + 1) / 2), max_faces, &unused, &stats, &hints);
  hints.assign(initial.positions.size(), -1);
  add_stats(stats, inf);
}

/// Step 2: each port's cap cut a bit behind its row and the cut zipped to the row. Returns,
/// per vertex of the compacted mesh, (port index << 20 | row index) for row points, else -1;
/// `hints` follows the compaction (none for cut and row vertices).
std::vector<int> cut_openings(core::SurfaceMesh& initial, std::vector<int>& hints, const std::vector<PortFrame>& ports,
                              const std::vector<Band>& bands) {
  std::vector<int> ring_origin;  // initial vertex -> (port index << 20 | row index), or -1
  ring_origin.assign(initial.positions.size(), -1);
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const double a = kBandDepth * ports[i].edge;
    PortFrame row_port = ports[i];
    row_port.ring = bands[i].row;
    // The cut may wind back about the axis at one depth and not at another: try a few.
    std::vector<int> ring;
    for (std::size_t attempt = 0; ring.empty(); ++attempt) {
      core::SurfaceMesh trial = initial;
      try {
        const std::vector<int> loop =
            detail::clip_port_cap(trial, ports[i], -a - kStripDepths[attempt] * ports[i].edge);
        ring = detail::zip_to_ring(trial, row_port, loop);
        initial = std::move(trial);
      } catch (const core::MeshingError&) {
        if (attempt + 1 == std::size(kStripDepths)) throw;
      }
    }
    ring_origin.resize(initial.positions.size(), -1);
    for (std::size_t k = 0; k < ring.size(); ++k) ring_origin[at(ring[k])] = static_cast<int>((i << 20) | k);
  }
  std::vector<int> map;
  detail::remove_unused_vertices(initial, &map);
  std::vector<int> compact(initial.positions.size(), -1), compact_hints(initial.positions.size(), -1);
  for (std::size_t v = 0; v < map.size(); ++v) {
    if (map[v] < 0) continue;
    compact[at(map[v])] = v < ring_origin.size() ? ring_origin[v] : -1;
    compact_hints[at(map[v])] = v < hints.size() ? hints[v] : -1;  // cut and ring vertices: none
  }
  hints = std::move(compact_hints);
  return compact;
}

/// The true surface's point nearest the midpoint of an edge whose ends are on it, where the
/// edge resolves the surface (the node within kMaxNodeOffset of the edge's length from the
/// midpoint); in model coordinates, NaN where there is none.
Eigen::Vector3d edge_node(const detail::SkinProjector& surface, const Frame& frame, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b) {
  const Eigen::Vector3d mid = 0.5 * (a + b);
  bool exact = false;
  const Eigen::Vector3d x = surface.project_exact(mid, -1, &exact).point;
  return exact && (x - mid).norm() <= kMaxNodeOffset * (a - b).norm() ? frame.to_model(x) : core::no_edge_nodes()[0];
}

/// Step 4: the remesher projects onto the reference mesh, whose chords lie up to a few percent
/// of a ball radius inside the skin: the finished vertices go onto the exact skin (collared
/// near the ports); the band rows stay as they are (they meet the rings). Fills c.unsnapped,
/// c.snapped, the vertex counts and, with options.edge_nodes, c.edge_nodes (an end off the
/// skin, e.g. a row point kept within kBandTilt of the ring, gives none). `is_row` per vertex.
/// @return whether tents of coincident vertices were removed (separate_coincident)
bool snap_to_exact_skin(core::SurfaceMesh& out, const std::vector<int>& origin, const std::vector<int>& ring_origin,
                        const std::vector<Band>& bands, const detail::SkinProjector& surface, const Frame& frame,
                        const JointOptions& options, Candidate& c, std::vector<char>& is_row) {
  c.unsnapped = out.positions;
  std::vector<char> on_skin(out.positions.size(), 0);
  for (std::size_t v = 0; v < out.positions.size(); ++v) {
    if (origin[v] >= 0 && ring_origin[at(origin[v])] >= 0) {  // a row point: stays where it is
      const int code = ring_origin[at(origin[v])];
      on_skin[v] = bands[at(code >> 20)].row_on_skin[at(code & 0xFFFFF)];
      continue;
    }
    bool exact = false;
    out.positions[v] = surface.project_exact(out.positions[v], -1, &exact).point;
    on_skin[v] = exact ? 1 : 0;
    ++(exact ? c.exact_vertices : c.inexact_vertices);
  }
  // Vertices on one point (see separate_coincident).
  is_row.assign(out.positions.size(), 0);
  for (std::size_t v = 0; v < out.positions.size(); ++v) is_row[v] = origin[v] >= 0 && ring_origin[at(origin[v])] >= 0;
  revert_sharp_turns(out, c.unsnapped, on_skin, c);
  const bool tents_removed = separate_coincident(out, c.unsnapped, on_skin, is_row, c);
  c.snapped.assign(out.positions.size(), 2);
  for (std::size_t v = 0; v < out.positions.size(); ++v)
    if (!is_row[v]) c.snapped[v] = on_skin[v];
  if (options.edge_nodes) {
    c.edge_nodes.assign(out.triangles.size(), core::no_edge_nodes());
    for (std::size_t f = 0; f < out.triangles.size(); ++f)
      for (std::size_t k = 0; k < 3; ++k) {
        const int a = out.triangles[f][k], b = out.triangles[f][(k + 1) % 3];
        if (on_skin[at(a)] && on_skin[at(b)])
          c.edge_nodes[f][k] = edge_node(surface, frame, out.positions[at(a)], out.positions[at(b)]);
      }
  }
  return tents_removed;
}

/// Step 5: back to model coordinates; then the bands from the rows to the exact rings (the
/// model's ring points, appended), with their edge nodes.
void attach_rings(core::SurfaceMesh& out, const std::vector<int>& origin, const std::vector<int>& ring_origin,
                  const std::vector<PortFrame>& ports, const std::vector<Band>& bands,
                  const detail::SkinProjector& surface, const Frame& frame, const skeleton::TreeModel& model,
                  const JointOptions& options, Candidate& c) {
  std::vector<std::vector<int>> row_vertex(ports.size());
  for (std::size_t i = 0; i < ports.size(); ++i) row_vertex[i].assign(ports[i].ring.size(), -1);
  std::size_t row_vertices = 0;
  for (std::size_t v = 0; v < out.positions.size(); ++v) {
    const int o = origin[v];
    if (o >= 0 && ring_origin[at(o)] >= 0) {
      const int code = ring_origin[at(o)];
      const std::size_t i = at(code >> 20), k = at(code & 0xFFFFF);
      out.positions[v] = c.unsnapped[v] = frame.to_model(bands[i].row[k]);
      row_vertex[i][k] = static_cast<int>(v);
      ++row_vertices;
    } else {
      out.positions[v] = frame.to_model(out.positions[v]);
      c.unsnapped[v] = frame.to_model(c.unsnapped[v]);
    }
  }
  std::size_t expected = 0;
  for (const PortFrame& p : ports) expected += p.ring.size();
  AM_ASSERT(row_vertices == expected, "remeshing lost a band row vertex");
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const core::Port& port = model.ports[at(ports[i].port_id)];
    const std::size_t n = port.ring.size();
    const int first = static_cast<int>(out.positions.size());
    std::vector<int>& ring = c.port_rings.emplace_back();
    for (const Eigen::Vector3d& x : port.ring) {
      ring.push_back(static_cast<int>(out.positions.size()));
      out.positions.push_back(x);
      c.unsnapped.push_back(x);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const int r0 = first + static_cast<int>(k), r1 = first + static_cast<int>((k + 1) % n);
      const int w0 = row_vertex[i][k], w1 = row_vertex[i][(k + 1) % n];
      // Counter-clockwise seen from outside: the ring runs counter-clockwise about the axis
      // and the row lies behind it.
      out.triangles.push_back({r1, r0, w0});
      out.triangles.push_back({w0, w1, r1});
      if (!options.edge_nodes) continue;
      // The band's edges between the ring and the row, and along the row, where both ends
      // are on the skin; the ring's own edges are the tube's (on its circle).
      const Band& band = bands[i];
      const std::size_t k1 = (k + 1) % n;
      const Eigen::Vector3d &q0 = ports[i].ring[k], &q1 = ports[i].ring[k1], &p0 = band.row[k], &p1 = band.row[k1];
      const bool s0 = band.ring_on_skin[k], s1 = band.ring_on_skin[k1], t0 = band.row_on_skin[k], t1 = band.row_on_skin[k1];
      std::array<Eigen::Vector3d, 3> first_face = core::no_edge_nodes(), second = core::no_edge_nodes();
      if (s0 && t0) first_face[1] = edge_node(surface, frame, q0, p0);   // (r0, w0)
      if (t0 && s1) first_face[2] = edge_node(surface, frame, p0, q1);   // (w0, r1), the diagonal
      if (t0 && t1) second[0] = edge_node(surface, frame, p0, p1);  // (w0, w1)
      if (t1 && s1) second[1] = edge_node(surface, frame, p1, q1);  // (w1, r1)
      second[2] = first_face[2];
      c.edge_nodes.push_back(first_face);
      c.edge_nodes.push_back(second);
    }
  }
  if (options.edge_nodes) c.edge_nodes.resize(out.triangles.size(), core::no_edge_nodes());
  c.snapped.resize(out.positions.size(), 2);
}

/// Step 6: the vertices left unused by removed tents dropped, the candidate's arrays and rings
/// renumbered with them.
void drop_unused_vertices(core::SurfaceMesh& out, Candidate& c) {
  std::vector<int> map;
  detail::remove_unused_vertices(out, &map);
  std::vector<Eigen::Vector3d> unsnapped(out.positions.size());
  std::vector<char> snapped(out.positions.size());
  for (std::size_t v = 0; v < map.size(); ++v)
    if (map[v] >= 0) unsnapped[at(map[v])] = c.unsnapped[v], snapped[at(map[v])] = c.snapped[v];
  c.unsnapped = std::move(unsnapped);
  c.snapped = std::move(snapped);
  for (std::vector<int>& ring : c.port_rings)
    for (int& v : ring) v = map[at(v)];
}

/// From the skin's initial mesh (closed, on the surface) to the joint surface in model
/// coordinates: (optionally remesh it closed first), cut each port's cap a bit behind its row
/// and zip the cut to the row, remesh with the rows fixed, snap the remeshed vertices onto the
/// exact skin, then add the bands from the rows to the exact rings.
/// @throws core::MeshingError when an opening cannot be cut or the remesher diverges
Candidate open_and_remesh(core::SurfaceMesh initial, bool remesh_closed_first, const std::vector<PortFrame>& ports,
                          const std::vector<Band>& bands, const detail::SkinProjector& surface,
                          const JointOptions& options, std::size_t max_faces, const Frame& frame,
                          const skeleton::TreeModel& model, JointSurfaceInfo& inf) {
  auto t0 = Clock::now();
  std::vector<int> hints;
  project_and_remesh_closed(initial, hints, remesh_closed_first, surface, options, max_faces, inf);
  inf.seconds_remesh += seconds_since(t0);

  t0 = Clock::now();
  const std::vector<int> ring_origin = cut_openings(initial, hints, ports, bands);
  inf.seconds_opening += seconds_since(t0);
  if (options.keep_stages) {
    inf.cut = initial;
    for (Eigen::Vector3d& x : inf.cut.positions) x = frame.to_model(x);
  }

  // Step 3: remeshing with the rows fixed (after a closed remesh, mostly the strips next to them).
  t0 = Clock::now();
  std::vector<char> fixed(initial.positions.size(), 0);
  for (std::size_t v = 0; v < fixed.size(); ++v) fixed[v] = ring_origin[v] >= 0 ? 1 : 0;
  std::vector<int> origin;
  detail::RemeshStats stats;
  const int iterations = remesh_closed_first ? std::max(2, options.remesh_iterations / 2) : options.remesh_iterations;
  core::SurfaceMesh out = detail::remesh_graded(initial, fixed, surface, iterations, max_faces, &origin, &stats, &hints);
  add_stats(stats, inf);
  inf.seconds_remesh += seconds_since(t0);

  Candidate c;
  std::vector<char> is_row;
  const bool tents_removed = snap_to_exact_skin(out, origin, ring_origin, bands, surface, frame, options, c, is_row);
  attach_rings(out, origin, ring_origin, ports, bands, surface, frame, model, options, c);
  if (tents_removed) drop_unused_vertices(out, c);
  c.mesh = std::move(out);
  return c;
}

/// Rounds of unsnap_around before the whole surface falls back to its unsnapped vertices.
constexpr int kUnsnapRounds = 3;

/// Puts the vertices of `faces`, and of the faces around them, back where the remesher left
/// them (`unsnapped`: on the reference mesh) and drops the second-order nodes of their edges.
void unsnap_around(Candidate& c, const std::vector<int>& faces, const std::vector<Eigen::Vector3d>& unsnapped) {
  std::vector<char> mark(c.mesh.positions.size(), 0);
  for (const int f : faces)
    for (const int v : c.mesh.triangles[at(f)]) mark[at(v)] = 1;
  std::vector<char> grown = mark;
  for (const auto& t : c.mesh.triangles)
    if (mark[at(t[0])] || mark[at(t[1])] || mark[at(t[2])])
      for (const int v : t) grown[at(v)] = 1;
  for (std::size_t v = 0; v < grown.size(); ++v) {
    if (!grown[v] || c.snapped[v] == 2) continue;
    c.mesh.positions[v] = unsnapped[v];
    if (c.snapped[v] == 1) {
      --c.exact_vertices;
      ++c.inexact_vertices;
    }
    c.snapped[v] = 0;
  }
  if (c.edge_nodes.empty()) return;
  for (std::size_t f = 0; f < c.mesh.triangles.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k)
      if (c.snapped[at(c.mesh.triangles[f][k])] == 0 || c.snapped[at(c.mesh.triangles[f][(k + 1) % 3])] == 0)
        c.edge_nodes[f][k] = core::no_edge_nodes()[0];
}

/// A candidate joint surface with its check_joint_surface score: 0 passes; topological
/// problems (4) weigh more than ring normals (2) and more than the 20 degree rule (1); -1 for
/// no surface yet.
struct Attempt {
  Candidate built;
  int score = -1;
  std::string problems;  ///< "; "-separated, for the warning when the best one still fails
  int genus = 0;         ///< check_joint_surface's genus
  std::vector<int> intersecting_faces;  ///< check_joint_surface's
  bool better_than(const Attempt& other) const { return score >= 0 && (other.score < 0 || score < other.score); }
};

Attempt scored(Candidate built, const std::vector<core::Port>& ports) {
  const SurfaceCheck check = check_joint_surface(built.mesh, ports);
  Attempt a;
  a.built = std::move(built);
  a.genus = check.genus;
  a.intersecting_faces = check.intersecting_faces;
  a.score = (check.valid() ? 0 : 4) + (check.fraction_below_20deg > 0.01 ? 1 : 0) +
            (check.max_ring_normal_deg > 10.0 ? 2 : 0);
  for (const std::string& problem : check.problems) a.problems += "; " + problem;
  if (check.fraction_below_20deg > 0.01)
    a.problems += "; " + std::to_string(100.0 * check.fraction_below_20deg) + "% of triangles below 20 degrees";
  if (check.max_ring_normal_deg > 10.0)
    a.problems += "; normals at a ring " + std::to_string(check.max_ring_normal_deg) + " degrees off the tube";
  return a;
}

/// Skin -> openings -> the two remeshing routes, from one CGAL skin mesh with `subdivisions`
/// steps, at the shrink factor inf.shrink, which this raises (see JointOptions::max_skin_excess)
/// while the closed skin encloses more than (1 + max_skin_excess) x `balls_volume`, the union
/// of the balls. @throws core::MeshingError when no route gives a surface
Attempt build_from_skin(const std::vector<detail::SkinBall>& balls, double balls_volume,
                        const std::vector<PortFrame>& ports, const Frame& frame, const skeleton::TreeModel& model,
                        const JointOptions& options, int subdivisions, const std::string& who,
                        JointSurfaceInfo& inf) {
  // --- skin
  auto t0 = Clock::now();
  detail::SkinMeshes skin;
  for (;;) {
    try {
      skin = detail::SkinMeshes();  // a bulging skin goes before the next is built
      skin = detail::mesh_skin_surface(balls, inf.shrink, subdivisions, detail::SkinMesher::kOwn,
                                       options.max_memory_mib * 1024.0 * 1024.0);
    } catch (const core::ExternalToolError& e) {
      throw core::ExternalToolError(who + ": " + e.what());
    } catch (const JointWorkLimitError& e) {
      throw JointWorkLimitError(who + ", " + std::to_string(balls.size()) + " balls: " + e.what() +
                                ". Prune twigs (--min-radius), leave out organs such as leaves and flowers "
                                "(--symbols, --drop-symbols), or raise --max-joint-memory");
    }
    inf.skin_attempts += skin.attempts;
    inf.cgal_skins += skin.by_cgal ? 1 : 0;
    inf.skin_volume_ratio = balls_volume > 0.0 ? core::enclosed_volume(skin.fine) / balls_volume : 0.0;
    if (options.max_skin_excess <= 0.0 || inf.skin_volume_ratio <= 1.0 + options.max_skin_excess ||
        inf.shrink >= options.max_shrink)
      break;
    const double raised = std::min(options.max_shrink, inf.shrink + kShrinkStep);
    core::log_info("joints", who + ": the skin encloses " + format_ratio(inf.skin_volume_ratio) +
                                 " x its balls' volume at shrink " + format_ratio(inf.shrink) +
                                 " (limit " + format_ratio(1.0 + options.max_skin_excess) + "); shrink raised to " +
                                 format_ratio(raised));
    inf.shrink = raised;
  }
  if (options.keep_stages) {
    inf.skin = skin.coarse;
    for (Eigen::Vector3d& x : inf.skin.positions) x = frame.to_model(x);
  }
  inf.seconds_skin += seconds_since(t0);

  // --- openings
  t0 = Clock::now();
  core::SurfaceMesh& reference = skin.fine;
  core::SurfaceMesh& initial = skin.coarse;
  std::vector<int>& face_cell = skin.fine_cell;
  std::vector<detail::Collar> collars;
  std::vector<int> zones;
  try {
    keep_component_of_ports(reference, ports, who, &face_cell);
    if (subdivisions == 0)
      initial = reference;  // the same mesh (mesh_skin_surface): one component pass is enough
    else
      keep_component_of_ports(initial, ports, who);
    inf.skin_triangles = static_cast<int>(reference.triangles.size());
    inf.port_deviation.clear();
    const detail::FaceAdjacency adjacency(reference);
    for (const PortFrame& port : ports) {
      const double collar = options.collar_length * port.radius;
      const detail::PortSection section =
          detail::measure_section(reference, adjacency, skin.complex, face_cell, port, collar);
      inf.port_deviation.push_back(section.max_deviation);
      if (section.max_deviation > options.max_port_deviation)
        throw core::MeshingError("port " + std::to_string(port.port_id) + ": the skin's section at the port plane is " +
                                 std::to_string(section.max_deviation) +
                                 " port radii away from the port circle (limit " +
                                 std::to_string(options.max_port_deviation) +
                                 "); the balls around the port need more room (ball placement)");
      collars.emplace_back(port, section, collar);
    }
    zones = detail::collar_zones(reference, adjacency, ports, collars);
  } catch (const core::MeshingError& e) {
    throw core::MeshingError(who + ": " + e.what());
  }
  detail::SizeFieldOptions size_options;
  size_options.gradation = options.size_gradation;
  size_options.max_edge_ratio = options.max_edge_ratio;
  size_options.curvature_ratio = options.curvature_ratio;
  const std::vector<double> sizes = detail::compute_size_field(reference, skin.complex, face_cell, ports, size_options);
  const detail::SkinProjector surface(reference, skin.complex, face_cell, zones, collars, sizes);

  // The band behind each ring (see kBandDepth): a row of N points at depth a behind the ring,
  // at the ring points' angles, radially on the skin but kept within kBandTilt of the ring's
  // radius. The remesher never sees the band: its boundary is the rows, and the band's
  // triangles join each row to its exact ring at the end.
  std::vector<Band> bands(ports.size());
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const PortFrame& p = ports[i];
    const double a = kBandDepth * p.edge;
    const double slack = a * std::tan(kBandTilt);
    const double tolerance = kOnSkin * p.radius;
    Band& band = bands[i];
    for (const Eigen::Vector3d& x : p.ring) {
      const Eigen::Vector3d e = p.radial(x).normalized();
      const Eigen::Vector3d base = p.centre - a * p.axis;
      // The skin's radius along the ray from `base`: the radial distance of the nearest skin
      // point, iterated to its fixed point (where the ray meets the skin; the skin is nearly
      // parallel to the axis here, so this settles in a few steps).
      double rho = p.radius;
      for (int step = 0; step < kRowSteps; ++step) {
        const double next = p.radial(surface.project_exact(base + rho * e).point).norm();
        const bool settled = std::abs(next - rho) <= 1e-3 * tolerance;
        rho = next;
        if (settled) break;
      }
      const double kept = std::clamp(rho, p.radius - slack, p.radius + slack);
      band.row.push_back(base + kept * e);
      band.row_on_skin.push_back(kept == rho && on_exact_skin(surface, band.row.back(), tolerance) ? 1 : 0);
      band.ring_on_skin.push_back(on_exact_skin(surface, x, tolerance) ? 1 : 0);
    }
  }

  inf.seconds_opening += seconds_since(t0);

  // Face budget of the remesher: a multiple of what the size field asks for, so that a
  // diverging run (vertices projected across a thin gap and split again and again) stops.
  double wanted = 0.0;
  for (const auto& t : reference.triangles) {
    const double h = (sizes[at(t[0])] + sizes[at(t[1])] + sizes[at(t[2])]) / 3.0;
    const Eigen::Vector3d& a = reference.positions[at(t[0])];
    wanted += 0.5 * (reference.positions[at(t[1])] - a).cross(reference.positions[at(t[2])] - a).norm() /
              (0.433 * h * h);
  }
  const std::size_t max_faces = static_cast<std::size_t>(8.0 * wanted) + 4 * initial.triangles.size() + 2000;

  std::vector<core::Port> model_ports;
  for (const PortFrame& p : ports) model_ports.push_back(model.ports[at(p.port_id)]);
  // Two routes: (0) open CGAL's mesh and remesh it; (1) remesh the closed skin first, then open
  // it and remesh again. CGAL's marching-tetrahedra triangles fold locally, so a plane may cut
  // them in a loop that winds back about the port axis (no opening), and a bad start can leave
  // bad triangles behind; route 1 costs about twice as much and is tried only when route 0
  // fails or its result fails check_joint_surface. The better result is kept.
  Attempt best;
  std::string failure;
  for (int route = 0; route < 2 && best.score != 0; ++route) {
    ++inf.routes;
    try {
      Candidate built = open_and_remesh(initial, route == 1, ports, bands, surface, options, max_faces, frame, model, inf);
      std::vector<Eigen::Vector3d> unsnapped = std::move(built.unsnapped);
      Attempt a = scored(std::move(built), model_ports);
      // Snapped vertices can cross where the skin is folded more tightly than the edges
      // resolve: first only the vertices around the crossing faces go back onto the reference
      // mesh, then (below) all of them.
      for (int round = 0; round < kUnsnapRounds && a.score > 0 && !a.intersecting_faces.empty(); ++round) {
        Candidate partial = a.built;
        unsnap_around(partial, a.intersecting_faces, unsnapped);
        Attempt b = scored(std::move(partial), model_ports);
        if (!b.better_than(a) && b.score != a.score) break;
        a = std::move(b);
      }
      if (a.score > 0) {
        Candidate on_reference;
        on_reference.mesh.triangles = a.built.mesh.triangles;
        on_reference.mesh.positions = std::move(unsnapped);
        on_reference.port_rings = a.built.port_rings;
        on_reference.inexact_vertices = a.built.exact_vertices + a.built.inexact_vertices;
        Attempt b = scored(std::move(on_reference), model_ports);
        if (b.better_than(a)) a = std::move(b);
      }
      if (a.better_than(best)) best = std::move(a);
    } catch (const core::MeshingError& e) {
      failure = e.what();
    }
  }
  if (best.score < 0) throw core::MeshingError(who + ": " + failure);
  return best;
}

}  // namespace

void check_joint_work(const skeleton::TreeModel& model, int joint_id, const JointOptions& options) {
  if (joint_id < 0 || at(joint_id) >= model.joints.size()) return;  // build_joint_surface says so
  const skeleton::ModelJoint& joint = model.joints[at(joint_id)];
  if (joint.balls.size() > static_cast<std::size_t>(options.max_balls))
    throw JointWorkLimitError(joint_name(joint) + ": " + std::to_string(joint.balls.size()) + " balls (limit " +
                             std::to_string(options.max_balls) + "): " + std::to_string(joint.ports.size()) +
                             " branches meet in this merged joint. Prune twigs (--min-radius), leave out organs "
                             "such as leaves and flowers (--symbols, --drop-symbols), or raise --max-joint-balls");
}

JointSurface build_joint_surface(const skeleton::TreeModel& model, int joint_id, const JointOptions& options,
                                 JointSurfaceInfo* info) {
  check_options(options);
  if (!(model.skin_shrink > 0.0 && model.skin_shrink < 1.0))
    throw core::InputError("the tree model's skin_shrink is " + std::to_string(model.skin_shrink) +
                           ": a skin needs a shrink factor in (0, 1) (TreeModelOptions::skin_shrink)");
  if (joint_id < 0 || at(joint_id) >= model.joints.size())
    throw core::InputError("joint " + std::to_string(joint_id) + " does not exist (the model has " +
                           std::to_string(model.joints.size()) + " joints)");
  const skeleton::ModelJoint& joint = model.joints[at(joint_id)];
  const std::string who = joint_name(joint);
  check_joint_work(model, joint_id, options);
  if (joint.ports.empty()) throw core::MeshingError(who + ": a joint without ports has no surface to open");
  if (joint.balls.size() < joint.ports.size())
    throw core::MeshingError(who + ": fewer balls than ports (one active ball per port is required)");

  JointSurfaceInfo local_info;
  JointSurfaceInfo& inf = info ? *info : local_info;
  inf = JointSurfaceInfo();
  inf.balls = static_cast<int>(joint.balls.size());

  // --- normalised frame
  Frame frame;
  double r_min = std::numeric_limits<double>::infinity();
  for (const skeleton::Ball& b : joint.balls) {
    if (!(b.radius > 0.0) || !std::isfinite(b.radius) || !b.centre.allFinite())
      throw core::MeshingError(who + ": a ball has a non-positive or non-finite radius or centre");
    frame.origin += b.centre;
    r_min = std::min(r_min, b.radius);
  }
  frame.origin /= static_cast<double>(joint.balls.size());
  frame.scale = std::ldexp(1.0, -static_cast<int>(std::lround(std::log2(r_min))));

  inf.shrink = model.skin_shrink;
  const double balls_volume = skeleton::balls_union_volume(joint.balls).volume * std::pow(frame.scale, 3);
  std::vector<detail::SkinBall> balls;
  balls.reserve(joint.balls.size());
  for (const skeleton::Ball& b : joint.balls) balls.push_back({frame.to_local(b.centre), b.radius * frame.scale});

  std::vector<PortFrame> ports;
  for (std::size_t i = 0; i < joint.ports.size(); ++i) {
    const int pid = joint.ports[i];
    if (pid < 0 || at(pid) >= model.ports.size()) throw core::MeshingError(who + ": port id out of range");
    const core::Port& port = model.ports[at(pid)];
    if (port.ring.size() < 3) throw core::MeshingError(who + ": port " + std::to_string(pid) + " has no ring");
    PortFrame f;
    f.port_id = pid;
    f.centre = frame.to_local(port.centre);
    f.axis = port.axis.normalized();
    f.u = port.u.normalized();
    f.v = f.axis.cross(f.u).normalized();
    f.radius = port.radius * frame.scale;
    for (const Eigen::Vector3d& x : port.ring) f.ring.push_back(frame.to_local(x));
    double sum = 0.0;
    for (std::size_t k = 0; k < f.ring.size(); ++k) sum += (f.ring[(k + 1) % f.ring.size()] - f.ring[k]).norm();
    f.edge = sum / static_cast<double>(f.ring.size());
    ports.push_back(std::move(f));
  }

  // A finer reference skin (one more subdivision step) is tried when the first gives no
  // valid surface: remeshing projects onto it, and CGAL's coarse marching-tetrahedra mesh can
  // let projections jump across thin gaps (runaway splitting) or fold in tight creases.
  Attempt best;
  std::string failure;
  const int last = std::min(4, options.subdivisions + 1);
  for (int subdivisions = options.subdivisions; subdivisions <= last && best.score != 0; ++subdivisions) {
    try {
      Attempt a = build_from_skin(balls, balls_volume, ports, frame, model, options, subdivisions, who, inf);
      if (a.better_than(best)) best = std::move(a);
    } catch (const JointWorkLimitError&) {
      throw;  // a finer skin costs more still
    } catch (const core::MeshingError& e) {
      if (failure.empty()) failure = e.what();
    }
  }
  if (best.score < 0) throw core::MeshingError(failure);
  if (best.score > 0) core::log_warning("joints", who + ": best surface found still fails its check" + best.problems);
  if (best.genus > 0)
    core::log_warning("joints", who + ": the surface has " + std::to_string(best.genus) +
                                    " handle(s): balls of two of its branches meet again away from the joint");
  inf.genus = best.genus;
  inf.exact_vertices = best.built.exact_vertices;
  inf.inexact_vertices = best.built.inexact_vertices;
  inf.edge_nodes = std::move(best.built.edge_nodes);
  JointSurface out;
  out.mesh = std::move(best.built.mesh);
  out.mesh.face_tags.assign(out.mesh.triangles.size(), joint_id);
  out.port_rings = std::move(best.built.port_rings);
  out.genus = best.genus;
  out.shrink = inf.shrink;
  AM_ASSERT(out.port_rings.size() == joint.ports.size(), "a joint surface lost a port ring");
  return out;
}

}  // namespace arbormesh::joints
