#include "skin_complex.h"

#include "arbormesh/core/log.h"
#include "arbormesh/joints/skin_joint.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <Eigen/Dense>
#include <string>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include "arbormesh/core/tolerance.h"

namespace arbormesh::joints::detail {

namespace tolerance = core::tolerance;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<int, Kernel, CGAL::Regular_triangulation_vertex_base_3<Kernel>>;
using CellBase = CGAL::Regular_triangulation_cell_base_3<Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Regular = CGAL::Regular_triangulation_3<Kernel, Tds>;
using WeightedPoint = Kernel::Weighted_point_3;
using BarePoint = Kernel::Point_3;

/// One simplex of the regular triangulation, with what its mixed cell needs.
struct Simplex {
  int dimension = 0;
  std::array<int, 4> vertices{};   ///< dense vertex ids, the first dimension + 1 used
  Eigen::Vector3d z = Eigen::Vector3d::Zero();  ///< orthocentre
  double power = 0.0;        ///< of z to the simplex's vertices (squared orthoradius)
  bool inside = false;       ///< z in the relative interior of the simplex
  bool hull = false;         ///< on the convex hull: the dual Voronoi face is unbounded
  int quadric = -1;
  int anchor_del = -1;       ///< the face whose orthocentre is the point of the simplex nearest z
  int anchor_vor = -1;       ///< the coface whose orthocentre is the point of the dual nearest z
  std::vector<int> cells;    ///< incident cells (indices into the cell list)
};

/// The simplices of one cell of the regular triangulation, by local vertex index.
struct CellSimplices {
  std::array<int, 4> vertex{};
  std::array<std::array<int, 4>, 4> edge{};  ///< symmetric; the diagonal unused
  std::array<int, 4> facet{};                ///< facet opposite local vertex i
  int cell = -1;
  /// The face on the local vertices of bit mask m (1..15).
  int face(int m) const {
    switch (__builtin_popcount(static_cast<unsigned>(m))) {
      case 1: return vertex[static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(m)))];
      case 2: {
        const int i = __builtin_ctz(static_cast<unsigned>(m));
        const int j = __builtin_ctz(static_cast<unsigned>(m & (m - 1)));
        return edge[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      }
      case 3: return facet[static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(~m & 15)))];
      default: return cell;
    }
  }
  /// The local bit mask of a face of this cell.
  template <class S>
  int mask_of(const S& x) const {
    int m = 0;
    for (int i = 0; i <= x.dimension; ++i)
      for (int k = 0; k < 4; ++k)
        if (vertex[static_cast<std::size_t>(k)] == x.vertices[static_cast<std::size_t>(i)]) m |= 1 << k;
    return m;
  }
};

/// Index of each key (the simplices' and cut points' keys below): open addressing with linear
/// probing in a power-of-two table (std::unordered_map cost about a quarter of building the complex:
/// a division by a prime and a node to chase for every lookup).
class KeyIndex {
 public:
  explicit KeyIndex(std::size_t expected = 16) { rehash(expected); }
  /// The index stored for key, inserting `value` first when there is none; .second says
  /// whether it was inserted.
  std::pair<int, bool> try_emplace(std::uint64_t key, int value) {
    std::size_t i = slot(key);
    while (keys_[i] != kEmpty) {
      if (keys_[i] == key) return {values_[i], false};
      i = (i + 1) & mask_;
    }
    keys_[i] = key;
    values_[i] = value;
    if (2 * ++size_ > keys_.size()) rehash(2 * size_);
    return {value, true};
  }
  /// The index stored for key, -1 when there is none.
  int find(std::uint64_t key) const {
    for (std::size_t i = slot(key); keys_[i] != kEmpty; i = (i + 1) & mask_)
      if (keys_[i] == key) return values_[i];
    return -1;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);  // no key has all 64 bits set
  std::size_t slot(std::uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_) & mask_;
  }
  void rehash(std::size_t expected) {
    std::size_t capacity = 16;
    int bits = 4;
    while (capacity < 2 * expected) capacity *= 2, ++bits;
    std::vector<std::uint64_t> keys(capacity, kEmpty);
    std::vector<int> values(capacity);
    keys.swap(keys_);
    values.swap(values_);
    mask_ = capacity - 1;
    shift_ = 64 - bits;
    size_ = 0;
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != kEmpty) try_emplace(keys[i], values[i]);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<int> values_;
  std::size_t mask_ = 0;
  int shift_ = 60;
  std::size_t size_ = 0;
};

std::uint64_t pair_key(std::uint64_t a, std::uint64_t b) { return a < b ? (a << 32) | b : (b << 32) | a; }

std::uint64_t triple_key(int a, int b, int c) {
  std::array<std::uint64_t, 3> k{static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(b),
                                 static_cast<std::uint64_t>(c)};
  std::sort(k.begin(), k.end());
  return (k[0] << 42) | (k[1] << 21) | k[2];
}

int parity(const std::array<int, 4>& p) {
  int inversions = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) inversions += p[static_cast<std::size_t>(i)] > p[static_cast<std::size_t>(j)];
  return inversions & 1;
}

/// The orthocentre of the simplex with centres `centre` and (grown) weights `weight`: the point
/// of its affine hull with equal power to all its vertices; `projector` (when given) gets the
/// orthogonal projector onto the simplex's directions.
Eigen::Vector3d orthocentre(const std::vector<Eigen::Vector3d>& centre, const std::vector<double>& weight,
                            const Simplex& simplex, Eigen::Matrix3d* projector, bool* inside = nullptr) {
  const int k = simplex.dimension;
  const Eigen::Vector3d& p0 = centre[static_cast<std::size_t>(simplex.vertices[0])];
  const double w0 = weight[static_cast<std::size_t>(simplex.vertices[0])];
  if (projector) projector->setZero();
  if (inside) *inside = true;
  if (k == 0) return p0;
  Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 3, 3> d(k, 3);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> b(k);
  for (int i = 1; i <= k; ++i) {
    const std::size_t v = static_cast<std::size_t>(simplex.vertices[static_cast<std::size_t>(i)]);
    const Eigen::Vector3d e = centre[v] - p0;
    d.row(i - 1) = e.transpose();
    b(i - 1) = 0.5 * (e.squaredNorm() - weight[v] + w0);
  }
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3> gram_inverse = (d * d.transpose()).inverse();
  if (projector) *projector = d.transpose() * gram_inverse * d;
  const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> lambda = gram_inverse * b;
  if (inside) *inside = lambda.minCoeff() > 0.0 && lambda.sum() < 1.0;
  return p0 + d.transpose() * lambda;
}

/// The quadric of the mixed cell of `simplex`: with z its orthocentre, psi the power of z to its
/// vertices and P the projector onto its directions,
/// f(x) = (x - z)^T ((1 - s) I - P) (x - z) + s (1 - s) psi.
Quadric mixed_cell_quadric(const std::vector<Eigen::Vector3d>& centre, const std::vector<double>& weight,
                           const Simplex& simplex, double s) {
  Eigen::Matrix3d projector;
  const Eigen::Vector3d z = orthocentre(centre, weight, simplex, &projector);
  const std::size_t v0 = static_cast<std::size_t>(simplex.vertices[0]);
  const double psi = (z - centre[v0]).squaredNorm() - weight[v0];
  const Eigen::Matrix3d a = (1.0 - s) * Eigen::Matrix3d::Identity() - projector;
  Quadric q;
  q.m = a + a.transpose();
  q.g0 = -2.0 * (a * z);
  q.f0 = z.dot(a * z) + s * (1.0 - s) * psi;
  return q;
}

/// The staircase triangulations of the product of a Delaunay chain of length a + 1 and a
/// Voronoi chain of length 4 - a: three steps, a of them along the Delaunay chain (bit set).
constexpr int kPathCount[4] = {1, 3, 3, 1};
constexpr int kPaths[4][3] = {{0b000}, {0b001, 0b010, 0b100}, {0b011, 0b101, 0b110}, {0b111}};

/// Root of the quadric along the segment u -> v, where it changes sign; falls back to the
/// linear interpolation of the end values when rounding hides the change.
Eigen::Vector3d segment_root(const Eigen::Vector3d& u, const Eigen::Vector3d& v, double fu, double fv, const Quadric& q) {
  const Eigen::Vector3d d = v - u;
  const double c0 = q.value(u);
  const double c1 = q.gradient(u).dot(d);
  const double c2 = 0.5 * d.dot(q.m * d);
  const double f1 = c0 + c1 + c2;
  double t = fu / (fu - fv);
  if ((c0 < 0.0) != (f1 < 0.0)) {
    const double disc = c1 * c1 - 4.0 * c2 * c0;
    double best = -1.0;
    if (std::abs(c2) <= 1e-14 * (std::abs(c1) + std::abs(c0))) {
      if (c1 != 0.0) best = -c0 / c1;
    } else if (disc >= 0.0) {
      const double h = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
      const double r0 = h / c2;
      const double r1 = h != 0.0 ? c0 / h : r0;
      const bool in0 = r0 >= -tolerance::kOnGeometry && r0 <= 1.0 + tolerance::kOnGeometry;
      const bool in1 = r1 >= -tolerance::kOnGeometry && r1 <= 1.0 + tolerance::kOnGeometry;
      if (in0 && in1) best = std::abs(r0 - t) < std::abs(r1 - t) ? r0 : r1;
      else if (in0) best = r0;
      else if (in1) best = r1;
    }
    if (best >= -tolerance::kOnGeometry && best <= 1.0 + tolerance::kOnGeometry) t = best;
  }
  t = std::clamp(t, 0.0, 1.0);
  return u + t * d;
}


/// The regular triangulation of the balls and a bounding octahedron of negative weight, so that
/// every simplex of the balls has a bounded dual and the skin lies inside the complex. `points`
/// gets the weighted points, infos = their index.
void triangulate_balls(const std::vector<GrownBall>& balls, double s, std::vector<std::pair<WeightedPoint, int>>& points,
                       Regular& regular) {
  points.reserve(balls.size() + 6);
  Eigen::Vector3d low = balls.front().centre, high = low;
  double max_weight = 0.0;
  for (std::size_t i = 0; i < balls.size(); ++i) {
    const GrownBall& b = balls[i];
    low = low.cwiseMin(b.centre);
    high = high.cwiseMax(b.centre);
    max_weight = std::max(max_weight, b.weight);
    points.emplace_back(WeightedPoint(BarePoint(b.centre.x(), b.centre.y(), b.centre.z()), b.weight),
                        static_cast<int>(i));
  }
  const Eigen::Vector3d mid = 0.5 * (low + high);
  const Eigen::Vector3d extent = high - low;
  const double dr = (extent.sum() + std::sqrt(max_weight) + 1e-3) / s;
  for (int axis = 0; axis < 3; ++axis)
    for (const double sign : {1.0, -1.0}) {
      Eigen::Vector3d c = mid;
      c[axis] += sign * dr;
      points.emplace_back(WeightedPoint(BarePoint(c.x(), c.y(), c.z()), -1.0), static_cast<int>(points.size()));
    }
  regular.insert(points.begin(), points.end());
}

std::string mib(double bytes) { return std::to_string(static_cast<long long>(std::ceil(bytes / (1024.0 * 1024.0)))); }

[[noreturn]] void throw_past_memory(double bytes, double max_bytes, std::size_t regular_cells, const char* when) {
  throw JointWorkLimitError("its skin's mixed complex " + std::string(when) + " " + mib(bytes) + " MiB (" +
                            std::to_string(regular_cells) + " cells of the balls' regular triangulation; limit " +
                            mib(max_bytes) + " MiB)");
}

/// The simplices of the regular triangulation with what their mixed cells need.
struct RegularComplex {
  std::vector<Eigen::Vector3d> centre;  ///< per dense vertex id
  std::vector<double> weight;
  /// Vertices first (simplex id = vertex id), then edges, facets and cells in cell order.
  std::vector<Simplex> simplices;
  std::vector<CellSimplices> cells;
};

/// The triangulated mixed complex while it is built: its corners and its cells.
struct Staircase {
  std::vector<Eigen::Vector3d> position;  ///< corners
  std::vector<double> value;              ///< the skin function at each corner (its cell's quadric)
  std::vector<std::array<int, 4>> tets;   ///< positively oriented
  std::vector<int> tet_quadric;
};

/// The simplices of `regular` with dense vertex ids, their orthocentres and incident cells, and
/// which lie on the hull. @return false when the triangulation is out of range or inconsistent
bool collect_simplices(const Regular& regular, const std::vector<std::pair<WeightedPoint, int>>& points,
                       RegularComplex& rc) {
  std::vector<Eigen::Vector3d>& centre = rc.centre;
  std::vector<double>& weight = rc.weight;
  std::vector<Simplex>& simplices = rc.simplices;
  std::vector<CellSimplices>& cells = rc.cells;
  // Dense vertex ids in input order (hidden balls have none).
  std::vector<int> vertex_id(points.size(), -1);
  for (auto v = regular.finite_vertices_begin(); v != regular.finite_vertices_end(); ++v)
    vertex_id[static_cast<std::size_t>(v->info())] = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (vertex_id[i] < 0) continue;
    vertex_id[i] = static_cast<int>(centre.size());
    const BarePoint& p = points[i].first.point();
    centre.emplace_back(p.x(), p.y(), p.z());
    weight.push_back(points[i].first.weight());
  }
  const int num_vertices = static_cast<int>(centre.size());
  if (num_vertices >= (1 << 21)) return false;

  // --- the simplices: vertices first (simplex id = vertex id), then edges, facets and cells in
  // the order the cells come, each with its orthocentre and incident cells
  simplices.assign(static_cast<std::size_t>(num_vertices), Simplex());
  for (int i = 0; i < num_vertices; ++i) simplices[static_cast<std::size_t>(i)].vertices[0] = i;
  KeyIndex edge_index(4 * regular.number_of_finite_cells()), facet_index(4 * regular.number_of_finite_cells());
  auto id_of = [&](Regular::Vertex_handle v) { return vertex_id[static_cast<std::size_t>(v->info())]; };
  auto add_simplex = [&](int dimension, const std::array<int, 4>& vertices) {
    Simplex x;
    x.dimension = dimension;
    x.vertices = vertices;
    simplices.push_back(std::move(x));
    return static_cast<int>(simplices.size()) - 1;
  };
  auto edge_of = [&](int a, int b) {
    const auto [index, added] = edge_index.try_emplace(pair_key(static_cast<std::uint64_t>(a), static_cast<std::uint64_t>(b)),
                                                       static_cast<int>(simplices.size()));
    if (added) add_simplex(1, {a, b, 0, 0});
    return index;
  };
  auto facet_of = [&](int a, int b, int c) {
    const auto [index, added] = facet_index.try_emplace(triple_key(a, b, c), static_cast<int>(simplices.size()));
    if (added) add_simplex(2, {a, b, c, 0});
    return index;
  };
  cells.reserve(regular.number_of_finite_cells());
  for (auto c = regular.finite_cells_begin(); c != regular.finite_cells_end(); ++c) {
    CellSimplices cs;
    for (int i = 0; i < 4; ++i) cs.vertex[static_cast<std::size_t>(i)] = id_of(c->vertex(i));
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const int e = edge_of(cs.vertex[static_cast<std::size_t>(i)], cs.vertex[static_cast<std::size_t>(j)]);
        cs.edge[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = e;
        cs.edge[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] = e;
      }
    for (int i = 0; i < 4; ++i)
      cs.facet[static_cast<std::size_t>(i)] = facet_of(cs.vertex[static_cast<std::size_t>((i + 1) & 3)],
                                                       cs.vertex[static_cast<std::size_t>((i + 2) & 3)],
                                                       cs.vertex[static_cast<std::size_t>((i + 3) & 3)]);
    cs.cell = add_simplex(3, cs.vertex);
    const int index = static_cast<int>(cells.size());
    for (int m = 1; m < 16; ++m) simplices[static_cast<std::size_t>(cs.face(m))].cells.push_back(index);
    cells.push_back(cs);
  }
  for (Simplex& x : simplices) {
    x.z = orthocentre(centre, weight, x, nullptr, &x.inside);
    const std::size_t v0 = static_cast<std::size_t>(x.vertices[0]);
    x.power = (x.z - centre[v0]).squaredNorm() - weight[v0];
  }
  // The finite facet of each infinite cell lies on the hull, with its edges and vertices.
  for (auto c = regular.all_cells_begin(); c != regular.all_cells_end(); ++c) {
    if (!regular.is_infinite(c)) continue;
    const int inf = c->index(regular.infinite_vertex());
    std::array<int, 3> v{};
    for (int k = 1; k <= 3; ++k) v[static_cast<std::size_t>(k - 1)] = id_of(c->vertex((inf + k) & 3));
    for (int k = 0; k < 3; ++k) {
      simplices[static_cast<std::size_t>(v[static_cast<std::size_t>(k)])].hull = true;
      const int e = edge_index.find(pair_key(static_cast<std::uint64_t>(v[static_cast<std::size_t>(k)]),
                                             static_cast<std::uint64_t>(v[static_cast<std::size_t>((k + 1) % 3)])));
      if (e < 0) return false;
      simplices[static_cast<std::size_t>(e)].hull = true;
    }
    const int f = facet_index.find(triple_key(v[0], v[1], v[2]));
    if (f < 0) return false;
    simplices[static_cast<std::size_t>(f)].hull = true;
  }
  return true;
}

/// The anchors of every simplex: its Delaunay and its Voronoi one.
void find_anchors(RegularComplex& rc) {
  std::vector<Simplex>& simplices = rc.simplices;
  const std::vector<CellSimplices>& cells = rc.cells;
  const std::vector<Eigen::Vector3d>& centre = rc.centre;
  const std::vector<double>& weight = rc.weight;
  // --- anchors (as CGAL's Compute_anchor_3 finds them with exact arithmetic): the
  // point of a Delaunay simplex nearest its orthocentre is the orthocentre of the face holding
  // it; the point of a bounded Voronoi face nearest its orthocentre is the orthocentre of the
  // coface whose dual holds it. The mixed complex is subdivided at these points, so each mixed
  // cell's quadric is centred where its cells meet (a vertex's cell is coned from the ball's
  // centre), and faces whose nearest point lies on their boundary collapse.
  auto nearer = [&](int candidate, int best, const Eigen::Vector3d& z) {
    if (best < 0) return true;
    const double dc = (simplices[static_cast<std::size_t>(candidate)].z - z).squaredNorm();
    const double db = (simplices[static_cast<std::size_t>(best)].z - z).squaredNorm();
    return dc < db || (dc == db && candidate < best);
  };
  // Whether the orthocentre of x lies inside its (bounded) dual face: no vertex of an incident
  // cell outside x has a smaller power to it.
  std::vector<signed char> dual_inside(simplices.size(), -1);
  auto inside_dual = [&](int id) {
    signed char& known = dual_inside[static_cast<std::size_t>(id)];
    if (known >= 0) return known == 1;
    const Simplex& x = simplices[static_cast<std::size_t>(id)];
    bool in = true;
    for (const int c : x.cells) {
      for (const int v : cells[static_cast<std::size_t>(c)].vertex) {
        if (std::find(x.vertices.begin(), x.vertices.begin() + x.dimension + 1, v) != x.vertices.begin() + x.dimension + 1)
          continue;
        const double power = (x.z - centre[static_cast<std::size_t>(v)]).squaredNorm() - weight[static_cast<std::size_t>(v)];
        if (!(power > x.power)) in = false;
      }
      if (!in) break;
    }
    known = in ? 1 : 0;
    return in;
  };
  for (const CellSimplices& cs : cells) {
    for (int m = 1; m < 16; ++m) {
      Simplex& x = simplices[static_cast<std::size_t>(cs.face(m))];
      if (x.anchor_del < 0) {
        int best = -1;
        for (int sub = m; sub > 0; sub = (sub - 1) & m) {
          const int f = cs.face(sub);
          if (simplices[static_cast<std::size_t>(f)].inside && nearer(f, best, x.z)) best = f;
        }
        x.anchor_del = best;
      }
    }
  }
  for (std::size_t id = 0; id < simplices.size(); ++id) {
    Simplex& x = simplices[id];
    if (x.hull) continue;
    int best = -1;
    for (const int c : x.cells) {
      const CellSimplices& cs = cells[static_cast<std::size_t>(c)];
      const int m = cs.mask_of(x);
      for (int sup = m; sup < 16; sup = (sup + 1) | m) {
        const int f = cs.face(sup);
        if (inside_dual(f) && nearer(f, best, x.z)) best = f;
      }
    }
    x.anchor_vor = best;
  }
}

/// The staircase cells of every mixed cell, with one quadric per mixed cell appended to
/// `quadrics`. @return false when rounding broke a cell's orientation, or no cell is left
/// @throws JointWorkLimitError past max_cells cells
bool build_staircase(RegularComplex& rc, double s, std::size_t max_cells, double max_bytes, std::size_t regular_cells,
                     std::vector<Quadric>& quadrics, Staircase& st) {
  std::vector<Simplex>& simplices = rc.simplices;
  const std::vector<CellSimplices>& cells = rc.cells;
  const std::vector<Eigen::Vector3d>& centre = rc.centre;
  const std::vector<double>& weight = rc.weight;
  std::vector<Eigen::Vector3d>& tmc_position = st.position;
  std::vector<double>& tmc_value = st.value;
  std::vector<std::array<int, 4>>& tets = st.tets;
  std::vector<int>& tet_quadric = st.tet_quadric;
  // --- the triangulated mixed complex: per flag of simplices (vertex, edge, facet, cell) and
  // per simplex X of it, the staircase triangulation of (1 - s) (Delaunay chain up to X) +
  // s (Voronoi chain from X), at the anchors; cells whose vertices collapse are left out
  KeyIndex tmc_index(cells.size() * 8);
  tets.reserve(cells.size() * 100);
  tet_quadric.reserve(cells.size() * 100);
  quadrics.clear();
  auto tmc_vertex = [&](int del, int vor) {
    const int a = simplices[static_cast<std::size_t>(del)].anchor_del;
    const int b = simplices[static_cast<std::size_t>(vor)].anchor_vor;
    const auto [index, added] = tmc_index.try_emplace((static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b),
                                                      static_cast<int>(tmc_position.size()));
    if (added) {
      tmc_position.push_back((1.0 - s) * simplices[static_cast<std::size_t>(a)].z + s * simplices[static_cast<std::size_t>(b)].z);
      tmc_value.push_back(std::numeric_limits<double>::quiet_NaN());
    }
    return index;
  };
  std::array<int, 4> perm{0, 1, 2, 3};
  for (const CellSimplices& cs : cells) {
    std::sort(perm.begin(), perm.end());
    do {
      const std::array<int, 4> chain{cs.vertex[static_cast<std::size_t>(perm[0])],
                                     cs.edge[static_cast<std::size_t>(perm[0])][static_cast<std::size_t>(perm[1])],
                                     cs.facet[static_cast<std::size_t>(perm[3])], cs.cell};
      const bool odd = parity(perm) != 0;
      for (int a = 0; a < 4; ++a) {
        Simplex& sigma = simplices[static_cast<std::size_t>(chain[static_cast<std::size_t>(a)])];
        if (sigma.hull) continue;
        for (int p = 0; p < kPathCount[a]; ++p) {
          std::array<int, 4> t{};
          int i = 0, j = a;
          t[0] = tmc_vertex(chain[0], chain[static_cast<std::size_t>(a)]);
          for (int step = 0; step < 3; ++step) {
            if ((kPaths[a][p] >> step) & 1) ++i; else ++j;
            t[static_cast<std::size_t>(step + 1)] =
                tmc_vertex(chain[static_cast<std::size_t>(i)], chain[static_cast<std::size_t>(j)]);
          }
          if (t[0] == t[1] || t[1] == t[2] || t[2] == t[3] || t[0] == t[2] || t[0] == t[3] || t[1] == t[3]) continue;
          // The staircase cell's orientation follows the flag's parity, reversed on the two
          // zigzag paths (checked against the geometry in SkinComplex tests).
          const bool zigzag = kPaths[a][p] == 0b010 || kPaths[a][p] == 0b101;
          if (odd != zigzag) std::swap(t[2], t[3]);
          if (sigma.quadric < 0) {
            sigma.quadric = static_cast<int>(quadrics.size());
            quadrics.push_back(mixed_cell_quadric(centre, weight, sigma, s));
          }
          const Quadric& q = quadrics[static_cast<std::size_t>(sigma.quadric)];
          for (const int v : t)
            if (std::isnan(tmc_value[static_cast<std::size_t>(v)]))
              tmc_value[static_cast<std::size_t>(v)] = q.value(tmc_position[static_cast<std::size_t>(v)]);
          // Near-degenerate layouts (centres nearly coplanar, nearly cospherical) can put an
          // anchor on the wrong side of a face by rounding; such a complex is not used.
          const Eigen::Vector3d& x0 = tmc_position[static_cast<std::size_t>(t[0])];
          if (!((tmc_position[static_cast<std::size_t>(t[1])] - x0)
                    .dot((tmc_position[static_cast<std::size_t>(t[2])] - x0).cross(tmc_position[static_cast<std::size_t>(t[3])] - x0)) > 0.0)) {
            return false;
          }
          tets.push_back(t);
          tet_quadric.push_back(sigma.quadric);
          if (tets.size() > max_cells)
            throw_past_memory(static_cast<double>(tets.size()) * kComplexBytesPerCell, max_bytes, regular_cells,
                              "reached");
        }
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
  }
  return !tets.empty();
}

/// The complex of the staircase cells: their corners, neighbours and quadrics (tet_quadric is
/// moved into it). @return false when a face lies in more than two cells
bool fill_complex(Staircase& st, MixedComplex& complex) {
  const std::vector<Eigen::Vector3d>& tmc_position = st.position;
  const std::vector<std::array<int, 4>>& tets = st.tets;
  std::vector<int>& tet_quadric = st.tet_quadric;
  // --- neighbours across faces: the faces bucketed by their smallest vertex (a counting
  // sort), each bucket sorted on its own; a face in two cells joins them, one in three breaks
  // the complex
  const std::size_t nt = tets.size();
  const std::size_t num_tmc = tmc_position.size();
  std::vector<std::size_t> start(num_tmc + 1, 0);
  auto face_of = [&](std::size_t t, int k) {
    std::array<int, 3> f{tets[t][static_cast<std::size_t>((k + 1) & 3)], tets[t][static_cast<std::size_t>((k + 2) & 3)],
                         tets[t][static_cast<std::size_t>((k + 3) & 3)]};
    std::sort(f.begin(), f.end());
    return f;
  };
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k) ++start[static_cast<std::size_t>(face_of(t, k)[0]) + 1];
  for (std::size_t v = 0; v < num_tmc; ++v) start[v + 1] += start[v];
  // Per face slot (4 cell + local face): the face's two larger vertices, then the slot.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> faces(4 * nt);
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 4; ++k) {
        const std::array<int, 3> f = face_of(t, k);
        faces[fill[static_cast<std::size_t>(f[0])]++] = {pair_key(static_cast<std::uint64_t>(f[1]), static_cast<std::uint64_t>(f[2])),
                                                        static_cast<std::uint32_t>(4 * t + static_cast<std::size_t>(k))};
      }
  }
  complex.neighbours.assign(nt, {-1, -1, -1, -1});
  for (std::size_t v = 0; v < num_tmc; ++v) {
    const auto first = faces.begin() + static_cast<std::ptrdiff_t>(start[v]);
    const auto last = faces.begin() + static_cast<std::ptrdiff_t>(start[v + 1]);
    std::sort(first, last);
    for (auto i = first; i != last;) {
      auto j = i + 1;
      while (j != last && j->first == i->first) ++j;
      if (j - i > 2) return false;
      if (j - i == 2) {
        const std::uint32_t a = i->second, b = (i + 1)->second;
        complex.neighbours[a / 4][a % 4] = static_cast<int>(b / 4);
        complex.neighbours[b / 4][b % 4] = static_cast<int>(a / 4);
      }
      i = j;
    }
  }
  faces.clear();
  faces.shrink_to_fit();
  complex.cells.resize(nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 4; ++k)
      complex.cells[t][static_cast<std::size_t>(k)] = tmc_position[static_cast<std::size_t>(tets[t][static_cast<std::size_t>(k)])];
  complex.quadric = std::move(tet_quadric);
  return true;
}

/// The skin's triangles, cut out of the staircase cells by the sign of the skin function at
/// their corners. @return false when nothing or something non-finite came out
bool march_tetrahedra(const Staircase& st, SkinComplexMesh& out) {
  const std::vector<Eigen::Vector3d>& tmc_position = st.position;
  const std::vector<double>& tmc_value = st.value;
  const std::vector<std::array<int, 4>>& tets = st.tets;
  const std::vector<Quadric>& quadrics = out.complex.quadrics;
  const MixedComplex& complex = out.complex;
  const std::size_t nt = tets.size();
  // --- marching tetrahedra: the surface crosses each cell edge whose ends differ in sign
  core::SurfaceMesh& mesh = out.mesh;
  mesh = core::SurfaceMesh();
  out.face_cell.clear();
  KeyIndex crossing(nt / 8);
  auto edge_point = [&](int u, int v, const Quadric& q) {
    const auto [index, added] = crossing.try_emplace(pair_key(static_cast<std::uint64_t>(u), static_cast<std::uint64_t>(v)),
                                                     static_cast<int>(mesh.positions.size()));
    if (added) {
      const int a = std::min(u, v), b = std::max(u, v);
      mesh.positions.push_back(segment_root(tmc_position[static_cast<std::size_t>(a)], tmc_position[static_cast<std::size_t>(b)],
                                            tmc_value[static_cast<std::size_t>(a)], tmc_value[static_cast<std::size_t>(b)], q));
    }
    return index;
  };
  // (a, b, c, d) an even permutation of (0, 1, 2, 3), for each a.
  static constexpr int kEven[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (std::size_t t = 0; t < nt; ++t) {
    const std::array<int, 4>& v = tets[t];
    int mask = 0;
    for (int k = 0; k < 4; ++k)
      if (tmc_value[static_cast<std::size_t>(v[static_cast<std::size_t>(k)])] < 0.0) mask |= 1 << k;
    if (mask == 0 || mask == 15) continue;
    const Quadric& q = quadrics[static_cast<std::size_t>(complex.quadric[t])];
    auto e = [&](int i, int j) { return edge_point(v[static_cast<std::size_t>(i)], v[static_cast<std::size_t>(j)], q); };
    const int inside = __builtin_popcount(static_cast<unsigned>(mask));
    if (inside == 1 || inside == 3) {
      const int a = __builtin_ctz(static_cast<unsigned>(inside == 1 ? mask : (~mask & 15)));
      const int b = kEven[a][0], c = kEven[a][1], d = kEven[a][2];
      if (inside == 1) mesh.triangles.push_back({e(a, b), e(a, c), e(a, d)});
      else mesh.triangles.push_back({e(a, b), e(a, d), e(a, c)});
      out.face_cell.push_back(static_cast<int>(t));
    } else {
      std::array<int, 4> order{};
      int n = 0;
      for (int k = 0; k < 4; ++k)
        if (mask & (1 << k)) order[static_cast<std::size_t>(n++)] = k;
      for (int k = 0; k < 4; ++k)
        if (!(mask & (1 << k))) order[static_cast<std::size_t>(n++)] = k;
      if (parity(order)) std::swap(order[2], order[3]);
      const int a = order[0], b = order[1], c = order[2], d = order[3];
      const int ac = e(a, c), ad = e(a, d), bd = e(b, d), bc = e(b, c);
      mesh.triangles.push_back({ac, ad, bd});
      mesh.triangles.push_back({ac, bd, bc});
      out.face_cell.push_back(static_cast<int>(t));
      out.face_cell.push_back(static_cast<int>(t));
    }
  }
  if (mesh.triangles.empty()) return false;
  for (const Eigen::Vector3d& x : mesh.positions)
    if (!x.allFinite()) return false;
  return true;
}

/// Whether every edge of `mesh` lies in exactly two faces, once each way.
bool closed_and_oriented(const core::SurfaceMesh& mesh) {
  // --- closed and consistently oriented: every edge in exactly two faces, once each way (the
  // directed edges bucketed by their first vertex; a bucket holds a vertex's few out-edges)
  const std::size_t nv = mesh.positions.size();
  std::vector<std::size_t> first_out(nv + 1, 0);
  for (const auto& f : mesh.triangles)
    for (const int a : f) ++first_out[static_cast<std::size_t>(a) + 1];
  for (std::size_t v = 0; v < nv; ++v) first_out[v + 1] += first_out[v];
  std::vector<int> out_to(first_out[nv]);
  {
    std::vector<std::size_t> fill(first_out.begin(), first_out.end() - 1);
    for (const auto& f : mesh.triangles)
      for (std::size_t k = 0; k < 3; ++k) out_to[fill[static_cast<std::size_t>(f[k])]++] = f[(k + 1) % 3];
  }
  auto count_out = [&](int a, int b) {
    return std::count(out_to.begin() + static_cast<std::ptrdiff_t>(first_out[static_cast<std::size_t>(a)]),
                      out_to.begin() + static_cast<std::ptrdiff_t>(first_out[static_cast<std::size_t>(a) + 1]), b);
  };
  for (std::size_t a = 0; a < nv; ++a)
    for (std::size_t i = first_out[a]; i < first_out[a + 1]; ++i) {
      const int b = out_to[i];
      if (count_out(static_cast<int>(a), b) != 1 || count_out(b, static_cast<int>(a)) != 1) return false;
    }
  return true;
}

}  // namespace

std::size_t count_regular_cells(const std::vector<GrownBall>& balls) {
  if (balls.empty()) return 0;
  std::vector<std::pair<WeightedPoint, int>> points;
  Regular regular;
  triangulate_balls(balls, 0.5, points, regular);
  return regular.number_of_finite_cells();
}

bool build_skin_complex(const std::vector<GrownBall>& balls, double shrink, SkinComplexMesh& out, double max_bytes) {
  const double s = shrink;
  std::vector<std::pair<WeightedPoint, int>> points;
  Regular regular;
  triangulate_balls(balls, s, points, regular);
  if (regular.dimension() != 3) return false;
  out.regular_cells = regular.number_of_finite_cells();
  if (max_bytes > 0.0 && estimated_complex_bytes(out.regular_cells) > max_bytes)
    throw_past_memory(estimated_complex_bytes(out.regular_cells), max_bytes, out.regular_cells, "would take about");
  const std::size_t max_cells =
      max_bytes > 0.0 ? static_cast<std::size_t>(max_bytes / kComplexBytesPerCell) : std::numeric_limits<std::size_t>::max();

  RegularComplex rc;
  if (!collect_simplices(regular, points, rc)) return false;
  find_anchors(rc);
  Staircase st;
  if (!build_staircase(rc, s, max_cells, max_bytes, out.regular_cells, out.complex.quadrics, st)) return false;
  core::log_debug("joints", "skin complex: " + std::to_string(balls.size()) + " balls, " +
                                std::to_string(out.regular_cells) + " regular cells, " + std::to_string(st.tets.size()) +
                                " complex cells");
  if (!fill_complex(st, out.complex)) return false;
  if (!march_tetrahedra(st, out)) return false;
  return closed_and_oriented(out.mesh);
}

}  // namespace arbormesh::joints::detail
