#include "closest_point.h"

#include <algorithm>
#include <array>
#include <limits>

namespace arbormesh::joints::detail {

namespace {

using Vec = Eigen::Vector3d;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

/// Squared distance from x to the box [lo, hi] (0 inside).
double box_distance2(const Vec& x, const Vec& lo, const Vec& hi) {
  double d = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::max({lo[k] - x[k], 0.0, x[k] - hi[k]});
    d += e * e;
  }
  return d;
}

}  // namespace

// Ericson, Real-Time Collision Detection, 5.1.5: the regions are tested corner by corner.
Vec closest_on_triangle(const Vec& p, const Vec& a, const Vec& b, const Vec& c, int* feature) {
  const Vec ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return *feature = 0, a;
  const Vec bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return *feature = 1, b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return *feature = 3, a + (d1 / (d1 - d3)) * ab;
  const Vec cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return *feature = 2, c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return *feature = 5, a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return *feature = 4, b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  *feature = 6;
  return a + ab * (vb * denom) + ac * (vc * denom);
}


TriangleBvh::TriangleBvh(const core::SurfaceMesh& mesh) : mesh_(mesh) {
  const int n = static_cast<int>(mesh.triangles.size());
  if (n == 0) return;
  std::vector<Vec> centroids(at(n));
  order_.resize(at(n));
  for (int f = 0; f < n; ++f) {
    const auto& t = mesh.triangles[at(f)];
    centroids[at(f)] = (mesh.positions[at(t[0])] + mesh.positions[at(t[1])] + mesh.positions[at(t[2])]) / 3.0;
    order_[at(f)] = f;
  }
  nodes_.reserve(at(2 * n));
  nodes_.emplace_back();
  build(0, 0, n, centroids);
  corners_.reserve(3 * at(n));
  for (const int f : order_)
    for (const int v : mesh.triangles[at(f)]) corners_.push_back(mesh.positions[at(v)]);
}

void TriangleBvh::build(int self, int begin, int end, const std::vector<Vec>& centroids) {
  Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const int f = order_[at(i)];
    for (const int v : mesh_.triangles[at(f)]) {
      lo = lo.cwiseMin(mesh_.positions[at(v)]);
      hi = hi.cwiseMax(mesh_.positions[at(v)]);
    }
    clo = clo.cwiseMin(centroids[at(f)]);
    chi = chi.cwiseMax(centroids[at(f)]);
  }
  nodes_[at(self)].lo = lo;
  nodes_[at(self)].hi = hi;
  constexpr int kLeaf = 4;
  if (end - begin <= kLeaf) {
    nodes_[at(self)].first = begin;
    nodes_[at(self)].count = end - begin;
    return;
  }
  // Median split along the centroids' longest extent (ties by face id: the same tree every run).
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
    const double ca = centroids[at(a)][axis], cb = centroids[at(b)][axis];
    return ca != cb ? ca < cb : a < b;
  });
  const int left = static_cast<int>(nodes_.size());
  nodes_[at(self)].first = left;
  nodes_.emplace_back();
  nodes_.emplace_back();
  build(left, begin, mid, centroids);
  build(left + 1, mid, end, centroids);
}

TriangleBvh::Hit TriangleBvh::closest(const Vec& x) const {
  Hit best;
  best.squared_distance = std::numeric_limits<double>::infinity();
  search(x, best);
  return best;
}

TriangleBvh::Hit TriangleBvh::closest(const Vec& x, const Hit& bound) const {
  if (bound.face < 0 || at(bound.face) >= mesh_.triangles.size()) return closest(x);
  Hit best = bound;
  best.squared_distance = (x - bound.point).squaredNorm();
  search(x, best);
  return best;
}

void TriangleBvh::search(const Vec& x, Hit& best) const {
  if (nodes_.empty()) return;
  // Depth-first, nearer child first; a node is skipped when its box is no closer than the best.
  std::array<std::pair<int, double>, 128> stack;
  int top = 0;
  stack[at(top++)] = {0, box_distance2(x, nodes_[0].lo, nodes_[0].hi)};
  while (top > 0) {
    const auto [n, d] = stack[at(--top)];
    if (!(d < best.squared_distance)) continue;
    const Node& node = nodes_[at(n)];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Vec* corner = &corners_[3 * at(i)];
        int feature = 6;
        const Vec p = closest_on_triangle(x, corner[0], corner[1], corner[2], &feature);
        const double e = (x - p).squaredNorm();
        if (e < best.squared_distance) best = {p, order_[at(i)], e};
      }
      continue;
    }
    const int l = node.first, r = node.first + 1;
    const double dl = box_distance2(x, nodes_[at(l)].lo, nodes_[at(l)].hi);
    const double dr = box_distance2(x, nodes_[at(r)].lo, nodes_[at(r)].hi);
    // Push the farther child first so that the nearer one is searched first.
    const bool left_first = dl <= dr;
    const std::pair<int, double> near{left_first ? l : r, left_first ? dl : dr};
    const std::pair<int, double> far{left_first ? r : l, left_first ? dr : dl};
    if (far.second < best.squared_distance) stack[at(top++)] = far;
    if (near.second < best.squared_distance) stack[at(top++)] = near;
  }
}

}  // namespace arbormesh::joints::detail
