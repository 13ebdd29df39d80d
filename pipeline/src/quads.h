#pragma once
// Private to pipeline/: the quad stage of mesh_tree (MeshTreeOptions::quads).

#include "arbormesh/pipeline/mesh_tree.h"

namespace arbormesh::pipeline {

/// Builds result.quads from result.model (joints' quad patches in parallel, then the quad
/// tubes, assembled) and result.report.quads; `pieces` are the triangle pieces (their names,
/// and the triangle surface's volume for the report).
/// @throws the first failing joint's error, or the tubes' (core::MeshingError naming the piece)
void build_quads(MeshTreeResult& result, const MeshTreeOptions& options);

}  // namespace arbormesh::pipeline
