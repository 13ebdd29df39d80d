#pragma once
/// @file tetrahedralize.h
/// Tetrahedralizing one closed piece with its boundary triangles kept exactly as given, so that
/// two pieces sharing an interface disk share its triangles (DESIGN.md, the port contract).

#include <string>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/core/tet_mesh.h"

namespace arbormesh::volume {

enum class Mesher { tetgen, gmsh };

struct TetOptions {
  Mesher mesher = Mesher::tetgen;
  /// Radius-edge ratio bound of quality tetrahedra (TetGen -q), > 1.1.
  double max_radius_edge = 1.6;
  /// Minimum dihedral angle asked of quality tetrahedra, degrees (TetGen -q second value).
  double min_dihedral_deg = 12.0;
  /// Interior element size. 1: as the mesher grades it from the boundary (coarser than the
  /// surface inside thick pieces). Below 1: every element at most the volume of a regular
  /// tetrahedron whose edge is this factor times the piece's mean surface edge (TetGen -a;
  /// Gmsh Mesh.MeshSizeFactor). Steep: 0.7 gives about 14 times the elements on a trunk.
  double size_factor = 1.0;
};

/// Tetrahedralizes the solid bounded by `surface` (closed, outward, manifold). The first
/// surface.num_vertices() output positions are the input's, in order, and the boundary
/// triangles of the result are exactly surface.triangles (each boundary tag = the face tag).
/// No Steiner point is inserted on the boundary; a run that would need one is retried with
/// relaxed quality and then reported.
/// @param[in] what  names the piece and its skeleton nodes in error messages
/// @throws core::MeshingError naming `what` when the piece cannot be meshed as required
core::TetMesh tetrahedralize(const core::SurfaceMesh& surface, const TetOptions& options, const std::string& what);

}  // namespace arbormesh::volume
