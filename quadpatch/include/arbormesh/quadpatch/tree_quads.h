#pragma once
/// @file tree_quads.h
/// The all-quad surface of a whole tree: the joints' quad patches and the quad tubes, welded at
/// the port rings by vertex ids (port id and ring index, never by distance), face tag = piece
/// index (joints first, then branches, as the triangle surface and the volume number them).

#include <vector>

#include "arbormesh/branches/branch_surface.h"
#include "arbormesh/quadpatch/quad_mesh.h"
#include "arbormesh/quadpatch/tube_quads.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::quadpatch {

/// One piece's quads, open at its port rings.
struct QuadPiece {
  QuadMesh mesh;                             ///< face_tags are replaced by the piece's index
  std::vector<int> ports;                    ///< ids of the ports whose rings bound it
  std::vector<std::vector<int>> port_rings;  ///< per entry of `ports`, the vertex of ring point k
  std::vector<int> base_faces;               ///< quads of the trunk's flat base
};

/// The assembled quads.
struct TreeQuads {
  QuadMesh mesh;                ///< face_tags = index of the piece in the input
  std::vector<int> base_faces;  ///< quads of the base (to clamp), in order
};

/// Concatenates `pieces`, making the points of each port ring one vertex (every piece that
/// names a port shares the first one's ring vertices, point k with point k).
/// @throws core::MeshingError when a port's ring counts differ between two pieces or more than
///         two pieces name one port
TreeQuads assemble_tree_quads(const std::vector<QuadPiece>& pieces, std::size_t num_ports);

/// The quad tube of branch `branch_id` as a piece (its ports: the start port unless it is the
/// ground port, then the end port).
QuadPiece tube_piece(const skeleton::TreeModel& model, int branch_id, TubeQuads tube);

/// The whole tree: `joints` (the joints' pieces in joint order, or none) followed by the quad
/// tube of every branch of `model`, assembled.
/// @throws core::MeshingError as build_tube_quads and assemble_tree_quads
TreeQuads build_tree_quads(const skeleton::TreeModel& model, std::vector<QuadPiece> joints,
                           const branches::BranchOptions& branch = {}, const TubeQuadOptions& options = {});

}  // namespace arbormesh::quadpatch
