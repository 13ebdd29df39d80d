#include "skin_surface.h"

// CGAL's skin surface code keys std::maps and std::sets by handles, i.e. by memory addresses
// (Triangulation_simplex_3::operator<, the marching tetrahedra's edge maps, the incremental
// builder's facet maps), and the triangulated mixed complex it builds depends on that order:
// with the default allocator the same balls gave different meshes from run to run. Every
// allocation CGAL makes in this translation unit therefore comes from a per-thread arena that
// hands out strictly increasing addresses, so address order is allocation order, which is the
// same in every run and on every thread. Must come before any CGAL header (CGAL/memory.h).
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <functional>
#include <new>

namespace arbormesh::joints::detail {

/// One large reserved (not committed) address range per thread, handed out bump-pointer style.
/// Freeing is a no-op; the range is rewound when nothing allocated from it is alive any more
/// (arena_rewind, between skin computations). When it is exhausted, allocations fall back to
/// the heap (correct, but no longer address-ordered).
struct SkinArena {
  static constexpr std::size_t kReserve = std::size_t{8} << 30;  // 8 GiB of address space
  char* base = nullptr;
  std::size_t used = 0;
  std::size_t live = 0;
  bool failed = false;
  void* allocate(std::size_t bytes) {
    if (!base && !failed) {
      void* p = ::mmap(nullptr, kReserve, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
      if (p == MAP_FAILED) failed = true; else base = static_cast<char*>(p);
    }
    const std::size_t size = (bytes + 63) & ~std::size_t{63};
    if (base && used + size <= kReserve) {
      void* p = base + used;
      used += size;
      ++live;
      return p;
    }
    void* p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return p;
  }
  void deallocate(void* p) {
    if (base && static_cast<char*>(p) >= base && static_cast<char*>(p) < base + kReserve) {
      --live;
      return;
    }
    std::free(p);
  }
  /// Rewinds to the start when every allocation was given back (keeps the pages).
  void rewind() {
    if (live == 0) used = 0;
  }
  ~SkinArena() {
    if (base) ::munmap(base, kReserve);
  }
};

inline SkinArena& skin_arena() {
  thread_local SkinArena arena;
  return arena;
}

template <class T>
struct SkinArenaAllocator {
  using value_type = T;
  SkinArenaAllocator() noexcept = default;
  template <class U>
  SkinArenaAllocator(const SkinArenaAllocator<U>&) noexcept {}
  template <class U>
  struct rebind {
    using other = SkinArenaAllocator<U>;
  };
  T* allocate(std::size_t n) { return static_cast<T*>(skin_arena().allocate(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) noexcept { skin_arena().deallocate(p); }
  template <class U>
  bool operator==(const SkinArenaAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const SkinArenaAllocator<U>&) const noexcept { return false; }
};

}  // namespace arbormesh::joints::detail

#define CGAL_ALLOCATOR(T) ::arbormesh::joints::detail::SkinArenaAllocator<T>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Skin_surface_3.h>
#include <CGAL/Skin_surface_polyhedral_items_3.h>
#include <CGAL/exceptions.h>
#include <CGAL/mesh_skin_surface_3.h>
#include <CGAL/subdivide_skin_surface_mesh_3.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "arbormesh/core/error.h"
#include "arbormesh/joints/skin_joint.h"
#include "morton.h"
#include "skin_complex.h"

namespace CGAL {

// CGAL's triangulated mixed complex keys std::maps by simplices of the regular triangulation
// (and by pairs of them), and its operator< on Triangulation_simplex_3 first runs the full
// operator== (for a facet: a neighbour lookup and an index search) before comparing the same
// addresses again: a tenth of a joint's time. These non-template overloads for the one
// triangulation used here are found by argument-dependent lookup and preferred to CGAL's
// templates; they give the same order (dimension, then the smallest and the largest address
// of the simplex's vertices, or of its two cells for a facet) with one pass, so the complex,
// and every mesh built from it, is unchanged. Addresses are taken through operator-> (the
// handle's pointer), never &*handle: CGAL's observer compares with a default simplex whose
// cell handle is null, and binding a reference to it is undefined (UBSan in the sanitizer
// build).
using ArbormeshSkinRegular = Regular_triangulation_3<Skin_surface_traits_3<Exact_predicates_inexact_constructions_kernel>>;
using ArbormeshSkinSimplex = Triangulation_simplex_3<ArbormeshSkinRegular>;

namespace arbormesh_detail {
struct SimplexKey {
  int dimension;
  const void* low;
  const void* high;
};
inline SimplexKey key_of(const ArbormeshSkinSimplex& s) {
  const std::less<const void*> less;
  const int d = s.dimension();
  const void* a = nullptr;
  const void* b = nullptr;
  switch (d) {
    case 0: {
      const ArbormeshSkinRegular::Vertex_handle v = s;
      a = v.operator->();
      break;
    }
    case 1: {
      const ArbormeshSkinRegular::Edge e = s;
      a = e.first->vertex(e.second).operator->();
      b = e.first->vertex(e.third).operator->();
      if (less(b, a)) std::swap(a, b);
      break;
    }
    case 2: {
      const ArbormeshSkinRegular::Facet f = s;
      a = f.first.operator->();
      b = f.first->neighbor(f.second).operator->();
      if (less(b, a)) std::swap(a, b);
      break;
    }
    default: {
      const ArbormeshSkinRegular::Cell_handle c = s;
      a = c.operator->();
      break;
    }
  }
  return {d, a, b};
}
}  // namespace arbormesh_detail

inline bool operator<(ArbormeshSkinSimplex s0, ArbormeshSkinSimplex s1) {
  const arbormesh_detail::SimplexKey a = arbormesh_detail::key_of(s0);
  const arbormesh_detail::SimplexKey b = arbormesh_detail::key_of(s1);
  if (a.dimension != b.dimension) return a.dimension < b.dimension;
  const std::less<const void*> less;
  if (a.low != b.low) return less(a.low, b.low);
  return less(a.high, b.high);
}

inline bool operator==(ArbormeshSkinSimplex s0, ArbormeshSkinSimplex s1) {
  const arbormesh_detail::SimplexKey a = arbormesh_detail::key_of(s0);
  const arbormesh_detail::SimplexKey b = arbormesh_detail::key_of(s1);
  return a.dimension == b.dimension && a.low == b.low && a.high == b.high;
}

}  // namespace CGAL

namespace arbormesh::joints::detail {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Skin_surface_traits_3<Kernel>;
using Skin = CGAL::Skin_surface_3<Traits>;
using BarePoint = Skin::Bare_point;
using WeightedPoint = Skin::Weighted_point;
// The polyhedral items remember the mixed-complex cell of every facet, so that subdivision
// projects new vertices starting from the right cell instead of locating them from scratch
// (twice as fast here).
using Polyhedron = CGAL::Polyhedron_3<Kernel, CGAL::Skin_surface_polyhedral_items_3<Skin>>;

/// SplitMix64: a tiny, portable, deterministic hash for the perturbation directions.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A value in [-1, 1) from (ball, attempt, axis).
double jitter(std::size_t ball, int attempt, int axis) {
  const std::uint64_t h = mix((static_cast<std::uint64_t>(ball) << 8) ^ (static_cast<std::uint64_t>(attempt) << 2) ^
                              static_cast<std::uint64_t>(axis));
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/// The polynomial form of a mixed cell's quadric, read through its public value and gradient:
/// f is quadratic, so f(0), grad f(0) and grad f(e_i) - grad f(0) = m e_i determine it.
Quadric read_quadric(Skin::Quadratic_surface& q) {
  using P = Kernel::Point_3;
  Quadric out;
  out.f0 = q.value(P(0, 0, 0));
  const auto g = q.gradient(P(0, 0, 0));
  out.g0 = Eigen::Vector3d(g.x(), g.y(), g.z());
  const P unit[3] = {P(1, 0, 0), P(0, 1, 0), P(0, 0, 1)};
  for (int i = 0; i < 3; ++i) {
    const auto gi = q.gradient(unit[i]);
    out.m.col(i) = Eigen::Vector3d(gi.x(), gi.y(), gi.z()) - out.g0;
  }
  out.m = 0.5 * (out.m + out.m.transpose());
  return out;
}

/// Addresses -> dense indices 0, 1, 2, ... in insertion order: an open-addressing table
/// (linear probing, power-of-two size, kept at most half full), one allocation for all
/// entries where a node-based map makes one per entry.
class AddressIndex {
 public:
  explicit AddressIndex(std::size_t expected) { rehash(expected); }
  /// The index of p, given the next one when p is new.
  int insert(const void* p) {
    if (2 * (static_cast<std::size_t>(size_) + 1) > slots_.size()) rehash(static_cast<std::size_t>(size_) + 1);
    std::size_t i = slot(p);
    for (; slots_[i].first; i = (i + 1) & mask_)
      if (slots_[i].first == p) return slots_[i].second;
    slots_[i] = {p, size_};
    return size_++;
  }
  /// The index of p, or -1.
  int find(const void* p) const {
    for (std::size_t i = slot(p); slots_[i].first; i = (i + 1) & mask_)
      if (slots_[i].first == p) return slots_[i].second;
    return -1;
  }
  int size() const { return size_; }

 private:
  std::size_t slot(const void* p) const {
    std::uint64_t x = static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(p));
    x ^= x >> 31;
    x *= 0x9E3779B97F4A7C15ull;
    return static_cast<std::size_t>(x >> 20) & mask_;
  }
  void rehash(std::size_t expected) {
    std::size_t n = 16;
    while (n < 2 * expected) n *= 2;
    std::vector<std::pair<const void*, int>> old(n, {nullptr, -1});
    old.swap(slots_);
    mask_ = n - 1;
    for (const auto& [p, index] : old) {
      if (!p) continue;
      std::size_t i = slot(p);
      while (slots_[i].first) i = (i + 1) & mask_;
      slots_[i] = {p, index};
    }
  }
  std::vector<std::pair<const void*, int>> slots_;
  std::size_t mask_ = 0;
  int size_ = 0;
};

/// Flattens the triangulated mixed complex and reads one quadric per mixed cell. Returns the
/// cell index of every TMC cell handle (for the facets' start cells).
AddressIndex read_complex(Skin& skin, MixedComplex& out) {
  std::vector<Quadric>& quadrics = out.quadrics;
  auto& tmc = skin.triangulated_mixed_complex();
  AddressIndex cell_index(tmc.number_of_cells());  // an upper bound: no rehashing
  AddressIndex quadric_index(64);
  for (auto c = tmc.finite_cells_begin(); c != tmc.finite_cells_end(); ++c) cell_index.insert(&*c);
  // Each vertex is shared by many cells; reading an exact-kernel point allocates, so every
  // vertex is read once.
  AddressIndex vertex_index(tmc.number_of_vertices());
  std::vector<Eigen::Vector3d> vertex_position;
  vertex_position.reserve(tmc.number_of_vertices());
  for (auto v = tmc.finite_vertices_begin(); v != tmc.finite_vertices_end(); ++v) {
    vertex_index.insert(&*v);
    const auto& p = v->point();
    vertex_position.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  }
  const std::size_t n = static_cast<std::size_t>(cell_index.size());
  out.cells.resize(n);
  out.neighbours.resize(n);
  out.quadric.resize(n);
  std::size_t i = 0;  // finite cells come in the order they were numbered
  for (auto c = tmc.finite_cells_begin(); c != tmc.finite_cells_end(); ++c, ++i) {
    for (int k = 0; k < 4; ++k) {
      out.cells[i][static_cast<std::size_t>(k)] =
          vertex_position[static_cast<std::size_t>(vertex_index.find(&*c->vertex(k)))];
      const auto nb = c->neighbor(k);
      out.neighbours[i][static_cast<std::size_t>(k)] = tmc.is_infinite(nb) ? -1 : cell_index.find(&*nb);
    }
    Skin::Quadratic_surface* q = c->info().second.get();
    const int before = quadric_index.size();
    const int index = quadric_index.insert(q);
    if (index == before) quadrics.push_back(read_quadric(*q));
    out.quadric[i] = index;
  }
  return cell_index;
}

core::SurfaceMesh to_surface_mesh(const Polyhedron& p) {
  core::SurfaceMesh m;
  m.positions.reserve(p.size_of_vertices());
  m.triangles.reserve(p.size_of_facets());
  AddressIndex index(p.size_of_vertices());
  for (auto v = p.vertices_begin(); v != p.vertices_end(); ++v) {
    index.insert(&*v);  // the index of m.positions
    const auto& q = v->point();
    m.positions.emplace_back(q.x(), q.y(), q.z());
  }
  for (auto f = p.facets_begin(); f != p.facets_end(); ++f) {
    auto h = f->facet_begin();
    std::array<int, 3> t{};
    int n = 0;
    do {
      if (n < 3) t[static_cast<std::size_t>(n)] = index.find(&*h->vertex());
      ++n;
    } while (++h != f->facet_begin());
    if (n != 3) throw core::ExternalToolError("CGAL skin surface returned a non-triangular facet");
    m.triangles.push_back(t);
  }
  return m;
}

/// Renumbers vertices along a Morton curve through the mesh's bounding box (ties by
/// coordinates) and sorts the faces (each rotated to start at its smallest vertex), permuting
/// `per_face` alike. Not what makes the output deterministic (that is the address-ordered
/// arena above: without it the vertex positions themselves differed), but it gives the meshes
/// an order independent of CGAL's, and one in which neighbours on the surface are mostly
/// neighbours in memory: the remesher's passes and its projections walk the mesh, the
/// reference faces in this order (the lexicographic order before, a thin slab at a time,
/// made mappleT_F_0's joints about 5% slower: waiting on memory).
void canonicalize(core::SurfaceMesh& m, std::vector<int>* per_face) {
  const std::size_t nv = m.positions.size();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Eigen::Vector3d& p : m.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::vector<std::uint64_t> key(nv);
  for (std::size_t i = 0; i < nv; ++i) key[i] = morton_key(m.positions[i], lo, hi);
  std::vector<int> order(nv);
  for (std::size_t i = 0; i < nv; ++i) order[i] = static_cast<int>(i);
  auto less_point = [&](int a, int b) {
    if (key[static_cast<std::size_t>(a)] != key[static_cast<std::size_t>(b)])
      return key[static_cast<std::size_t>(a)] < key[static_cast<std::size_t>(b)];
    const Eigen::Vector3d& p = m.positions[static_cast<std::size_t>(a)];
    const Eigen::Vector3d& q = m.positions[static_cast<std::size_t>(b)];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less_point);
  std::vector<int> new_index(nv);
  std::vector<Eigen::Vector3d> positions(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    new_index[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
    positions[i] = m.positions[static_cast<std::size_t>(order[i])];
  }
  m.positions = std::move(positions);
  for (auto& t : m.triangles) {
    for (int& v : t) v = new_index[static_cast<std::size_t>(v)];
    const auto smallest = std::min_element(t.begin(), t.end());
    std::rotate(t.begin(), smallest, t.end());
  }
  std::vector<int> faces(m.triangles.size());
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<int>(f);
  std::sort(faces.begin(), faces.end(), [&](int a, int b) {
    const auto& ta = m.triangles[static_cast<std::size_t>(a)];
    const auto& tb = m.triangles[static_cast<std::size_t>(b)];
    return ta != tb ? ta < tb : a < b;
  });
  std::vector<std::array<int, 3>> triangles(faces.size());
  std::vector<int> data(per_face ? faces.size() : 0);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    triangles[f] = m.triangles[static_cast<std::size_t>(faces[f])];
    if (per_face) data[f] = (*per_face)[static_cast<std::size_t>(faces[f])];
  }
  m.triangles = std::move(triangles);
  if (per_face) *per_face = std::move(data);
}

void flip_all(core::SurfaceMesh& m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
}

}  // namespace

SkinMeshes mesh_skin_surface(const std::vector<SkinBall>& balls, double shrink, int subdivisions, SkinMesher mesher,
                             double max_bytes) {
  AM_ASSERT(!balls.empty(), "a skin surface needs at least one ball");
  AM_ASSERT(shrink > 0.0 && shrink < 1.0, "skin shrink factor must be in (0, 1)");
  double r_min = balls.front().radius;
  for (const SkinBall& b : balls) r_min = std::min(r_min, b.radius);
  AM_ASSERT(r_min > 0.0, "skin balls need positive radii");

  static constexpr double kRelativeOffsets[] = {1e-7, 1e-5, 1e-3};
  std::string last_error = "invalid mesh";
  int attempt = 0;
  // The double-precision complex first, through all three perturbations (it costs a fraction
  // of CGAL's, and rounding breaks it only in nearly degenerate layouts); then CGAL's.
  const bool own_first = subdivisions == 0 && mesher == SkinMesher::kOwn;
  std::size_t regular_cells = 0;  // of the last complex built (for CGAL's memory estimate)
  for (int pass = own_first ? 0 : 1; pass < 2; ++pass)
  for (int round = 1; round <= 3; ++round) {
    ++attempt;
    skin_arena().rewind();  // nothing of the previous attempt is alive here
    const double offset = kRelativeOffsets[round - 1] * r_min;
    std::vector<WeightedPoint> points;
    points.reserve(balls.size());
    for (std::size_t i = 0; i < balls.size(); ++i) {
      const SkinBall& b = balls[i];
      points.emplace_back(BarePoint(b.centre.x() + offset * jitter(i, round, 0),
                                    b.centre.y() + offset * jitter(i, round, 1),
                                    b.centre.z() + offset * jitter(i, round, 2)),
                          b.radius * b.radius);  // squared radius; see the header on grow_balls
    }
    if (pass == 0) {
      std::vector<GrownBall> grown(points.size());
      for (std::size_t i = 0; i < points.size(); ++i) {
        const auto& p = points[i].point();
        grown[i].centre = Eigen::Vector3d(p.x(), p.y(), p.z());
        grown[i].weight = points[i].weight() / shrink;
      }
      SkinComplexMesh built;
      const bool valid = build_skin_complex(grown, shrink, built, max_bytes);
      regular_cells = built.regular_cells;
      if (!valid) continue;
      SkinMeshes out;
      out.fine = std::move(built.mesh);
      out.fine_cell = std::move(built.face_cell);
      out.complex = std::move(built.complex);
      if (core::enclosed_volume(out.fine) < 0.0) flip_all(out.fine);
      canonicalize(out.fine, &out.fine_cell);
      out.coarse = out.fine;
      out.attempts = attempt;
      return out;
    }
    if (max_bytes > 0.0 && round == 1) {
      if (regular_cells == 0) {
        std::vector<GrownBall> grown(points.size());
        for (std::size_t i = 0; i < points.size(); ++i)
          grown[i] = {Eigen::Vector3d(points[i].point().x(), points[i].point().y(), points[i].point().z()),
                      points[i].weight() / shrink};
        regular_cells = count_regular_cells(grown);
      }
      const double bytes = kCgalMemoryFactor * estimated_complex_bytes(regular_cells) * std::pow(4.0, subdivisions);
      if (bytes > max_bytes)
        throw JointWorkLimitError(
            std::string(own_first ? "rounding broke its skin's double-precision complex, and " : "") +
            "CGAL's skin" + (subdivisions > 0 ? " with " + std::to_string(subdivisions) + " subdivisions" : "") +
            " would take about " + std::to_string(static_cast<long long>(bytes / (1024.0 * 1024.0))) + " MiB (" +
            std::to_string(regular_cells) + " cells of the balls' regular triangulation; limit " +
            std::to_string(static_cast<long long>(max_bytes / (1024.0 * 1024.0))) + " MiB)");
    }
    try {
      Skin skin(points.begin(), points.end(), shrink, /*grow_balls=*/true);
      Polyhedron p;
      CGAL::mesh_skin_surface_3(skin, p);
      if (p.empty() || !p.is_closed() || !p.is_valid()) continue;
      SkinMeshes out;
      if (subdivisions > 0) {
        out.coarse = to_surface_mesh(p);
        CGAL::subdivide_skin_surface_mesh_3(skin, p, subdivisions);
        if (!p.is_closed() || !p.is_valid()) continue;
      }
      out.fine = to_surface_mesh(p);
      const auto cell_index = read_complex(skin, out.complex);
      out.fine_cell.reserve(p.size_of_facets());
      for (auto f = p.facets_begin(); f != p.facets_end(); ++f) {
        out.fine_cell.push_back(std::max(0, cell_index.find(&*f->tmc_ch)));
      }
      // Marching tetrahedra orients facets consistently; make them face outwards.
      if (core::enclosed_volume(out.fine) < 0.0) flip_all(out.fine);
      canonicalize(out.fine, &out.fine_cell);
      if (subdivisions > 0) {
        if (core::enclosed_volume(out.coarse) < 0.0) flip_all(out.coarse);
        canonicalize(out.coarse, nullptr);
      } else {
        out.coarse = out.fine;  // no subdivision: the same mesh
      }
      out.attempts = attempt;
      out.by_cgal = true;
      return out;
    } catch (const CGAL::Failure_exception& e) {
      last_error = e.what();
    }
  }
  throw core::ExternalToolError("CGAL skin surface failed on " + std::to_string(balls.size()) +
                                " balls after " + std::to_string(attempt) + " perturbations: " + last_error);
}

}  // namespace arbormesh::joints::detail
