#pragma once
/// @file writers.h
/// Writers for the tree's surface (.obj, .ply, .stl, .off) and volume mesh (.msh 4.1/2.2, .vtu).
/// Every file is written to a temporary beside the target and renamed when complete, so a
/// failed run never leaves a file that looks whole.

#include <string>
#include <vector>

#include "arbormesh/core/piece.h"
#include "arbormesh/core/tet_mesh.h"
#include "arbormesh/volume/assemble.h"

namespace arbormesh::volume {

/// What every exported element carries besides its geometry (DESIGN.md, names for solvers).
struct PieceInfo {
  std::string name;  ///< physical volume name: trunk_0, branch_<id>, joint_<id>
  core::PieceKind kind = core::PieceKind::branch;
  int id = -1;
  int branch_order = 0;
  double radius = 0.0;
  Eigen::Vector3d fibre = Eigen::Vector3d::UnitZ();
};

std::vector<PieceInfo> piece_infos(const std::vector<core::Piece>& pieces);

struct ExportOptions {
  std::string unit;      ///< length unit, written into every file's header/comments
  int msh_version = 41;  ///< 41 or 22
  bool binary = false;   ///< binary .msh
};

/// True for .obj .ply .stl .off (surface-only outputs).
bool is_surface_format(const std::string& path);
/// True for .msh .vtu (volume outputs; .inp is added by the solver-export stage).
bool is_volume_format(const std::string& path);

/// Writes the closed tree surface with a piece id per face (OBJ groups, PLY face properties
/// `piece` and `kind`) and the base marked (PLY `kind` = 2, OBJ group `base`).
void write_surface(const std::string& path, const AssembledSurface& surface, const std::vector<PieceInfo>& pieces,
                   const ExportOptions& options);

/// Writes the stitched volume mesh: physical volumes one per piece, physical surfaces bark and
/// base, per-element part_id, part_kind, branch_order, radius and fibre direction.
void write_volume(const std::string& path, const core::TetMesh& mesh, const std::vector<PieceInfo>& pieces,
                  const ExportOptions& options);

}  // namespace arbormesh::volume
