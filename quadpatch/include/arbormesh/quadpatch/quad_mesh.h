#pragma once
/// @file quad_mesh.h
/// The exchange type for quad surfaces between the quad stages (joints' patches, tubes, caps,
/// the base) and the writers.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace arbormesh::quadpatch {

/// A quad surface with one integer tag per face (the piece id by convention, as
/// core::SurfaceMesh). Quads are counter-clockwise seen from outside (normals point out of the
/// solid); vertices a b c d in order around the face.
struct QuadMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 4>> quads;
  std::vector<int> face_tags;  ///< empty, or one per quad

  std::size_t num_vertices() const { return positions.size(); }
  std::size_t num_faces() const { return quads.size(); }
};

}  // namespace arbormesh::quadpatch
