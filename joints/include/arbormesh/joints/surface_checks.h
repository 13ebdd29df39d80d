#pragma once
/// @file surface_checks.h
/// Validation of joint surfaces against the contract of DESIGN.md ("The port"): an oriented
/// 2-manifold with boundary, without self-intersections, facing outwards, whose boundary loops
/// are exactly its ports' rings. Used by tests and by `--debug` checks in the application.

#include <string>
#include <vector>

#include "arbormesh/core/port.h"
#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::joints {

/// Figures and verdicts of check_joint_surface.
struct SurfaceCheck {
  bool manifold = false;        ///< each edge in 1 or 2 faces, each vertex's faces one fan
  bool oriented = false;        ///< every interior edge used once in each direction
  bool self_intersecting = true;  ///< any two non-adjacent faces intersect (CGAL, exact predicates)
  /// When self_intersecting and checkable: the faces that intersect another, ascending.
  std::vector<int> intersecting_faces;
  bool outward = false;         ///< enclosed volume > 0 after closing every boundary loop
  int degenerate_faces = 0;     ///< zero-area faces or repeated vertices
  int boundary_loops = 0;
  int pieces = 0;               ///< edge-connected components (when manifold)
  /// Handles of the one piece (0: a sphere with one hole per loop; -1: not one manifold
  /// piece). Not a verdict: a handle is the union of the balls enclosing a tunnel.
  int genus = -1;
  /// Each port ring is one boundary loop: same points, same coordinates bit for bit, in ring
  /// order (the loop runs counter-clockwise about the port axis); loops share no vertex.
  bool rings_exact = false;
  std::size_t faces = 0;
  double min_angle_deg = 0.0;          ///< smallest triangle angle
  double mean_min_angle_deg = 0.0;     ///< mean of the per-triangle smallest angles
  double fraction_below_20deg = 1.0;   ///< triangles whose smallest angle is < 20 degrees
  /// Largest angle between the normal of a face on a port ring edge and the tube's normal there
  /// (the radial direction at the edge's midpoint): how smoothly the joint meets the branches.
  double max_ring_normal_deg = 180.0;
  std::vector<std::string> problems;  ///< one line per failed verdict

  /// All verdicts hold (no problems).
  bool valid() const { return problems.empty(); }
};

/// The smallest angle of each triangle of `mesh`, in degrees, in triangle order; 0 for a
/// degenerate one (a repeated vertex or zero area). check_joint_surface's angle figures.
std::vector<double> smallest_angles_deg(const core::SurfaceMesh& mesh);

/// Checks `mesh` against `ports` (the joint's ports, any order).
/// @param[in] mesh   the joint surface
/// @param[in] ports  the ports whose rings must be the boundary loops
SurfaceCheck check_joint_surface(const core::SurfaceMesh& mesh, const std::vector<core::Port>& ports);

}  // namespace arbormesh::joints
