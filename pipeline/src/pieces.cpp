#include "pipeline.h"

#include <tbb/parallel_for.h>

#include <chrono>

#include "arbormesh/core/error.h"
#include "arbormesh/core/largest_first.h"
#include "arbormesh/core/progress.h"
#include "arbormesh/core/thread_limit.h"
#include "joint_debug.h"

namespace arbormesh::app {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<std::vector<Eigen::Vector3d>> rings_of(const skeleton::TreeModel& model, const std::vector<int>& ports) {
  std::vector<std::vector<Eigen::Vector3d>> rings;
  for (int p : ports) rings.push_back(model.ports[static_cast<std::size_t>(p)].ring);
  return rings;
}

core::Piece joint_piece(const skeleton::TreeModel& model, int id, core::SurfaceMesh surface) {
  const auto& j = model.joints[static_cast<std::size_t>(id)];
  core::Piece p;
  p.kind = core::PieceKind::joint;
  p.id = id;
  p.name = "joint_" + std::to_string(id);
  p.surface = std::move(surface);
  p.ports = j.ports;
  if (!core::find_ring_vertices(p.surface, rings_of(model, j.ports), p.port_rings))
    throw core::MeshingError(p.name + ": its surface does not carry its port rings exactly");
  p.skeleton_nodes = j.nodes;
  // Fibre: the cross-section-weighted mean of the incident branch axes, all turned to point
  // away from the root (the parent port's axis points down into the parent branch).
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  if (!j.ports.empty()) up = -model.ports[static_cast<std::size_t>(j.ports[0])].axis;
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int pid : j.ports) {
    const auto& port = model.ports[static_cast<std::size_t>(pid)];
    const Eigen::Vector3d a = port.axis.dot(up) < 0 ? Eigen::Vector3d(-port.axis) : port.axis;
    f += port.radius * port.radius * a;
    p.radius = std::max(p.radius, port.radius);
  }
  p.fibre = f.norm() > 0 ? Eigen::Vector3d(f.normalized()) : Eigen::Vector3d::UnitZ();
  return p;
}

core::Piece branch_piece(const skeleton::TreeModel& model, int id, branches::BranchSurface s) {
  const auto& b = model.branches[static_cast<std::size_t>(id)];
  core::Piece p;
  p.kind = b.is_trunk ? core::PieceKind::trunk : core::PieceKind::branch;
  p.id = id;
  p.name = b.is_trunk ? "trunk_0" : "branch_" + std::to_string(id);
  p.surface = std::move(s.mesh);
  if (b.start_port >= 0 && b.start_port != model.ground_port) {
    p.ports.push_back(b.start_port);
    p.port_rings.push_back(s.start_ring);
  }
  if (b.end_port >= 0) {
    p.ports.push_back(b.end_port);
    p.port_rings.push_back(s.end_ring);
  }
  p.base_faces = std::move(s.base_faces);
  p.edge_nodes = std::move(s.edge_nodes);
  p.skeleton_nodes = b.nodes;
  p.branch_order = b.order;
  double r = 0;
  for (double x : b.path_radius) r += x;
  p.radius = b.path_radius.empty() ? 0.0 : r / static_cast<double>(b.path_radius.size());
  const Eigen::Vector3d d = b.path.back() - b.path.front();
  p.fibre = d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
  return p;
}

}  // namespace

std::vector<core::Piece> build_pieces(const skeleton::Tree& tree, const skeleton::TreeModel& model,
                                      const PipelineOptions& options, StageTimes& times) {
  (void)tree;
  const core::ThreadLimit limit(options.threads);
  const std::size_t nj = options.parts == Parts::branches ? 0 : model.joints.size();
  const std::size_t nb = options.parts == Parts::joints ? 0 : model.branches.size();
  std::vector<core::Piece> pieces(nj + nb);
  std::vector<std::string> errors(nj + nb);

  auto t0 = std::chrono::steady_clock::now();
  {
    core::Progress progress("joints", nj);
    // A merged joint of a thousand balls takes as long as a hundred small ones: start with the
    // largest, so none is left to run alone at the end, but never two of kExclusiveBalls or
    // more at once (each holds some hundreds of MiB: mappleT_F_0's two largest, 1044 and 706
    // balls, took the peak from 0.6 to 1.0 GiB together).
    constexpr double kExclusiveBalls = 400;
    std::vector<double> cost(nj);
    for (std::size_t i = 0; i < nj; ++i) cost[i] = static_cast<double>(model.joints[i].balls.size());
    core::run_largest_first(cost, [&](std::size_t i) {
      const int id = static_cast<int>(i);
      joints::JointSurfaceInfo info;
      joints::JointOptions joint_options = options.joint;
      joint_options.keep_stages = !options.debug_dir.empty();
      try {
        pieces[i] = joint_piece(model, id, joints::build_joint_surface(model, id, joint_options, &info));
        pieces[i].edge_nodes = std::move(info.edge_nodes);
        pieces[i].skin_shrink = info.shrink;
      } catch (const core::Error& e) {
        errors[i] = e.what();
      }
      if (!options.debug_dir.empty()) {
        try {
          write_joint_debug(options.debug_dir, model, id, info, errors[i].empty() ? &pieces[i].surface : nullptr);
        } catch (const core::Error& e) {
          if (errors[i].empty()) errors[i] = e.what();
        }
      }
      progress.advance();
    }, kExclusiveBalls);
  }
  times.add("joints", seconds_since(t0));
  t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(std::size_t(0), nb, [&](std::size_t i) {
    try {
      const int id = static_cast<int>(i);
      pieces[nj + i] = branch_piece(model, id, branches::build_branch_surface(model, id, options.branch));
    } catch (const core::Error& e) {
      errors[nj + i] = e.what();
    }
  });
  times.add("branches", seconds_since(t0));
  for (const auto& e : errors)
    if (!e.empty()) throw core::MeshingError(e);
  return pieces;
}

}  // namespace arbormesh::app
