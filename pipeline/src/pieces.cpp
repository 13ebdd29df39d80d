#include "arbormesh/pipeline/mesh_tree.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <exception>

#include "arbormesh/core/error.h"
#include "arbormesh/core/largest_first.h"
#include "arbormesh/core/progress.h"
#include "arbormesh/core/thread_limit.h"
#include "joint_debug.h"

namespace arbormesh::pipeline {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

core::Piece joint_piece(const skeleton::TreeModel& model, int id, joints::JointSurface surface) {
  const auto& j = model.joints[static_cast<std::size_t>(id)];
  core::Piece p;
  p.kind = core::PieceKind::joint;
  p.id = id;
  p.name = "joint_" + std::to_string(id);
  p.surface = std::move(surface.mesh);
  p.ports = j.ports;
  p.port_rings = std::move(surface.port_rings);
  p.genus = surface.genus;
  p.skin_shrink = surface.shrink;
  std::vector<std::vector<Eigen::Vector3d>> rings;
  for (int pid : j.ports) rings.push_back(model.ports[static_cast<std::size_t>(pid)].ring);
  AM_ASSERT(core::rings_match_exactly(p.surface, rings, p.port_rings), p.name + ": its port rings are not exact");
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

std::vector<core::Piece> build_pieces(const skeleton::TreeModel& model, const MeshTreeOptions& options,
                                      std::vector<StageTime>* times) {
  const core::ThreadLimit limit(options.threads);
  const std::size_t nj = options.parts == Parts::branches ? 0 : model.joints.size();
  const std::size_t nb = options.parts == Parts::joints ? 0 : model.branches.size();
  std::vector<core::Piece> pieces(nj + nb);
  // Each piece's own exception, class and all: the first in piece order is rethrown.
  std::vector<std::exception_ptr> errors(nj + nb);
  joints::JointOptions joint_options = options.joint;
  joint_options.keep_stages = !options.debug_dir.empty();
  joint_options.edge_nodes = options.order == 2;
  branches::BranchOptions branch_options = options.branch;
  branch_options.edge_nodes = options.order == 2;

  // Bounds on each joint's work, before any joint starts: a tree that would run away fails in
  // seconds, naming the joint.
  for (std::size_t i = 0; i < nj; ++i) joints::check_joint_work(model, static_cast<int>(i), joint_options);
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
      try {
        pieces[i] = joint_piece(model, id, joints::build_joint_surface(model, id, joint_options, &info));
        pieces[i].edge_nodes = std::move(info.edge_nodes);
      } catch (...) {
        errors[i] = std::current_exception();
      }
      if (!options.debug_dir.empty()) {
        try {
          write_joint_debug(options.debug_dir, model, id, info, errors[i] ? nullptr : &pieces[i].surface);
        } catch (...) {
          if (!errors[i]) errors[i] = std::current_exception();
        }
      }
      progress.advance();
    }, kExclusiveBalls);
  }
  if (times) times->push_back({"joints", seconds_since(t0)});
  t0 = std::chrono::steady_clock::now();
  {
    core::Progress progress("tubes", nb);
    tbb::parallel_for(std::size_t(0), nb, [&](std::size_t i) {
      try {
        const int id = static_cast<int>(i);
        pieces[nj + i] = branch_piece(model, id, branches::build_branch_surface(model, id, branch_options));
      } catch (...) {
        errors[nj + i] = std::current_exception();
      }
      progress.advance();
    });
  }
  if (times) times->push_back({"branches", seconds_since(t0)});
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return pieces;
}

}  // namespace arbormesh::pipeline
