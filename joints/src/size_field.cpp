#include "size_field.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace arbormesh::joints::detail {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

/// Vertex neighbours (sorted, unique) of an indexed triangle mesh.
std::vector<std::vector<int>> vertex_neighbours(const core::SurfaceMesh& m) {
  std::vector<std::vector<int>> nb(m.positions.size());
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      nb[at(t[static_cast<std::size_t>(k)])].push_back(t[static_cast<std::size_t>((k + 1) % 3)]);
      nb[at(t[static_cast<std::size_t>((k + 1) % 3)])].push_back(t[static_cast<std::size_t>(k)]);
    }
  for (auto& n : nb) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return nb;
}

/// Largest absolute normal curvature along the edges at each vertex, from area-weighted vertex
/// normals: kappa_ij = |(n_j - n_i) . (p_j - p_i)| / |p_j - p_i|^2, averaged once with the
/// neighbours to calm the noise of CGAL's irregular triangles.
std::vector<double> max_curvature(const core::SurfaceMesh& m, const std::vector<std::vector<int>>& nb) {
  std::vector<Eigen::Vector3d> normal(m.positions.size(), Eigen::Vector3d::Zero());
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d n = (m.positions[at(t[1])] - m.positions[at(t[0])])
                                  .cross(m.positions[at(t[2])] - m.positions[at(t[0])]);
    for (const int v : t) normal[at(v)] += n;
  }
  for (auto& n : normal)
    if (n.norm() > 0.0) n.normalize();
  std::vector<double> k(m.positions.size(), 0.0);
  for (std::size_t i = 0; i < nb.size(); ++i)
    for (const int j : nb[i]) {
      const Eigen::Vector3d e = m.positions[at(j)] - m.positions[i];
      const double l2 = e.squaredNorm();
      if (l2 > 0.0) k[i] = std::max(k[i], std::abs((normal[at(j)] - normal[i]).dot(e)) / l2);
    }
  std::vector<double> smooth(k.size(), 0.0);
  for (std::size_t i = 0; i < nb.size(); ++i) {
    double s = k[i];
    for (const int j : nb[i]) s += k[at(j)];
    smooth[i] = s / static_cast<double>(nb[i].size() + 1);
  }
  return smooth;
}

}  // namespace

std::vector<double> compute_size_field(const core::SurfaceMesh& reference, const std::vector<PortFrame>& ports,
                                       const SizeFieldOptions& options) {
  const std::size_t n = reference.positions.size();
  double h_ring_max = 0.0, h_ring_min = std::numeric_limits<double>::infinity();
  double angular = std::numeric_limits<double>::infinity();  // edge / radius of the finest ring
  for (const PortFrame& p : ports) {
    h_ring_max = std::max(h_ring_max, p.edge);
    h_ring_min = std::min(h_ring_min, p.edge);
    angular = std::min(angular, p.edge / p.radius);
  }
  const double h_max = std::max(h_ring_min, options.max_edge_ratio * h_ring_max);
  // Never finer than half the finest ring: the curvature estimate is noisy.
  const double h_min = 0.5 * h_ring_min;
  const double g = options.gradation;

  const auto nb = vertex_neighbours(reference);
  std::vector<double> h(n, h_max);
  std::vector<double> kappa;
  if (options.curvature_ratio > 0.0) kappa = max_curvature(reference, nb);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& x = reference.positions[i];
    for (const PortFrame& p : ports) {
      const double t = p.axial(x);
      const double rho = p.radial(x).norm();
      const double dist = std::hypot(rho - p.radius, t);  // to the ring's circle
      h[i] = std::min(h[i], p.edge + g * dist);
    }
    if (!kappa.empty() && kappa[i] > 0.0) h[i] = std::min(h[i], options.curvature_ratio * angular / kappa[i]);
    h[i] = std::max(h[i], h_min);
  }
  // Limit the growth along the surface: the smallest g-Lipschitz field below h (Dijkstra).
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (std::size_t i = 0; i < n; ++i) queue.emplace(h[i], static_cast<int>(i));
  while (!queue.empty()) {
    const auto [hv, v] = queue.top();
    queue.pop();
    if (hv > h[at(v)]) continue;
    for (const int u : nb[at(v)]) {
      const double cand = hv + g * (reference.positions[at(u)] - reference.positions[at(v)]).norm();
      if (cand < h[at(u)]) {
        h[at(u)] = cand;
        queue.emplace(cand, u);
      }
    }
  }
  return h;
}

}  // namespace arbormesh::joints::detail
