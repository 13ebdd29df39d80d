#pragma once
// Private to volume/: one TetGen run with the given switches, checked for boundary
// preservation. Returns nullopt with `why` set when TetGen fails or breaks a boundary rule.

#include <optional>
#include <string>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/core/tet_mesh.h"

namespace arbormesh::volume::detail {

std::optional<core::TetMesh> run_tetgen(const core::SurfaceMesh& surface, const std::string& switches,
                                        std::string& why);

/// run_tetgen in a child process. TetGen 1.5 frees its memory pools before it throws an error
/// code and then again in tetgenmesh's destructor (a double free that brings the whole
/// process down), and it may abort on internal assertions; a forked child confines both.
/// The child's result comes back over a pipe; a child that dies is reported in `why`.
std::optional<core::TetMesh> run_tetgen_isolated(const core::SurfaceMesh& surface, const std::string& switches,
                                                 std::string& why);

}  // namespace arbormesh::volume::detail
