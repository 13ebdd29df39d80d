#include "arbormesh/volume/fibre_field.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include "arbormesh/core/tolerance.h"

namespace arbormesh::volume {

namespace tolerance = core::tolerance;
namespace {

using Vec = Eigen::Vector3d;

/// The point of segment s nearest to q: its distance, the distance of q beyond the
/// segment's ends along it, and the radius there.
struct SegmentPoint {
  double distance = std::numeric_limits<double>::infinity();
  double overshoot = 0.0;
  Vec point = Vec::Zero();
  double radius = 0.0;
  double effective() const { return distance + overshoot; }
};

double nearest_parameter(const AxisSegment& s, const Vec& q) {
  const Vec d = s.b - s.a;
  const double len2 = d.squaredNorm();
  return len2 > 0.0 ? std::clamp((q - s.a).dot(d) / len2, 0.0, 1.0) : 0.0;
}

/// The point of s at parameter t, its ends exactly at t = 0 and 1 (so that a point beyond a
/// vertex is at bit for bit the same distance from both of its segments).
Vec point_at(const AxisSegment& s, double t) { return t <= 0.0 ? s.a : t >= 1.0 ? s.b : Vec(s.a + t * (s.b - s.a)); }

double squared_distance(const AxisSegment& s, const Vec& q) { return (q - point_at(s, nearest_parameter(s, q))).squaredNorm(); }

SegmentPoint on_segment(const AxisSegment& s, const Vec& q) {
  SegmentPoint out;
  const double t = nearest_parameter(s, q);
  out.point = point_at(s, t);
  out.distance = (q - out.point).norm();
  const double along = (q - s.a).dot(s.direction), length = (s.b - s.a).norm();
  out.overshoot = std::max(0.0, -along) + std::max(0.0, along - length);
  out.radius = s.radius_a + t * (s.radius_b - s.radius_a);
  return out;
}

/// An axis-aligned bounding-volume hierarchy over segments, for the nearest one to a point.
class SegmentTree {
 public:
  explicit SegmentTree(const std::vector<AxisSegment>& segments) : segments_(segments) {
    order_.resize(segments.size());
    std::iota(order_.begin(), order_.end(), std::size_t(0));
    if (segments.empty()) return;
    nodes_.resize(1);
    build(0, 0, segments.size());
  }

  /// The largest |cos| of the angle between `dir` (unit) and the segments nearest to q (those
  /// within a relative 1e-9 of the least distance: beyond a bend's vertex, a point is as near
  /// to both of its segments); -1 without segments.
  double best_alignment(const Vec& q, const Vec& dir) const {
    if (nodes_.empty()) return -1.0;
    double best = std::numeric_limits<double>::infinity();
    visit(q, best, [&](std::size_t id) { best = std::min(best, squared_distance(segments_[id], q)); });
    const double limit = best * (1.0 + 2e-9);
    double cos = -1.0;
    visit(q, limit, [&](std::size_t id) {
      if (squared_distance(segments_[id], q) > limit) return;
      const Vec d = segments_[id].b - segments_[id].a;
      const double len = d.norm();
      if (len > 0) cos = std::max(cos, std::abs(d.dot(dir)) / len);
    });
    return cos;
  }

  /// fibre_at over the tree's segments: the same result, bit for bit (the nearest of least
  /// index, the blend summed in index order), visiting only the segments near q. `buffer`
  /// holds the blend's candidates between calls.
  Vec fibre(const Vec& q, const Vec& fallback, double fallback_radius, const FibreOptions& o,
            std::vector<std::pair<std::size_t, double>>& buffer) const {
    if (nodes_.empty()) return fallback.norm() > 0 ? Vec(fallback.normalized()) : Vec::UnitZ();
    // The effective distance is at least the distance, so a box farther than the least
    // effective distance found holds no nearer candidate.
    double e_min = std::numeric_limits<double>::infinity(), bound2 = e_min, r = 0.0;
    std::size_t nearest = 0;
    visit(q, bound2, [&](std::size_t id) {
      const SegmentPoint sp = on_segment(segments_[id], q);
      const double e = sp.effective();
      if (e < e_min || (e == e_min && id < nearest)) {
        e_min = e;
        nearest = id;
        r = sp.radius;
        bound2 = e * e;
      }
    });
    if (!(r > 0)) r = fallback_radius;
    const double width = o.blend * r;
    if (!(width > 0) || !std::isfinite(e_min)) return segments_[nearest].direction;
    buffer.clear();
    const double reach2 = (e_min + width) * (e_min + width);
    visit(q, reach2, [&](std::size_t id) {
      const double x = (on_segment(segments_[id], q).effective() - e_min) / width;
      if (x < 1.0) buffer.emplace_back(id, 1.0 - x * x * (3.0 - 2.0 * x));
    });
    std::sort(buffer.begin(), buffer.end());
    Vec sum = Vec::Zero();
    for (const auto& [id, w] : buffer) sum += w * segments_[id].direction;
    const double n = sum.norm();
    return n > tolerance::kOnGeometry ? Vec(sum / n) : segments_[nearest].direction;
  }

 private:
  struct Node {
    Vec lo, hi;
    std::size_t first = 0;  ///< leaf: first index into order_; inner: the left child (right = first + 1)
    std::size_t count = 0;  ///< leaf: its segments; 0 for an inner node
  };

  static double box_distance2(const Node& n, const Vec& q) {
    const Vec d = (n.lo - q).cwiseMax(q - n.hi).cwiseMax(0.0);
    return d.squaredNorm();
  }

  /// Calls fn(segment) for the segments of every leaf whose box is within squared distance
  /// `bound2` of q (fn may lower it), nearer leaves first.
  template <class Fn>
  void visit(const Vec& q, const double& bound2, const Fn& fn) const {
    std::size_t stack[128];
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (box_distance2(n, q) > bound2) continue;
      if (n.count > 0) {
        for (std::size_t k = n.first; k < n.first + n.count; ++k) fn(order_[k]);
        continue;
      }
      // The nearer child last, so that it is visited first.
      const std::size_t l = n.first, r = n.first + 1;
      const bool left_first = box_distance2(nodes_[l], q) <= box_distance2(nodes_[r], q);
      stack[top++] = left_first ? r : l;
      stack[top++] = left_first ? l : r;
    }
  }

  /// Fills node `id` with the segments order_[begin, end); an inner node's two children are
  /// appended side by side.
  void build(std::size_t id, std::size_t begin, std::size_t end) {
    Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t k = begin; k < end; ++k) {
      const AxisSegment& s = segments_[order_[k]];
      lo = lo.cwiseMin(s.a).cwiseMin(s.b);
      hi = hi.cwiseMax(s.a).cwiseMax(s.b);
    }
    nodes_[id].lo = lo;
    nodes_[id].hi = hi;
    if (end - begin <= 4) {
      nodes_[id].first = begin;
      nodes_[id].count = end - begin;
      return;
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const std::size_t mid = begin + (end - begin) / 2;
    auto key = [&](std::size_t s) { return segments_[s].a[axis] + segments_[s].b[axis]; };
    std::nth_element(order_.begin() + static_cast<std::ptrdiff_t>(begin), order_.begin() + static_cast<std::ptrdiff_t>(mid),
                     order_.begin() + static_cast<std::ptrdiff_t>(end), [&](std::size_t x, std::size_t y) {
                       const double kx = key(x), ky = key(y);
                       return kx < ky || (kx == ky && x < y);
                     });
    const std::size_t left = nodes_.size();
    nodes_.resize(left + 2);
    nodes_[id].first = left;
    nodes_[id].count = 0;
    build(left, begin, mid);
    build(left + 1, mid, end);
  }

  const std::vector<AxisSegment>& segments_;
  std::vector<std::size_t> order_;
  std::vector<Node> nodes_;
};

Vec centroid(const core::TetMesh& m, std::size_t t) {
  Vec c = Vec::Zero();
  for (int n : m.tets[t]) c += m.positions[static_cast<std::size_t>(n)];
  return c / 4.0;
}

}  // namespace

AxisSegment axis_segment(const Vec& a, const Vec& b, double radius_a, double radius_b) {
  const Vec d = b - a;
  return {a, b, radius_a, radius_b, d.norm() > 0 ? Vec(d.normalized()) : Vec::UnitZ()};
}

std::vector<AxisSegment> axis_chain(const std::vector<Vec>& line, const std::vector<double>& radius) {
  std::vector<Vec> p;
  std::vector<double> r;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const double ri = i < radius.size() ? radius[i] : 0.0;
    if (!p.empty() && (line[i] - p.back()).norm() <= tolerance::kRounding * (1.0 + line[i].norm())) {
      r.back() = ri;
      continue;
    }
    p.push_back(line[i]);
    r.push_back(ri);
  }
  std::vector<AxisSegment> out;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) out.push_back(axis_segment(p[i], p[i + 1], r[i], r[i + 1]));
  return out;
}

std::vector<AxisSegment> piece_axis(const PieceInfo& piece) {
  if (!piece.axis.empty()) return piece.axis;
  std::vector<double> radius = piece.centre_radius;
  if (radius.size() != piece.centre_line.size()) radius.assign(piece.centre_line.size(), piece.radius);
  return axis_chain(piece.centre_line, radius);
}

Vec fibre_at(const std::vector<AxisSegment>& axis, const Vec& q, const Vec& fallback, double fallback_radius,
             const FibreOptions& o) {
  const Vec fb = fallback.norm() > 0 ? Vec(fallback.normalized()) : Vec::UnitZ();
  if (axis.empty()) return fb;
  // The nearest candidate first (its distance and local radius set the blend's scale).
  double e_min = std::numeric_limits<double>::infinity();
  std::size_t nearest = 0;
  double r = 0.0;
  for (std::size_t k = 0; k < axis.size(); ++k) {
    const SegmentPoint sp = on_segment(axis[k], q);
    if (sp.effective() < e_min) {
      e_min = sp.effective();
      nearest = k;
      r = sp.radius;
    }
  }
  if (!(r > 0)) r = fallback_radius;
  const double width = o.blend * r;
  if (!(width > 0) || !std::isfinite(e_min)) return axis[nearest].direction;
  Vec sum = Vec::Zero();
  for (const AxisSegment& s : axis) {
    const double x = (on_segment(s, q).effective() - e_min) / width;
    if (x >= 1.0) continue;
    sum += (1.0 - x * x * (3.0 - 2.0 * x)) * s.direction;  // 1 at the nearest, 0 a band's width beyond
  }
  const double n = sum.norm();
  return n > tolerance::kOnGeometry ? Vec(sum / n) : axis[nearest].direction;
}

std::vector<Vec> fibre_field(const core::TetMesh& mesh, const std::vector<PieceInfo>& pieces, const FibreOptions& o) {
  std::vector<std::vector<AxisSegment>> axes(pieces.size());
  for (std::size_t i = 0; i < pieces.size(); ++i) axes[i] = piece_axis(pieces[i]);
  std::vector<SegmentTree> trees;
  trees.reserve(pieces.size());
  for (const auto& a : axes) trees.emplace_back(a);
  std::vector<Vec> out(mesh.tets.size(), Vec::UnitZ());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.tets.size(), 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<std::pair<std::size_t, double>> buffer;
    for (std::size_t t = range.begin(); t < range.end(); ++t) {
      const auto i = static_cast<std::size_t>(mesh.tet_tags[t]);
      const PieceInfo& p = pieces.at(i);
      out[t] = trees[i].fibre(centroid(mesh, t), p.fibre, p.radius, o, buffer);
    }
  });
  return out;
}

Vec nearest_axis_point(const std::vector<AxisSegment>& axis, const Vec& q) {
  SegmentPoint best;
  best.point = q;
  for (const AxisSegment& s : axis) {
    const SegmentPoint sp = on_segment(s, q);
    if (sp.distance < best.distance) best = sp;
  }
  return best.point;
}

FibreAgreement fibre_agreement(const core::TetMesh& mesh, const std::vector<Vec>& fibre,
                               const std::vector<PieceInfo>& pieces, const std::vector<AxisSegment>& skeleton) {
  FibreAgreement out;
  if (fibre.size() != mesh.tets.size() || skeleton.empty()) return out;
  const SegmentTree tree(skeleton);
  const double deg = 3.14159265358979323846 / 180.0;
  const double cos15 = std::cos(15.0 * deg), cos30 = std::cos(30.0 * deg);
  // Per element: 0 beyond 30 degrees, 1 within 30, 2 within 15.
  std::vector<unsigned char> grade(mesh.tets.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.tets.size(), 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t t = range.begin(); t < range.end(); ++t) {
      const double fl = fibre[t].norm();
      if (!(fl > 0)) continue;
      const double c = tree.best_alignment(centroid(mesh, t), fibre[t] / fl);
      grade[t] = c >= cos15 ? 2 : c >= cos30 ? 1 : 0;
    }
  });
  // Sums in element order: the same figures on any thread count.
  std::array<std::array<double, 3>, 3> sums{};  // kind -> volume, within 30, within 15
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    const auto kind = static_cast<std::size_t>(pieces.at(static_cast<std::size_t>(mesh.tet_tags[t])).kind);
    const double v = core::tet_volume(mesh, t);
    sums[kind][0] += v;
    if (grade[t] >= 1) sums[kind][1] += v;
    if (grade[t] >= 2) sums[kind][2] += v;
  }
  std::array<double, 3> total{};
  for (std::size_t k = 0; k < 3; ++k) {
    FibreAgreement::Share& s = out.kind[k];
    s.volume = sums[k][0];
    if (s.volume > 0) {
      s.within_30deg = sums[k][1] / s.volume;
      s.within_15deg = sums[k][2] / s.volume;
    }
    for (std::size_t j = 0; j < 3; ++j) total[j] += sums[k][j];
  }
  out.all.volume = total[0];
  if (total[0] > 0) {
    out.all.within_30deg = total[1] / total[0];
    out.all.within_15deg = total[2] / total[0];
  }
  return out;
}

}  // namespace arbormesh::volume
