#pragma once
/// @file piece_info.h
/// What every exported element carries besides its geometry (DESIGN.md, names for solvers).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "arbormesh/core/piece.h"

namespace arbormesh::volume {

struct PieceInfo {
  std::string name;  ///< physical volume name: trunk_0, branch_<id>, joint_<id>
  core::PieceKind kind = core::PieceKind::branch;
  int id = -1;
  int branch_order = 0;
  double radius = 0.0;
  Eigen::Vector3d fibre = Eigen::Vector3d::UnitZ();
  /// The piece's centre line, root side first, in the mesh's length unit: for a trunk or branch
  /// the line its tube was swept along (second-order boundary nodes of the tube go on the tube
  /// around it; the radial direction of the material frame points away from it); for a joint a
  /// line through the joint along `fibre`. Empty: fibre through the piece's centroid.
  std::vector<Eigen::Vector3d> centre_line;
  std::vector<double> centre_radius;  ///< tube radius at each centre_line point (tube pieces)
};

/// Name, kind, id, order, radius and fibre of each piece (centre_line left empty).
std::vector<PieceInfo> piece_infos(const std::vector<core::Piece>& pieces);

}  // namespace arbormesh::volume
