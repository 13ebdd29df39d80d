// The quad stage: the joints' quad patches (quadpatch/joint_quads.h) and the quad tubes
// (tube_quads.h), assembled into one quad surface (tree_quads.h) with the triangle surface's
// piece numbering, and its figures for the report.

#include "quads.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <exception>

#include "arbormesh/core/progress.h"
#include "arbormesh/core/thread_limit.h"
#include "arbormesh/volume/assemble.h"

namespace arbormesh::pipeline {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Percentile p (0..1) of sorted values (nearest rank).
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(p * static_cast<double>(sorted.size() - 1), 0.0,
                                                     static_cast<double>(sorted.size() - 1)));
  return sorted[k];
}

}  // namespace

void build_quads(MeshTreeResult& result, const MeshTreeOptions& o) {
  const skeleton::TreeModel& model = result.model;
  const core::ThreadLimit limit(o.threads);
  const std::size_t nj = o.parts == Parts::branches ? 0 : model.joints.size();
  const std::size_t nb = o.parts == Parts::joints ? 0 : model.branches.size();
  std::vector<quadpatch::QuadPiece> pieces(nj + nb);
  std::vector<quadpatch::JointQuadInfo> infos(nj);
  std::vector<std::exception_ptr> errors(nj + nb);
  MeshReport::Quads rq;
  auto t0 = std::chrono::steady_clock::now();
  {
    core::Progress progress("joint quads", nj);
    tbb::parallel_for(std::size_t(0), nj, [&](std::size_t i) {
      try {
        quadpatch::JointQuads jq = quadpatch::build_joint_quads(model, static_cast<int>(i), o.joint_quads);
        pieces[i].mesh = std::move(jq.mesh);
        pieces[i].ports = model.joints[i].ports;
        pieces[i].port_rings = std::move(jq.port_rings);
        infos[i] = jq.info;
      } catch (...) {
        errors[i] = std::current_exception();
      }
      progress.advance();
    });
  }
  rq.seconds_joints = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  {
    core::Progress progress("quad tubes", nb);
    tbb::parallel_for(std::size_t(0), nb, [&](std::size_t i) {
      try {
        const int id = static_cast<int>(i);
        pieces[nj + i] = quadpatch::tube_piece(model, id, quadpatch::build_tube_quads(model, id, o.branch, o.tube_quads));
      } catch (...) {
        errors[nj + i] = std::current_exception();
      }
      progress.advance();
    });
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  auto quads = std::make_shared<quadpatch::TreeQuads>(quadpatch::assemble_tree_quads(pieces, model.ports.size()));
  rq.seconds_tubes = seconds_since(t0);  // with the assembly
  t0 = std::chrono::steady_clock::now();

  const quadpatch::QuadMeshCheck c = quadpatch::check_quad_mesh(quads->mesh);
  rq.vertices = quads->mesh.positions.size();
  rq.quads = quads->mesh.quads.size();
  rq.components = c.components;
  rq.boundary_loops = c.boundary_loops;
  rq.closed = c.closed_manifold();
  rq.genus = c.genus;
  rq.irregular_by_valence = c.irregular_by_valence;
  rq.min_scaled_jacobian = c.min_scaled_jacobian;
  rq.below_0_3 = c.below_0_3;
  rq.inverted = c.inverted;
  std::vector<double> sj(quads->mesh.quads.size());
  for (std::size_t f = 0; f < sj.size(); ++f) sj[f] = quadpatch::scaled_jacobian(quads->mesh, f);
  std::sort(sj.begin(), sj.end());
  rq.scaled_jacobian_p1 = percentile(sj, 0.01);
  rq.scaled_jacobian_p5 = percentile(sj, 0.05);
  rq.scaled_jacobian_p50 = percentile(sj, 0.5);
  if (o.parts == Parts::all) {
    rq.enclosed_volume = quadpatch::enclosed_volume(quads->mesh);
    rq.triangle_volume = result.surface ? core::enclosed_volume(result.surface->mesh)
                                        : core::enclosed_volume(volume::assemble_surface(result.pieces, model.ports).mesh);
  }
  rq.seconds_check = seconds_since(t0);
  for (std::size_t i = 0; i < nj; ++i) {
    MeshReport::Quads::Joint j;
    j.name = "joint_" + std::to_string(i);
    j.patches = infos[i].patches;
    j.six_sided = infos[i].six_sided;
    j.two_fives = infos[i].two_fives;
    j.layout = infos[i].layout;
    j.singularities_by_valence = infos[i].singularities_by_valence;
    j.min_scaled_jacobian = infos[i].min_scaled_jacobian;
    j.seconds = infos[i].seconds;
    rq.joints.push_back(std::move(j));
  }
  result.report.quads = std::move(rq);
  result.quads = std::move(quads);
}

}  // namespace arbormesh::pipeline
