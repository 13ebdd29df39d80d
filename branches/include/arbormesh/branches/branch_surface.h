#pragma once
/// @file branch_surface.h
/// Tube surfaces of branch pieces: a sweep along the branch's centre line with a
/// rotation-minimising frame, whose end rings are the port rings exactly, closed by a rounded
/// cap at a tip and a flat cap (tagged base) at the ground port.

#include <Eigen/Core>
#include <array>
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

}  // namespace arbormesh::branches
