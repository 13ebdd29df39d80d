#include "arbormesh/core/surface_mesh.h"

#include <fstream>
#include <iomanip>

namespace arbormesh::core {

bool write_off(const std::string& path, const SurfaceMesh& mesh) {
  std::ofstream out(path);
  out << "OFF\n" << mesh.positions.size() << ' ' << mesh.triangles.size() << " 0\n" << std::setprecision(17);
  for (const Eigen::Vector3d& p : mesh.positions) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : mesh.triangles) out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  out.close();
  return static_cast<bool>(out);
}

}  // namespace arbormesh::core
