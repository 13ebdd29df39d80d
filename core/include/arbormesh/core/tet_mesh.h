#pragma once
/// @file tet_mesh.h
/// The exchange type for tetrahedral meshes.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace arbormesh::core {

/// Linear tetrahedra, positively oriented: (p1 - p0) . ((p2 - p0) x (p3 - p0)) > 0.
struct TetMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 4>> tets;
  std::vector<int> tet_tags;  ///< one per tet (piece id)
  /// Boundary triangles (outward), with a tag each (see the producer for the meaning).
  std::vector<std::array<int, 3>> boundary;
  std::vector<int> boundary_tags;
};

/// Signed volume of tet t (positive when correctly oriented).
inline double tet_volume(const TetMesh& m, std::size_t t) {
  const auto& e = m.tets[t];
  const Eigen::Vector3d a = m.positions[e[1]] - m.positions[e[0]];
  const Eigen::Vector3d b = m.positions[e[2]] - m.positions[e[0]];
  const Eigen::Vector3d c = m.positions[e[3]] - m.positions[e[0]];
  return a.dot(b.cross(c)) / 6.0;
}

/// The faces of a set of tetrahedra bucketed by their smallest vertex (linear time): bucket v
/// holds the other two vertices of each face whose smallest vertex is v, once per tetrahedron
/// having it. 8 bytes per face, not a tree node per face. Buckets are independent: different
/// ones may be visited on different threads.
class TetFaceBuckets {
 public:
  /// Vertex ids must be in [0, num_vertices).
  TetFaceBuckets(const std::vector<std::array<int, 4>>& tets, std::size_t num_vertices) : start_(num_vertices + 1, 0) {
    for (const auto& e : tets)
      for (int k = 0; k < 4; ++k) ++start_[static_cast<std::size_t>(face(e, k)[0]) + 1];
    for (std::size_t v = 0; v < num_vertices; ++v) start_[v + 1] += start_[v];
    std::vector<std::size_t> at(start_.begin(), start_.end() - 1);
    rest_.resize(start_[num_vertices]);
    for (const auto& e : tets)
      for (int k = 0; k < 4; ++k) {
        const auto f = face(e, k);
        rest_[at[static_cast<std::size_t>(f[0])]++] = {f[1], f[2]};
      }
  }
  std::size_t num_vertices() const { return start_.size() - 1; }

  /// Calls visit(face, count) once for each distinct face whose smallest vertex is v, with the
  /// face's vertices in increasing order and the number of tetrahedra that have it, in
  /// lexicographic order (sorts the bucket).
  template <class Visit>
  void visit(std::size_t v, Visit&& visit) {
    const auto first = rest_.begin() + static_cast<std::ptrdiff_t>(start_[v]);
    const auto last = rest_.begin() + static_cast<std::ptrdiff_t>(start_[v + 1]);
    std::sort(first, last);
    for (auto i = first; i != last;) {
      auto j = i + 1;
      while (j != last && *j == *i) ++j;
      visit(std::array<int, 3>{static_cast<int>(v), (*i)[0], (*i)[1]}, static_cast<int>(j - i));
      i = j;
    }
  }

 private:
  static std::array<int, 3> face(const std::array<int, 4>& e, int k) {
    std::array<int, 3> f{};
    for (int i = 0, n = 0; i < 4; ++i)
      if (i != k) f[static_cast<std::size_t>(n++)] = e[static_cast<std::size_t>(i)];
    std::sort(f.begin(), f.end());
    return f;
  }
  std::vector<std::size_t> start_;
  std::vector<std::array<int, 2>> rest_;
};

/// Calls visit(face, count) once for each distinct face of `tets`, with the face's vertices in
/// increasing order and the number of tetrahedra that have it; faces come in lexicographic
/// order (TetFaceBuckets, one bucket after the other). Vertex ids must be in [0, num_vertices).
template <class Visit>
void visit_tet_faces(const std::vector<std::array<int, 4>>& tets, std::size_t num_vertices, Visit&& visit) {
  TetFaceBuckets buckets(tets, num_vertices);
  for (std::size_t v = 0; v < num_vertices; ++v) buckets.visit(v, visit);
}

}  // namespace arbormesh::core
