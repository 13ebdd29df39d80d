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

}  // namespace arbormesh::volume::detail
