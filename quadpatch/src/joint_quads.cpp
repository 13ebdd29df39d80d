#include "arbormesh/quadpatch/joint_quads.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <set>

#include "arbormesh/core/error.h"
#include "arbormesh/joints/joint_skin.h"
#include "joint_layout.h"
#include "patch_patterns.h"

namespace arbormesh::quadpatch {

namespace {

using Clock = std::chrono::steady_clock;
std::size_t at(int i) { return static_cast<std::size_t>(i); }
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void check_options(const JointQuadOptions& o) {
  auto bad = [](const std::string& what) { throw core::InputError("joint quads: " + what); };
  if (!(o.edge_ratio >= 0.25 && o.edge_ratio <= 4.0)) bad("edge_ratio must be in [0.25, 4]");
  if (!(o.max_skew >= 0.0 && o.max_skew <= 1.0)) bad("max_skew must be in [0, 1]");
  if (o.relax_iterations < 0 || o.relax_iterations > 200) bad("relax_iterations must be in [0, 200]");
  if (o.skin_subdivisions < 0 || o.skin_subdivisions > 3) bad("skin_subdivisions must be in [0, 3]");
}

std::string joint_name(const skeleton::ModelJoint& j) {
  std::string s = "joint_" + std::to_string(j.id) + " (skeleton node";
  s += j.nodes.size() > 1 ? "s" : "";
  for (std::size_t k = 0; k < j.nodes.size() && k < 8; ++k) s += (k ? ", " : " ") + std::to_string(j.nodes[k]);
  return s + (j.nodes.size() > 8 ? ", ...)" : ")");
}

/// The hexagon of Delaunay triangle (i, j, k): side counts (arc i, path ij, arc j, path jk,
/// arc k, path ki) and, per side, where it starts and ends on the rings.
struct Hexagon {
  std::array<int, 3> tips{};
  std::array<int, 3> edges{};   ///< ij, jk, ki
  std::array<bool, 3> forward{};  ///< edge stored from the first tip to the second
};

}  // namespace

JointQuads build_joint_quads(const skeleton::TreeModel& model, int joint_id, const JointQuadOptions& options) {
  const auto t_all = Clock::now();
  check_options(options);
  if (joint_id < 0 || at(joint_id) >= model.joints.size())
    throw core::InputError("joint " + std::to_string(joint_id) + " does not exist (the model has " +
                           std::to_string(model.joints.size()) + " joints)");
  const skeleton::ModelJoint& joint = model.joints[at(joint_id)];
  const std::string who = joint_name(joint);
  std::vector<detail::RingFrame> rings;
  for (int pid : joint.ports) {
    const core::Port& p = model.ports.at(at(pid));
    if (p.ring.size() % 2 != 0)
      throw core::InputError(who + ": port " + std::to_string(pid) + " has " + std::to_string(p.ring.size()) +
                             " ring points; quads need even ring counts (TreeModelOptions::segment_multiple 2 or 4)");
    detail::RingFrame r;
    r.centre = p.centre, r.axis = p.axis.normalized(), r.u = p.u.normalized();
    r.v = r.axis.cross(r.u).normalized();
    r.radius = p.radius, r.phase = p.phase, r.ring = p.ring;
    rings.push_back(std::move(r));
  }
  if (rings.size() < 3)
    throw core::MeshingError(who + ": " + std::to_string(rings.size()) +
                             " ports; the patch layout needs at least three (a Delaunay triangle)");

  JointQuads out;
  JointQuadInfo& info = out.info;
  info.tips = static_cast<int>(rings.size());
  auto t0 = Clock::now();
  joints::JointOptions skin_options;
  skin_options.subdivisions = options.skin_subdivisions;
  const joints::JointSkin skin(model, joint_id, skin_options);
  {
    const core::SurfaceMesh& m = skin.mesh();
    std::set<std::pair<int, int>> edges;
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) edges.insert(std::minmax(t[at(k)], t[at((k + 1) % 3)]));
    const long euler = static_cast<long>(m.positions.size()) - static_cast<long>(edges.size()) +
                       static_cast<long>(m.triangles.size());
    if (euler != 2)
      throw core::MeshingError(who + ": the skin has Euler characteristic " + std::to_string(euler) +
                               " (a handle or several pieces); the patch layout needs a sphere's");
  }
  info.seconds_skin = seconds_since(t0);

  // --- layout
  t0 = Clock::now();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const skeleton::Ball& b : joint.balls) centre += b.centre;
  centre /= static_cast<double>(joint.balls.size());
  double h = 0.0, r_min = rings[0].radius;
  for (const auto& r : rings) h = std::max(h, r.edge()), r_min = std::min(r_min, r.radius);
  h *= options.edge_ratio;
  detail::JointLayout layout = detail::build_joint_layout(skin, rings, centre, h, who);
  info.layout = layout.source;
  info.delaunay_edges = static_cast<int>(layout.edges.size());

  std::vector<Hexagon> hexagons;
  for (const auto& t : layout.triangles) {
    Hexagon x;
    x.tips = t;
    for (int s = 0; s < 3; ++s) {
      const int a = t[at(s)], b = t[at((s + 1) % 3)];
      x.edges[at(s)] = layout.edge_of.at({std::min(a, b), std::max(a, b)});
      x.forward[at(s)] = a < b;
    }
    hexagons.push_back(x);
  }
  // The arc of side 2s runs down the ring of tip s from the crossing of edge (prev, tip) to
  // that of edge (tip, next); `end` the slot of the crossing in layout.ring_vertex.
  auto slot = [&](int e, int tip) -> int& { return layout.ring_vertex[at(e)][layout.edges[at(e)][0] == tip ? 0 : 1]; };
  auto arc_from = [&](const Hexagon& x, int s) -> int& { return slot(x.edges[at((s + 2) % 3)], x.tips[at(s)]); };
  auto arc_to = [&](const Hexagon& x, int s) -> int& { return slot(x.edges[at(s)], x.tips[at(s)]); };
  auto arc_count = [&](const Hexagon& x, int s) {
    const int n = rings[at(x.tips[at(s)])].n();
    const int c = ((arc_from(x, s) - arc_to(x, s)) % n + n) % n;
    return c == 0 ? n : c;  // a ring with one path on it: the whole ring
  };
  auto counts_of = [&](const Hexagon& x) {
    return std::array<int, 6>{arc_count(x, 0), layout.count[at(x.edges[0])], arc_count(x, 1),
                              layout.count[at(x.edges[1])], arc_count(x, 2), layout.count[at(x.edges[2])]};
  };
  // Parity: the valence-6 layout needs an even sum of arcs and an even sum of paths in every
  // patch. Over a spanning tree of the patches' adjacency, from the leaves, a patch with an odd
  // sum moves the crossing of the path it shares with its parent by one ring point (arcs), or
  // adds an edge to that path (paths): either changes its parent's sum too, and the root ends
  // even because the rings' counts are.
  std::vector<std::vector<std::pair<int, int>>> adjacent(hexagons.size());  // (patch, edge)
  {
    std::map<int, std::vector<int>> of_edge;
    for (std::size_t p = 0; p < hexagons.size(); ++p)
      for (int e : hexagons[p].edges) of_edge[e].push_back(static_cast<int>(p));
    for (const auto& [e, ps] : of_edge)
      if (ps.size() == 2) adjacent[at(ps[0])].push_back({ps[1], e}), adjacent[at(ps[1])].push_back({ps[0], e});
  }
  std::vector<int> parent_edge(hexagons.size(), -1), order{0};
  {
    std::vector<char> seen(hexagons.size(), 0);
    seen[0] = 1;
    for (std::size_t k = 0; k < order.size(); ++k)
      for (const auto& [q, e] : adjacent[at(order[k])])
        if (!seen[at(q)]) seen[at(q)] = 1, parent_edge[at(q)] = e, order.push_back(q);
  }
  auto arc_sum = [&](const Hexagon& x) { return arc_count(x, 0) + arc_count(x, 1) + arc_count(x, 2); };
  // Arc balance: the valence-6 layout needs every patch's arcs to satisfy the triangle
  // inequality with splits >= 1 (so every arc >= 2) and an even sum. Hill climbing over moves
  // of one crossing by one ring point (which lengthens one arc and shortens its neighbour on
  // the same ring, in the two patches beside that path), best move first, while the total
  // deficit falls.
  {
    auto deficit = [&](const Hexagon& x) {
      std::array<int, 3> a{arc_count(x, 0), arc_count(x, 1), arc_count(x, 2)};
      std::sort(a.begin(), a.end());
      int d = std::max(0, a[2] - (a[1] + a[0] - 2)) + ((a[0] + a[1] + a[2]) % 2);
      for (int v : a) d += 2 * std::max(0, 2 - v);
      return d;
    };
    std::vector<std::vector<int>> patches_of_edge(layout.edges.size());
    for (std::size_t p = 0; p < hexagons.size(); ++p)
      for (int e : hexagons[p].edges) patches_of_edge[at(e)].push_back(static_cast<int>(p));
    for (int round = 0; round < 1000; ++round) {
      int best_gain = 0, best_e = -1, best_side = 0, best_step = 0;
      for (std::size_t e = 0; e < layout.edges.size(); ++e)
        for (int side = 0; side < 2; ++side) {
          const int tip = layout.edges[e][at(side)];
          const int n = rings[at(tip)].n();
          int& c = layout.ring_vertex[e][at(side)];
          const int before = c;
          // every patch whose arcs on this ring change: those beside e
          int old_d = 0;
          for (int p : patches_of_edge[e]) old_d += deficit(hexagons[at(p)]);
          for (int step : {1, -1}) {
            c = ((before + step) % n + n) % n;
            bool valid = true;
            int new_d = 0;
            for (int p : patches_of_edge[e]) {
              const Hexagon& x = hexagons[at(p)];
              for (int s2 = 0; s2 < 3; ++s2)
                if (x.tips[at(s2)] == tip && ((arc_from(x, s2) - arc_to(x, s2)) % n + n) % n == 0) valid = false;
              new_d += deficit(x);
            }
            if (valid && old_d - new_d > best_gain)
              best_gain = old_d - new_d, best_e = static_cast<int>(e), best_side = side, best_step = step;
          }
          c = before;
        }
      if (best_e < 0) break;
      const int n = rings[at(layout.edges[at(best_e)][at(best_side)])].n();
      int& c = layout.ring_vertex[at(best_e)][at(best_side)];
      c = ((c + best_step) % n + n) % n;
    }
  }
  for (std::size_t k = order.size(); k-- > 1;) {
    const Hexagon& x = hexagons[at(order[k])];
    const int e = parent_edge[at(order[k])];
    if (arc_sum(x) % 2 == 0) continue;
    // Move the crossing of e on one of its two rings by one point, the way that leaves the
    // shortest arc on that ring longest (every arc at least one segment).
    bool moved = false;
    for (int side = 0; side < 2 && !moved; ++side) {
      const int tip = layout.edges[at(e)][at(side)];
      const int n = rings[at(tip)].n();
      int& c = layout.ring_vertex[at(e)][at(side)];
      const int before = c;
      int best = 0, best_short = 0;
      for (int step : {1, -1}) {
        c = ((before + step) % n + n) % n;
        int shortest = n;
        for (const Hexagon& y : hexagons)
          for (int s2 = 0; s2 < 3; ++s2)
            if (y.tips[at(s2)] == tip) shortest = std::min(shortest, ((arc_from(y, s2) - arc_to(y, s2)) % n + n) % n);
        if (shortest >= 1 && shortest > best_short) best = step, best_short = shortest;
      }
      c = ((before + best) % n + n) % n;
      moved = best != 0;
    }
    if (!moved) throw core::MeshingError(who + ": no even split of the rings between the patches");
  }
  // Path counts: the geodesic lengths / h, then made to satisfy every patch's triangle
  // inequality with a margin (the valence-6 splits of its paths at least 2 before parity, so
  // at least 1 after): a path longer than the other two together less 4 gives up half the
  // excess, the other two take a quarter each.
  const std::vector<int> wanted = layout.count;
  std::vector<int> minimum(layout.count.size(), 1);
  auto regularize_paths = [&]() {
    for (std::size_t e = 0; e < layout.count.size(); ++e) layout.count[e] = std::max(wanted[e], minimum[e]);
    for (int round = 0; round < 200; ++round) {
      bool changed = false;
      for (const Hexagon& x : hexagons) {
        std::array<int, 3> e{x.edges[0], x.edges[1], x.edges[2]};
        std::sort(e.begin(), e.end(), [&](int a, int b) { return layout.count[at(a)] > layout.count[at(b)]; });
        const int excess = layout.count[at(e[0])] - (layout.count[at(e[1])] + layout.count[at(e[2])] - 4);
        if (excess <= 0) continue;
        changed = true;
        const int give = std::min((excess + 1) / 2, layout.count[at(e[0])] - minimum[at(e[0])]);
        layout.count[at(e[0])] -= give;
        const int rest = excess - give;
        layout.count[at(e[1])] += (rest + 1) / 2;
        layout.count[at(e[2])] += (rest + 1) / 2;
      }
      if (!changed) break;
    }
    for (std::size_t k = order.size(); k-- > 1;) {
      const Hexagon& x = hexagons[at(order[k])];
      int paths = 0;
      for (int s2 = 0; s2 < 3; ++s2) paths += layout.count[at(x.edges[at(s2)])];
      if (paths % 2 != 0) layout.count[at(parent_edge[at(order[k])])] += 1;
    }
  };
  // Patterns; where a patch has none, the path opposite its longest arc (which the band of a
  // two-fives layout ends on) gets two more edges at least, and the counts are made again.
  std::vector<detail::PatchPattern> patterns(hexagons.size());
  auto side_polyline_mid = [&](const Hexagon& x, int side) -> Eigen::Vector3d {
    if (side % 2 == 1) {
      const auto& p = layout.trimmed[at(x.edges[at(side / 2)])];
      return p[p.size() / 2];
    }
    const auto& r = rings[at(x.tips[at(side / 2)])];
    const int n = r.n();
    return r.ring[at(((arc_to(x, side / 2) + arc_count(x, side / 2) / 2) % n + n) % n)];
  };
  for (int round = 0;; ++round) {
    regularize_paths();
    bool all = true;
    for (std::size_t p = 0; p < hexagons.size(); ++p) {
      const Hexagon& x = hexagons[p];
      const auto m = counts_of(x);
      std::array<double, 3> band{};
      for (int a = 0; a < 3; ++a) band[at(a)] = (side_polyline_mid(x, a) - side_polyline_mid(x, a + 3)).norm() / h;
      patterns[p] = detail::choose_hexagon_pattern(m, options.max_skew, band);
      if (patterns[p].kind != detail::PatchPattern::kNone) continue;
      all = false;
      int longest = 0;
      for (int s = 0; s < 3; ++s)
        if (m[at(2 * s)] > m[at(2 * longest)]) longest = s;
      const int e = x.edges[at((longest + 1) % 3)];  // the path opposite arc `longest`
      minimum[at(e)] = layout.count[at(e)] + 2;
    }
    if (all) break;
    if (round > 30) {
      std::string counts;
      for (std::size_t p = 0; p < hexagons.size(); ++p)
        if (patterns[p].kind == detail::PatchPattern::kNone) {
          const auto m = counts_of(hexagons[p]);
          counts += " (";
          for (int k = 0; k < 6; ++k) counts += (k ? " " : "") + std::to_string(m[at(k)]);
          counts += ")";
        }
      throw core::MeshingError(who + ": no quad layout for the patch edge counts (arc path arc path arc path):" +
                               counts);
    }
  }
  info.seconds_layout = seconds_since(t0);

  // --- vertices: rings, paths; then each patch
  t0 = Clock::now();
  QuadMesh& mesh = out.mesh;
  std::vector<char> singular, fixed;
  for (const auto& r : rings) {
    out.port_rings.emplace_back();
    for (const Eigen::Vector3d& x : r.ring) {
      out.port_rings.back().push_back(static_cast<int>(mesh.positions.size()));
      mesh.positions.push_back(x);
    }
  }
  fixed.assign(mesh.positions.size(), 1);
  singular.assign(mesh.positions.size(), 0);
  // Onto the exact skin: where the Newton steps from x miss (JointSkin::Hit::exact false),
  // again from the reference mesh's point they fell back to.
  auto exact_hit = [&](const Eigen::Vector3d& x) {
    joints::JointSkin::Hit hit = skin.project(x);
    for (int retry = 0; retry < 3 && !hit.exact; ++retry) hit = skin.project(hit.point, hit.hint);
    return hit;
  };
  auto project = [&](const Eigen::Vector3d& x) { return exact_hit(x).point; };
  auto project_normal = [&](const Eigen::Vector3d& x) {
    const joints::JointSkin::Hit hit = exact_hit(x);
    return std::make_pair(hit.point, hit.normal);
  };
  std::vector<std::vector<int>> path_ids(layout.edges.size());
  for (std::size_t e = 0; e < layout.edges.size(); ++e) {
    const auto pts = detail::resample(layout.trimmed[e], layout.count[e]);
    path_ids[e].push_back(out.port_rings[at(layout.edges[e][0])][at(layout.ring_vertex[e][0])]);
    for (std::size_t k = 1; k + 1 < pts.size(); ++k) {
      path_ids[e].push_back(static_cast<int>(mesh.positions.size()));
      mesh.positions.push_back(project(pts[k]));
      singular.push_back(0);
    }
    path_ids[e].push_back(out.port_rings[at(layout.edges[e][1])][at(layout.ring_vertex[e][1])]);
  }
  std::vector<int> quad_patch;
  detail::PatchMesher mesher{mesh.positions, mesh.quads, quad_patch, singular, project_normal};
  for (std::size_t p = 0; p < hexagons.size(); ++p) {
    const Hexagon& x = hexagons[p];
    std::vector<std::vector<int>> sides;
    for (int s = 0; s < 3; ++s) {
      const auto& r = out.port_rings[at(x.tips[at(s)])];
      const int n = static_cast<int>(r.size());
      std::vector<int> arc;
      for (int k = 0; k <= arc_count(x, s); ++k) arc.push_back(r[at(((arc_from(x, s) - k) % n + n) % n)]);
      sides.push_back(arc);
      std::vector<int> path = path_ids[at(x.edges[at(s)])];
      if (!x.forward[at(s)]) std::reverse(path.begin(), path.end());
      sides.push_back(path);
    }
    mesher.hexagon(sides, patterns[p], static_cast<int>(p), layout.triangle_centre[p]);
    ++info.patches;
    (patterns[p].kind == detail::PatchPattern::kCentre ? info.six_sided : info.two_fives) += 1;
  }
  fixed.resize(mesh.positions.size(), 0);

  // --- relaxation: every vertex but the rings to the mean of its neighbours, back onto the
  // exact skin; the positions with the fewest inverted quads, then the largest smallest scaled
  // Jacobian, are kept (the mean of the incident quads' centroids measured the same on walnut)
  auto score = [&]() {
    std::size_t inverted = 0;
    double m = 1.0;
    for (std::size_t f = 0; f < mesh.quads.size(); ++f) {
      const double q = scaled_jacobian(mesh, f);
      inverted += q <= 0.0 ? 1 : 0;
      m = std::min(m, q);
    }
    return std::make_pair(-static_cast<double>(inverted), m);
  };
  std::vector<std::set<int>> nbr(mesh.positions.size());
  for (const auto& q : mesh.quads)
    for (int k = 0; k < 4; ++k) nbr[at(q[at(k)])].insert(q[at((k + 1) % 4)]), nbr[at(q[at((k + 1) % 4)])].insert(q[at(k)]);
  std::vector<Eigen::Vector3d> best_positions = mesh.positions;
  auto best_score = score();
  for (int it = 0; it < options.relax_iterations; ++it) {
    std::vector<Eigen::Vector3d> next = mesh.positions;
    for (std::size_t v = 0; v < next.size(); ++v) {
      if (fixed[v] || nbr[v].empty()) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int w : nbr[v]) c += mesh.positions[at(w)];
      next[v] = project(c / static_cast<double>(nbr[v].size()));
    }
    mesh.positions = std::move(next);
    const auto s = score();
    if (s > best_score) best_score = s, best_positions = mesh.positions;
  }
  mesh.positions = std::move(best_positions);
  mesh.face_tags.assign(mesh.quads.size(), joint_id);
  for (std::size_t v = 0; v < singular.size(); ++v)
    if (singular[v]) out.centres.push_back(static_cast<int>(v));
  info.seconds_grid = seconds_since(t0);

  const QuadMeshCheck check = check_quad_mesh(mesh);
  info.quads = mesh.quads.size();
  info.singularities_by_valence = check.irregular_by_valence;
  info.min_scaled_jacobian = check.min_scaled_jacobian;
  info.below_0_3 = check.below_0_3;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (!fixed[v])
      info.max_skin_distance_rel =
          std::max(info.max_skin_distance_rel, skin.off_skin(mesh.positions[v]) / r_min);
  // No surface passed off as valid: a joint whose quads fold or leave the skin fails, named.
  if (check.inverted > 0 || !(check.min_scaled_jacobian > 0.1) ||
      static_cast<double>(check.below_0_3) > 0.01 * static_cast<double>(check.faces) ||
      !(info.max_skin_distance_rel <= 1e-6))
    throw core::MeshingError(who + ": the quads fail their check (" + std::to_string(check.inverted) +
                             " inverted, smallest scaled Jacobian " + std::to_string(check.min_scaled_jacobian) +
                             ", " + std::to_string(check.below_0_3) + " of " + std::to_string(check.faces) +
                             " under 0.3, a vertex " + std::to_string(info.max_skin_distance_rel) +
                             " port radii off the skin)");
  if (options.keep_stages) {
    JointQuadStages& st = out.stages;
    st.skin = skin.mesh();
    st.voronoi_label = layout.voronoi.label;
    st.tips = layout.tips;
    st.delaunay_edges = layout.edges;
    st.delaunay_triangles = layout.triangles;
    st.paths = layout.paths;
    st.trimmed_paths = layout.trimmed;
    st.quad_patch = quad_patch;
  }
  info.seconds = seconds_since(t_all);
  return out;
}

}  // namespace arbormesh::quadpatch
