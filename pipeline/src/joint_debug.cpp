#include "joint_debug.h"

#include <Eigen/Geometry>
#include <array>
#include <fstream>
#include <iomanip>
#include <map>
#include <utility>
#include <vector>

#include "arbormesh/core/error.h"

namespace arbormesh::pipeline {
namespace {

/// The unit icosphere: an icosahedron split `levels` times, vertices pushed onto the sphere.
core::SurfaceMesh unit_icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  core::SurfaceMesh m;
  m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Eigen::Vector3d& p : m.positions) p.normalize();
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> middle;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = middle.find(key);
      if (it != middle.end()) return it->second;
      const int id = static_cast<int>(m.positions.size());
      m.positions.push_back((m.positions[static_cast<std::size_t>(a)] + m.positions[static_cast<std::size_t>(b)]).normalized());
      middle.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& f : m.triangles) {
      const int a = mid(f[0], f[1]), b = mid(f[1], f[2]), c = mid(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles = std::move(next);
  }
  return m;
}

void write_or_throw(const std::string& path, const core::SurfaceMesh& mesh) {
  if (!core::write_off(path, mesh)) throw core::OutputError(path, "cannot write the file");
}

}  // namespace

void write_joint_debug(const std::string& dir, const skeleton::TreeModel& model, int joint_id,
                       const joints::JointSurfaceInfo& info, const core::SurfaceMesh* surface) {
  const skeleton::ModelJoint& joint = model.joints[static_cast<std::size_t>(joint_id)];
  const std::string stem = dir + "/joint_" + std::to_string(joint_id);
  {
    const std::string path = stem + ".balls.csv";
    std::ofstream csv(path);
    csv << "ball,kind,x,y,z,radius,branch,port\n" << std::setprecision(17);
    for (std::size_t i = 0; i < joint.balls.size(); ++i) {
      const skeleton::Ball& b = joint.balls[i];
      const int port = i < joint.ports.size() ? joint.ports[i] : -1;
      csv << i << ',' << (b.active ? "active" : "dormant") << ',' << b.centre.x() << ',' << b.centre.y() << ','
          << b.centre.z() << ',' << b.radius << ',' << b.branch << ',' << port << '\n';
    }
    csv.close();
    if (!csv) throw core::OutputError(path, "cannot write the file");
  }
  static const core::SurfaceMesh sphere = unit_icosphere(2);
  core::SurfaceMesh spheres;
  for (const skeleton::Ball& b : joint.balls) {
    const int offset = static_cast<int>(spheres.positions.size());
    for (const Eigen::Vector3d& p : sphere.positions) spheres.positions.push_back(b.centre + b.radius * p);
    for (const auto& f : sphere.triangles) spheres.triangles.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  }
  write_or_throw(stem + ".balls.off", spheres);
  if (!info.skin.triangles.empty()) write_or_throw(stem + ".skin.off", info.skin);
  if (!info.cut.triangles.empty()) write_or_throw(stem + ".cut.off", info.cut);
  if (surface) write_or_throw(stem + ".surface.off", *surface);
}

}  // namespace arbormesh::pipeline
