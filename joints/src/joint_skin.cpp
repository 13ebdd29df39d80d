#include "arbormesh/joints/joint_skin.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/math.h"
#include "arbormesh/skeleton/union_volume.h"
#include "mesh_topology.h"
#include "opening.h"
#include "remesh.h"
#include "skin_surface.h"

namespace arbormesh::joints {

namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

}  // namespace

struct JointSkin::Impl {
  // The normalised frame of build_joint_surface: the balls' centroid, a power-of-two scale
  // bringing the smallest radius near 1 (CGAL's skin code uses absolute tolerances).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double scale = 1.0;
  double shrink = 0.0;
  detail::SkinMeshes skin;
  core::SurfaceMesh model_mesh;
  std::vector<detail::Collar> collars;
  std::vector<int> zones;
  std::vector<double> sizes;
  std::unique_ptr<detail::SkinProjector> projector;
};

JointSkin::JointSkin(const skeleton::TreeModel& model, int joint_id, const JointOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (joint_id < 0 || at(joint_id) >= model.joints.size())
    throw core::InputError("joint " + std::to_string(joint_id) + " does not exist");
  const skeleton::ModelJoint& joint = model.joints[at(joint_id)];
  const std::string who = "joint_" + std::to_string(joint_id);
  check_joint_work(model, joint_id, options);
  if (joint.balls.empty() || joint.ports.empty()) throw core::MeshingError(who + ": no balls or no ports");
  Impl& m = *impl_;
  double r_min = std::numeric_limits<double>::infinity();
  for (const skeleton::Ball& b : joint.balls) m.origin += b.centre, r_min = std::min(r_min, b.radius);
  m.origin /= static_cast<double>(joint.balls.size());
  m.scale = std::ldexp(1.0, -static_cast<int>(std::lround(std::log2(r_min))));
  std::vector<detail::SkinBall> balls;
  for (const skeleton::Ball& b : joint.balls) balls.push_back({(b.centre - m.origin) * m.scale, b.radius * m.scale});
  std::vector<detail::PortFrame> ports;
  double edge_min = std::numeric_limits<double>::infinity();
  for (int pid : joint.ports) {
    const core::Port& port = model.ports.at(at(pid));
    detail::PortFrame f;
    f.port_id = pid;
    f.centre = (port.centre - m.origin) * m.scale;
    f.axis = port.axis.normalized();
    f.u = port.u.normalized();
    f.v = f.axis.cross(f.u).normalized();
    f.radius = port.radius * m.scale;
    for (const Eigen::Vector3d& x : port.ring) f.ring.push_back((x - m.origin) * m.scale);
    f.edge = 2.0 * std::sin(core::kPi / static_cast<double>(std::max<std::size_t>(3, f.ring.size()))) *
             f.radius;
    edge_min = std::min(edge_min, f.edge);
    ports.push_back(std::move(f));
  }
  const double balls_volume = skeleton::balls_union_volume(joint.balls).volume * std::pow(m.scale, 3);
  m.shrink = model.skin_shrink;
  for (;;) {
    m.skin = detail::SkinMeshes();
    m.skin = detail::mesh_skin_surface(balls, m.shrink, options.subdivisions, detail::SkinMesher::kOwn,
                                       options.max_memory_mib * 1024.0 * 1024.0);
    const double ratio = balls_volume > 0.0 ? core::enclosed_volume(m.skin.fine) / balls_volume : 0.0;
    if (options.max_skin_excess <= 0.0 || ratio <= 1.0 + options.max_skin_excess || m.shrink >= options.max_shrink)
      break;
    m.shrink = std::min(options.max_shrink, m.shrink + 0.1);  // as build_joint_surface
  }
  const core::SurfaceMesh& reference = m.skin.fine;
  const detail::FaceAdjacency adjacency(reference);
  for (const detail::PortFrame& port : ports) {
    const double collar = options.collar_length * port.radius;
    const detail::PortSection section =
        detail::measure_section(reference, adjacency, m.skin.complex, m.skin.fine_cell, port, collar);
    if (section.max_deviation > options.max_port_deviation)
      throw core::MeshingError(who + ": port " + std::to_string(port.port_id) +
                               ": the skin's section at the port plane is off the port circle by " +
                               std::to_string(section.max_deviation) + " port radii");
    m.collars.emplace_back(port, section, collar);
  }
  m.zones = detail::collar_zones(reference, adjacency, ports, m.collars);
  m.sizes.assign(reference.positions.size(), edge_min);
  m.projector = std::make_unique<detail::SkinProjector>(reference, m.skin.complex, m.skin.fine_cell, m.zones,
                                                        m.collars, m.sizes);
  m.model_mesh = reference;
  for (Eigen::Vector3d& x : m.model_mesh.positions) x = x / m.scale + m.origin;
}

JointSkin::~JointSkin() = default;

const core::SurfaceMesh& JointSkin::mesh() const { return impl_->model_mesh; }

double JointSkin::shrink() const { return impl_->shrink; }

JointSkin::Hit JointSkin::project(const Eigen::Vector3d& x, int hint) const {
  const Impl& m = *impl_;
  bool exact = true;
  const detail::SkinProjector::Hit h = m.projector->project_exact((x - m.origin) * m.scale, hint, &exact);
  Hit out;
  out.point = h.point / m.scale + m.origin;
  out.normal = h.normal;
  out.hint = h.face;
  out.exact = exact;
  return out;
}

double JointSkin::off_skin(const Eigen::Vector3d& x) const {
  const Impl& m = *impl_;
  const Eigen::Vector3d y = (x - m.origin) * m.scale;
  const detail::SkinProjector::Hit h = m.projector->project(y);
  const int zone = h.face >= 0 ? m.zones[at(h.face)] : -1;
  const Eigen::Vector3d plain = zone >= 0 ? m.collars[at(zone)].invert(y) : y;
  const int cell = m.skin.complex.locate(plain, h.face >= 0 ? m.skin.fine_cell[at(h.face)] : 0);
  if (cell < 0) return std::numeric_limits<double>::infinity();
  const detail::Quadric& q = m.skin.complex.quadrics[at(m.skin.complex.quadric[at(cell)])];
  const double g = q.gradient(plain).norm();
  return g > 0.0 ? std::abs(q.value(plain)) / g / m.scale : std::numeric_limits<double>::infinity();
}

}  // namespace arbormesh::joints
