#include "arbormesh/volume/second_order.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "arbormesh/core/error.h"
#include "arbormesh/volume/assemble.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::volume {

namespace tolerance = core::tolerance;
namespace {

using Vec = Eigen::Vector3d;

/// Local edges of a tetrahedron, in the QuadraticNodes::tet_edges order.
constexpr int kTetEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
constexpr int kFaceEdge[3][2] = {{0, 1}, {1, 2}, {2, 0}};

/// Closest point of a polyline to q: the point, its arc length, the local radius (linear along
/// arc length) and the unit direction of its segment.
struct LinePoint {
  Vec point = Vec::Zero();
  Vec direction = Vec::UnitZ();
  double radius = 0.0;
  double distance = std::numeric_limits<double>::infinity();
};

LinePoint closest_on_line(const std::vector<Vec>& line, const std::vector<double>& radius, const Vec& q) {
  LinePoint best;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec d = line[i + 1] - line[i];
    const double len2 = d.squaredNorm();
    if (len2 <= 0.0) continue;
    const double t = std::clamp((q - line[i]).dot(d) / len2, 0.0, 1.0);
    const Vec p = line[i] + t * d;
    const double dist = (q - p).norm();
    if (dist < best.distance) {
      best.distance = dist;
      best.point = p;
      best.direction = d / std::sqrt(len2);
      best.radius = radius[i] + t * (radius[i + 1] - radius[i]);
    }
  }
  return best;
}

/// True when q lies on the tube about `line` (distance = local radius) and is not at a segment
/// end cap of the polyline (its projection falls inside a segment or at a straight joint).
bool on_tube(const PieceInfo& piece, const Vec& q) {
  const LinePoint lp = closest_on_line(piece.centre_line, piece.centre_radius, q);
  if (!(lp.radius > 0.0) || !std::isfinite(lp.distance)) return false;
  if (std::abs(lp.distance - lp.radius) > tolerance::kContact * lp.radius) return false;
  // The radial vector must be perpendicular to the segment: not past the line's ends.
  return std::abs((q - lp.point).dot(lp.direction)) <= tolerance::kContact * lp.radius;
}

bool is_tube(const PieceInfo& p) {
  return p.kind != core::PieceKind::joint && p.centre_line.size() >= 2 && p.centre_radius.size() == p.centre_line.size();
}

/// dL_i/dxi_k for the barycentric coordinates L0 = 1 - xi1 - xi2 - xi3, L_k = xi_k.
double dl(int i, int k) { return i == 0 ? -1.0 : (i == k + 1 ? 1.0 : 0.0); }

/// The Jacobian matrix of the 10-node map at reference point (x1, x2, x3): column k is the
/// derivative with respect to xi_k.
Eigen::Matrix3d jacobian(const std::array<Vec, 10>& x, double x1, double x2, double x3) {
  const double l[4] = {1.0 - x1 - x2 - x3, x1, x2, x3};
  Eigen::Matrix3d j = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    Vec col = Vec::Zero();
    for (int i = 0; i < 4; ++i) col += (4.0 * l[i] - 1.0) * dl(i, k) * x[static_cast<std::size_t>(i)];
    for (int e = 0; e < 6; ++e) {
      const int a = kTetEdge[e][0], b = kTetEdge[e][1];
      col += 4.0 * (dl(a, k) * l[b] + l[a] * dl(b, k)) * x[static_cast<std::size_t>(4 + e)];
    }
    j.col(k) = col;
  }
  return j;
}

double jacobian_det(const std::array<Vec, 10>& x, double x1, double x2, double x3) {
  return jacobian(x, x1, x2, x3).determinant();
}

/// The evaluation points of quadratic_jacobian_ratio: the 10 nodes and the 4-point Gauss rule.
constexpr double kJacobianPoints[14][3] = {
    {0, 0, 0},     {1, 0, 0},       {0, 1, 0},       {0, 0, 1},       {0.5, 0, 0},
    {0.5, 0.5, 0}, {0, 0.5, 0},     {0, 0, 0.5},     {0.5, 0, 0.5},   {0, 0.5, 0.5},
    {0.1381966011250105, 0.1381966011250105, 0.1381966011250105},
    {0.5854101966249685, 0.1381966011250105, 0.1381966011250105},
    {0.1381966011250105, 0.5854101966249685, 0.1381966011250105},
    {0.1381966011250105, 0.1381966011250105, 0.5854101966249685}};

/// The gradient of det J at reference point p with respect to the position of edge node
/// `edge` (0..5, kTetEdge order): sum over k of dN/dxi_k times the cross product of the other
/// two columns of J.
Vec jacobian_gradient(const std::array<Vec, 10>& x, const double* p, int edge) {
  const double l[4] = {1.0 - p[0] - p[1] - p[2], p[0], p[1], p[2]};
  const Eigen::Matrix3d j = jacobian(x, p[0], p[1], p[2]);
  const int a = kTetEdge[edge][0], b = kTetEdge[edge][1];
  Vec g = Vec::Zero();
  for (int k = 0; k < 3; ++k) {
    const double dn = 4.0 * (dl(a, k) * l[b] + l[a] * dl(b, k));
    g += dn * Vec(j.col((k + 1) % 3)).cross(Vec(j.col((k + 2) % 3)));
  }
  return g;
}

/// The worst evaluation point of an element: its row in kJacobianPoints.
int worst_point(const std::array<Vec, 10>& x) {
  int worst = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 14; ++i) {
    const double d = jacobian_det(x, kJacobianPoints[i][0], kJacobianPoints[i][1], kJacobianPoints[i][2]);
    if (d < lowest) lowest = d, worst = i;
  }
  return worst;
}

/// Incidence lists in compressed rows: for each id in [0, n), the items (indices into `items`)
/// whose entries, minus `offset`, name it.
struct Incidence {
  std::vector<int> start, items;
  template <std::size_t K>
  Incidence(const std::vector<std::array<int, K>>& lists, int offset, std::size_t n) : start(n + 1, 0), items(K * lists.size()) {
    for (const auto& l : lists)
      for (const int id : l) ++start[static_cast<std::size_t>(id - offset) + 1];
    for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t t = 0; t < lists.size(); ++t)
      for (const int id : lists[t]) items[static_cast<std::size_t>(fill[static_cast<std::size_t>(id - offset)]++)] = static_cast<int>(t);
  }
  int begin(std::size_t id) const { return start[id]; }
  int end(std::size_t id) const { return start[id + 1]; }
  std::size_t at(int i) const { return static_cast<std::size_t>(items[static_cast<std::size_t>(i)]); }
};

/// The edges of a tetrahedral mesh, numbered in order of first appearance (tetrahedron by
/// tetrahedron, local edges in kTetEdge order). Each vertex keeps the sorted list of its
/// higher-numbered neighbours (from the tetrahedra around it), and each entry of those rows an
/// edge id: a lookup is a search in a row of a few entries, with no hashing.
class EdgeNumbering {
 public:
  EdgeNumbering(const std::vector<std::array<int, 4>>& tets, const Incidence& tets_at, std::size_t nv)
      : start_(nv + 1, 0) {
    std::vector<int> higher;
    for (std::size_t a = 0; a < nv; ++a) {
      higher.clear();
      for (int i = tets_at.begin(a); i < tets_at.end(a); ++i)
        for (const int b : tets[tets_at.at(i)])
          if (static_cast<std::size_t>(b) > a) higher.push_back(b);
      std::sort(higher.begin(), higher.end());
      higher.erase(std::unique(higher.begin(), higher.end()), higher.end());
      neighbour_.insert(neighbour_.end(), higher.begin(), higher.end());
      start_[a + 1] = static_cast<int>(neighbour_.size());
    }
    id_.assign(neighbour_.size(), -1);
    for (const auto& t : tets)
      for (int e = 0; e < 6; ++e) {
        const int a = t[static_cast<std::size_t>(kTetEdge[e][0])],
                  b = t[static_cast<std::size_t>(kTetEdge[e][1])];
        int& id = id_[slot(a, b)];
        if (id < 0) {
          id = static_cast<int>(edges_.size());
          edges_.push_back({a, b});
        }
      }
  }
  /// The id of edge ab (either order); ab must be an edge of a tetrahedron.
  int id(int a, int b) const { return id_[slot(a, b)]; }
  /// End points of each edge, as first met.
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }

 private:
  std::size_t slot(int a, int b) const {
    if (a > b) std::swap(a, b);
    const auto first = neighbour_.begin() + start_[static_cast<std::size_t>(a)];
    const auto last = neighbour_.begin() + start_[static_cast<std::size_t>(a) + 1];
    const auto it = std::lower_bound(first, last, b);
    AM_ASSERT(it != last && *it == b, "an edge that is not an edge of any tetrahedron");
    return static_cast<std::size_t>(it - neighbour_.begin());
  }
  std::vector<int> start_, neighbour_, id_;
  std::vector<std::array<int, 2>> edges_;
};

/// Per boundary edge (numbered by first appearance in the boundary faces): bark faces seen,
/// base faces seen, the pieces around it (a closed boundary has two faces at an edge, so at
/// most two pieces), the first bark face giving the surface builder's point of the edge.
struct BoundaryEdge {
  int edge = -1;
  int bark = 0, base = 0;
  std::array<int, 4> pieces{};
  int piece_count = 0;
  int given_face = -1, given_side = 0;
};

/// A bark face at a vertex: its unit normal and its corner angle there.
struct Corner {
  Vec normal;
  double angle;
};

/// Elements whose Jacobian ratio is below this are folded: their nodes are pulled back.
constexpr double kMinRatio = 0.05;

/// The state make_second_order's steps share: the edge numbering, the boundary edges with
/// their bark faces, and each node's displacement from its edge's midpoint with its weight
/// (1 = fully placed, 0 = straight).
struct QuadraticBuilder {
  const core::TetMesh& mesh;
  const std::vector<PieceInfo>& pieces;
  const std::vector<std::array<Vec, 3>>& given;
  const int nv;
  // The tetrahedra around each vertex: for the edge numbering and the boundary faces' pieces.
  std::optional<Incidence> tets_at_vertex;
  const EdgeNumbering numbering;
  const std::vector<std::array<int, 2>>& edges;
  const std::size_t ne;
  QuadraticNodes q;
  SecondOrderReport rep;

  std::vector<int> face_piece;      // piece of each boundary face
  std::vector<int> boundary_slot;   // edge -> its row in bedge, -1 inside
  std::vector<BoundaryEdge> bedge;
  std::vector<std::vector<Corner>> corners;  // bark faces around each vertex
  std::vector<int> bark_start, bark_faces;   // the bark faces beside each boundary edge
  std::vector<Vec> displacement;
  std::vector<double> weight;
  std::vector<char> relaxed;      // boundary nodes moved back towards their chord
  std::vector<char> on_boundary;  // edge on the boundary
  std::vector<std::size_t> bad;   // folded elements, in element order
  // The elements around each node (built when any element is folded).
  Incidence tets_around = Incidence(std::vector<std::array<int, 6>>{}, 0, 0);

  QuadraticBuilder(const core::TetMesh& m, const std::vector<PieceInfo>& p, const std::vector<std::array<Vec, 3>>& g)
      : mesh(m),
        pieces(p),
        given(g),
        nv(static_cast<int>(m.positions.size())),
        tets_at_vertex(std::in_place, m.tets, 0, static_cast<std::size_t>(nv)),
        numbering(m.tets, *tets_at_vertex, static_cast<std::size_t>(nv)),
        edges(numbering.edges()),
        ne(edges.size()) {}

  const Vec& end_point(std::size_t e, int k) const {
    return mesh.positions[static_cast<std::size_t>(edges[e][static_cast<std::size_t>(k)])];
  }
  Vec midpoint(std::size_t e) const { return 0.5 * (end_point(e, 0) + end_point(e, 1)); }
  double edge_length(std::size_t e) const { return (end_point(e, 0) - end_point(e, 1)).norm(); }
  Vec face_normal(std::size_t f) const;  // not normalized
  static Vec unit_of(const Vec& fn) { return fn.norm() > 0.0 ? Vec(fn.normalized()) : Vec::Zero(); }
  Vec unit_normal(std::size_t f) const { return unit_of(face_normal(f)); }
  bool is_bark(std::size_t f) const { return mesh.boundary_tags[f] != SurfaceTag::base; }
  Vec normal_at(int a, const Vec& mean) const;
  std::array<Vec, 10> nodes_of(std::size_t t) const;
  void apply(std::size_t e) { q.positions[e] = midpoint(e) + weight[e] * displacement[e]; }

  void number_edges();
  void find_face_pieces();
  void collect_boundary_edges();
  void list_bark_faces();
  void place_boundary_nodes();
  bool place_on_tube(const BoundaryEdge& be, const Vec& a, const Vec& b, const Vec& m);
  void find_folded_elements();
  std::vector<std::size_t> recheck(const std::vector<std::size_t>& changed,
                                   const std::vector<std::size_t>& previous) const;
  double penalty(std::size_t e, Vec* gradient) const;
  void curve_interior_nodes();
  void relax_folded_elements();
  void measure(SecondOrderReport* report);
};

Vec QuadraticBuilder::face_normal(std::size_t f) const {
  const auto& tri = mesh.boundary[f];
  const Vec& p0 = mesh.positions[static_cast<std::size_t>(tri[0])];
  return (mesh.positions[static_cast<std::size_t>(tri[1])] - p0)
      .cross(mesh.positions[static_cast<std::size_t>(tri[2])] - p0);
}

/// Normal at vertex a seen from an edge whose faces have mean normal `mean`: the angle-weighted
/// mean over the faces around a within 45 degrees of it (a crease, such as the rim of a flat
/// tip, keeps each side flat).
Vec QuadraticBuilder::normal_at(int a, const Vec& mean) const {
  Vec n = Vec::Zero();
  for (const Corner& c : corners[static_cast<std::size_t>(a)])
    if (c.normal.dot(mean) > 0.7071) n += c.angle * c.normal;
  return n.norm() > 0.0 ? Vec(n.normalized()) : Vec::Zero();
}

std::array<Vec, 10> QuadraticBuilder::nodes_of(std::size_t t) const {
  std::array<Vec, 10> x;
  for (int k = 0; k < 4; ++k) x[static_cast<std::size_t>(k)] = mesh.positions[static_cast<std::size_t>(mesh.tets[t][static_cast<std::size_t>(k)])];
  for (int k = 0; k < 6; ++k) x[static_cast<std::size_t>(4 + k)] = q.positions[static_cast<std::size_t>(q.tet_edges[t][static_cast<std::size_t>(k)] - nv)];
  return x;
}

/// Every element's six edge nodes, numbered after the vertices, at their edges' midpoints.
void QuadraticBuilder::number_edges() {
  q.tet_edges.resize(mesh.tets.size());
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    for (int e = 0; e < 6; ++e)
      q.tet_edges[t][static_cast<std::size_t>(e)] =
          nv + numbering.id(mesh.tets[t][static_cast<std::size_t>(kTetEdge[e][0])],
                            mesh.tets[t][static_cast<std::size_t>(kTetEdge[e][1])]);
  q.positions.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) q.positions[e] = midpoint(e);
}

/// Piece of each boundary face: the tag of the tetrahedron it bounds, found among the
/// tetrahedra around its first corner. The vertex incidence is not needed after this.
void QuadraticBuilder::find_face_pieces() {
  const Incidence& tets_at = *tets_at_vertex;
  face_piece.assign(mesh.boundary.size(), -1);
  for (std::size_t f = 0; f < mesh.boundary.size(); ++f) {
    const auto& tri = mesh.boundary[f];
    for (int i = tets_at.begin(static_cast<std::size_t>(tri[0])); i < tets_at.end(static_cast<std::size_t>(tri[0])); ++i) {
      const auto& e = mesh.tets[tets_at.at(i)];
      if (std::find(e.begin(), e.end(), tri[1]) != e.end() && std::find(e.begin(), e.end(), tri[2]) != e.end()) {
        face_piece[f] = mesh.tet_tags[tets_at.at(i)];
        break;
      }
    }
  }
  tets_at_vertex.reset();
}

/// The boundary edges with what surrounds them, and the bark faces around each vertex with
/// their unit normals and corner angles: normals for the Hermite interpolation are averaged
/// over the faces on the edge's side of a crease only.
void QuadraticBuilder::collect_boundary_edges() {
  boundary_slot.assign(ne, -1);
  corners.resize(static_cast<std::size_t>(nv));
  q.face_edges.resize(mesh.boundary.size());
  for (std::size_t f = 0; f < mesh.boundary.size(); ++f) {
    const auto& tri = mesh.boundary[f];
    const bool bark = is_bark(f);
    const int piece = face_piece[f];
    const Vec fn = face_normal(f);
    const Vec unit = unit_of(fn);
    for (int e = 0; e < 3; ++e) {
      const int id = numbering.id(tri[static_cast<std::size_t>(kFaceEdge[e][0])],
                                  tri[static_cast<std::size_t>(kFaceEdge[e][1])]);
      q.face_edges[f][static_cast<std::size_t>(e)] = nv + id;
      int& slot = boundary_slot[static_cast<std::size_t>(id)];
      if (slot < 0) {
        slot = static_cast<int>(bedge.size());
        bedge.emplace_back();
        bedge.back().edge = id;
      }
      BoundaryEdge& be = bedge[static_cast<std::size_t>(slot)];
      (bark ? be.bark : be.base) += 1;
      const auto pieces_end = be.pieces.begin() + be.piece_count;
      if (piece >= 0 && std::find(be.pieces.begin(), pieces_end, piece) == pieces_end) {
        AM_ASSERT(be.piece_count < static_cast<int>(be.pieces.size()),
                  "a boundary edge of more than four pieces");
        be.pieces[static_cast<std::size_t>(be.piece_count++)] = piece;
      }
      if (bark && be.given_face < 0 && !given.empty() && given[f][static_cast<std::size_t>(e)].allFinite()) {
        be.given_face = static_cast<int>(f);
        be.given_side = e;
      }
    }
    if (!bark || fn.norm() <= 0.0) continue;
    for (int k = 0; k < 3; ++k) {
      const Vec& p = mesh.positions[static_cast<std::size_t>(tri[static_cast<std::size_t>(k)])];
      const Vec u = mesh.positions[static_cast<std::size_t>(tri[static_cast<std::size_t>((k + 1) % 3)])] - p;
      const Vec v = mesh.positions[static_cast<std::size_t>(tri[static_cast<std::size_t>((k + 2) % 3)])] - p;
      corners[static_cast<std::size_t>(tri[static_cast<std::size_t>(k)])].push_back({unit, std::atan2(u.cross(v).norm(), u.dot(v))});
    }
  }
  on_boundary.assign(ne, 0);
  for (const BoundaryEdge& be : bedge) on_boundary[static_cast<std::size_t>(be.edge)] = 1;
}

/// The bark faces beside each boundary edge, in face order (their unit normals: crease test
/// and mean normal below).
void QuadraticBuilder::list_bark_faces() {
  bark_start.assign(bedge.size() + 1, 0);
  for (std::size_t k = 0; k < bedge.size(); ++k) bark_start[k + 1] = bark_start[k] + bedge[k].bark;
  bark_faces.resize(static_cast<std::size_t>(bark_start.back()));
  std::vector<int> fill(bark_start.begin(), bark_start.end() - 1);
  for (std::size_t f = 0; f < mesh.boundary.size(); ++f)
    if (is_bark(f))
      for (int e = 0; e < 3; ++e) {
        const int slot =
            boundary_slot[static_cast<std::size_t>(q.face_edges[f][static_cast<std::size_t>(e)] - nv)];
        bark_faces[static_cast<std::size_t>(fill[static_cast<std::size_t>(slot)]++)] = static_cast<int>(f);
      }
}

/// A bark edge of a tube piece whose ends lie on the tube: its node goes radially onto the
/// tube. Returns whether it did.
bool QuadraticBuilder::place_on_tube(const BoundaryEdge& be, const Vec& a, const Vec& b, const Vec& m) {
  for (int k = 0; k < be.piece_count; ++k) {
    const int pi = be.pieces[static_cast<std::size_t>(k)];
    const PieceInfo& piece = pieces.at(static_cast<std::size_t>(pi));
    if (!is_tube(piece) || !on_tube(piece, a) || !on_tube(piece, b)) continue;
    const LinePoint lp = closest_on_line(piece.centre_line, piece.centre_radius, m);
    Vec d = m - lp.point;
    d -= d.dot(lp.direction) * lp.direction;
    if (d.norm() <= tolerance::kRounding * lp.radius) continue;
    displacement[static_cast<std::size_t>(be.edge)] = lp.point + lp.radius * d.normalized() - m;
    ++rep.on_tube;
    return true;
  }
  return false;
}

/// Each bark edge's node: on its tube, else the surface builder's point, else (off a crease)
/// the midpoint of the Hermite curve between its ends; straight on the base and at creases.
void QuadraticBuilder::place_boundary_nodes() {
  rep.edges = ne;
  std::vector<Vec> en;  // the bark faces' unit normals beside the edge at hand
  displacement.assign(ne, Vec::Zero());
  weight.assign(ne, 0.0);
  for (std::size_t slot = 0; slot < bedge.size(); ++slot) {
    const BoundaryEdge& be = bedge[slot];
    const int e = be.edge;
    if (be.bark == 0) {
      ++rep.straight_boundary;
      continue;
    }
    const Vec& a = mesh.positions[static_cast<std::size_t>(edges[static_cast<std::size_t>(e)][0])];
    const Vec& b = mesh.positions[static_cast<std::size_t>(edges[static_cast<std::size_t>(e)][1])];
    const Vec m = 0.5 * (a + b);
    bool placed = place_on_tube(be, a, b, m);
    if (!placed) {
      if (be.given_face >= 0) {
        displacement[static_cast<std::size_t>(e)] =
            given[static_cast<std::size_t>(be.given_face)][static_cast<std::size_t>(be.given_side)] - m;
        placed = true;
        ++rep.given;
      }
    }
    en.clear();
    for (int i = bark_start[slot]; i < bark_start[slot + 1]; ++i)
      en.push_back(unit_normal(static_cast<std::size_t>(bark_faces[static_cast<std::size_t>(i)])));
    const bool crease = en.size() == 2 && en[0].dot(en[1]) < 0.866;  // faces more than 30 degrees apart
    if (!placed && crease) {
      ++rep.straight_boundary;
      continue;
    }
    if (!placed) {
      Vec mean = Vec::Zero();
      for (const Vec& n : en) mean += n;
      if (mean.norm() > 0.0) mean.normalize();
      const Vec na = normal_at(edges[static_cast<std::size_t>(e)][0], mean);
      const Vec nb = normal_at(edges[static_cast<std::size_t>(e)][1], mean);
      const Vec chord = b - a;
      Vec ta = chord - chord.dot(na) * na, tb = chord - chord.dot(nb) * nb;
      if (na.norm() > 0.0 && nb.norm() > 0.0 && ta.norm() > 0.0 && tb.norm() > 0.0) {
        ta *= chord.norm() / ta.norm();
        tb *= chord.norm() / tb.norm();
        // Midpoint of the cubic Hermite curve from a to b with end tangents ta, tb.
        displacement[static_cast<std::size_t>(e)] = (ta - tb) / 8.0;
        ++rep.interpolated;
      }
    }
    weight[static_cast<std::size_t>(e)] = 1.0;
  }
  for (std::size_t e = 0; e < ne; ++e) apply(e);
}

/// Every element's Jacobian ratio, on all threads (each element on its own; the list of the
/// folded ones is gathered in element order), and the elements around each node when any is
/// folded: a node's move changes only those, so only those are checked again.
void QuadraticBuilder::find_folded_elements() {
  relaxed.assign(ne, 0);
  std::vector<char> folded(mesh.tets.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.tets.size(), 4096),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t t = r.begin(); t != r.end(); ++t)
                        folded[t] = quadratic_jacobian_ratio(nodes_of(t)) < kMinRatio ? 1 : 0;
                    });
  for (std::size_t t = 0; t < mesh.tets.size(); ++t)
    if (folded[t]) bad.push_back(t);
  folded = {};
  if (!bad.empty()) tets_around = Incidence(q.tet_edges, nv, ne);
}

/// The folded elements among `previous` and those around the nodes in `changed`.
std::vector<std::size_t> QuadraticBuilder::recheck(const std::vector<std::size_t>& changed,
                                                   const std::vector<std::size_t>& previous) const {
  std::vector<std::size_t> candidates = previous;
  for (const std::size_t e : changed)
    for (int i = tets_around.begin(e); i < tets_around.end(e); ++i) candidates.push_back(tets_around.at(i));
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<std::size_t> still;
  for (const std::size_t t : candidates)
    if (quadratic_jacobian_ratio(nodes_of(t)) < kMinRatio) still.push_back(t);
  return still;
}

/// Around node e: the penalty sum over the elements' evaluation points of
/// (kCurvedRatio - ratio)^2 where the ratio is below kCurvedRatio, and its gradient with
/// respect to the node (a smooth stand-in for the worst ratio: ties do not stall it).
double QuadraticBuilder::penalty(std::size_t e, Vec* gradient) const {
  constexpr double kCurvedRatio = 0.2;
  double sum = 0.0;
  if (gradient) gradient->setZero();
  for (int i = tets_around.begin(e); i < tets_around.end(e); ++i) {
    const std::size_t t = tets_around.at(i);
    const std::array<Vec, 10> x = nodes_of(t);
    const double v6 = (x[1] - x[0]).dot((x[2] - x[0]).cross(x[3] - x[0]));
    int local = 0;
    while (q.tet_edges[t][static_cast<std::size_t>(local)] - nv != static_cast<int>(e)) ++local;
    for (const auto& p : kJacobianPoints) {
      const double deficit = kCurvedRatio - jacobian_det(x, p[0], p[1], p[2]) / v6;
      if (deficit <= 0.0) continue;
      sum += deficit * deficit;
      if (gradient) *gradient -= (2.0 * deficit / v6) * jacobian_gradient(x, p, local);
    }
  }
  return sum;
}

/// Curving the inside first: the mid-edge nodes of a folded element's interior edges follow
/// its curved boundary (descent on a penalty of the Jacobians around each node), so that the
/// boundary nodes can stay on the true surface.
void QuadraticBuilder::curve_interior_nodes() {
  if (bad.empty()) return;
  constexpr int kCurveRounds = 2, kCurveSteps = 8;
  std::vector<char> moved(ne, 0);
  for (int round = 0; round < kCurveRounds && !bad.empty(); ++round) {
    std::vector<std::size_t> changed;
    for (const std::size_t t : bad)
      for (int k = 0; k < 6; ++k) {
        const auto e = static_cast<std::size_t>(q.tet_edges[t][static_cast<std::size_t>(k)] - nv);
        if (on_boundary[e]) continue;
        const double len = edge_length(e);
        for (int step = 0; step < kCurveSteps; ++step) {
          Vec g;
          const double before = penalty(e, &g);
          if (!(before > 0.0) || !(g.norm() > 0.0)) break;
          const Vec from = q.positions[e];
          bool better = false;
          for (double h = 0.25; h > 0.01 && !better; h *= 0.5) {
            q.positions[e] = from - h * len * g.normalized();
            better = penalty(e, nullptr) < before;
          }
          if (!better) {
            q.positions[e] = from;
            break;
          }
          if (!moved[e]) changed.push_back(e);
          moved[e] = 1;
        }
      }
    bad = recheck(changed, bad);
  }
  // A moved inside node goes back with the boundary nodes when those are relaxed below.
  for (std::size_t e = 0; e < ne; ++e)
    if (moved[e]) {
      displacement[e] = q.positions[e] - midpoint(e);
      weight[e] = 1.0;
      ++rep.interior_curved;
    }
}

/// Element validity: pull nodes back towards the chord where an element would fold. Rounds:
/// first only the node whose displacement lowers the worst Jacobian most is halved, then every
/// node of a folded element, and at last its nodes go straight.
void QuadraticBuilder::relax_folded_elements() {
  constexpr int kSelectiveRounds = 24, kHalvingRounds = 10, kRelaxRounds = kSelectiveRounds + kHalvingRounds + 2;
  std::vector<std::size_t> changed;
  auto relax = [&](std::size_t e, double factor) {
    changed.push_back(e);
    weight[e] *= factor;
    if (on_boundary[e]) relaxed[e] = 1;
    apply(e);
  };
  for (int round = 0; round < kRelaxRounds && !bad.empty(); ++round) {
    for (std::size_t t : bad) {
      if (round < kSelectiveRounds) {
        const std::array<Vec, 10> x = nodes_of(t);
        const double* p = kJacobianPoints[worst_point(x)];
        int pick = -1;
        double lowest = 0.0;
        for (int k = 0; k < 6; ++k) {
          const auto e = static_cast<std::size_t>(q.tet_edges[t][static_cast<std::size_t>(k)] - nv);
          if (weight[e] <= 0.0) continue;
          const double c = jacobian_gradient(x, p, k).dot(weight[e] * displacement[e]);
          if (c < lowest) lowest = c, pick = k;
        }
        if (pick >= 0) {
          relax(static_cast<std::size_t>(q.tet_edges[t][static_cast<std::size_t>(pick)] - nv), 0.5);
          continue;
        }
      }
      for (int k = 0; k < 6; ++k) {
        const auto e = static_cast<std::size_t>(q.tet_edges[t][static_cast<std::size_t>(k)] - nv);
        if (weight[e] > 0.0) relax(e, round < kSelectiveRounds + kHalvingRounds ? 0.5 : 0.0);
      }
    }
    bad = recheck(changed, bad);
    changed.clear();
  }
}

/// The worst Jacobian ratio left (an error when an element folds even with straight edges)
/// and how far relaxed nodes moved back.
void QuadraticBuilder::measure(SecondOrderReport* report) {
  double min_ratio = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, mesh.tets.size(), 4096), std::numeric_limits<double>::infinity(),
      [&](const tbb::blocked_range<std::size_t>& r, double lowest) {
        for (std::size_t t = r.begin(); t != r.end(); ++t)
          lowest = std::min(lowest, quadratic_jacobian_ratio(nodes_of(t)));
        return lowest;
      },
      [](double a, double b) { return std::min(a, b); });  // a minimum: the same in any order
  if (mesh.tets.empty()) min_ratio = 1.0;
  if (!(min_ratio > 0.0))
    throw core::MeshingError("second-order elements: an element has a non-positive Jacobian (ratio " +
                             std::to_string(min_ratio) + ") even with straight edges");
  rep.relaxed = static_cast<std::size_t>(std::count(relaxed.begin(), relaxed.end(), 1));
  for (std::size_t e = 0; e < ne; ++e)
    if (relaxed[e]) {
      const double len = edge_length(e);
      if (len > 0.0) rep.max_relaxed_offset = std::max(rep.max_relaxed_offset, (1.0 - weight[e]) * displacement[e].norm() / len);
    }
  rep.min_jacobian_ratio = min_ratio;
  if (report) *report = rep;
}

}  // namespace

QuadraticNodes make_second_order(const core::TetMesh& mesh, const std::vector<PieceInfo>& pieces,
                                 SecondOrderReport* report, const std::vector<std::array<Vec, 3>>& given) {
  if (!given.empty() && given.size() != mesh.boundary.size())
    throw core::MeshingError("second-order elements: " + std::to_string(given.size()) +
                             " faces of given edge nodes for " + std::to_string(mesh.boundary.size()) + " boundary faces");
  QuadraticBuilder b(mesh, pieces, given);
  b.number_edges();
  b.find_face_pieces();
  b.collect_boundary_edges();
  b.list_bark_faces();
  b.place_boundary_nodes();
  b.find_folded_elements();
  b.curve_interior_nodes();
  b.relax_folded_elements();
  b.measure(report);
  return std::move(b.q);
}

double quadratic_jacobian_ratio(const std::array<Vec, 10>& x) {
  const double v6 = (x[1] - x[0]).dot((x[2] - x[0]).cross(x[3] - x[0]));
  if (!(v6 > 0.0)) return v6 < 0.0 ? -1.0 : 0.0;
  double m = std::numeric_limits<double>::infinity();
  for (const auto& p : kJacobianPoints) m = std::min(m, jacobian_det(x, p[0], p[1], p[2]));
  return m / v6;
}

}  // namespace arbormesh::volume
