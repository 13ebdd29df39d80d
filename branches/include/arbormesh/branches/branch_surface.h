#pragma once
/// @file branch_surface.h
/// Tube surfaces of branch pieces: a sweep along the branch's centre line with a
/// rotation-minimising frame, whose end rings are the port rings exactly, closed by a rounded
/// cap at a tip and a flat cap (tagged base) at the ground port.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::branches {

struct BranchOptions {
  /// Ring spacing along the tube as a multiple of the ring edge length 2 pi r / N; sqrt(3)/2
  /// with rings half a step out of phase gives equilateral triangles.
  double ring_spacing = 0.8660254037844386;
  /// Height of a tip cap as a multiple of the tip radius (1 = hemisphere); it never takes more
  /// than half of the branch.
  double tip_cap_height = 1.0;
  /// Compute BranchSurface::edge_nodes (points of the tube and of the tip cap on their edges,
  /// for second-order elements).
  bool edge_nodes = false;
};

/// The surface of one branch piece, open at its port rings.
struct BranchSurface {
  core::SurfaceMesh mesh;         ///< face_tags = branch id; outward normals
  std::vector<int> start_ring;    ///< mesh vertex of port ring point k (start port), k = 0..N-1
  std::vector<int> end_ring;      ///< same for the end port; empty for a tip
  std::vector<int> base_faces;    ///< faces of the flat base cap (trunk only)
  /// With BranchOptions::edge_nodes: per face, the points of the true surface on its edges
  /// (0,1) (1,2) (2,0): on the tube's sweep of circles (half-way in the sweep's length and angle
  /// parameters: on the ring's circle for a ring's edge, across a bend on the circle leaning
  /// between the two rings), on the cap's ellipsoid for the cap's faces, NaN on the flat base.
  std::vector<std::array<Eigen::Vector3d, 3>> edge_nodes;
};

/// Sweeps branch `branch_id` of `model`. The start ring's vertices are exactly
/// model.ports[start_port].ring (same doubles), and so for the end ring; a ground-port start is
/// closed with the port's disk (core::make_port_disk) and those faces listed in base_faces.
/// @throws core::MeshingError naming the branch and its skeleton nodes if the path is degenerate
BranchSurface build_branch_surface(const skeleton::TreeModel& model, int branch_id,
                                   const BranchOptions& options = {});

/// The exact geometry build_branch_surface sweeps, for surfaces of other cells on the same
/// tube (quadpatch's quad tubes): the sweep of circles, its ring stations, the twist that lines
/// it up with the end port, and the tip cap's half-spheroid.
struct TubeGeometry {
  int ring_points = 0;      ///< N, the points of both port rings
  double length = 0.0;      ///< arc length of the centre line
  double sweep_end = 0.0;   ///< end of the sweep of full circles: length, or where the tip cap starts
  /// Stations x (arc length, 0 < x < sweep_end, increasing) of the interior rings, spaced by
  /// options.ring_spacing times the ring edge length 2 pi r(x) / N.
  std::vector<double> stations;
  double start_phase = 0.0;  ///< angle of start ring point 0 in the sweep's frame, turns
  /// Twist of the sweep at x = length, turns (in (-1/2N, 1/2N]); at x it is twist_end x / length.
  /// With it, sweep angle start_phase + i / N + twist_end at x = length meets end port ring
  /// point (end_offset - i) mod N.
  double twist_end = 0.0;
  int end_offset = 0;
  /// The sweep of circles: the point at arc length x (0 <= x <= length) and angle t (turns).
  std::function<Eigen::Vector3d(double x, double t)> point;
  /// Tip cap (no end port): the half-spheroid (rho / cap_radius)^2 + (z / cap_height)^2 = 1,
  /// z >= 0 along cap_axis from cap_base, angles measured from cap_u towards cap_v (the sweep's
  /// frame: the tube's ring angles carry over). cap_height is 0 with an end port.
  Eigen::Vector3d cap_base = Eigen::Vector3d::Zero(), cap_axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d cap_u = Eigen::Vector3d::UnitX(), cap_v = Eigen::Vector3d::UnitY();
  double cap_radius = 0.0, cap_height = 0.0;
};

/// The geometry of branch `branch_id`'s tube with `options` (ring_spacing sets the stations).
/// `model` must outlive the result (TubeGeometry::point refers to it).
/// @throws core::MeshingError as build_branch_surface
TubeGeometry tube_geometry(const skeleton::TreeModel& model, int branch_id, const BranchOptions& options = {});

}  // namespace arbormesh::branches
