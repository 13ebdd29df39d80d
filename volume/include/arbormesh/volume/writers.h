#pragma once
/// @file writers.h
/// Writers for the tree's surface (.obj, .ply, .stl, .off) and volume mesh (.msh 4.1/2.2, .vtu,
/// .inp for Abaqus/CalculiX, see inp.h).
/// Every file is written to a temporary beside the target and renamed when complete, so a
/// failed run never leaves a file that looks whole.

#include <string>
#include <vector>

#include "arbormesh/core/piece.h"
#include "arbormesh/core/tet_mesh.h"
#include "arbormesh/volume/assemble.h"
#include "arbormesh/volume/materials.h"
#include "arbormesh/volume/piece_info.h"
#include "arbormesh/volume/second_order.h"

namespace arbormesh::volume {

/// Everything a volume file holds.
struct VolumeOutput {
  core::TetMesh mesh;            ///< the linear mesh (element vertices, boundary, tags)
  QuadraticNodes quadratic;      ///< mid-edge nodes for second-order elements; empty: first order
  MaterialAssignment materials;  ///< material of each piece
  /// The wood's fibre direction of each tetrahedron (one unit vector per mesh.tets entry,
  /// fibre_field.h); empty: the writers compute it from the pieces' axes (fibre_field()).
  std::vector<Eigen::Vector3d> fibre;
};

struct ExportOptions {
  std::string unit;      ///< length unit, written into every file's header/comments
  int msh_version = 41;  ///< 41 or 22
  bool binary = false;   ///< binary .msh
};

/// True for .obj .ply .stl .off (surface-only outputs).
bool is_surface_format(const std::string& path);
/// True for .msh .vtu .inp (volume outputs).
bool is_volume_format(const std::string& path);

/// Writes the closed tree surface with a piece id per face (OBJ groups, PLY face properties
/// `piece` and `kind`) and the base marked (PLY `kind` = 2, OBJ group `base`).
void write_surface(const std::string& path, const AssembledSurface& surface, const std::vector<PieceInfo>& pieces,
                   const ExportOptions& options);

/// Writes the stitched volume mesh, first or second order (msh types 4/11, vtu 10/24, C3D4/C3D10):
/// physical volumes one per piece (one per material when the materials come from a rule file),
/// physical surfaces bark and base, per-element part_id, part_kind, branch_order, radius, fibre
/// direction and material_id (MSH 2.2: none, see writers.cpp). The fibre is each element's own
/// (VolumeOutput::fibre; a boundary face carries its tetrahedron's). A .inp also gets the sets,
/// surfaces, materials and per-element orientations of write_inp().
/// @throws core::InputError for an unknown extension or an unwritable file
void write_volume(const std::string& path, const VolumeOutput& volume, const std::vector<PieceInfo>& pieces,
                  const ExportOptions& options);

/// First-order mesh with the default material.
void write_volume(const std::string& path, const core::TetMesh& mesh, const std::vector<PieceInfo>& pieces,
                  const ExportOptions& options);

}  // namespace arbormesh::volume
