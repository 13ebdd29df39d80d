#pragma once
// The sidecar JSON written beside every volume mesh (DESIGN.md, names carried to the solver):
// each piece with its physical tag, kind, order, radius, fibre direction, ports and the skeleton
// nodes it covers, each node traced back to the input (line, label) with its attributes.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arbormesh/core/piece.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/skeleton/tree.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::pipeline {

/// With a provenance: its "arbormesh_version" and "configuration" (what --config reads back).
nlohmann::json sidecar_json(const skeleton::Tree& tree, const skeleton::TreeModel& model,
                            const std::vector<core::Piece>& pieces, const Provenance& provenance = {});

}  // namespace arbormesh::pipeline
