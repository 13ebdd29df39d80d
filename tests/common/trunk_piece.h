#pragma once
// The piece of a model's trunk (branch 0) as the pipeline makes it, for volume and export tests
// that mesh a single tube without the whole app.

#include <utility>

#include "arbormesh/branches/branch_surface.h"
#include "arbormesh/core/piece.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::test {

/// Branch 0 of `model` as piece "trunk_0" (kind trunk, id 0), with its base faces.
inline core::Piece trunk_piece(const skeleton::TreeModel& model) {
  auto s = branches::build_branch_surface(model, 0);
  core::Piece p;
  p.kind = core::PieceKind::trunk;
  p.id = 0;
  p.name = "trunk_0";
  p.surface = std::move(s.mesh);
  p.base_faces = std::move(s.base_faces);
  return p;
}

}  // namespace arbormesh::test
