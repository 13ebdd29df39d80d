#include "remesh.h"

#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "arbormesh/core/math.h"
#include "arbormesh/core/error.h"
#include "closest_point.h"
#include "mesh_topology.h"
#include "morton.h"

namespace arbormesh::joints::detail {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using HalfedgeIndex = Mesh::Halfedge_index;
using EdgeIndex = Mesh::Edge_index;
using FaceIndex = Mesh::Face_index;

using Vec = Eigen::Vector3d;

Vec to_vec(const Point& p) { return Vec(p.x(), p.y(), p.z()); }
Point to_point(const Vec& v) { return Point(v.x(), v.y(), v.z()); }

/// A measure of the smallest angle of triangle (a, b, c) that orders triangles the same way the
/// angle does: its squared sine (the smallest angle is at most 60 degrees, where the sine
/// increases); 0 for a degenerate triangle. The remesher compares angles far more often than it
/// adds or scales them, so it compares measures and converts only where it calculates.
double min_angle_measure(const Vec& a, const Vec& b, const Vec& c) {
  const double la = (b - c).squaredNorm(), lb = (c - a).squaredNorm(), lc = (a - b).squaredNorm();
  const double area2_sq = (b - a).cross(c - a).squaredNorm();
  if (!(area2_sq > 0.0)) return 0.0;
  // The smallest angle is opposite the shortest side: sin = twice the area / the other two sides.
  const double others = la <= lb && la <= lc ? lb * lc : (lb <= lc ? la * lc : la * lb);
  return std::min(1.0, area2_sq / others);
}

/// The measure of an angle (radians, at most 90 degrees) and back.
double angle_measure(double radians) {
  const double s = std::sin(radians);
  return s * s;
}
double radians_of(double measure) { return std::asin(std::sqrt(measure)); }

/// The angle rules' thresholds as measures, computed once: collapses and smoothing moves keep
/// every angle above ~6 degrees (unless one was smaller already), valence flips keep them above
/// ~11 degrees, and the sliver pass works on triangles under 12 degrees.
const double kMinMoveAngle = angle_measure(0.1);
const double kMinValenceFlipAngle = angle_measure(0.2);
const double kSliverAngle = angle_measure(12.0 * core::kPi / 180.0);

/// Above every measure: the starting value of a running minimum.
constexpr double kNoFace = 3.0;

/// No vertex of a sound remeshed surface comes near this valence (CGAL's skin meshes reach
/// about 30; remeshing aims at 6).
constexpr std::size_t kMaxValence = 100;
/// Edges shorter than this x the target size join two vertices at one point (merge_coincident):
/// collapsing one moves a vertex by at most a thousandth of an edge.
constexpr double kCoincident = 1e-3;
/// Edges shorter than this x the target size (CGAL's skin meshes are several times finer than
/// the target) first try to collapse onto their kept end, which is on the surface already: no
/// projection. Longer ones collapse to their projected middle.
constexpr double kHalfedgeCollapse = 0.8;

Vec tri_normal(const Vec& a, const Vec& b, const Vec& c) { return (b - a).cross(c - a); }


/// A relaxation move shorter than this x the target size is left out, with its projection:
/// the vertex has settled (about a third of the moves on mappleT_F_0's joints).
constexpr double kSettled = 0.01;

class Remesher {
 public:
  Remesher(const core::SurfaceMesh& initial, const std::vector<char>& fixed, const SkinProjector& surface,
           std::size_t max_faces, const std::vector<int>* hints)
      : surface_(surface), max_faces_(max_faces) {
    fixed_ = mesh_.add_property_map<VertexIndex, char>("v:fixed", 0).first;
    origin_ = mesh_.add_property_map<VertexIndex, int>("v:origin", -1).first;
    size_ = mesh_.add_property_map<VertexIndex, double>("v:size", 0.0).first;
    normal_ = mesh_.add_property_map<VertexIndex, Vec>("v:normal", Vec::Zero()).first;
    hint_ = mesh_.add_property_map<VertexIndex, int>("v:hint", -1).first;
    std::vector<VertexIndex> vmap(initial.positions.size());
    std::vector<char> used(initial.positions.size(), 0);
    for (const auto& t : initial.triangles)
      for (const int v : t) used[static_cast<std::size_t>(v)] = 1;
    for (std::size_t i = 0; i < initial.positions.size(); ++i) {
      if (!used[i]) continue;
      vmap[i] = mesh_.add_vertex(to_point(initial.positions[i]));
      fixed_[vmap[i]] = fixed[i];
      if (fixed[i]) origin_[vmap[i]] = static_cast<int>(i);
    }
    for (const auto& t : initial.triangles) {
      const FaceIndex f = mesh_.add_face(vmap[static_cast<std::size_t>(t[0])], vmap[static_cast<std::size_t>(t[1])],
                                         vmap[static_cast<std::size_t>(t[2])]);
      if (f == Mesh::null_face()) throw core::MeshingError("joint surface before remeshing is not a manifold mesh");
    }
    for (const VertexIndex v : mesh_.vertices())
      if (mesh_.is_border(v) && !fixed_[v])
        throw core::MeshingError("joint surface before remeshing has a boundary that is not a port ring");
    // Fixed vertices keep their position; they only take the size and normal found there.
    std::vector<int> hint_of(mesh_.number_of_vertices(), -1);
    if (hints && hints->size() == initial.positions.size())
      for (std::size_t i = 0; i < initial.positions.size(); ++i)
        if (used[i]) hint_of[static_cast<std::size_t>(vmap[i].idx())] = (*hints)[i];
    for (const VertexIndex v : mesh_.vertices())
      place(v, surface_.project(pos(v), hint_of[static_cast<std::size_t>(v.idx())]), !fixed_[v]);
  }

  void run(int iterations) {
    merge_coincident();
    // The skins' marching-tetrahedra meshes are several times finer than the target, with long
    // sliver edges: collapsing first spares splitting those only to collapse them again.
    collapse_short_edges();
    for (int it = 0; it < iterations; ++it) {
      split_long_edges();
      collapse_short_edges();
      flip_for_valence();
      flip_for_angles();
      relax(2);
    }
    for (int k = 0; k < 3; ++k) {
      collapse_short_edges();
      flip_for_angles();
      relax(1);
    }
    flip_for_angles();
    remove_slivers();
    repair_folds();
  }

  core::SurfaceMesh result(std::vector<int>* origin) const {
    core::SurfaceMesh out;
    std::vector<int> index(mesh_.number_of_vertices() + mesh_.number_of_removed_vertices(), -1);
    if (origin) origin->clear();
    for (const VertexIndex v : mesh_.vertices()) {
      index[static_cast<std::size_t>(v.idx())] = static_cast<int>(out.positions.size());
      out.positions.push_back(pos(v));
      if (origin) origin->push_back(origin_[v]);
    }
    for (const FaceIndex f : mesh_.faces()) {
      std::array<int, 3> t{};
      int k = 0;
      for (const VertexIndex v : CGAL::vertices_around_face(mesh_.halfedge(f), mesh_))
        t[static_cast<std::size_t>(k++)] = index[static_cast<std::size_t>(v.idx())];
      out.triangles.push_back(t);
    }
    return out;
  }

  RemeshStats stats;

 private:
  const SkinProjector& surface_;
  std::size_t max_faces_;
  Mesh mesh_;
  Mesh::Property_map<VertexIndex, char> fixed_;
  Mesh::Property_map<VertexIndex, int> origin_;
  Mesh::Property_map<VertexIndex, double> size_;
  Mesh::Property_map<VertexIndex, Vec> normal_;  ///< the surface's unit normal at the vertex
  Mesh::Property_map<VertexIndex, int> hint_;    ///< reference face of the last projection
  std::vector<unsigned> mark_;  ///< link_condition's marks: a vertex is marked when it holds stamp_
  unsigned stamp_ = 0;

  Vec pos(VertexIndex v) const { return to_vec(mesh_.point(v)); }

  void place(VertexIndex v, const SkinProjector::Hit& hit, bool move) {
    if (move) mesh_.point(v) = to_point(hit.point);
    size_[v] = hit.size;
    normal_[v] = hit.normal;
    hint_[v] = hit.face;
  }

  static double item_length(double ratio, double size) { return ratio * size; }
  double target(HalfedgeIndex h) const { return 0.5 * (size_[mesh_.source(h)] + size_[mesh_.target(h)]); }
  double length(HalfedgeIndex h) const { return (pos(mesh_.target(h)) - pos(mesh_.source(h))).norm(); }

  /// A triangle (in mesh orientation) is acceptable when it is not degenerate and its normal
  /// stays within 60 degrees of the surface normals at its corners. The surface's normals,
  /// not the old faces', are the reference: CGAL's marching-tetrahedra slivers have
  /// meaningless normals.
  static bool face_ok(const Vec& a, const Vec& b, const Vec& c, const Vec& na, const Vec& nb, const Vec& nc) {
    const Vec n = tri_normal(a, b, c);
    const double len = n.norm();
    if (!(len > 1e-14 * std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()})))
      return false;
    return n.dot(na + nb + nc) >= 0.5 * len * (na + nb + nc).norm();
  }

  /// Moving vertex v to p (normal np), after removing the faces holding both v and `other`:
  /// false when a remaining face around v would be unacceptable or get a new edge longer than
  /// 4/3 h. `min_before` / `min_after` receive the smallest angle of those faces (as
  /// min_angle_measure).
  bool move_is_safe(VertexIndex v, VertexIndex other, const Vec& p, const Vec& np, double h, double* min_before,
                    double* min_after) const {
    *min_before = *min_after = kNoFace;
    const Vec pv = pos(v);
    bool safe = true;
    for_star(v, other, [&](VertexIndex a, VertexIndex b) {
      if (!safe) return;
      const Vec pa = pos(a), pb = pos(b);
      if (!face_ok(pa, p, pb, normal_[a], np, normal_[b])) {
        safe = false;
        return;
      }
      const double l_new = (pa - p).norm();
      if (l_new > 4.0 / 3.0 * 0.5 * (h + size_[a]) && l_new > (pa - pv).norm()) {
        safe = false;
        return;
      }
      *min_before = std::min(*min_before, min_angle_measure(pa, pv, pb));
      *min_after = std::min(*min_after, min_angle_measure(pa, p, pb));
    });
    return safe;
  }

  /// Calls f(a, b) for every face (a, v, b) around v (in mesh orientation) that does not hold
  /// `other` (Mesh::null_vertex() for none).
  template <class F>
  void for_star(VertexIndex v, VertexIndex other, F&& f) const {
    for (const HalfedgeIndex hh : CGAL::halfedges_around_target(mesh_.halfedge(v), mesh_)) {
      if (mesh_.is_border(hh)) continue;
      const VertexIndex a = mesh_.source(hh);
      const VertexIndex b = mesh_.target(mesh_.next(hh));
      if (a == other || b == other) continue;
      f(a, b);
    }
  }

  void split_long_edges() {
    for (int pass = 0; pass < 8; ++pass) {
      std::vector<std::pair<double, EdgeIndex>> todo;
      for (const EdgeIndex e : mesh_.edges()) {
        if (mesh_.is_border(e)) continue;
        const HalfedgeIndex h = mesh_.halfedge(e);
        const double ratio = length(h) / target(h);
        if (ratio > 4.0 / 3.0) todo.emplace_back(ratio, e);
      }
      if (todo.empty()) return;
      std::sort(todo.begin(), todo.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
      if (mesh_.number_of_faces() + 2 * todo.size() > max_faces_)
        throw core::MeshingError("remeshing diverged (more than " + std::to_string(max_faces_) + " triangles)");
      // The middles are projected first, all together (project_all): splitting an edge
      // moves no vertex of the others.
      std::vector<Vec> mids(todo.size());
      std::vector<int> hints(todo.size());
      for (std::size_t i = 0; i < todo.size(); ++i) {
        const HalfedgeIndex h = mesh_.halfedge(todo[i].second);
        mids[i] = 0.5 * (pos(mesh_.source(h)) + pos(mesh_.target(h)));
        hints[i] = hint_[mesh_.source(h)];
      }
      const std::vector<SkinProjector::Hit> hits = surface_.project_all(mids, hints);
      for (std::size_t i = 0; i < todo.size(); ++i) {
        const HalfedgeIndex h = mesh_.halfedge(todo[i].second);
        const HalfedgeIndex hnew = CGAL::Euler::split_edge(h, mesh_);
        const VertexIndex v = mesh_.target(hnew);
        fixed_[v] = 0;
        origin_[v] = -1;
        place(v, hits[i], true);
        // Both incident faces are now quadrilaterals: cut each from the new vertex.
        if (!mesh_.is_border(hnew)) CGAL::Euler::split_face(hnew, mesh_.next(h), mesh_);
        const HalfedgeIndex o = mesh_.opposite(h);
        if (!mesh_.is_border(o)) CGAL::Euler::split_face(o, mesh_.next(mesh_.opposite(hnew)), mesh_);
        ++stats.splits;
      }
      check_valences();
    }
  }

  /// Splitting multiplies a fan that wraps around its vertex more than once (a fold where the
  /// surface nearly touches itself): each split adds a spoke, and every later link-condition
  /// test at that vertex costs its valence squared. Such a run cannot end well; stop it.
  void check_valences() const {
    for (const VertexIndex v : mesh_.vertices())
      if (mesh_.degree(v) > kMaxValence)
        throw core::MeshingError("remeshing diverged (a vertex of valence " + std::to_string(mesh_.degree(v)) +
                                 ", where the surface folds onto itself)");
  }

  /// CGAL::Euler::does_satisfy_link_condition(e, mesh_), with the neighbours the edge's ends
  /// share found by marking one end's neighbours: CGAL circulates the star of every neighbour
  /// of the other end, which was a third of the collapse pass on the skins' fine meshes.
  bool link_condition(EdgeIndex e) {
    const HalfedgeIndex h = mesh_.halfedge(e), o = mesh_.opposite(h);
    const VertexIndex v0 = mesh_.source(h), v1 = mesh_.target(h);
    const VertexIndex left = mesh_.target(mesh_.next(h)), right = mesh_.target(mesh_.next(o));
    mark_.resize(mesh_.number_of_vertices() + mesh_.number_of_removed_vertices(), 0);
    if (++stamp_ == 0) {  // wrapped round: start the marks afresh
      std::fill(mark_.begin(), mark_.end(), 0u);
      stamp_ = 1;
    }
    for (const VertexIndex k : CGAL::vertices_around_target(h, mesh_)) mark_[static_cast<std::size_t>(k.idx())] = stamp_;
    // Every vertex next to both ends must make a face with them.
    for (const VertexIndex k : CGAL::vertices_around_target(o, mesh_)) {
      if (k == v1 || mark_[static_cast<std::size_t>(k.idx())] != stamp_) continue;
      if (!((k == left && !mesh_.is_border(h)) || (k == right && !mesh_.is_border(o)))) return false;
    }
    // A lone triangle, or one hanging on the mesh by a vertex.
    for (const HalfedgeIndex g : {h, o})
      if (!mesh_.is_border(g) && mesh_.is_border(mesh_.opposite(mesh_.next(g))) &&
          mesh_.is_border(mesh_.opposite(mesh_.prev(g))))
        return false;
    if (mesh_.is_border(h) || mesh_.is_border(o)) return true;
    // An inner edge between two boundary vertices, a tetrahedron, or two faces back to back.
    if (mesh_.is_border(v0) && mesh_.is_border(v1)) return false;
    if (CGAL::is_tetrahedron(h, mesh_)) return false;
    return !(mesh_.next(h) == mesh_.opposite(mesh_.prev(o)) && mesh_.prev(h) == mesh_.opposite(mesh_.next(o)));
  }

  /// Collapses edge e into its end b, which keeps its identity (fixed flag, origin) and goes to
  /// `hit`.
  void collapse_into(EdgeIndex e, VertexIndex b, const SkinProjector::Hit& hit) {
    const char keep_fixed = fixed_[b];
    const int keep_origin = origin_[b];
    // collapse_edge keeps one of the two vertex handles; give it b's identity.
    const VertexIndex kept = CGAL::Euler::collapse_edge(e, mesh_);
    fixed_[kept] = keep_fixed;
    origin_[kept] = keep_origin;
    place(kept, hit, true);
    ++stats.collapses;
  }

  void collapse_short_edges() {
    std::vector<std::pair<double, EdgeIndex>> todo;
    for (const EdgeIndex e : mesh_.edges()) {
      if (mesh_.is_border(e)) continue;
      const HalfedgeIndex h = mesh_.halfedge(e);
      const double ratio = length(h) / target(h);
      if (ratio < 4.0 / 5.0) todo.emplace_back(ratio, e);
    }
    std::sort(todo.begin(), todo.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& item : todo) {
      const EdgeIndex e = item.second;
      if (mesh_.is_removed(e) || mesh_.is_border(e)) continue;
      const HalfedgeIndex h = mesh_.halfedge(e);
      if (length(h) >= 4.0 / 5.0 * target(h)) continue;
      VertexIndex a = mesh_.source(h), b = mesh_.target(h);  // a goes, b stays
      if (fixed_[a] && fixed_[b]) continue;
      if (fixed_[a]) std::swap(a, b);
      // The merged vertex goes to the middle of the edge, projected onto the surface (b's place
      // when b is fixed). No unacceptable faces, and no angle below ~6 degrees unless one was
      // already there (collapsing is how needles go away). Most candidates fail these tests,
      // so they are tried first on the unprojected middle (which lies within ~h^2/R of the
      // surface): only the candidates that pass there pay for the projection. The link
      // condition (a collapse must not pinch the surface) is tested last, on the candidates
      // that passed them.
      const auto collapse_if_linked = [&](const SkinProjector::Hit& hit) {
        if (link_condition(e)) collapse_into(e, b, hit);
      };
      auto acceptable = [&](const SkinProjector::Hit& at) {
        double before_a = 0.0, after_a = 0.0, before_b = kNoFace, after_b = kNoFace;
        if (!move_is_safe(a, b, at.point, at.normal, at.size, &before_a, &after_a)) return false;
        if (!fixed_[b] && !move_is_safe(b, a, at.point, at.normal, at.size, &before_b, &after_b)) return false;
        return std::min(after_a, after_b) >= std::min({kMinMoveAngle, before_a, before_b});
      };
      SkinProjector::Hit hit{pos(b), size_[b], normal_[b], hint_[b]};
      if (!fixed_[b] && item.first < kHalfedgeCollapse && acceptable(hit)) {
        collapse_if_linked(hit);
        continue;
      }
      if (!fixed_[b]) {
        const Vec n = normal_[a] + normal_[b];
        const SkinProjector::Hit guess{0.5 * (pos(a) + pos(b)), 0.5 * (size_[a] + size_[b]),
                                       n.squaredNorm() > 0.0 ? Vec(n.normalized()) : normal_[b], hint_[b]};
        if (!acceptable(guess)) continue;
        hit = surface_.project(guess.point, hint_[b]);
      }
      if (acceptable(hit)) collapse_if_linked(hit);
    }
  }

  int valence(VertexIndex v) const { return static_cast<int>(mesh_.degree(v)); }
  // Boundary vertices are exactly the fixed ones: boundary edges are never split or collapsed.
  int target_valence(VertexIndex v) const { return fixed_[v] ? 4 : 6; }

  /// Whether to flip h (a->b in face a,b,c; b->a in face b,a,d; the faces after it are (a,d,c)
  /// and (d,b,c)): `wanted(min_before, min_after)`, on the smallest angle measures of the two
  /// faces before and after, and the flip is valid: the new faces are acceptable and the edge
  /// c-d does not exist yet. The angle test comes first: most edges fail it, and it is the
  /// cheapest.
  template <class Wanted>
  bool flip_is_wanted(HalfedgeIndex h, Wanted&& wanted) const {
    const HalfedgeIndex o = mesh_.opposite(h);
    const VertexIndex a = mesh_.source(h), b = mesh_.target(h);
    const VertexIndex c = mesh_.target(mesh_.next(h)), d = mesh_.target(mesh_.next(o));
    if (c == d) return false;
    const Vec pa = pos(a), pb = pos(b), pc = pos(c), pd = pos(d);
    const double min_before = std::min(min_angle_measure(pa, pb, pc), min_angle_measure(pb, pa, pd));
    const double min_after = std::min(min_angle_measure(pa, pd, pc), min_angle_measure(pd, pb, pc));
    if (!wanted(min_before, min_after)) return false;
    if (mesh_.halfedge(c, d) != Mesh::null_halfedge()) return false;
    if (!face_ok(pa, pd, pc, normal_[a], normal_[d], normal_[c]) || !face_ok(pd, pb, pc, normal_[d], normal_[b], normal_[c]))
      return false;
    // Keep the shape: the new diagonal must not cut much deeper than the old one (the two new
    // faces may not bend against each other by more than 60 degrees).
    const Vec m0 = tri_normal(pa, pd, pc), m1 = tri_normal(pd, pb, pc);
    return m0.dot(m1) >= 0.5 * m0.norm() * m1.norm();
  }

  void flip_for_valence() {
    // The valences, counted once (CGAL's degree() walks round the vertex) and kept up to
    // date by the flips.
    std::vector<int> degree(mesh_.number_of_vertices() + mesh_.number_of_removed_vertices(), 0);
    for (const VertexIndex v : mesh_.vertices()) degree[static_cast<std::size_t>(v.idx())] = valence(v);
    auto deg = [&](VertexIndex v) -> int& { return degree[static_cast<std::size_t>(v.idx())]; };
    for (const EdgeIndex e : mesh_.edges()) {
      if (mesh_.is_border(e)) continue;
      const HalfedgeIndex h = mesh_.halfedge(e);
      const HalfedgeIndex o = mesh_.opposite(h);
      const VertexIndex a = mesh_.source(h), b = mesh_.target(h);
      const VertexIndex c = mesh_.target(mesh_.next(h)), d = mesh_.target(mesh_.next(o));
      auto dev = [&](VertexIndex v, int delta) {
        const int x = deg(v) + delta - target_valence(v);
        return x * x;
      };
      const int before = dev(a, 0) + dev(b, 0) + dev(c, 0) + dev(d, 0);
      const int after = dev(a, -1) + dev(b, -1) + dev(c, 1) + dev(d, 1);
      if (after >= before) continue;
      if (deg(a) <= 3 || deg(b) <= 3) continue;
      // Valence alone may trade a good triangle pair for a bad one on a graded mesh.
      if (!flip_is_wanted(h, [](double q0, double q1) {
            return q1 >= kMinValenceFlipAngle && radians_of(q1) >= 0.5 * radians_of(q0);
          }))
        continue;
      CGAL::Euler::flip_edge(h, mesh_);
      --deg(a), --deg(b), ++deg(c), ++deg(d);
      ++stats.flips;
    }
  }

  void flip_for_angles() {
    for (int pass = 0; pass < 3; ++pass) {
      int flips = 0;
      for (const EdgeIndex e : mesh_.edges()) {
        if (mesh_.is_border(e)) continue;
        const HalfedgeIndex h = mesh_.halfedge(e);
        // (the measure is monotone in the angle: q1 <= q0 settles most edges without asin;
        // the valences, which walk round both ends, only for the flips wanted)
        if (!flip_is_wanted(h, [](double q0, double q1) { return q1 > q0 && radians_of(q1) > radians_of(q0) + 1e-3; }))
          continue;
        if (valence(mesh_.source(h)) <= 3 || valence(mesh_.target(h)) <= 3) continue;
        CGAL::Euler::flip_edge(h, mesh_);
        ++stats.flips;
        ++flips;
      }
      if (flips == 0) return;
    }
  }

  /// Largest angle of the face of h, and the halfedge opposite it (its longest edge).
  HalfedgeIndex longest_edge(HalfedgeIndex h) const {
    HalfedgeIndex best = h;
    for (int k = 0; k < 2; ++k) {
      h = mesh_.next(h);
      if (length(h) > length(best)) best = h;
    }
    return best;
  }

  /// Faces around v with v at p (the normal there np), skipping those that hold `other`: how
  /// many are unacceptable (face_ok) and their smallest angle. Lexicographic: fewer bad faces
  /// first, then the larger smallest angle.
  struct StarQuality {
    int bad = 0;
    double min = kNoFace;
    void add(const StarQuality& o) { bad += o.bad, min = std::min(min, o.min); }
    bool better_than(const StarQuality& o) const { return bad != o.bad ? bad < o.bad : min > o.min; }
  };
  StarQuality star_quality(VertexIndex v, VertexIndex other, const Vec& p, const Vec& np) const {
    StarQuality q;
    for_star(v, other, [&](VertexIndex a, VertexIndex b) {
      const Vec pa = pos(a), pb = pos(b);
      q.bad += face_ok(pa, p, pb, normal_[a], np, normal_[b]) ? 0 : 1;
      q.min = std::min(q.min, min_angle_measure(pa, p, pb));
    });
    return q;
  }

  /// Collapses edge e moving `a` onto `b` (b keeps its position) when the faces left around b
  /// are better (StarQuality) than the faces around a and b now; returns whether it did.
  bool collapse_onto(EdgeIndex e, VertexIndex a, VertexIndex b) {
    if (fixed_[a]) return false;
    if (!link_condition(e)) return false;
    const Vec pb = pos(b);
    StarQuality before = star_quality(a, Mesh::null_vertex(), pos(a), normal_[a]);
    before.add(star_quality(b, Mesh::null_vertex(), pb, normal_[b]));
    StarQuality after = star_quality(a, b, pb, normal_[b]);
    after.add(star_quality(b, a, pb, normal_[b]));
    if (!after.better_than(before)) return false;
    collapse_into(e, b, {pb, size_[b], normal_[b], hint_[b]});
    return true;
  }

  /// Flips h when the two new faces are better (StarQuality of the pair) than the two old.
  bool flip_if_better(HalfedgeIndex h) {
    const HalfedgeIndex o = mesh_.opposite(h);
    const VertexIndex a = mesh_.source(h), b = mesh_.target(h);
    const VertexIndex c = mesh_.target(mesh_.next(h)), d = mesh_.target(mesh_.next(o));
    if (c == d || mesh_.halfedge(c, d) != Mesh::null_halfedge()) return false;
    if (valence(a) <= 3 || valence(b) <= 3) return false;
    const Vec pa = pos(a), pb = pos(b), pc = pos(c), pd = pos(d);
    auto pair = [&](const Vec& x0, const Vec& x1, const Vec& x2, VertexIndex v0, VertexIndex v1, VertexIndex v2,
                    const Vec& y0, const Vec& y1, const Vec& y2, VertexIndex w0, VertexIndex w1, VertexIndex w2) {
      StarQuality q;
      q.bad = (face_ok(x0, x1, x2, normal_[v0], normal_[v1], normal_[v2]) ? 0 : 1) +
              (face_ok(y0, y1, y2, normal_[w0], normal_[w1], normal_[w2]) ? 0 : 1);
      q.min = std::min(min_angle_measure(x0, x1, x2), min_angle_measure(y0, y1, y2));
      return q;
    };
    const StarQuality before = pair(pa, pb, pc, a, b, c, pb, pa, pd, b, a, d);
    const StarQuality after = pair(pa, pd, pc, a, d, c, pd, pb, pc, d, b, c);
    if (!after.better_than(before)) return false;
    // Keep the shape where the old pair was sound: no new crease sharper than 60 degrees.
    const Vec m0 = tri_normal(pa, pd, pc), m1 = tri_normal(pd, pb, pc);
    if (before.bad == 0 && m0.dot(m1) < 0.5 * m0.norm() * m1.norm()) return false;
    CGAL::Euler::flip_edge(h, mesh_);
    ++stats.flips;
    return true;
  }

  /// Folds the local tests let through (two faces crossing each other in a tight crease of a
  /// large joint): the vertices of the crossing faces and their neighbours are moved to the
  /// centroid of their neighbours and projected back onto the surface (three Gauss-Seidel
  /// sweeps), then the sliver pass runs again; up to three rounds while crossings remain.
  void repair_folds() {
    for (int round = 0; round < 3; ++round) {
      std::vector<std::pair<FaceIndex, FaceIndex>> pairs;
      CGAL::Polygon_mesh_processing::self_intersections(mesh_, std::back_inserter(pairs));
      // Neighbours folded onto each other (their normals more than kFoldTurn apart) do not
      // cross, but no smooth skin turns that sharply between two faces, and TetGen can only
      // put a flat tetrahedron into such a crease.
      const std::vector<EdgeIndex> folds = fold_edges();
      for (const EdgeIndex e : folds)
        pairs.emplace_back(mesh_.face(mesh_.halfedge(e)), mesh_.face(mesh_.opposite(mesh_.halfedge(e))));
      if (pairs.empty()) return;
      std::vector<char> mark(mesh_.number_of_vertices() + mesh_.number_of_removed_vertices(), 0);
      for (const auto& [f, g] : pairs)
        for (const FaceIndex face : {f, g})
          for (const VertexIndex v : CGAL::vertices_around_face(mesh_.halfedge(face), mesh_)) {
            mark[static_cast<std::size_t>(v.idx())] = 1;
            for (const VertexIndex w : CGAL::vertices_around_target(mesh_.halfedge(v), mesh_))
              mark[static_cast<std::size_t>(w.idx())] = 1;
          }
      for (int sweep = 0; sweep < 3; ++sweep)
        for (const VertexIndex v : mesh_.vertices()) {
          if (!mark[static_cast<std::size_t>(v.idx())] || fixed_[v]) continue;
          Vec centroid = Vec::Zero();
          int n = 0;
          for (const VertexIndex w : CGAL::vertices_around_target(mesh_.halfedge(v), mesh_)) centroid += pos(w), ++n;
          if (n == 0) continue;
          place(v, surface_.project(centroid / n, hint_[v]), true);
        }
      // Smoothing projects back onto the surface, which may put a fold's vertices on the same
      // side again where the skin nearly touches itself (a handle's thin gap): a fold left is
      // flipped away, or its edge collapsed onto the end that gives the better faces.
      for (const EdgeIndex e : fold_edges()) {
        if (mesh_.is_removed(e) || mesh_.is_border(e) || !is_fold(mesh_.halfedge(e))) continue;
        const HalfedgeIndex h = mesh_.halfedge(e);
        const VertexIndex a = mesh_.source(h), b = mesh_.target(h);
        if (!flip_if_better(h)) collapse_onto(e, a, b) || collapse_onto(e, b, a);
      }
      remove_slivers();
    }
  }

  /// Whether the two faces of h turn by more than kFoldTurn.
  bool is_fold(HalfedgeIndex h) const {
    const HalfedgeIndex hg = mesh_.opposite(h);
    const Vec nf = tri_normal(pos(mesh_.source(h)), pos(mesh_.target(h)), pos(mesh_.target(mesh_.next(h))));
    const Vec ng = tri_normal(pos(mesh_.source(hg)), pos(mesh_.target(hg)), pos(mesh_.target(mesh_.next(hg))));
    return nf.dot(ng) < std::cos(kFoldTurn) * nf.norm() * ng.norm();
  }

  /// The inner edges whose two faces turn by more than kFoldTurn.
  std::vector<EdgeIndex> fold_edges() const {
    std::vector<EdgeIndex> out;
    for (const EdgeIndex e : mesh_.edges())
      if (!mesh_.is_border(e) && is_fold(mesh_.halfedge(e))) out.push_back(e);
    return out;
  }

  /// Collapses the edges whose ends are one point to the meshers (shorter than kCoincident x
  /// the target size: CGAL's marching tetrahedra leave some, down to 1e-8 of an edge apart),
  /// whatever the faces' quality, since next to nothing moves. The quality rules of the other
  /// collapses refuse them where three vertices sit on one point (a chain of needles: each
  /// collapse leaves another needle, no better than before). Such needles make TetGen merge points and fail once the
  /// pieces' surfaces are put together.
  void merge_coincident() {
    for (int pass = 0; pass < 8; ++pass) {
      std::vector<EdgeIndex> todo;
      for (const EdgeIndex e : mesh_.edges())
        if (!mesh_.is_border(e) && length(mesh_.halfedge(e)) < kCoincident * target(mesh_.halfedge(e))) todo.push_back(e);
      int merged = 0;
      for (const EdgeIndex e : todo) {
        if (mesh_.is_removed(e) || mesh_.is_border(e)) continue;
        const HalfedgeIndex h = mesh_.halfedge(e);
        if (!(length(h) < kCoincident * target(h))) continue;
        VertexIndex a = mesh_.source(h), b = mesh_.target(h);  // a goes, b stays
        if (fixed_[a] && fixed_[b]) continue;
        if (fixed_[a]) std::swap(a, b);
        if (!link_condition(e)) continue;
        collapse_into(e, b, {pos(b), size_[b], normal_[b], hint_[b]});
        ++merged;
      }
      if (merged == 0) return;
    }
  }

  /// Last pass against slivers (a triangle under kSliverAngle): the remesher's own rules (sizes,
  /// valence, the flips' shape rule) can leave a needle or a cap in a tight crease, and one
  /// such triangle is enough to make TetGen fail on the closed piece. A needle's shortest
  /// edge is collapsed onto whichever end gives the better faces; a cap's longest edge is
  /// flipped; a sliver next to an interior vertex of valence 3 loses that vertex.
  void remove_slivers() {
    merge_coincident();
    for (int pass = 0; pass < 6; ++pass) {
      std::vector<std::pair<double, FaceIndex>> bad;
      for (const FaceIndex f : mesh_.faces()) {
        const HalfedgeIndex h = mesh_.halfedge(f);
        const double q = min_angle_measure(pos(mesh_.source(h)), pos(mesh_.target(h)), pos(mesh_.target(mesh_.next(h))));
        if (q < kSliverAngle) bad.emplace_back(q, f);
      }
      if (bad.empty()) return;
      std::sort(bad.begin(), bad.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      int changed = 0;
      for (const auto& [q0, f] : bad) {
        if (mesh_.is_removed(f)) continue;
        const HalfedgeIndex h0 = mesh_.halfedge(f);
        const VertexIndex corner[3] = {mesh_.source(h0), mesh_.target(h0), mesh_.target(mesh_.next(h0))};
        const double q = min_angle_measure(pos(corner[0]), pos(corner[1]), pos(corner[2]));
        if (!(q < kSliverAngle)) continue;
        // Valence-3 interior vertices: their three faces can only be fixed by removing them.
        bool done = false;
        for (const VertexIndex v : corner) {
          if (done || fixed_[v] || mesh_.is_border(v) || valence(v) != 3) continue;
          std::vector<HalfedgeIndex> spokes;  // collected first: a collapse invalidates the circulator
          for (const HalfedgeIndex hv : CGAL::halfedges_around_target(mesh_.halfedge(v), mesh_)) spokes.push_back(hv);
          for (const HalfedgeIndex hv : spokes)
            if (!done) done = collapse_onto(mesh_.edge(hv), v, mesh_.source(hv));
        }
        if (done) {
          ++changed;
          continue;  // h0 may be gone
        }
        // Needle: the shortest edge is much shorter than the longest.
        const HalfedgeIndex hl = longest_edge(h0);
        HalfedgeIndex hs = h0;
        for (HalfedgeIndex h = mesh_.next(h0); h != h0; h = mesh_.next(h))
          if (length(h) < length(hs)) hs = h;
        if (length(hs) < 0.35 * length(hl) && !mesh_.is_border(mesh_.edge(hs))) {
          const EdgeIndex e = mesh_.edge(hs);
          const VertexIndex a = mesh_.source(hs), b = mesh_.target(hs);
          done = collapse_onto(e, a, b) || collapse_onto(e, b, a);
        }
        // Cap: flip the longest edge.
        if (!done && !mesh_.is_border(mesh_.edge(hl))) done = flip_if_better(hl);
        changed += done;
      }
      if (changed == 0) return;
    }
  }

  /// Tangential relaxation towards the density-weighted (1/h^2) centroid of the incident face
  /// centroids, then back onto the surface. Jacobi style: all targets from the old positions.
  /// Settled vertices (a move under kSettled x the target size) stay where they are.
  void relax(int rounds) {
    for (int round = 0; round < rounds; ++round) {
      std::vector<std::pair<VertexIndex, Vec>> moves;
      moves.reserve(mesh_.number_of_vertices());
      for (const VertexIndex v : mesh_.vertices()) {
        if (fixed_[v]) continue;
        Vec centroid = Vec::Zero();
        double weight = 0.0;
        for (const FaceIndex f : CGAL::faces_around_target(mesh_.halfedge(v), mesh_)) {
          if (f == Mesh::null_face()) continue;
          const HalfedgeIndex fh = mesh_.halfedge(f);
          const VertexIndex x = mesh_.source(fh), y = mesh_.target(fh), z = mesh_.target(mesh_.next(fh));
          const Vec px = pos(x), py = pos(y), pz = pos(z);
          const double area = 0.5 * tri_normal(px, py, pz).norm();
          const double h = (size_[x] + size_[y] + size_[z]) / 3.0;
          const double w = area / (h * h);
          centroid += w * (px + py + pz) / 3.0;
          weight += w;
        }
        if (!(weight > 0.0)) continue;
        const Vec p = pos(v);
        const Vec& n = normal_[v];
        Vec delta = centroid / weight - p;
        delta -= delta.dot(n) * n;
        if (delta.squaredNorm() < kSettled * kSettled * size_[v] * size_[v]) continue;
        moves.emplace_back(v, p + delta);
      }
      // The moves are projected first, all together (project_all's order is kinder to the
      // caches), then tried in vertex order: a projection does not depend on the moves
      // before it.
      std::vector<Vec> targets(moves.size());
      std::vector<int> hints(moves.size());
      for (std::size_t i = 0; i < moves.size(); ++i) targets[i] = moves[i].second, hints[i] = hint_[moves[i].first];
      const std::vector<SkinProjector::Hit> hits = surface_.project_all(targets, hints);
      for (std::size_t i = 0; i < moves.size(); ++i) {
        const VertexIndex v = moves[i].first;
        const SkinProjector::Hit& hit = hits[i];
        double before = 0.0, after = 0.0;
        if (!move_is_safe(v, Mesh::null_vertex(), hit.point, hit.normal, std::numeric_limits<double>::infinity(),
                          &before, &after))
          continue;
        if (after < std::min(kMinMoveAngle, before)) continue;
        place(v, hit, true);
      }
    }
  }
};

}  // namespace

struct SkinProjector::Impl {
  const core::SurfaceMesh& reference;
  const MixedComplex& skin;
  const std::vector<int>& face_cell;
  const std::vector<int>& face_zone;
  const std::vector<Collar>& collars;
  const std::vector<double>& sizes;
  TriangleBvh tree;
  DirectedEdges around;  ///< faces around each reference vertex (the face of each out-edge)
  Vec lo, hi;             ///< the reference's bounding box (project_all's Morton curve)

  Impl(const core::SurfaceMesh& r, const MixedComplex& k, const std::vector<int>& fc, const std::vector<int>& fz,
       const std::vector<Collar>& c, const std::vector<double>& s)
      : reference(r), skin(k), face_cell(fc), face_zone(fz), collars(c), sizes(s), tree(r), around(r),
        lo(Vec::Constant(std::numeric_limits<double>::infinity())), hi(-lo) {
    for (const Vec& p : r.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }

  /// SkinProjector::project; *zone (when not null) gets the collar zone it used (-1: none).
  SkinProjector::Hit project(const Vec& x, int hint, int* zone) const;

  Vec corner(std::size_t f, int k) const {
    return reference.positions[static_cast<std::size_t>(reference.triangles[f][static_cast<std::size_t>(k)])];
  }

  /// Walks from face f towards x: while the closest point of f is on a vertex or an edge, moves
  /// to the face around that feature that is closer to x. Ends in a local minimum (or after a
  /// bounded number of steps) with its closest point in *q.
  std::size_t descend(const Vec& x, std::size_t f, Vec* q) const {
    int feature = 6;
    *q = closest_on_triangle(x, corner(f, 0), corner(f, 1), corner(f, 2), &feature);
    double best = (x - *q).squaredNorm();
    for (int step = 0; step < 32 && feature != 6; ++step) {
      const auto& t = reference.triangles[f];
      const int k = feature < 3 ? feature : feature - 3;
      const int ends[2] = {t[static_cast<std::size_t>(k)], feature < 3 ? -1 : t[static_cast<std::size_t>((k + 1) % 3)]};
      std::size_t next = f;
      Vec next_q = *q;
      int next_feature = feature;
      for (const int v : ends) {
        if (v < 0) continue;
        for (int i = around.begin(v); i < around.end(v); ++i) {
          const std::size_t g = static_cast<std::size_t>(around.face(i));
          if (g == f) continue;
          int feature_g = 6;
          const Vec p = closest_on_triangle(x, corner(g, 0), corner(g, 1), corner(g, 2), &feature_g);
          const double d = (x - p).squaredNorm();
          if (d < best) best = d, next = g, next_q = p, next_feature = feature_g;
        }
      }
      if (next == f) break;
      f = next, *q = next_q, feature = next_feature;
    }
    return f;
  }

  /// The closest point on the reference mesh (exact, TriangleBvh). A local descent from face
  /// `hint` (when valid) gives the search a tight bound, which makes nearby queries fast; the
  /// tree still finds the global closest point when the descent stops in a local minimum.
  void closest_global(const Vec& x, int hint, Vec* q, std::size_t* face) const {
    TriangleBvh::Hit bound;
    if (hint >= 0 && static_cast<std::size_t>(hint) < reference.triangles.size())
      bound.face = static_cast<int>(descend(x, static_cast<std::size_t>(hint), &bound.point));
    const TriangleBvh::Hit hit = tree.closest(x, bound);
    *face = static_cast<std::size_t>(hit.face);
    *q = hit.point;
  }

  /// The size field at q in face f (barycentric interpolation).
  double size_at(const Vec& q, std::size_t f) const {
    const auto& t = reference.triangles[f];
    const Vec a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
    const Vec n = (b - a).cross(c - a);
    const double nn = n.squaredNorm();
    double wa = 1.0 / 3.0, wb = 1.0 / 3.0, wc = 1.0 / 3.0;
    if (nn > 0.0) {
      wa = std::clamp((c - b).cross(q - b).dot(n) / nn, 0.0, 1.0);
      wb = std::clamp((a - c).cross(q - c).dot(n) / nn, 0.0, 1.0);
      wc = std::max(0.0, 1.0 - wa - wb);
    }
    return wa * sizes[static_cast<std::size_t>(t[0])] + wb * sizes[static_cast<std::size_t>(t[1])] +
           wc * sizes[static_cast<std::size_t>(t[2])];
  }
};

SkinProjector::SkinProjector(const core::SurfaceMesh& reference, const MixedComplex& skin,
                             const std::vector<int>& face_cell, const std::vector<int>& face_zone,
                             const std::vector<Collar>& collars, const std::vector<double>& sizes)
    : impl_(std::make_unique<Impl>(reference, skin, face_cell, face_zone, collars, sizes)) {}

SkinProjector::~SkinProjector() = default;

SkinProjector::Hit SkinProjector::Impl::project(const Vec& x, int hint, int* zone_out) const {
  const Impl& m = *this;
  Vec q;
  std::size_t face = 0;
  // The closest point on the reference mesh, searched globally (TriangleBvh); the neighbour
  // descent from `hint` only bounds that search. The descent alone, or a Newton snap onto the
  // exact skin, would be faster but not robust: the descent stops in local minima and the snap
  // can land on another sheet of a cell's quadric, which folds the mesh (self-intersections,
  // runaway splitting). With the ports placed clear of other balls (TreeModel::skin_shrink),
  // the collars are identities.
  m.closest_global(x, hint, &q, &face);
  Vec normal = (m.corner(face, 1) - m.corner(face, 0)).cross(m.corner(face, 2) - m.corner(face, 0));
  const int zone = m.face_zone[face];
  if (zone_out) *zone_out = zone;
  if (zone >= 0) {
    m.closest_global(m.collars[static_cast<std::size_t>(zone)].invert(x), static_cast<int>(face), &q, &face);
    normal = (m.corner(face, 1) - m.corner(face, 0)).cross(m.corner(face, 2) - m.corner(face, 0));
    q = m.collars[static_cast<std::size_t>(zone)].apply(q);
  } else {
    // The exact skin's normal at q (its mixed cell's quadric gradient): the reference faces'
    // normals are those of CGAL's marching-tetrahedra triangles, tilted by tens of degrees
    // in creases, and the remesher's fold tests (face_ok) would trust them.
    const int cell = m.skin.locate(q, m.face_cell[face]);
    if (cell >= 0) {
      const Vec g = m.skin.quadrics[static_cast<std::size_t>(m.skin.quadric[static_cast<std::size_t>(cell)])].gradient(q);
      if (g.dot(normal) > 0.0 && g.norm() > 0.0) normal = g;
    }
  }
  return {q, m.size_at(q, face), normal.normalized(), static_cast<int>(face)};
}

SkinProjector::Hit SkinProjector::project(const Vec& x, int hint) const { return impl_->project(x, hint, nullptr); }

std::vector<SkinProjector::Hit> SkinProjector::project_all(const std::vector<Vec>& x, const std::vector<int>& hints) const {
  AM_ASSERT(x.size() == hints.size(), "project_all: one hint per point");
  const Impl& m = *impl_;
  std::vector<std::pair<std::uint64_t, std::size_t>> order(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) order[i] = {morton_key(x[i], m.lo, m.hi), i};
  std::sort(order.begin(), order.end());
  std::vector<Hit> out(x.size());
  for (const auto& [key, i] : order) out[i] = m.project(x[i], hints[i], nullptr);
  return out;
}

std::vector<int> SkinProjector::vertex_hints(const core::SurfaceMesh& mesh) const {
  const Impl& m = *impl_;
  std::vector<int> hints(mesh.positions.size(), -1);
  const std::size_t n = std::min(mesh.positions.size(), m.reference.positions.size());
  for (std::size_t v = 0; v < n; ++v) {
    const int i = static_cast<int>(v);
    if (mesh.positions[v] == m.reference.positions[v] && m.around.begin(i) < m.around.end(i))
      hints[v] = m.around.face(m.around.begin(i));
  }
  return hints;
}

bool SkinProjector::is_own_projection(const Vec& x, int hint) const {
  const Impl& m = *impl_;
  if (hint < 0 || static_cast<std::size_t>(hint) >= m.reference.triangles.size()) return false;
  if (m.face_zone[static_cast<std::size_t>(hint)] >= 0) return false;
  for (int k = 0; k < 3; ++k)
    if (m.corner(static_cast<std::size_t>(hint), k) == x) return true;
  return false;
}

SkinProjector::Hit SkinProjector::project_exact(const Vec& x, int hint, bool* exact) const {
  const Impl& m = *impl_;
  if (exact) *exact = false;
  // The collar zone as project() decides it, from the reference face closest to x itself; the
  // face it ends on (closest to x pulled back through that collar) gives the cell to start
  // from. Newton from x itself (near the true surface: a vertex, or the midpoint of an edge
  // whose ends are on it); the reference is up to a few tenths of an edge off.
  int zone = -1;
  const Hit fallback = m.project(x, hint, &zone);
  const Collar* collar = zone >= 0 ? &m.collars[static_cast<std::size_t>(zone)] : nullptr;
  const Vec plain = collar ? collar->invert(x) : x;
  int cell = m.face_cell[static_cast<std::size_t>(fallback.face)];
  const Vec s = m.skin.snap(plain, &cell);
  if (!s.allFinite() || (s - plain).norm() > fallback.size) return fallback;
  // The cell holding the result (a neighbour of the last one when it ended on their common
  // face), whose quadric must vanish there: the skin is continuous across cells.
  cell = m.skin.locate(s, cell);
  if (cell < 0) return fallback;
  // Settled: on the zero set of the quadric of the cell it ends in, to rounding.
  const Quadric& quadric = m.skin.quadrics[static_cast<std::size_t>(m.skin.quadric[static_cast<std::size_t>(cell)])];
  const Vec g = quadric.gradient(s);
  if (!(g.norm() > 0.0) || std::abs(quadric.value(s)) > 1e-9 * g.norm() * fallback.size) return fallback;
  Hit h = fallback;
  h.point = collar ? collar->apply(s) : s;
  if (!collar && g.dot(h.normal) > 0.0) h.normal = g.normalized();
  if (exact) *exact = true;
  return h;
}

core::SurfaceMesh remesh_graded(const core::SurfaceMesh& initial, const std::vector<char>& fixed,
                                const SkinProjector& surface, int iterations, std::size_t max_faces,
                                std::vector<int>* origin, RemeshStats* stats, const std::vector<int>* hints) {
  AM_ASSERT(fixed.size() == initial.positions.size(), "remesh_graded: one fixed flag per vertex");
  Remesher r(initial, fixed, surface, max_faces, hints);
  r.run(std::max(1, iterations));
  if (stats) *stats = r.stats;
  return r.result(origin);
}

}  // namespace arbormesh::joints::detail
