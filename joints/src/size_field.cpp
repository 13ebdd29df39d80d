#include "size_field.h"

#include <Eigen/Eigenvalues>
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

/// Largest normal curvature of the exact skin at each vertex: inside a mixed cell the skin is
/// the zero set of the cell's quadric f, whose normal curvatures are bounded by
/// |M|_2 / |grad f| (M = the Hessian). Exact, unlike estimates from CGAL's irregular triangles;
/// the largest over the faces around the vertex.
std::vector<double> max_curvature(const core::SurfaceMesh& m, const MixedComplex& skin,
                                  const std::vector<int>& face_cell) {
  std::vector<double> bound(skin.quadrics.size(), 0.0);
  for (std::size_t q = 0; q < skin.quadrics.size(); ++q) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(skin.quadrics[q].m, Eigen::EigenvaluesOnly);
    bound[q] = eig.eigenvalues().cwiseAbs().maxCoeff();
  }
  std::vector<double> k(m.positions.size(), 0.0);
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const int cell = face_cell[f];
    if (cell < 0 || at(cell) >= skin.quadric.size()) continue;
    const std::size_t q = at(skin.quadric[at(cell)]);
    for (const int v : m.triangles[f]) {
      const double g = skin.quadrics[q].gradient(m.positions[at(v)]).norm();
      if (g > 0.0) k[at(v)] = std::max(k[at(v)], bound[q] / g);
    }
  }
  return k;
}

}  // namespace

std::vector<double> compute_size_field(const core::SurfaceMesh& reference, const MixedComplex& skin,
                                       const std::vector<int>& face_cell, const std::vector<PortFrame>& ports,
                                       const SizeFieldOptions& options) {
  const std::size_t n = reference.positions.size();
  double h_ring_max = 0.0, h_ring_min = std::numeric_limits<double>::infinity();
  double angular = 0.0;  // edge / radius of the coarsest ring
  for (const PortFrame& p : ports) {
    h_ring_max = std::max(h_ring_max, p.edge);
    h_ring_min = std::min(h_ring_min, p.edge);
    angular = std::max(angular, p.edge / p.radius);
  }
  const double h_max = std::max(h_ring_min, options.max_edge_ratio * h_ring_max);
  // Never finer than half the finest ring, however tight the skin's creases.
  const double h_min = 0.5 * h_ring_min;
  const double g = options.gradation;

  const auto nb = vertex_neighbours(reference);
  std::vector<double> h(n, h_max);
  std::vector<double> kappa;
  if (options.curvature_ratio > 0.0) kappa = max_curvature(reference, skin, face_cell);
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
