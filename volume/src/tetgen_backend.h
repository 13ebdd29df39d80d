#pragma once
// Private to volume/: one TetGen run with the given switches, checked for boundary
// preservation. Returns nullopt with `why` set when TetGen fails or breaks a boundary rule.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>
#include <string>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/core/tet_mesh.h"

namespace arbormesh::volume::detail {

/// Turns a mesher's output into a TetMesh, positively oriented, after checking the rules of
/// the port contract: the first surface.positions.size() points are the input's, unmoved; no
/// flat tetrahedron; the free faces are exactly surface.triangles (so no Steiner point on the
/// boundary). Returns nullopt with `why` (naming `mesher`) when a rule is broken.
std::optional<core::TetMesh> checked_tet_mesh(const core::SurfaceMesh& surface, std::vector<Eigen::Vector3d> points,
                                              std::vector<std::array<int, 4>> tets, const std::string& mesher,
                                              std::string& why);

/// Gmsh 4.8: the surface as a discrete entity, a built-in-kernel volume bounded by it, 3D Delaunay
/// (algorithm 1) or HXT (10), checked with checked_tet_mesh. Gmsh's global state is created
/// and destroyed inside the call; run it in a process of its own (run_job) when running several at once.
std::optional<core::TetMesh> run_gmsh(const core::SurfaceMesh& surface, int algorithm, double size_factor,
                                      std::string& why);

/// TetGen on `surface` with `switches` (its boundary kept: -Y); `unsorted`: points inserted in
/// input order (MeshJob::tetgen_unsorted); `mend_slivers`: run again with points inside the
/// slivers it leaves (TetOptions::mend_slivers).
std::optional<core::TetMesh> run_tetgen(const core::SurfaceMesh& surface, const std::string& switches,
                                        bool unsorted, bool mend_slivers, std::string& why);

}  // namespace arbormesh::volume::detail
