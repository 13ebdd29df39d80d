#pragma once
/// @file opening.h
/// Private to joints/: the port openings of paper §4.2 in the form the port contract fixes
/// them (docs/architecture.md, "Joints"). The port circle lies on the skin only when every
/// other ball j keeps away from ball i's ring blown up by 1/s:
///   |w|^2 - 2 (r_i / s) |w_perp| >= (r_j^2 - r_i^2) / s,   w = c_j - c_i, w_perp its part normal to D_i
/// and ball placement may miss that by a few percent of r. So the opening is exact either way:
///  1. measure the skin's section at the port plane along rays from the port centre: radius
///     rho_0(phi) and slope sigma(phi) = d rho / d t behind the plane;
///  2. the collar (class Collar): move the skin radially by  w(t) (r - rho_0(phi) - sigma(phi) t)
///     over -L <= t <= 0 (w: smoothstep from 0 at -L to 1 at 0): the section at t = 0 is the
///     port circle, tangent to the branch;
///  3. clip the cap beyond the plane (only the part connected to this port) and close the gap
///     to the port's ring points with a strip (zip_to_ring).

#include <Eigen/Core>
#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "mesh_topology.h"
#include "mixed_complex.h"

namespace arbormesh::joints::detail {

/// A port in the joint's normalised frame.
struct PortFrame {
  int port_id = -1;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, from the joint into the branch
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  double radius = 0.0;
  std::vector<Eigen::Vector3d> ring;  ///< the port ring, normalised
  double edge = 0.0;                  ///< mean ring edge length

  double axial(const Eigen::Vector3d& x) const { return (x - centre).dot(axis); }
  /// Radial offset of x from the axis (perpendicular to it).
  Eigen::Vector3d radial(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d w = x - centre;
    return w - w.dot(axis) * axis;
  }
  double angle(const Eigen::Vector3d& x) const;
};

/// The skin's cross-section near a port plane, sampled at equal angles about the axis.
struct PortSection {
  std::vector<double> rho;    ///< radius of the section at t = 0, per angle
  std::vector<double> slope;  ///< d rho / d t just behind the plane, per angle
  double max_deviation = 0.0;  ///< max |rho - r| / r
  double max_slope = 0.0;      ///< max |slope|
  double outer_radius = 0.0;   ///< max rho
  int exit_face = -1;          ///< the face of the measured mesh where the axis leaves it
  /// Interpolated (periodic, linear) value of `values` at angle phi.
  static double at(const std::vector<double>& values, double phi);
};

/// Measures the section of the skin at the plane of `port`: along rays from the port centre,
/// the first crossing of `mesh` (closed skin), refined onto the exact skin.
/// @throws core::MeshingError when the axis does not leave the skin through this port or the
///         section is not star-shaped about the port centre within 3 port radii
PortSection measure_section(const core::SurfaceMesh& mesh, const FaceAdjacency& adjacency,
                            const MixedComplex& skin, const std::vector<int>& face_cell, const PortFrame& port,
                            double collar_length);

/// Step 2 as a map of space: skin -> collared surface, radial about the port axis,
///   x + f(rho) w(t) (r - rho_0(phi) - sigma(phi) t) e_rho   for t > -L,
/// with w the smoothstep from 0 at t = -L to 1 at t = 0 (1 beyond) and f fading the correction
/// out between just outside the measured section and one radius further (so skin far from the
/// axis, e.g. the trunk a branch leaves from, is not dragged along).
class Collar {
 public:
  Collar(const PortFrame& port, const PortSection& section, double length);
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const;
  /// The inverse of apply (a few fixed-point steps; the correction is small and smooth).
  Eigen::Vector3d invert(const Eigen::Vector3d& x) const;
  double length() const { return length_; }
  double rho_none() const { return rho_none_; }
  const PortSection& section() const { return section_; }

 private:
  PortFrame port_;
  PortSection section_;
  double length_, rho_full_, rho_none_;
  double shift(double t, double phi, double rho) const;
};

/// For every face of `mesh`, the index of the port whose collar it lies in (connected to the
/// port's cap through faces reaching beyond t = -L within the collar's reach), else -1.
/// `mesh` is the one the collars' sections were measured on.
std::vector<int> collar_zones(const core::SurfaceMesh& mesh, const FaceAdjacency& adjacency,
                              const std::vector<PortFrame>& ports, const std::vector<Collar>& collars);

/// Step 3a: removes the part of the skin beyond the plane t = offset that is connected to the
/// port's cap, clipping the triangles that cross the plane.
/// @returns the new boundary loop (vertex indices, counter-clockwise about the axis)
/// @throws core::MeshingError when the removed part is not a disk bounded by one loop
std::vector<int> clip_port_cap(core::SurfaceMesh& mesh, const PortFrame& port, double offset);

/// Step 3b: appends the ring points as new vertices and triangulates the band between `loop`
/// (counter-clockwise about the axis, behind the plane) and the ring, outward oriented.
/// @returns the indices of the ring vertices, in ring order
/// @throws core::MeshingError when the loop is not angularly monotone about the axis
std::vector<int> zip_to_ring(core::SurfaceMesh& mesh, const PortFrame& port, const std::vector<int>& loop);

}  // namespace arbormesh::joints::detail
