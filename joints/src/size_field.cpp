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

/// Vertex neighbours (sorted, unique) of an indexed triangle mesh, in one array: those of
/// vertex v at first[v] .. first[v + 1] (a vector per vertex cost an allocation or three each).
struct Neighbours {
  std::vector<int> first, list;
};
Neighbours vertex_neighbours(const core::SurfaceMesh& m) {
  Neighbours nb;
  nb.first.assign(m.positions.size() + 1, 0);
  for (const auto& t : m.triangles)
    for (const int v : t) nb.first[at(v) + 1] += 2;
  for (std::size_t v = 0; v + 1 < nb.first.size(); ++v) nb.first[v + 1] += nb.first[v];
  nb.list.resize(at(nb.first.back()));
  std::vector<int> fill(nb.first.begin(), nb.first.end() - 1);
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      nb.list[at(fill[at(a)]++)] = b;
      nb.list[at(fill[at(b)]++)] = a;
    }
  // Sorted and unique within each vertex's run, the runs closed up.
  int out = 0;
  for (std::size_t v = 0; v + 1 < nb.first.size(); ++v) {
    const auto begin = nb.list.begin() + nb.first[v], end = nb.list.begin() + nb.first[v + 1];
    std::sort(begin, end);
    const int start = out;
    for (auto i = begin; i != end; ++i)
      if (i == begin || *i != *(i - 1)) nb.list[at(out++)] = *i;
    nb.first[v] = start;
  }
  nb.first.back() = out;
  nb.list.resize(at(out));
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
    for (int i = nb.first[at(v)]; i < nb.first[at(v) + 1]; ++i) {
      const int u = nb.list[at(i)];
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
