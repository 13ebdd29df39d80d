#pragma once
/// @file assemble.h
/// Joining pieces by port identity: the whole outer surface of a tree, and the stitched,
/// conforming volume mesh of its separately tetrahedralized pieces.

#include <string>
#include <vector>

#include "arbormesh/core/piece.h"
#include "arbormesh/core/port.h"
#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/core/tet_mesh.h"
#include "arbormesh/volume/tetrahedralize.h"

namespace arbormesh::volume {

/// Boundary tags of an assembled tree (TetMesh::boundary_tags, AssembledSurface::kind).
enum SurfaceTag : int { bark = 1, base = 2 };

struct AssembledSurface {
  core::SurfaceMesh mesh;       ///< closed; face_tags = index of the piece in the input
  std::vector<int> face_kind;   ///< SurfaceTag per face
};

/// Concatenates the pieces, making the points of each port ring one vertex (by port id and
/// ring index, never by distance).
/// @throws core::MeshingError when a port ring is not shared by exactly two pieces
AssembledSurface assemble_surface(const std::vector<core::Piece>& pieces, const std::vector<core::Port>& ports);

/// Figures of the conformity check run on every volume mesh.
struct ConformityReport {
  std::size_t interior_faces = 0, boundary_faces = 0;
  std::size_t nonconforming_faces = 0;  ///< faces in more than two tets, or boundary faces not bark/base
  std::size_t inverted = 0;             ///< tets with volume <= 0
  std::size_t unused_nodes = 0;
  double volume = 0.0;
  bool ok() const { return nonconforming_faces == 0 && inverted == 0 && unused_nodes == 0; }
};

/// Checks a stitched mesh: every face shared by at most two tets, every face seen once lies
/// on the tagged boundary, no inverted element, every node used.
ConformityReport check_conformity(const core::TetMesh& mesh);

struct VolumeOptions {
  TetOptions tet;
  int threads = 0;  ///< 0 = all cores
  /// When not empty, a piece that fails is written there, closed with its disks, as
  /// `<piece name>.off`, and the error message names that file; so is a piece meshed only by a
  /// later attempt (relaxed quality or the other mesher).
  std::string diagnostics_dir;
};

/// Closes each piece with its ports' disks, tetrahedralizes the pieces independently (in
/// parallel) and stitches them by port identity into one conforming mesh. tet_tags = piece
/// index; boundary = every piece surface face, tagged bark or base, piece by piece in order
/// and each piece's faces in order. Deterministic: the result does not depend on the thread
/// count.
/// @param[out] fallbacks  when not null: one entry per piece meshed only by a later attempt
///                        (relaxed quality or the other mesher), "<name>: <what happened>", in
///                        piece order
/// @throws core::MeshingError naming the piece (and its skeleton nodes) that failed
core::TetMesh mesh_volume(const std::vector<core::Piece>& pieces, const std::vector<core::Port>& ports,
                          const VolumeOptions& options, std::vector<std::string>* fallbacks = nullptr);

/// The pieces' edge_nodes (core::Piece) in the order of mesh_volume's boundary faces, NaN
/// where a piece gives none; empty when no piece gives any (make_second_order's `given`).
std::vector<std::array<Eigen::Vector3d, 3>> boundary_edge_nodes(const std::vector<core::Piece>& pieces);

}  // namespace arbormesh::volume
