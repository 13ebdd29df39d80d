#pragma once
/// @file mixed_complex.h
/// Private to joints/: the exact skin surface, as a triangulated mixed complex (built by
/// skin_complex.cpp, or exported from CGAL's, skin_surface.cpp): cells with one quadric each,
/// and Newton projection onto it.
/// Plain C++, so the remesher's inner loop does not need CGAL's skin headers.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace arbormesh::joints::detail {

/// The quadric f(x) = f0 + g0.x + x^T m x / 2 of one mixed cell: the skin is f = 0 inside the
/// cell, f < 0 inside the body. Exact (up to rounding) where the piecewise-linear meshes are
/// not, so vertices can be snapped onto the true skin with Newton steps.
struct Quadric {
  double f0 = 0.0;
  Eigen::Vector3d g0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  double value(const Eigen::Vector3d& x) const { return f0 + g0.dot(x) + 0.5 * x.dot(m * x); }
  Eigen::Vector3d gradient(const Eigen::Vector3d& x) const { return g0 + m * x; }
  /// Newton steps along the gradient onto f = 0, starting near the surface.
  Eigen::Vector3d snap(Eigen::Vector3d x, int steps = 3) const {
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector3d g = gradient(x);
      const double gg = g.squaredNorm();
      if (!(gg > 0.0)) break;
      x -= (value(x) / gg) * g;
    }
    return x;
  }
};

/// A triangulated mixed complex, flattened: every cell lies in one mixed cell, so the
/// skin inside it is the zero set of one quadric. Used to evaluate the exact skin anywhere.
class MixedComplex {
 public:
  std::vector<std::array<Eigen::Vector3d, 4>> cells;  ///< positively oriented tetrahedra
  std::vector<std::array<int, 4>> neighbours;         ///< across the face opposite vertex i; -1 outside
  std::vector<int> quadric;                           ///< index into `quadrics`

  /// The cell holding x, walking from `start` (visibility walk); -1 when the walk leaves the
  /// complex or does not settle.
  int locate(const Eigen::Vector3d& x, int start) const;

  /// Newton steps from x (near the skin) onto the exact skin, locating the mixed cell before
  /// each step, so that the result does not depend on which face the search started from.
  /// `cell` is the start cell on input and the final cell on output. Returns x unchanged when
  /// the location fails.
  Eigen::Vector3d snap(Eigen::Vector3d x, int* cell) const;
  /// The same along the ray origin + rho dir: returns the rho of the crossing near `rho`.
  double snap_on_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double rho, int cell) const;

  std::vector<Quadric> quadrics;  ///< one per mixed cell
};

}  // namespace arbormesh::joints::detail
