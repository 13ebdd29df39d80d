#pragma once
/// @file surface_mesh.h
/// The exchange type for triangle surfaces between modules.

#include <Eigen/Core>
#include <array>
#include <iosfwd>
#include <string>
#include <vector>

namespace arbormesh::core {

/// A triangle surface with one integer tag per face (the piece id by convention).
/// Faces are counter-clockwise seen from outside (normals point out of the solid).
struct SurfaceMesh {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> face_tags;  ///< empty, or one per triangle

  std::size_t num_vertices() const { return positions.size(); }
  std::size_t num_faces() const { return triangles.size(); }
};

/// The signed volume a closed, consistently oriented mesh encloses (positive for outward
/// faces); for an open mesh, the signed volume of the cone from the origin over its faces.
double enclosed_volume(const SurfaceMesh& mesh);

/// Writes `mesh` as ASCII OFF with 17 significant digits and no comment line (TetGen's reader
/// and others take the line after `OFF` for the counts). The one OFF writer: surface output (volume/writers.h)
/// and diagnostics (--debug-dir) both use it.
void write_off(std::ostream& out, const SurfaceMesh& mesh);
/// The same into a file; false when the file cannot be written.
bool write_off(const std::string& path, const SurfaceMesh& mesh);

}  // namespace arbormesh::core
