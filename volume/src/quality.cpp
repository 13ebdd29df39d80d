#include "arbormesh/volume/quality.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

namespace arbormesh::volume {
namespace {

using Vec = Eigen::Vector3d;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

void dihedral_range_deg(const core::TetMesh& mesh, std::size_t t, double& min_deg, double& max_deg) {
  const auto& e = mesh.tets[t];
  const Vec p[4] = {mesh.positions[static_cast<std::size_t>(e[0])], mesh.positions[static_cast<std::size_t>(e[1])],
                    mesh.positions[static_cast<std::size_t>(e[2])], mesh.positions[static_cast<std::size_t>(e[3])]};
  // Outward face normals; face i is opposite vertex i.
  Vec n[4];
  for (int i = 0; i < 4; ++i) {
    const Vec& a = p[(i + 1) % 4];
    const Vec& b = p[(i + 2) % 4];
    const Vec& c = p[(i + 3) % 4];
    Vec m = (b - a).cross(c - a);
    if (m.dot(p[i] - a) > 0) m = -m;
    const double len = m.norm();
    n[i] = len > 0 ? Vec(m / len) : Vec::Zero();
  }
  // The dihedral angle at the edge shared by faces i and j is pi minus the angle between
  // their outward normals: it grows with the normals' dot product, so the extreme angles come
  // from the extreme dot products (two arc cosines instead of six).
  double lo = 1.0, hi = -1.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const double c = std::clamp(n[i].dot(n[j]), -1.0, 1.0);
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
  min_deg = 180.0 - std::acos(lo) * kDeg;
  max_deg = 180.0 - std::acos(hi) * kDeg;
}

double radius_edge_ratio(const core::TetMesh& mesh, std::size_t t) {
  const auto& e = mesh.tets[t];
  const Vec o = mesh.positions[static_cast<std::size_t>(e[0])];
  const Vec a = mesh.positions[static_cast<std::size_t>(e[1])] - o;
  const Vec b = mesh.positions[static_cast<std::size_t>(e[2])] - o;
  const Vec c = mesh.positions[static_cast<std::size_t>(e[3])] - o;
  const double det = 2.0 * a.dot(b.cross(c));
  if (det == 0.0) return std::numeric_limits<double>::infinity();
  const Vec centre = (a.squaredNorm() * b.cross(c) + b.squaredNorm() * c.cross(a) + c.squaredNorm() * a.cross(b)) / det;
  const double shortest =
      std::sqrt(std::min({a.squaredNorm(), b.squaredNorm(), c.squaredNorm(), (b - a).squaredNorm(),
                          (c - a).squaredNorm(), (c - b).squaredNorm()}));
  return centre.norm() / shortest;
}

QualityReport measure_quality(const core::TetMesh& mesh) {
  QualityReport q;
  q.tets = mesh.tets.size();
  if (q.tets == 0) return q;
  std::vector<double> mins(q.tets), ratios(q.tets);
  // Per element on all threads; the largest dihedral angle is an exact maximum, the same in
  // any order.
  q.max_dihedral_deg = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, q.tets, 4096), 0.0,
      [&](const tbb::blocked_range<std::size_t>& r, double largest) {
        for (std::size_t t = r.begin(); t != r.end(); ++t) {
          double hi = 0;
          dihedral_range_deg(mesh, t, mins[t], hi);
          largest = std::max(largest, hi);
          ratios[t] = radius_edge_ratio(mesh, t);
        }
        return largest;
      },
      [](double a, double b) { return std::max(a, b); });
  q.min_dihedral_deg = 180.0;
  for (std::size_t t = 0; t < q.tets; ++t) {
    q.min_dihedral_deg = std::min(q.min_dihedral_deg, mins[t]);
    q.below_5deg += mins[t] < 5.0;
    q.max_radius_edge = std::max(q.max_radius_edge, ratios[t]);
    if (t < mesh.tet_tags.size() && mesh.tet_tags[t] >= 0) {
      const auto tag = static_cast<std::size_t>(mesh.tet_tags[t]);
      if (q.tets_per_tag.size() <= tag) q.tets_per_tag.resize(tag + 1, 0);
      ++q.tets_per_tag[tag];
    }
  }
  q.dihedral_p01 = percentile(mins, 0.01);
  q.dihedral_p05 = percentile(mins, 0.05);
  q.dihedral_p50 = percentile(mins, 0.50);
  q.radius_edge_p50 = percentile(ratios, 0.50);
  q.radius_edge_p95 = percentile(ratios, 0.95);
  q.radius_edge_p99 = percentile(ratios, 0.99);
  return q;
}

}  // namespace arbormesh::volume
