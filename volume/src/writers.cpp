#include "arbormesh/volume/writers.h"

#include <algorithm>
#include <array>
#include <map>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "arbormesh/core/error.h"
#include "arbormesh/volume/inp.h"

namespace arbormesh::volume {
namespace fs = std::filesystem;

namespace {

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

/// Writes through a temporary file renamed into place only when the writer succeeded.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& body) {
  const fs::path target(path);
  const fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".partial");
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw core::InputError(path, 0, "cannot write file");
    try {
      body(out);
    } catch (...) {
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw;
    }
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw core::InputError(path, 0, "write failed (disk full?)");
    }
  }
  fs::rename(tmp, target);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

template <typename T>
void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

std::string unit_text(const std::string& unit) { return unit.empty() ? "undeclared (the input's)" : unit; }

// ---- surfaces ---------------------------------------------------------------------------------

void write_obj(std::ostream& out, const AssembledSurface& s, const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
  out << "# arbormesh tree surface\n# unit: " << unit_text(o.unit) << "\n";
  for (const auto& p : s.mesh.positions) out << "v " << num(p.x()) << ' ' << num(p.y()) << ' ' << num(p.z()) << '\n';
  // Faces grouped by piece (and base), in piece order.
  std::vector<std::size_t> order(s.mesh.triangles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto group = [&](std::size_t f) { return std::make_pair(s.mesh.face_tags[f], s.face_kind[f]); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return group(a) < group(b); });
  std::pair<int, int> current{-1, -1};
  for (std::size_t f : order) {
    if (group(f) != current) {
      current = group(f);
      const auto& info = pieces[static_cast<std::size_t>(current.first)];
      out << "g " << (current.second == SurfaceTag::base ? "base" : info.name) << "\n";
    }
    const auto& t = s.mesh.triangles[f];
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
}

/// ASCII PLY with 17 significant digits (round-trips doubles exactly). Binary PLY with a face
/// list followed by scalar face properties is not read correctly by every reader (meshio 5).
void write_ply(std::ostream& out, const AssembledSurface& s, const ExportOptions& o) {
  out << "ply\nformat ascii 1.0\ncomment arbormesh tree surface\ncomment unit: " << unit_text(o.unit)
      << "\ncomment face piece: index of the piece; kind: 1 bark, 2 base\n"
      << "element vertex " << s.mesh.positions.size() << "\nproperty double x\nproperty double y\nproperty double z\n"
      << "element face " << s.mesh.triangles.size()
      << "\nproperty list uchar int vertex_indices\nproperty int piece\nproperty int kind\nend_header\n";
  for (const auto& p : s.mesh.positions) out << num(p.x()) << ' ' << num(p.y()) << ' ' << num(p.z()) << '\n';
  for (std::size_t f = 0; f < s.mesh.triangles.size(); ++f) {
    const auto& t = s.mesh.triangles[f];
    out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << s.mesh.face_tags[f] << ' ' << s.face_kind[f] << '\n';
  }
}

void write_stl(std::ostream& out, const AssembledSurface& s, const ExportOptions& o) {
  char header[80] = {};
  std::snprintf(header, sizeof header, "arbormesh tree surface, unit: %s", unit_text(o.unit).c_str());
  out.write(header, 80);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.mesh.triangles.size()));
  for (const auto& t : s.mesh.triangles) {
    const auto& a = s.mesh.positions[static_cast<std::size_t>(t[0])];
    const auto& b = s.mesh.positions[static_cast<std::size_t>(t[1])];
    const auto& c = s.mesh.positions[static_cast<std::size_t>(t[2])];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    for (int k = 0; k < 3; ++k) put<float>(out, static_cast<float>(n[k]));
    for (const auto* p : {&a, &b, &c})
      for (int k = 0; k < 3; ++k) put<float>(out, static_cast<float>((*p)[k]));
    put<std::uint16_t>(out, 0);
  }
}

void write_off(std::ostream& out, const AssembledSurface& s, const ExportOptions& o) {
  core::write_off(out, s.mesh, "arbormesh tree surface, unit: " + unit_text(o.unit));
}

// ---- volumes ----------------------------------------------------------------------------------

struct Bounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  void add(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

/// Element ordering shared by the writers: tets grouped by piece (stable), then boundary faces
/// grouped by tag.
struct Layout {
  std::vector<std::vector<std::size_t>> tets_of_piece;
  std::vector<std::size_t> bark, base;
};
Layout layout(const core::TetMesh& m, std::size_t n_pieces) {
  Layout l;
  l.tets_of_piece.resize(n_pieces);
  for (std::size_t t = 0; t < m.tets.size(); ++t) l.tets_of_piece.at(static_cast<std::size_t>(m.tet_tags[t])).push_back(t);
  for (std::size_t f = 0; f < m.boundary.size(); ++f) (m.boundary_tags[f] == SurfaceTag::base ? l.base : l.bark).push_back(f);
  return l;
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

/// For each boundary face, the piece (tet tag) of the tetrahedron it bounds.
std::vector<int> boundary_pieces(const core::TetMesh& m) {
  auto key = [](std::array<int, 3> f) {
    std::sort(f.begin(), f.end());
    return f;
  };
  std::map<std::array<int, 3>, std::size_t> index;
  for (std::size_t f = 0; f < m.boundary.size(); ++f) index.emplace(key(m.boundary[f]), f);
  std::vector<int> piece(m.boundary.size(), 0);
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const auto& e = m.tets[t];
    const std::array<std::array<int, 3>, 4> fs{{{e[0], e[1], e[2]}, {e[0], e[1], e[3]}, {e[0], e[2], e[3]}, {e[1], e[2], e[3]}}};
    for (const auto& f : fs) {
      const auto it = index.find(key(f));
      if (it != index.end()) piece[it->second] = m.tet_tags[t];
    }
  }
  return piece;
}

/// The node ids (0-based) of element t in writer order, first or second order; `gmsh` swaps the
/// last two mid-edge nodes (Gmsh numbers edge (2,3) before (1,3)).
std::vector<int> tet_nodes(const VolumeOutput& v, std::size_t t, bool gmsh) {
  const auto& e = v.mesh.tets[t];
  std::vector<int> n(e.begin(), e.end());
  if (!v.quadratic.empty()) {
    const auto& q = v.quadratic.tet_edges[t];
    n.insert(n.end(), q.begin(), q.end());
    if (gmsh) std::swap(n[8], n[9]);
  }
  return n;
}
std::vector<int> face_nodes(const VolumeOutput& v, std::size_t f) {
  const auto& t = v.mesh.boundary[f];
  std::vector<int> n(t.begin(), t.end());
  if (!v.quadratic.empty()) n.insert(n.end(), v.quadratic.face_edges[f].begin(), v.quadratic.face_edges[f].end());
  return n;
}
std::vector<const Eigen::Vector3d*> all_nodes(const VolumeOutput& v) {
  std::vector<const Eigen::Vector3d*> out;
  out.reserve(v.mesh.positions.size() + v.quadratic.positions.size());
  for (const auto& p : v.mesh.positions) out.push_back(&p);
  for (const auto& p : v.quadratic.positions) out.push_back(&p);
  return out;
}

/// Physical volume tag of piece i (1-based): the piece, or its material with a rule file.
int physical_volume(const VolumeOutput& v, std::size_t i) {
  return v.materials.from_rules ? v.materials.piece_material.at(i) + 1 : static_cast<int>(i) + 1;
}
int material_of(const VolumeOutput& v, std::size_t i) {
  return v.materials.piece_material.empty() ? 0 : v.materials.piece_material.at(i);
}

void write_physical_names(std::ostream& out, const VolumeOutput& v, const std::vector<PieceInfo>& pieces) {
  const std::size_t nvol = v.materials.from_rules ? v.materials.materials.size() : pieces.size();
  out << "$PhysicalNames\n" << (2 + nvol) << "\n2 1 \"bark\"\n2 2 \"base\"\n";
  for (std::size_t i = 0; i < nvol; ++i)
    out << "3 " << i + 1 << ' ' << quoted(v.materials.from_rules ? v.materials.materials[i].name : pieces[i].name) << "\n";
  out << "$EndPhysicalNames\n";
}

void write_msh41(std::ostream& out, const VolumeOutput& v, const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
  const core::TetMesh& m = v.mesh;
  const Layout l = layout(m, pieces.size());
  const std::size_t np = pieces.size();
  const bool quad = !v.quadratic.empty();
  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  out << "$Comments\narbormesh volume mesh; unit: " << unit_text(o.unit) << "; order " << (quad ? 2 : 1)
      << "\n$EndComments\n";
  // Physical groups: surfaces bark (1), base (2); volumes one per piece (tag = index + 1), or
  // one per material with a rule file. Geometric entities stay one per piece.
  write_physical_names(out, v, pieces);
  const auto nodes = all_nodes(v);
  Bounds bark_b, base_b;
  for (std::size_t f : l.bark)
    for (int n : face_nodes(v, f)) bark_b.add(*nodes[static_cast<std::size_t>(n)]);
  for (std::size_t f : l.base)
    for (int n : face_nodes(v, f)) base_b.add(*nodes[static_cast<std::size_t>(n)]);
  std::vector<Bounds> vb(np);
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t t : l.tets_of_piece[i])
      for (int n : tet_nodes(v, t, false)) vb[i].add(*nodes[static_cast<std::size_t>(n)]);
  auto bbox = [&](const Bounds& b) {
    return num(b.lo.x()) + ' ' + num(b.lo.y()) + ' ' + num(b.lo.z()) + ' ' + num(b.hi.x()) + ' ' + num(b.hi.y()) + ' ' +
           num(b.hi.z());
  };
  const int n_surf = (l.bark.empty() ? 0 : 1) + (l.base.empty() ? 0 : 1);
  out << "$Entities\n0 0 " << n_surf << ' ' << np << "\n";
  if (!l.bark.empty()) out << "1 " << bbox(bark_b) << " 1 1 0\n";
  if (!l.base.empty()) out << "2 " << bbox(base_b) << " 1 2 0\n";
  for (std::size_t i = 0; i < np; ++i) out << i + 1 << ' ' << bbox(vb[i]) << " 1 " << physical_volume(v, i) << " 0\n";
  out << "$EndEntities\n";
  // All nodes in one block on the first volume entity.
  out << "$Nodes\n1 " << nodes.size() << " 1 " << nodes.size() << "\n3 1 0 " << nodes.size() << "\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) out << i + 1 << '\n';
  for (const auto* p : nodes) out << num(p->x()) << ' ' << num(p->y()) << ' ' << num(p->z()) << '\n';
  out << "$EndNodes\n";
  std::size_t blocks = n_surf, nel = l.bark.size() + l.base.size() + m.tets.size();
  for (std::size_t i = 0; i < np; ++i) blocks += l.tets_of_piece[i].empty() ? 0 : 1;
  out << "$Elements\n" << blocks << ' ' << nel << " 1 " << nel << "\n";
  std::size_t tag = 1;
  auto faces = [&](int entity, const std::vector<std::size_t>& list) {
    if (list.empty()) return;
    out << "2 " << entity << (quad ? " 9 " : " 2 ") << list.size() << "\n";
    for (std::size_t f : list) {
      out << tag++;
      for (int n : face_nodes(v, f)) out << ' ' << n + 1;
      out << '\n';
    }
  };
  faces(1, l.bark);
  faces(2, l.base);
  std::vector<std::size_t> tet_tag(m.tets.size());
  for (std::size_t i = 0; i < np; ++i) {
    if (l.tets_of_piece[i].empty()) continue;
    out << "3 " << i + 1 << (quad ? " 11 " : " 4 ") << l.tets_of_piece[i].size() << "\n";
    for (std::size_t t : l.tets_of_piece[i]) {
      tet_tag[t] = tag;
      out << tag++;
      for (int n : tet_nodes(v, t, true)) out << ' ' << n + 1;
      out << '\n';
    }
  }
  out << "$EndElements\n";
  // Per-element data on every element, in element-tag order (readers such as meshio expect a
  // value for each element): a boundary face carries the data of the piece it bounds.
  const std::vector<int> face_piece = boundary_pieces(m);
  auto element_data = [&](const std::string& name, int comps, const std::function<void(std::size_t)>& values) {
    out << "$ElementData\n1\n" << quoted(name) << "\n1\n0.0\n3\n0\n" << comps << '\n' << nel << '\n';
    std::size_t etag = 1;
    for (const auto* list : {&l.bark, &l.base})
      for (std::size_t f : *list) {
        out << etag++;
        values(static_cast<std::size_t>(face_piece[f]));
        out << '\n';
      }
    for (std::size_t i = 0; i < np; ++i)
      for (std::size_t t : l.tets_of_piece[i]) {
        out << tet_tag[t];
        values(i);
        out << '\n';
      }
    out << "$EndElementData\n";
  };
  element_data("part_id", 1, [&](std::size_t i) { out << ' ' << i; });
  element_data("part_kind", 1, [&](std::size_t i) { out << ' ' << static_cast<int>(pieces[i].kind); });
  element_data("branch_order", 1, [&](std::size_t i) { out << ' ' << pieces[i].branch_order; });
  element_data("radius", 1, [&](std::size_t i) { out << ' ' << num(pieces[i].radius); });
  element_data("fibre", 3, [&](std::size_t i) {
    const auto& f = pieces[i].fibre;
    out << ' ' << num(f.x()) << ' ' << num(f.y()) << ' ' << num(f.z());
  });
  element_data("material_id", 1, [&](std::size_t i) { out << ' ' << material_of(v, i); });
}

void write_msh22(std::ostream& out, const VolumeOutput& v, const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
  const core::TetMesh& m = v.mesh;
  const Layout l = layout(m, pieces.size());
  const std::size_t np = pieces.size();
  const bool quad = !v.quadratic.empty();
  out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  write_physical_names(out, v, pieces);
  const auto nodes = all_nodes(v);
  out << "$Nodes\n" << nodes.size() << "\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& p = *nodes[i];
    out << i + 1 << ' ' << num(p.x()) << ' ' << num(p.y()) << ' ' << num(p.z()) << '\n';
  }
  const std::size_t nel = l.bark.size() + l.base.size() + m.tets.size();
  out << "$EndNodes\n$Elements\n" << nel << "\n";
  // Tags: physical group, then elementary entity (the piece for volumes).
  std::size_t tag = 1;
  for (int kind : {1, 2})
    for (std::size_t f : kind == 1 ? l.bark : l.base) {
      out << tag++ << (quad ? " 9 2 " : " 2 2 ") << kind << ' ' << kind;
      for (int n : face_nodes(v, f)) out << ' ' << n + 1;
      out << '\n';
    }
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t t : l.tets_of_piece[i]) {
      out << tag++ << (quad ? " 11 2 " : " 4 2 ") << physical_volume(v, i) << ' ' << i + 1;
      for (int n : tet_nodes(v, t, true)) out << ' ' << n + 1;
      out << '\n';
    }
  out << "$EndElements\n";
  (void)o;
}

/// VTK XML unstructured grid, raw binary appended data (UInt64 headers), tetrahedra only
/// (VTK_TETRA 10 or VTK_QUADRATIC_TETRA 24, whose node order is QuadraticNodes' own).
void write_vtu(std::ostream& out, const VolumeOutput& v, const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
  const core::TetMesh& m = v.mesh;
  const Layout l = layout(m, pieces.size());
  const bool quad = !v.quadratic.empty();
  const std::size_t npe = quad ? 10 : 4;
  std::vector<std::size_t> order;
  for (const auto& list : l.tets_of_piece) order.insert(order.end(), list.begin(), list.end());
  const auto nodes = all_nodes(v);
  const std::size_t nt = order.size(), nv = nodes.size();
  struct Array {
    std::string type, name;
    int comps;
    std::size_t bytes;
  };
  std::vector<Array> cell_arrays = {{"Int32", "part_id", 1, nt * 4},      {"Int32", "part_kind", 1, nt * 4},
                                    {"Int32", "branch_order", 1, nt * 4}, {"Float64", "radius", 1, nt * 8},
                                    {"Float64", "fibre", 3, nt * 24},     {"Int32", "material_id", 1, nt * 4}};
  std::size_t offset = 0;
  auto header = [&](const std::string& type, const std::string& name, int comps, std::size_t bytes) {
    out << "        <DataArray type=\"" << type << "\"" << (name.empty() ? "" : " Name=\"" + name + "\"")
        << " NumberOfComponents=\"" << comps << "\" format=\"appended\" offset=\"" << offset << "\"/>\n";
    offset += 8 + bytes;
  };
  out << "<?xml version=\"1.0\"?>\n<!-- arbormesh volume mesh; unit: " << unit_text(o.unit) << "; order "
      << (quad ? 2 : 1) << " -->\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" << nv << "\" NumberOfCells=\"" << nt << "\">\n"
      << "      <Points>\n";
  header("Float64", "Points", 3, nv * 24);
  out << "      </Points>\n      <Cells>\n";
  header("Int64", "connectivity", 1, nt * npe * 8);
  header("Int64", "offsets", 1, nt * 8);
  header("UInt8", "types", 1, nt);
  out << "      </Cells>\n      <CellData Scalars=\"part_id\">\n";
  for (const auto& a : cell_arrays) header(a.type, a.name, a.comps, a.bytes);
  out << "      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
  auto block = [&](std::size_t bytes) { put<std::uint64_t>(out, bytes); };
  block(nv * 24);
  for (const auto* p : nodes)
    for (int k = 0; k < 3; ++k) put<double>(out, (*p)[k]);
  block(nt * npe * 8);
  for (std::size_t t : order)
    for (int n : tet_nodes(v, t, false)) put<std::int64_t>(out, n);
  block(nt * 8);
  for (std::size_t i = 0; i < nt; ++i) put<std::int64_t>(out, static_cast<std::int64_t>(npe * (i + 1)));
  block(nt);
  for (std::size_t i = 0; i < nt; ++i) put<std::uint8_t>(out, quad ? 24 : 10);  // VTK_QUADRATIC_TETRA / VTK_TETRA
  auto piece_of = [&](std::size_t t) { return static_cast<std::size_t>(m.tet_tags[t]); };
  auto info = [&](std::size_t t) -> const PieceInfo& { return pieces[piece_of(t)]; };
  block(nt * 4);
  for (std::size_t t : order) put<std::int32_t>(out, m.tet_tags[t]);
  block(nt * 4);
  for (std::size_t t : order) put<std::int32_t>(out, static_cast<int>(info(t).kind));
  block(nt * 4);
  for (std::size_t t : order) put<std::int32_t>(out, info(t).branch_order);
  block(nt * 8);
  for (std::size_t t : order) put<double>(out, info(t).radius);
  block(nt * 24);
  for (std::size_t t : order)
    for (int k = 0; k < 3; ++k) put<double>(out, info(t).fibre[k]);
  block(nt * 4);
  for (std::size_t t : order) put<std::int32_t>(out, material_of(v, piece_of(t)));
  out << "\n  </AppendedData>\n</VTKFile>\n";
}

}  // namespace

std::vector<PieceInfo> piece_infos(const std::vector<core::Piece>& pieces) {
  std::vector<PieceInfo> out;
  for (const auto& p : pieces) {
    PieceInfo info;
    info.name = p.name;
    info.kind = p.kind;
    info.id = p.id;
    info.branch_order = p.branch_order;
    info.radius = p.radius;
    info.fibre = p.fibre;
    out.push_back(std::move(info));
  }
  return out;
}

bool is_surface_format(const std::string& path) {
  const std::string e = lower_ext(path);
  return e == ".obj" || e == ".ply" || e == ".stl" || e == ".off";
}

bool is_volume_format(const std::string& path) {
  const std::string e = lower_ext(path);
  return e == ".msh" || e == ".vtu" || e == ".inp";
}

void write_surface(const std::string& path, const AssembledSurface& s, const std::vector<PieceInfo>& pieces,
                   const ExportOptions& o) {
  const std::string e = lower_ext(path);
  write_atomically(path, [&](std::ostream& out) {
    if (e == ".obj") write_obj(out, s, pieces, o);
    else if (e == ".ply") write_ply(out, s, o);
    else if (e == ".stl") write_stl(out, s, o);
    else if (e == ".off") write_off(out, s, o);
    else throw core::InputError(path, 0, "not a surface format (accepted: .obj, .ply, .stl, .off)");
  });
}

void write_volume(const std::string& path, const VolumeOutput& v, const std::vector<PieceInfo>& pieces,
                  const ExportOptions& o) {
  const std::string e = lower_ext(path);
  if (e == ".msh" && o.binary)
    throw core::InputError(path, 0, "binary .msh output is not available yet; write ASCII (omit --binary)");
  if (!is_volume_format(path)) throw core::InputError(path, 0, "not a volume format (accepted: .msh, .vtu, .inp)");
  AM_ASSERT(v.materials.piece_material.empty() || v.materials.piece_material.size() == pieces.size(),
            "one material per piece");
  write_atomically(path, [&](std::ostream& out) {
    if (e == ".msh" && o.msh_version == 22) write_msh22(out, v, pieces, o);
    else if (e == ".msh") write_msh41(out, v, pieces, o);
    else if (e == ".vtu") write_vtu(out, v, pieces, o);
    else write_inp(out, v, pieces, o);
  });
}

void write_volume(const std::string& path, const core::TetMesh& m, const std::vector<PieceInfo>& pieces,
                  const ExportOptions& o) {
  VolumeOutput v;
  v.mesh = m;
  v.materials = default_materials(pieces.size());
  write_volume(path, v, pieces, o);
}

}  // namespace arbormesh::volume
