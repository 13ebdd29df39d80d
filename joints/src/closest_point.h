// Exact closest-point queries on a triangle mesh: a bounding-volume hierarchy over its faces,
// searched nearest box first. Plain C++ (no CGAL): the remesher projects every new vertex with it.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::joints::detail {

/// Closest point to p on triangle (a, b, c) (Voronoi regions of the corners and edges).
/// `feature` receives 0..2 for a corner (a, b, c), 3..5 for an edge (ab, bc, ca), 6 inside.
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c, int* feature);

class TriangleBvh {
 public:
  /// Keeps a reference to `mesh`, which must outlive the hierarchy and not change.
  explicit TriangleBvh(const core::SurfaceMesh& mesh);

  struct Hit {
    Eigen::Vector3d point;
    int face = -1;
    double squared_distance = 0.0;
  };

  /// The closest point of the mesh to x (the first face found at the smallest distance).
  /// `bound`, when its face is valid, is a point known on that face: only strictly closer
  /// faces replace it, and a tight bound prunes most of the tree.
  Hit closest(const Eigen::Vector3d& x, const Hit& bound) const;
  Hit closest(const Eigen::Vector3d& x) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int first = 0;  ///< leaf: first entry of order_; inner: index of the left child (right = left + 1)
    int count = 0;  ///< leaf: number of faces; 0 for an inner node
  };
  void build(int self, int begin, int end, const std::vector<Eigen::Vector3d>& centroids);
  void search(const Eigen::Vector3d& x, Hit& best) const;

  const core::SurfaceMesh& mesh_;
  std::vector<int> order_;  ///< face ids, grouped by leaf
  /// The corners of face order_[i] at 3 i .. 3 i + 2: a leaf's triangles are read from one
  /// contiguous run instead of through the face and vertex arrays.
  std::vector<Eigen::Vector3d> corners_;
  std::vector<Node> nodes_;
};

}  // namespace arbormesh::joints::detail
