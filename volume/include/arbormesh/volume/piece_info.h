#pragma once
/// @file piece_info.h
/// What every exported element carries besides its geometry (DESIGN.md, names for solvers).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "arbormesh/core/piece.h"

namespace arbormesh::volume {

/// One segment of the skeleton a piece was built from, the input of the fibre field
/// (fibre_field.h): from `a` to `b`, pointing away from the tree's root, with the wood's radius
/// at each end and its unit direction (b - a normalized; axis_segment() fills it).
struct AxisSegment {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius_a = 0.0, radius_b = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

struct PieceInfo {
  std::string name;  ///< physical volume name: trunk_0, branch_<id>, joint_<id>
  core::PieceKind kind = core::PieceKind::branch;
  int id = -1;
  int branch_order = 0;
  double radius = 0.0;
  Eigen::Vector3d fibre = Eigen::Vector3d::UnitZ();  ///< representative fibre (one per piece)
  /// The skeleton the piece's wood grew along, for the fibre of each of its elements
  /// (fibre_field.h): a tube's centre line (axis_chain of its path); for a joint the skeleton
  /// segments of its nodes (merged and absorbed ones included) and their neighbours, and the
  /// incident branches' centre lines near it. Empty: the centre line below, as a chain.
  std::vector<AxisSegment> axis;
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
