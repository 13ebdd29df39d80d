#pragma once
/// @file piece.h
/// A piece of the tree surface (a joint, a branch or the trunk) as the volume stage receives
/// it: an open surface whose boundary loops are port rings, with the ids that tie every
/// element back to the skeleton.

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::core {

enum class PieceKind { trunk = 0, branch = 1, joint = 2 };

/// "trunk", "branch" or "joint".
const char* piece_kind_name(PieceKind kind);

struct Piece {
  PieceKind kind = PieceKind::branch;
  int id = -1;        ///< branch or joint id in the TreeModel
  std::string name;   ///< physical name: trunk_0, branch_<id>, joint_<id>
  SurfaceMesh surface;  ///< open at its port rings, outward normals
  std::vector<int> ports;  ///< port ids whose rings bound the surface
  /// For each entry of `ports`, the surface vertex of ring point k (k = 0..N-1).
  std::vector<std::vector<int>> port_rings;
  std::vector<int> base_faces;     ///< faces of the trunk's base cap
  std::vector<int> skeleton_nodes; ///< skeleton node indices this piece covers
  int branch_order = 0;
  double radius = 0.0;  ///< representative radius (branch radius, or the joint's largest port)
  Eigen::Vector3d fibre = Eigen::Vector3d::UnitZ();  ///< representative fibre direction
  /// Joints: the skin shrink factor used (above the option's where the skin would have bulged,
  /// see joints::JointOptions::max_skin_excess); 0 for branches.
  double skin_shrink = 0.0;
  /// Joints: handles of the surface (where balls of two of its branches meet again away from
  /// the joint); 0 for branches.
  int genus = 0;
  /// Empty, or per surface face the points of the true surface (the exact skin of a joint) on
  /// its edges (0,1) (1,2) (2,0), for the mid-edge nodes of second-order elements; NaN where
  /// the piece gives none.
  std::vector<std::array<Eigen::Vector3d, 3>> edge_nodes;
};

/// An edge_nodes entry that gives no point (NaN): the volume stage places those nodes itself.
inline std::array<Eigen::Vector3d, 3> no_edge_nodes() {
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return {nan, nan, nan};
}

/// Whether vertex ring_vertices[r][k] of `surface` is ring point rings[r][k], bit for bit (the
/// port contract: the pieces that build the rings list their vertices; nothing searches for
/// them by coordinates).
bool rings_match_exactly(const SurfaceMesh& surface, const std::vector<std::vector<Eigen::Vector3d>>& rings,
                         const std::vector<std::vector<int>>& ring_vertices);

}  // namespace arbormesh::core
