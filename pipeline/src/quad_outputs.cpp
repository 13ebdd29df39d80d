// Writers of the all-quad tree surface (quad_outputs.h).

#include "arbormesh/pipeline/quad_outputs.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <ostream>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"

namespace arbormesh::pipeline {
namespace {

std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

/// The shortest text that reads back as the same double.
std::string exact(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::string point(const Eigen::Vector3d& p) { return exact(p.x()) + ' ' + exact(p.y()) + ' ' + exact(p.z()); }

std::string unit_text(const std::string& unit) { return unit.empty() ? "undeclared (the input's)" : unit; }

constexpr int kBark = 1, kBase = 2;  // face kinds, as the triangle surface's (volume::SurfaceTag)

std::vector<int> face_kinds(const quadpatch::TreeQuads& q) {
  std::vector<int> kind(q.mesh.quads.size(), kBark);
  for (int f : q.base_faces) kind[static_cast<std::size_t>(f)] = kBase;
  return kind;
}

/// Per quad its kind, and the quads grouped: by piece, the base last (one group per piece's
/// bark, then the base).
struct Groups {
  std::vector<int> kind;
  std::vector<std::vector<std::size_t>> of_piece;  ///< bark quads per piece
  std::vector<std::size_t> base;
};
Groups group_quads(const quadpatch::TreeQuads& q, std::size_t pieces) {
  Groups g;
  g.kind = face_kinds(q);
  g.of_piece.resize(pieces);
  for (std::size_t f = 0; f < q.mesh.quads.size(); ++f) {
    if (g.kind[f] == kBase)
      g.base.push_back(f);
    else
      g.of_piece.at(static_cast<std::size_t>(q.mesh.face_tags[f])).push_back(f);
  }
  return g;
}

void write_obj(std::ostream& out, const quadpatch::TreeQuads& q, const std::vector<std::string>& names,
               const std::string& unit) {
  out << "# arbormesh all-quad tree surface\n# unit: " << unit_text(unit) << "\n";
  for (const auto& p : q.mesh.positions) out << "v " << point(p) << '\n';
  const Groups g = group_quads(q, names.size());
  auto faces = [&](const std::string& name, const std::vector<std::size_t>& list) {
    if (list.empty()) return;
    out << "g " << name << '\n';
    for (std::size_t f : list) {
      const auto& v = q.mesh.quads[f];
      out << "f " << v[0] + 1 << ' ' << v[1] + 1 << ' ' << v[2] + 1 << ' ' << v[3] + 1 << '\n';
    }
  };
  for (std::size_t i = 0; i < names.size(); ++i) faces(names[i], g.of_piece[i]);
  faces("base", g.base);
}

void write_ply(std::ostream& out, const quadpatch::TreeQuads& q, const std::string& unit) {
  out << "ply\nformat ascii 1.0\ncomment arbormesh all-quad tree surface\ncomment unit: " << unit_text(unit)
      << "\ncomment face piece: index of the piece; kind: 1 bark, 2 base\n"
      << "element vertex " << q.mesh.positions.size() << "\nproperty double x\nproperty double y\nproperty double z\n"
      << "element face " << q.mesh.quads.size()
      << "\nproperty list uchar int vertex_indices\nproperty int piece\nproperty int kind\nend_header\n";
  for (const auto& p : q.mesh.positions) out << point(p) << '\n';
  const std::vector<int> kind = face_kinds(q);
  for (std::size_t f = 0; f < q.mesh.quads.size(); ++f) {
    const auto& v = q.mesh.quads[f];
    out << "4 " << v[0] << ' ' << v[1] << ' ' << v[2] << ' ' << v[3] << ' ' << q.mesh.face_tags[f] << ' ' << kind[f]
        << '\n';
  }
}

void write_vtu(std::ostream& out, const quadpatch::TreeQuads& q, const std::string& unit) {
  const std::size_t nq = q.mesh.quads.size();
  const std::vector<int> kind = face_kinds(q);
  out << "<?xml version=\"1.0\"?>\n<!-- arbormesh all-quad tree surface; unit: " << unit_text(unit)
      << " -->\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n"
      << "<Piece NumberOfPoints=\"" << q.mesh.positions.size() << "\" NumberOfCells=\"" << nq << "\">\n"
      << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : q.mesh.positions) out << point(p) << '\n';
  out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& v : q.mesh.quads) out << v[0] << ' ' << v[1] << ' ' << v[2] << ' ' << v[3] << '\n';
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t f = 0; f < nq; ++f) out << 4 * (f + 1) << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t f = 0; f < nq; ++f) out << "9\n";  // VTK_QUAD
  out << "</DataArray>\n</Cells>\n<CellData Scalars=\"piece\">\n<DataArray type=\"Int32\" Name=\"piece\" format=\"ascii\">\n";
  for (int t : q.mesh.face_tags) out << t << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"kind\" format=\"ascii\">\n";
  for (int k : kind) out << k << '\n';
  out << "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
}

/// Gmsh 4.1 ASCII: one discrete surface entity per piece (its bark quads) and one for the base,
/// each its own physical surface (tag = piece index + 1; base = pieces + 1); nodes in one
/// block on the first entity; 4-node quadrangles (type 3).
void write_msh(std::ostream& out, const quadpatch::TreeQuads& q, const std::vector<std::string>& names,
               const std::string& unit) {
  const Groups g = group_quads(q, names.size());
  struct Entity {
    int tag;
    std::string name;
    const std::vector<std::size_t>* quads;
  };
  std::vector<Entity> entities;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (!g.of_piece[i].empty()) entities.push_back({static_cast<int>(i) + 1, names[i], &g.of_piece[i]});
  if (!g.base.empty()) entities.push_back({static_cast<int>(names.size()) + 1, "base", &g.base});
  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Comments\narbormesh all-quad tree surface; unit: " << unit_text(unit)
      << "\n$EndComments\n$PhysicalNames\n" << entities.size() << '\n';
  for (const auto& e : entities) out << "2 " << e.tag << " \"" << e.name << "\"\n";
  out << "$EndPhysicalNames\n$Entities\n0 0 " << entities.size() << " 0\n";
  for (const auto& e : entities) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
    for (std::size_t f : *e.quads)
      for (int v : q.mesh.quads[f]) {
        lo = lo.cwiseMin(q.mesh.positions[static_cast<std::size_t>(v)]);
        hi = hi.cwiseMax(q.mesh.positions[static_cast<std::size_t>(v)]);
      }
    out << e.tag << ' ' << point(lo) << ' ' << point(hi) << " 1 " << e.tag << " 0\n";
  }
  const std::size_t nv = q.mesh.positions.size();
  out << "$EndEntities\n$Nodes\n1 " << nv << " 1 " << nv << '\n';
  out << "2 " << (entities.empty() ? 1 : entities.front().tag) << " 0 " << nv << '\n';
  for (std::size_t v = 0; v < nv; ++v) out << v + 1 << '\n';
  for (const auto& p : q.mesh.positions) out << point(p) << '\n';
  const std::size_t nq = q.mesh.quads.size();
  out << "$EndNodes\n$Elements\n" << entities.size() << ' ' << nq << " 1 " << nq << '\n';
  std::size_t id = 1;
  for (const auto& e : entities) {
    out << "2 " << e.tag << " 3 " << e.quads->size() << '\n';
    for (std::size_t f : *e.quads) {
      const auto& v = q.mesh.quads[f];
      out << id++ << ' ' << v[0] + 1 << ' ' << v[1] + 1 << ' ' << v[2] + 1 << ' ' << v[3] + 1 << '\n';
    }
  }
  out << "$EndElements\n";
}

}  // namespace

bool is_quad_format(const std::string& path) {
  const std::string e = lower_ext(path);
  return e == ".obj" || e == ".ply" || e == ".vtu" || e == ".msh";
}

void write_quad_surface(const std::string& path, const quadpatch::TreeQuads& quads,
                        const std::vector<std::string>& names, const std::string& unit) {
  const std::string e = lower_ext(path);
  if (!is_quad_format(path))
    throw core::InputError(path, 0, "the all-quad surface is written as .obj, .ply, .vtu or .msh");
  core::write_file_atomically(path, [&](std::ostream& out) {
    if (e == ".obj") write_obj(out, quads, names, unit);
    if (e == ".ply") write_ply(out, quads, unit);
    if (e == ".vtu") write_vtu(out, quads, unit);
    if (e == ".msh") write_msh(out, quads, names, unit);
  });
}

}  // namespace arbormesh::pipeline
