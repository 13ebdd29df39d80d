#include "arbormesh/joints/surface_checks.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <iterator>
#include <utility>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "arbormesh/core/math.h"
#include "mesh_topology.h"

namespace arbormesh::joints {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

constexpr double kDeg = core::kDegPerRad;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

double angle_at(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d u = a - p, v = b - p;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

/// Every vertex's incident faces form one fan (edge-connected around the vertex).
bool vertices_are_manifold(const core::SurfaceMesh& m) {
  std::vector<std::vector<int>> faces_of(m.positions.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (const int v : m.triangles[f]) faces_of[at(v)].push_back(static_cast<int>(f));
  for (std::size_t v = 0; v < faces_of.size(); ++v) {
    const auto& fs = faces_of[v];
    if (fs.empty()) continue;
    // Union the faces that share an edge through v (the other endpoint equal).
    std::map<int, std::vector<int>> by_other;
    for (std::size_t i = 0; i < fs.size(); ++i)
      for (const int w : m.triangles[at(fs[i])])
        if (w != static_cast<int>(v)) by_other[w].push_back(static_cast<int>(i));
    std::vector<int> parent(fs.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    auto find = [&](int x) {
      while (parent[at(x)] != x) x = parent[at(x)] = parent[at(parent[at(x)])];
      return x;
    };
    for (const auto& [w, list] : by_other)
      for (std::size_t i = 1; i < list.size(); ++i) parent[at(find(list[i]))] = find(list[0]);
    const int root = find(0);
    for (std::size_t i = 1; i < fs.size(); ++i)
      if (find(static_cast<int>(i)) != root) return false;
  }
  return true;
}

bool is_degenerate(const core::SurfaceMesh& mesh, const std::array<int, 3>& t) {
  const auto& P = mesh.positions;
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
         (P[at(t[1])] - P[at(t[0])]).cross(P[at(t[2])] - P[at(t[0])]).norm() == 0.0;
}

}  // namespace

std::vector<double> smallest_angles_deg(const core::SurfaceMesh& mesh) {
  const auto& P = mesh.positions;
  std::vector<double> out;
  out.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    if (is_degenerate(mesh, t)) {
      out.push_back(0.0);
      continue;
    }
    const double a0 = angle_at(P[at(t[0])], P[at(t[1])], P[at(t[2])]);
    const double a1 = angle_at(P[at(t[1])], P[at(t[2])], P[at(t[0])]);
    out.push_back(std::min({a0, a1, core::kPi - a0 - a1}) * kDeg);
  }
  return out;
}

SurfaceCheck check_joint_surface(const core::SurfaceMesh& mesh, const std::vector<core::Port>& ports) {
  SurfaceCheck c;
  c.faces = mesh.triangles.size();
  const auto& P = mesh.positions;

  // Degenerate faces and angles.
  double sum_min = 0.0;
  std::size_t below = 0;
  c.min_angle_deg = 180.0;
  const std::vector<double> smallest = smallest_angles_deg(mesh);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (is_degenerate(mesh, mesh.triangles[f])) {
      ++c.degenerate_faces;
      ++below;
      c.min_angle_deg = 0.0;
      continue;
    }
    const double m = smallest[f];
    sum_min += m;
    c.min_angle_deg = std::min(c.min_angle_deg, m);
    if (m < 20.0) ++below;
  }
  if (!mesh.triangles.empty()) {
    c.mean_min_angle_deg = sum_min / static_cast<double>(mesh.triangles.size());
    c.fraction_below_20deg = static_cast<double>(below) / static_cast<double>(mesh.triangles.size());
  }
  if (c.degenerate_faces > 0) c.problems.push_back(std::to_string(c.degenerate_faces) + " degenerate faces");

  // Topology.
  const detail::FaceAdjacency adj(mesh);
  c.oriented = adj.defects() == 0;
  c.manifold = c.oriented && vertices_are_manifold(mesh);
  if (!c.oriented) c.problems.push_back("edges used twice in one direction or by more than two faces");
  if (c.oriented && !c.manifold) c.problems.push_back("non-manifold vertices");
  const auto loops = detail::boundary_loops(mesh);
  c.boundary_loops = static_cast<int>(loops.size());
  if (c.manifold) {
    // One piece with b boundary loops has Euler characteristic V - E + F = 2 - 2g - b: a
    // joint should be a sphere with one hole per port (g = 0). A handle (g > 0) is the skin
    // of the balls faithfully: balls of two branches meet again away from the joint centre
    // and their union encloses a tunnel. It is reported, not counted as a problem: the surface
    // is still a sound manifold that closes and tetrahedralizes.
    detail::face_components(mesh, &c.pieces);
    std::vector<char> used(P.size(), 0);
    for (const auto& t : mesh.triangles)
      for (const int v : t) used[at(v)] = 1;
    const long vertices = static_cast<long>(std::count(used.begin(), used.end(), 1));
    const long faces = static_cast<long>(mesh.triangles.size());
    long boundary_edges = 0;
    for (const auto& loop : loops) boundary_edges += static_cast<long>(loop.size());
    const long edges = (3 * faces + boundary_edges) / 2;
    const long chi = vertices - edges + faces;
    if (c.pieces == 1) c.genus = static_cast<int>((2 - static_cast<long>(loops.size()) - chi) / 2);
    if (c.pieces != 1) c.problems.push_back(std::to_string(c.pieces) + " separate pieces");
  }

  // Outward: close every loop with a fan to its centroid; the enclosed volume must be positive.
  double volume6 = 0.0;
  for (const auto& t : mesh.triangles) volume6 += P[at(t[0])].dot(P[at(t[1])].cross(P[at(t[2])]));
  for (const auto& loop : loops) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const int v : loop) centre += P[at(v)];
    centre /= static_cast<double>(loop.size());
    // The loop follows its faces; the cap runs the other way.
    for (std::size_t i = 0; i < loop.size(); ++i)
      volume6 += centre.dot(P[at(loop[(i + 1) % loop.size()])].cross(P[at(loop[i])]));
  }
  c.outward = volume6 > 0.0;
  if (!c.outward) c.problems.push_back("faces point inwards (enclosed volume " + std::to_string(volume6 / 6.0) + ")");

  // Rings: each port's ring is one loop, in ring order.
  c.rings_exact = loops.size() == ports.size();
  std::vector<char> loop_used(loops.size(), 0);
  c.max_ring_normal_deg = 0.0;
  for (const core::Port& port : ports) {
    const std::size_t n = port.ring.size();
    bool found = false;
    for (std::size_t li = 0; li < loops.size() && !found; ++li) {
      const auto& loop = loops[li];
      if (loop.size() != n || loop_used[li]) continue;
      // The loop runs along its faces, i.e. clockwise about the axis: ring order reversed.
      std::size_t start = n;
      for (std::size_t k = 0; k < n; ++k)
        if (P[at(loop[k])] == port.ring[0]) start = k;
      if (start == n) continue;
      bool same = true;
      for (std::size_t k = 0; k < n && same; ++k) same = P[at(loop[(start + n - k) % n])] == port.ring[k];
      if (!same) continue;
      found = true;
      loop_used[li] = 1;
    }
    if (!found) {
      c.rings_exact = false;
      c.problems.push_back("port " + std::to_string(port.id) + ": no boundary loop equals its ring");
    }
  }
  if (loops.size() != ports.size())
    c.problems.push_back(std::to_string(loops.size()) + " boundary loops for " + std::to_string(ports.size()) + " ports");

  // Smoothness at the rings: faces on ring edges against the tube's radial normal.
  {
    std::map<std::pair<int, int>, int> face_of_edge;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k)
        face_of_edge[{mesh.triangles[f][static_cast<std::size_t>(k)], mesh.triangles[f][static_cast<std::size_t>((k + 1) % 3)]}] =
            static_cast<int>(f);
    std::map<std::pair<double, std::pair<double, double>>, int> vertex_of;
    for (std::size_t v = 0; v < P.size(); ++v) vertex_of[{P[v].x(), {P[v].y(), P[v].z()}}] = static_cast<int>(v);
    for (const core::Port& port : ports) {
      const std::size_t n = port.ring.size();
      for (std::size_t k = 0; k < n; ++k) {
        const auto a = vertex_of.find({port.ring[k].x(), {port.ring[k].y(), port.ring[k].z()}});
        const auto& q = port.ring[(k + 1) % n];
        const auto b = vertex_of.find({q.x(), {q.y(), q.z()}});
        if (a == vertex_of.end() || b == vertex_of.end()) continue;
        const auto f = face_of_edge.find({b->second, a->second});
        if (f == face_of_edge.end()) continue;
        const auto& t = mesh.triangles[at(f->second)];
        const Eigen::Vector3d nf = (P[at(t[1])] - P[at(t[0])]).cross(P[at(t[2])] - P[at(t[0])]).normalized();
        Eigen::Vector3d radial = 0.5 * (port.ring[k] + q) - port.centre;
        radial -= radial.dot(port.axis) * port.axis;
        const double ang = std::acos(std::clamp(nf.dot(radial.normalized()), -1.0, 1.0)) * kDeg;
        c.max_ring_normal_deg = std::max(c.max_ring_normal_deg, ang);
      }
    }
  }

  // Self-intersections (exact predicates) on a CGAL copy.
  c.self_intersecting = true;
  if (c.manifold) {
    Mesh sm;
    std::vector<Mesh::Vertex_index> vs;
    vs.reserve(P.size());
    for (const auto& p : P) vs.push_back(sm.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
    bool built = true;
    for (const auto& t : mesh.triangles)
      if (sm.add_face(vs[at(t[0])], vs[at(t[1])], vs[at(t[2])]) == Mesh::null_face()) built = false;
    if (built) c.self_intersecting = CGAL::Polygon_mesh_processing::does_self_intersect(sm);
    if (built && c.self_intersecting) {
      std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
      CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs));
      for (const auto& [f, g] : pairs) {  // faces were added in order: index = triangle
        c.intersecting_faces.push_back(static_cast<int>(f.idx()));
        c.intersecting_faces.push_back(static_cast<int>(g.idx()));
      }
      std::sort(c.intersecting_faces.begin(), c.intersecting_faces.end());
      c.intersecting_faces.erase(std::unique(c.intersecting_faces.begin(), c.intersecting_faces.end()),
                                 c.intersecting_faces.end());
    }
  }
  if (c.self_intersecting) c.problems.push_back("self-intersections (or not checkable: non-manifold)");
  return c;
}

}  // namespace arbormesh::joints
