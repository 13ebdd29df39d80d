// The pipeline's sequence (mesh_tree.h): each step a library call, timed and reported.

#include "arbormesh/pipeline/mesh_tree.h"

#include <sys/resource.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <set>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "arbormesh/core/progress.h"
#include "arbormesh/core/thread_limit.h"
#include "arbormesh/skeleton/union_volume.h"
#include "arbormesh/volume/fibre_field.h"
#include "arbormesh/volume/tetrahedralize.h"
#include "quads.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::pipeline {

namespace tolerance = core::tolerance;
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The process's peak resident memory so far, MiB (StageTime::peak_memory_mib).
double peak_memory_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // KiB on Linux
}

/// Centre lines of the pieces (for second-order boundary nodes and material frames): the swept
/// path of a branch, a line along the fibre through the joint's first skeleton node.
void add_centre_lines(const skeleton::Tree& tree, const skeleton::TreeModel& model,
                      const std::vector<core::Piece>& pieces, std::vector<volume::PieceInfo>& infos) {
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const core::Piece& p = pieces[i];
    volume::PieceInfo& info = infos[i];
    if (p.kind == core::PieceKind::joint) {
      const auto& j = model.joints.at(static_cast<std::size_t>(p.id));
      if (j.nodes.empty()) continue;
      const Eigen::Vector3d c = tree.nodes.at(static_cast<std::size_t>(j.nodes[0])).position;
      const double reach = 10.0 * std::max(p.radius, tolerance::kRounding);
      info.centre_line = {c - reach * p.fibre, c + reach * p.fibre};
    } else {
      const auto& b = model.branches.at(static_cast<std::size_t>(p.id));
      info.centre_line = b.path;
      info.centre_radius = b.path_radius;
    }
  }
}

/// Kind, order, radius and input attributes of each piece, for the material rules.
std::vector<volume::PieceFacts> piece_facts(const skeleton::Tree& tree, const std::vector<core::Piece>& pieces) {
  std::vector<volume::PieceFacts> out;
  for (const auto& p : pieces) {
    volume::PieceFacts f;
    f.kind = p.kind;
    f.branch_order = p.branch_order;
    f.radius = p.radius;
    for (const auto& name : tree.attribute_names) {
      std::string value;
      for (int n : p.skeleton_nodes) {
        const std::string& v = tree.attribute(n, name);
        if (!v.empty()) {
          value = v;
          break;
        }
      }
      f.attributes.emplace_back(name, value);
    }
    out.push_back(std::move(f));
  }
  return out;
}

/// The pieces as they are, open at their ports (Parts::joints or Parts::branches).
volume::AssembledSurface open_parts(const std::vector<core::Piece>& pieces) {
  volume::AssembledSurface s;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const core::SurfaceMesh& m = pieces[i].surface;
    const int off = static_cast<int>(s.mesh.positions.size());
    s.mesh.positions.insert(s.mesh.positions.end(), m.positions.begin(), m.positions.end());
    std::vector<char> base(m.triangles.size(), 0);
    for (int f : pieces[i].base_faces) base[static_cast<std::size_t>(f)] = 1;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const auto& t = m.triangles[f];
      s.mesh.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
      s.mesh.face_tags.push_back(static_cast<int>(i));
      s.face_kind.push_back(base[f] ? volume::SurfaceTag::base : volume::SurfaceTag::bark);
    }
  }
  return s;
}

void report_pieces(const std::vector<core::Piece>& pieces, const skeleton::TreeModel& model, MeshReport& rep) {
  for (const auto& p : pieces) {
    rep.pieces.surface_triangles += p.surface.triangles.size();
    if (p.kind != core::PieceKind::joint) {
      ++rep.pieces.branches;
      continue;
    }
    ++rep.pieces.joints;
    if (p.genus > 0) {
      rep.pieces.handles += p.genus;
      rep.pieces.joints_with_handles.push_back(p.name);
    }
    if (p.skin_shrink > model.skin_shrink) rep.pieces.joints_with_raised_shrink.push_back(p.name);
  }
  rep.pieces.ports = model.ports.size();
}

/// Tetrahedra, stitching, the conformity check and quality figures.
void build_volume(const std::vector<core::Piece>& pieces, const skeleton::TreeModel& model,
                  const MeshTreeOptions& o, volume::VolumeOutput& out, MeshReport& rep) {
  auto t0 = Clock::now();
  volume::VolumeOptions vo = o.volume;
  vo.threads = o.threads;
  if (vo.diagnostics_dir.empty()) vo.diagnostics_dir = o.debug_dir;
  MeshReport::Volume v;
  out.mesh = volume::mesh_volume(pieces, model.ports, vo, &v.pieces_meshed_after_a_failure);
  rep.seconds.push_back({"tetrahedralize", seconds_since(t0), peak_memory_mib()});
  t0 = Clock::now();
  core::progress_stage("check");
  const volume::ConformityReport c = volume::check_conformity(out.mesh);
  rep.seconds.push_back({"check", seconds_since(t0), peak_memory_mib()});
  if (!c.ok())
    throw core::MeshingError("the stitched mesh is not conforming: " + std::to_string(c.nonconforming_faces) +
                             " bad faces, " + std::to_string(c.inverted) + " inverted elements, " +
                             std::to_string(c.unused_nodes) + " unused nodes");
  v.nodes = out.mesh.positions.size();
  v.tetrahedra = out.mesh.tets.size();
  v.boundary_faces = out.mesh.boundary.size();
  v.volume = c.volume;
  t0 = Clock::now();
  core::progress_stage("quality");
  v.quality = volume::measure_quality(out.mesh);
  for (const auto& p : pieces) v.piece_names.push_back(p.name);
  rep.seconds.push_back({"quality", seconds_since(t0), peak_memory_mib()});
  if (v.quality.below_5deg > 0)
    core::log_warning("mesh", std::to_string(v.quality.below_5deg) +
                                  " tetrahedra have a dihedral angle below 5 degrees (min " +
                                  std::to_string(v.quality.min_dihedral_deg) + ")");
  rep.volume = std::move(v);
}

/// The fibre field (volume/fibre_field.h): each piece's axis segments from the skeleton, the
/// fibre of every tetrahedron, and how far it follows the skeleton. A tube's axis is its swept
/// centre line; a joint's, the skeleton segments at its nodes (merged and absorbed ones
/// included) and their neighbours, the segments of its incident branches within reach of its
/// balls (the joint's wood runs out along them to the ports) and those branches' centre lines
/// near the ports. Every segment points away from the root (skeleton parent to child; paths run
/// root side first).
void add_fibre_field(MeshTreeResult& result, const MeshTreeOptions& o, volume::VolumeOutput& out, MeshReport& rep) {
  const auto t0 = Clock::now();
  core::progress_stage("fibre");
  const skeleton::Tree& tree = result.tree;
  const skeleton::TreeModel& model = result.model;
  auto segment = [&](int parent, int child) {
    const skeleton::Node& a = tree.nodes.at(static_cast<std::size_t>(parent));
    const skeleton::Node& b = tree.nodes.at(static_cast<std::size_t>(child));
    return volume::axis_segment(a.position, b.position, a.radius, b.radius);
  };
  std::vector<volume::PieceInfo> info = *result.piece_info;
  for (std::size_t i = 0; i < result.pieces.size(); ++i) {
    const core::Piece& p = result.pieces[i];
    std::vector<volume::AxisSegment>& axis = info[i].axis;
    if (p.kind != core::PieceKind::joint) {
      const auto& b = model.branches.at(static_cast<std::size_t>(p.id));
      axis = volume::axis_chain(b.path, b.path_radius);
      continue;
    }
    const skeleton::ModelJoint& j = model.joints.at(static_cast<std::size_t>(p.id));
    std::set<std::pair<int, int>> taken;  // (parent, child): each skeleton segment once
    auto add = [&](int parent, int child) {
      if (parent >= 0 && taken.insert({parent, child}).second) axis.push_back(segment(parent, child));
    };
    auto near_balls = [&](int node) {
      const Eigen::Vector3d& x = tree.nodes.at(static_cast<std::size_t>(node)).position;
      for (const auto& ball : j.balls)
        if ((x - ball.centre).norm() <= 2.0 * ball.radius) return true;
      return false;
    };
    std::vector<int> own = j.nodes;
    own.insert(own.end(), j.absorbed_nodes.begin(), j.absorbed_nodes.end());
    for (int n : own) {
      const skeleton::Node& node = tree.nodes.at(static_cast<std::size_t>(n));
      add(node.parent, n);
      for (int c : node.children) add(n, c);
    }
    for (int pid : j.ports) {
      const core::Port& port = model.ports.at(static_cast<std::size_t>(pid));
      const auto& b = model.branches.at(static_cast<std::size_t>(port.branch));
      // The branch's skeleton segments whose ends lie near the joint's balls.
      for (int n : b.nodes) {
        const int parent = tree.nodes.at(static_cast<std::size_t>(n)).parent;
        if (parent >= 0 && (near_balls(n) || near_balls(parent))) add(parent, n);
      }
      // Its centre line from the port over three port radii (or its first segment).
      const std::vector<volume::AxisSegment> chain = volume::axis_chain(b.path, b.path_radius);
      const bool starts_here = b.start_port == pid;
      const double reach = 3.0 * port.radius;
      double run = 0.0;
      for (std::size_t k = 0; k < chain.size() && run < reach; ++k) {
        const volume::AxisSegment& s = chain[starts_here ? k : chain.size() - 1 - k];
        axis.push_back(s);
        run += (s.b - s.a).norm();
      }
    }
  }
  result.piece_info = std::make_shared<const std::vector<volume::PieceInfo>>(std::move(info));
  const core::ThreadLimit limit(o.threads);
  out.fibre = volume::fibre_field(out.mesh, *result.piece_info);
  std::vector<volume::AxisSegment> skeleton_segments;
  for (std::size_t n = 0; n < tree.nodes.size(); ++n)
    if (tree.nodes[n].parent >= 0) skeleton_segments.push_back(segment(tree.nodes[n].parent, static_cast<int>(n)));
  rep.fibre = volume::fibre_agreement(out.mesh, out.fibre, *result.piece_info, skeleton_segments);
  rep.seconds.push_back({"fibre", seconds_since(t0), peak_memory_mib()});
}

void assign_materials(const skeleton::Tree& tree, const std::vector<core::Piece>& pieces, const MeshTreeOptions& o,
                      volume::VolumeOutput& out, MeshReport& rep) {
  if (o.materials) {
    std::vector<std::string> names;
    for (const auto& p : pieces) names.push_back(p.name);
    out.materials = volume::assign_materials(*o.materials, piece_facts(tree, pieces), names);
  } else {
    out.materials = volume::default_materials(pieces.size());
    if (tree.unit != "m")
      core::log_warning("mesh", "the default material is in SI units (Pa, kg/m^3) but the mesh is in " +
                                    (tree.unit.empty() ? std::string("an undeclared unit") : tree.unit) +
                                    ": use --to-unit m, or give --materials in consistent units");
  }
  for (std::size_t m = 0; m < out.materials.materials.size(); ++m) {
    const auto& mt = out.materials.materials[m];
    const auto n = std::count(out.materials.piece_material.begin(), out.materials.piece_material.end(),
                              static_cast<int>(m));
    rep.materials.push_back({mt.name, static_cast<std::size_t>(n), mt.E_L, mt.density});
  }
}

}  // namespace

PreparedTree prepare_tree(const skeleton::Tree& input, const MeshTreeOptions& o, std::vector<StageTime>* times) {
  PreparedTree p;
  auto t0 = Clock::now();
  core::progress_stage("regularize");
  p.tree = o.regularize ? skeleton::regularize_tree(input, o.regularization, &p.regularization) : input;
  for (const auto& line : p.regularization.lines) core::log_info("regularize", line);
  if (times) times->push_back({"regularize", seconds_since(t0), peak_memory_mib()});
  t0 = Clock::now();
  core::progress_stage("model");
  p.model = skeleton::build_tree_model(p.tree, o.model);
  skeleton::resolve_collisions(p.tree, p.model, o.model, o.on_collision, &p.collisions);
  for (const auto& line : p.collisions.lines) core::log_info("collisions", line);
  if (times) times->push_back({"model", seconds_since(t0), peak_memory_mib()});
  return p;
}

MeshTreeResult mesh_tree(const skeleton::Tree& input, const MeshTreeOptions& o) {
  if (o.order != 1 && o.order != 2) throw core::InputError("the element order must be 1 or 2");
  if (o.build_volume && o.parts != Parts::all)
    throw core::InputError("only surfaces can be made of some of the parts (.obj, .ply, .stl, .off), not a volume mesh");
  MeshTreeResult result;
  MeshReport& rep = result.report;
  rep.input = skeleton::compute_stats(input);
  rep.input_warnings = input.warnings;
  for (const auto& w : input.warnings) core::log_warning("input", w);  // what the reader left out or changed
  rep.order = o.order;

  PreparedTree prepared = prepare_tree(input, o, &rep.seconds);
  result.tree = std::move(prepared.tree);
  result.model = std::move(prepared.model);
  rep.unit = result.tree.unit;
  rep.regularization = prepared.regularization.lines;
  rep.regularized_nodes = result.tree.nodes.size();
  rep.collisions = prepared.collisions.lines;

  result.pieces = build_pieces(result.model, o, &rep.seconds);
  for (StageTime& t : rep.seconds)
    if (t.peak_memory_mib == 0.0) t.peak_memory_mib = peak_memory_mib();  // joints, branches
  const std::vector<core::Piece>& pieces = result.pieces;
  report_pieces(pieces, result.model, rep);
  std::vector<volume::PieceInfo> info = volume::piece_infos(pieces);
  add_centre_lines(result.tree, result.model, pieces, info);
  result.piece_info = std::make_shared<const std::vector<volume::PieceInfo>>(std::move(info));

  if (o.build_surface) {
    const auto t0 = Clock::now();
    core::progress_stage("surface");
    auto s = std::make_shared<volume::AssembledSurface>(o.parts == Parts::all ? volume::assemble_surface(pieces, result.model.ports)
                                                                              : open_parts(pieces));
    MeshReport::Surface sr;
    sr.vertices = s->mesh.positions.size();
    sr.triangles = s->mesh.triangles.size();
    if (o.parts == Parts::all) {
      // The closed surface's volume against the skeleton's (union of capsules and balls).
      sr.closed = true;
      sr.enclosed_volume = core::enclosed_volume(s->mesh);
      sr.skeleton_union_volume = skeleton::skeleton_union_volume(result.model).volume;
      sr.volume_ratio = sr.skeleton_union_volume > 0 ? sr.enclosed_volume / sr.skeleton_union_volume : 0.0;
    }
    rep.surface = sr;
    result.surface = std::move(s);
    rep.seconds.push_back({"surface", seconds_since(t0), peak_memory_mib()});
  }
  if (o.quads) {
    const auto t0 = Clock::now();
    core::progress_stage("quads");
    build_quads(result, o);
    rep.seconds.push_back({"quads", seconds_since(t0), peak_memory_mib()});
  }
  if (o.build_volume) {
    auto out = std::make_shared<volume::VolumeOutput>();
    build_volume(pieces, result.model, o, *out, rep);
    add_fibre_field(result, o, *out, rep);
    if (o.order == 2) {
      const auto t0 = Clock::now();
      core::progress_stage("second order");
      volume::SecondOrderReport so;
      out->quadratic = volume::make_second_order(out->mesh, *result.piece_info, &so, volume::boundary_edge_nodes(pieces));
      rep.seconds.push_back({"second_order", seconds_since(t0), peak_memory_mib()});
      if (so.relaxed > 0)
        core::log_info("mesh", std::to_string(so.relaxed) +
                                   " boundary mid-edge nodes were moved towards their edge to keep elements valid");
      rep.second_order = so;
    }
    assign_materials(result.tree, pieces, o, *out, rep);
    result.volume = std::move(out);
  }
  return result;
}

}  // namespace arbormesh::pipeline
