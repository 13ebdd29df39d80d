#include "arbormesh/core/surface_mesh.h"

#include <Eigen/Geometry>
#include <fstream>
#include <ios>
#include <ostream>

namespace arbormesh::core {

double enclosed_volume(const SurfaceMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles)
    v += mesh.positions[static_cast<std::size_t>(t[0])].dot(
        mesh.positions[static_cast<std::size_t>(t[1])].cross(mesh.positions[static_cast<std::size_t>(t[2])]));
  return v / 6.0;
}

void write_off(std::ostream& out, const SurfaceMesh& mesh) {
  // No comment line: TetGen's and other readers take the line after OFF for the counts.
  const std::streamsize precision = out.precision(17);
  out << "OFF\n";
  out << mesh.positions.size() << ' ' << mesh.triangles.size() << " 0\n";
  for (const Eigen::Vector3d& p : mesh.positions) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : mesh.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  out.precision(precision);
}

bool write_off(const std::string& path, const SurfaceMesh& mesh) {
  std::ofstream out(path);
  write_off(out, mesh);
  out.close();
  return static_cast<bool>(out);
}

}  // namespace arbormesh::core
