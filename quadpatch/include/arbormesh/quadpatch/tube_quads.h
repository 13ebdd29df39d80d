#pragma once
/// @file tube_quads.h
/// Quad tubes (paper §5, carried to the branches): a structured grid, ring x length, on the
/// same sweep and port rings as the triangle tube (branches::tube_geometry), a tip closed by a
/// polar grid on the tip cap's half-spheroid and the trunk's flat base by one on the ground
/// port's plane, each polar grid ending in a small structured grid in the middle (no
/// triangles, no fan).

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "arbormesh/branches/branch_surface.h"
#include "arbormesh/quadpatch/quad_mesh.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::quadpatch {

struct TubeQuadOptions {
  /// Row spacing along the tube as a multiple of the ring edge length 2 pi r / N (the triangle
  /// tube's target size: its edges have that length too); 1 gives square quads. (0.25, 4].
  double row_spacing = 1.0;
};

/// The quads of one branch piece, open at its port rings.
struct TubeQuads {
  QuadMesh mesh;                ///< face_tags = branch id; quads counter-clockwise from outside
  std::vector<int> start_ring;  ///< mesh vertex of start port ring point k (the port's own doubles)
  std::vector<int> end_ring;    ///< same for the end port; empty for a tip
  std::vector<int> base_faces;  ///< quads of the flat base (trunk only)
};

/// Closes a loop of vertices with quads: `boundary` (an even number n >= 4 of vertex ids of
/// `mesh`, counter-clockwise about the disk's normal when `counter_clockwise`, else clockwise)
/// at angles `turns` (increasing, one turn in all) on the unit circle of a disk parameter w;
/// `map(w)` is the surface point of w (|w| <= 1; map of the unit circle at turns[k] is vertex
/// boundary[k]). Polar layers from the loop to a structured grid of p x q quads in the middle
/// (2 (p + q) = n; its 4 corners are the disk's only irregular vertices, valence 3).
/// `radial_length` is the surface length of a radius of the disk and `centre_length` the
/// surface length of a unit of w at its centre; `edge` the target edge length. New quads are
/// appended with tag `tag`, their indices to `faces` when not null.
/// @throws core::LogicError for an odd or too short loop
void close_disk_with_quads(QuadMesh& mesh, const std::vector<int>& boundary, const std::vector<double>& turns,
                           const std::function<Eigen::Vector3d(const Eigen::Vector2d&)>& map, double radial_length,
                           double centre_length, double edge, bool counter_clockwise, int tag,
                           std::vector<int>* faces = nullptr);

/// Builds branch `branch_id`'s quad tube. Ring stations as the triangle tube's sweep
/// (branches::tube_geometry with ring_spacing = options.row_spacing); the start and end rings
/// are model.ports[...].ring exactly (same doubles); a tip gets the cap of branch.tip_cap_height.
/// @throws core::MeshingError naming the branch for a ring with an odd number of points (build
///         the model with TreeModelOptions::segment_multiple >= 2) or a degenerate path
TubeQuads build_tube_quads(const skeleton::TreeModel& model, int branch_id, const branches::BranchOptions& branch = {},
                           const TubeQuadOptions& options = {});

}  // namespace arbormesh::quadpatch
