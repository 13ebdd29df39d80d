#pragma once
/// @file quad_outputs.h
/// Writers of the all-quad tree surface (mesh_tree with MeshTreeOptions::quads): .obj
/// (`f a b c d`, a group per piece and `base`), .ply (face properties piece and kind), .vtu
/// (VTK_QUAD cells, cell data piece and kind), .msh 4.1 (quadrangles, one physical surface per
/// piece named as the triangle surface's and the volume's, plus `base`). Coordinates with the
/// digits that read back as the same double.

#include <string>
#include <vector>

#include "arbormesh/quadpatch/tree_quads.h"

namespace arbormesh::pipeline {

/// True for the formats write_quad_surface writes (.obj .ply .vtu .msh).
bool is_quad_format(const std::string& path);

/// Writes `quads` to `path` (format by extension), `names[i]` the name of piece i (face tag i),
/// `unit` the length unit written into the header ("" = undeclared).
/// @throws core::InputError for an extension it does not write; core::OutputError when the
///         file cannot be written
void write_quad_surface(const std::string& path, const quadpatch::TreeQuads& quads,
                        const std::vector<std::string>& names, const std::string& unit);

}  // namespace arbormesh::pipeline
