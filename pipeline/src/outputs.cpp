// The report as JSON, and the outputs of mesh_tree written all or nothing.

#include <cctype>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"
#include "arbormesh/pipeline/mesh_tree.h"
#include "arbormesh/pipeline/quad_outputs.h"
#include "arbormesh/pipeline/render.h"
#include "sidecar.h"

namespace arbormesh::pipeline {

std::string report_json(const MeshReport& r, int indent) {
  nlohmann::json j;
  j["unit"] = r.unit;
  j["input"] = {{"nodes", r.input.nodes},       {"joints", r.input.joints}, {"branches", r.input.branches},
                {"tips", r.input.tips},         {"height", r.input.height}, {"warnings", r.input_warnings}};
  j["regularization"] = r.regularization;
  j["regularized_nodes"] = r.regularized_nodes;
  j["collisions"] = r.collisions;
  j["pieces"] = {{"joints", r.pieces.joints},
                 {"branches", r.pieces.branches},
                 {"ports", r.pieces.ports},
                 {"surface_triangles", r.pieces.surface_triangles},
                 {"handles", r.pieces.handles},
                 {"joints_with_handles", r.pieces.joints_with_handles},
                 {"joints_with_raised_shrink", r.pieces.joints_with_raised_shrink}};
  if (r.surface) {
    j["surface"] = {{"vertices", r.surface->vertices}, {"triangles", r.surface->triangles}};
    if (r.surface->closed) {
      j["surface"]["enclosed_volume"] = r.surface->enclosed_volume;
      j["surface"]["skeleton_union_volume"] = r.surface->skeleton_union_volume;
      j["surface"]["volume_ratio"] = r.surface->volume_ratio;
    }
  }
  if (r.volume) {
    const auto& v = *r.volume;
    const auto& q = v.quality;
    j["volume"] = {{"nodes", v.nodes},
                   {"tetrahedra", v.tetrahedra},
                   {"boundary_faces", v.boundary_faces},
                   {"volume", v.volume},
                   {"pieces_meshed_after_a_failure", v.pieces_meshed_after_a_failure}};
    nlohmann::json per_piece = nlohmann::json::object();
    for (std::size_t i = 0; i < q.tets_per_tag.size() && i < v.piece_names.size(); ++i)
      per_piece[v.piece_names[i]] = q.tets_per_tag[i];
    j["quality"] = {{"min_dihedral_deg", q.min_dihedral_deg},
                    {"max_dihedral_deg", q.max_dihedral_deg},
                    {"min_dihedral_percentiles_deg", {{"p1", q.dihedral_p01}, {"p5", q.dihedral_p05}, {"p50", q.dihedral_p50}}},
                    {"max_radius_edge", q.max_radius_edge},
                    {"radius_edge_percentiles", {{"p50", q.radius_edge_p50}, {"p95", q.radius_edge_p95}, {"p99", q.radius_edge_p99}}},
                    {"tets_below_5deg", q.below_5deg},
                    {"tetrahedra_per_piece", per_piece}};
    nlohmann::json mats = nlohmann::json::array();
    for (std::size_t m = 0; m < r.materials.size(); ++m)
      mats.push_back({{"id", m}, {"name", r.materials[m].name}, {"pieces", r.materials[m].pieces},
                      {"E_L", r.materials[m].E_L}, {"density", r.materials[m].density}});
    j["materials"] = mats;
    j["order"] = r.order;
  }
  if (r.second_order) {
    const auto& so = *r.second_order;
    j["second_order"] = {{"nodes", (r.volume ? r.volume->nodes : 0) + so.edges},
                         {"mid_edge_nodes", so.edges},
                         {"boundary_on_tube", so.on_tube},
                         {"boundary_on_surface", so.given},
                         {"boundary_interpolated", so.interpolated},
                         {"boundary_straight", so.straight_boundary},
                         {"boundary_relaxed", so.relaxed},
                         {"interior_curved", so.interior_curved},
                         {"max_relaxed_offset_per_edge_length", so.max_relaxed_offset},
                         {"min_jacobian_ratio", so.min_jacobian_ratio}};
  }
  if (r.fibre) {
    // The element fibres against the nearest segment of the (regularized) skeleton.
    auto share = [](const volume::FibreAgreement::Share& s) {
      return nlohmann::json{{"volume", s.volume}, {"volume_share_within_15deg", s.within_15deg},
                            {"volume_share_within_30deg", s.within_30deg}};
    };
    nlohmann::json f = nlohmann::json::object();
    for (auto kind : {core::PieceKind::trunk, core::PieceKind::branch, core::PieceKind::joint})
      f[core::piece_kind_name(kind)] = share(r.fibre->kind[static_cast<std::size_t>(kind)]);
    f["all"] = share(r.fibre->all);
    j["fibre"] = f;
  }
  if (r.quads) {
    const auto& q = *r.quads;
    auto valences = [](const std::map<int, std::size_t>& m) {
      nlohmann::json v = nlohmann::json::object();
      for (const auto& [valence, count] : m) v[std::to_string(valence)] = count;
      return v;
    };
    nlohmann::json joints = nlohmann::json::array();
    for (const auto& jq : q.joints)
      joints.push_back({{"name", jq.name}, {"patches", jq.patches}, {"six_sided", jq.six_sided},
                        {"two_fives", jq.two_fives}, {"layout", jq.layout},
                        {"singularities_by_valence", valences(jq.singularities_by_valence)},
                        {"min_scaled_jacobian", jq.min_scaled_jacobian}, {"seconds", jq.seconds}});
    j["quads"] = {{"vertices", q.vertices},
                  {"quads", q.quads},
                  {"closed", q.closed},
                  {"components", q.components},
                  {"boundary_loops", q.boundary_loops},
                  {"genus", q.genus},
                  {"irregular_vertices_by_valence", valences(q.irregular_by_valence)},
                  {"min_scaled_jacobian", q.min_scaled_jacobian},
                  {"scaled_jacobian_percentiles", {{"p1", q.scaled_jacobian_p1}, {"p5", q.scaled_jacobian_p5}, {"p50", q.scaled_jacobian_p50}}},
                  {"quads_below_0_3", q.below_0_3},
                  {"inverted", q.inverted},
                  {"joints", joints},
                  {"seconds_joints", q.seconds_joints},
                  {"seconds_tubes", q.seconds_tubes},
                  {"seconds_check", q.seconds_check}};
    if (q.triangle_volume != 0.0) {
      j["quads"]["enclosed_volume"] = q.enclosed_volume;
      j["quads"]["triangle_surface_volume"] = q.triangle_volume;
    }
  }
  nlohmann::json st = nlohmann::json::object();
  for (const auto& s : r.seconds) st[s.stage] = s.seconds;
  j["seconds"] = st;
  nlohmann::json mem = nlohmann::json::object();
  for (const auto& s : r.seconds) mem[s.stage] = s.peak_memory_mib;
  j["stage_peak_memory_mib"] = mem;
  return j.dump(indent);
}

bool is_preview_format(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

std::string sidecar_path(const std::string& mesh_path) {
  return std::filesystem::path(mesh_path).replace_extension(".parts.json").string();
}

void write_outputs(const std::vector<Output>& outputs, const volume::ExportOptions& options,
                   const Provenance& provenance) {
  // Check everything before writing anything.
  for (const Output& out : outputs) {
    if (!out.result) throw core::LogicError("write_outputs: an output without a result");
    if (out.result->quads && !is_preview_format(out.path)) {
      if (!is_quad_format(out.path))
        throw core::InputError(out.path, 0, "the all-quad surface is written as .obj, .ply, .vtu or .msh");
    } else if (volume::is_volume_format(out.path)) {
      if (!out.result->volume)
        throw core::InputError(out.path, 0, "no volume mesh was made for this output (surface parts only?)");
    } else if (volume::is_surface_format(out.path)) {
      if (!out.result->surface) throw core::InputError(out.path, 0, "no surface was assembled for this output");
    } else if (is_preview_format(out.path)) {
      if (!out.result->volume && !out.result->surface)
        throw core::InputError(out.path, 0, "no surface or volume mesh was made to draw");
    } else {
      throw core::InputError(out.path, 0,
                             "unknown output format (accepted: .msh, .vtu, .inp, .obj, .ply, .stl, .off, .png)");
    }
  }
  core::AtomicFileSet files;
  std::vector<const MeshTreeResult*> with_sidecar;
  for (const Output& out : outputs) {
    const MeshTreeResult& r = *out.result;
    volume::ExportOptions ex = options;
    ex.unit = r.tree.unit;
    if (r.quads && !is_preview_format(out.path)) {
      std::vector<std::string> names;
      for (const auto& p : r.pieces) names.push_back(p.name);
      files.add(out.path, [&r, names](const std::string& path) { write_quad_surface(path, *r.quads, names, r.tree.unit); });
    } else if (volume::is_volume_format(out.path)) {
      files.add(out.path, [&](const std::string& path) { volume::write_volume(path, *r.volume, *r.piece_info, ex); });
      // One sidecar per result, beside its first volume output.
      if (std::find(with_sidecar.begin(), with_sidecar.end(), &r) == with_sidecar.end()) {
        with_sidecar.push_back(&r);
        const nlohmann::json side = sidecar_json(r.tree, r.model, r.pieces, provenance);
        files.add_stream(sidecar_path(out.path), [&](std::ostream& s) { s << side.dump(1) << '\n'; });
      }
    } else if (is_preview_format(out.path)) {
      const std::vector<std::uint8_t> png = encode_png(render_preview(r));
      files.add_stream(out.path, [&](std::ostream& s) {
        s.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
      });
    } else {
      files.add(out.path, [&](const std::string& path) { volume::write_surface(path, *r.surface, *r.piece_info, ex); });
    }
  }
  files.commit();
}

}  // namespace arbormesh::pipeline
