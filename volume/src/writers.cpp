#include "arbormesh/volume/writers.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string_view>

#include "arbormesh/core/error.h"
#include "arbormesh/core/file_set.h"
#include "arbormesh/volume/fibre_field.h"
#include "arbormesh/volume/inp.h"
#include "text_out.h"

namespace arbormesh::volume {
namespace fs = std::filesystem;
using detail::TextOut;

namespace {

std::string lower_ext(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

/// Writes through a temporary file renamed into place only when the writer succeeded.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& body) {
  core::write_file_atomically(path, body);
}

template <typename T>
void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

std::string unit_text(const std::string& unit) { return unit.empty() ? "undeclared (the input's)" : unit; }

// ---- surfaces ---------------------------------------------------------------------------------

void write_obj(std::ostream& stream, const AssembledSurface& s, const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
  TextOut out(stream);
  out << "# arbormesh tree surface\n# unit: " << unit_text(o.unit) << "\n";
  for (const auto& p : s.mesh.positions) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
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

/// ASCII PLY, each coordinate with the digits that read back as the same double. Binary PLY
/// with a face list followed by scalar face properties is not read correctly by every reader
/// (meshio 5).
void write_ply(std::ostream& stream, const AssembledSurface& s, const ExportOptions& o) {
  TextOut out(stream);
  out << "ply\nformat ascii 1.0\ncomment arbormesh tree surface\ncomment unit: " << unit_text(o.unit)
      << "\ncomment face piece: index of the piece; kind: 1 bark, 2 base\n"
      << "element vertex " << s.mesh.positions.size() << "\nproperty double x\nproperty double y\nproperty double z\n"
      << "element face " << s.mesh.triangles.size()
      << "\nproperty list uchar int vertex_indices\nproperty int piece\nproperty int kind\nend_header\n";
  for (const auto& p : s.mesh.positions) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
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
  // OFF has no room for the unit: readers (TetGen's among them) take no comment line.
  core::write_off(out, s.mesh);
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

/// For each boundary face, the tetrahedron it bounds: the tetrahedra around the face's first
/// vertex are searched for the one holding all three.
std::vector<std::size_t> boundary_tets(const core::TetMesh& m) {
  const std::size_t nv = m.positions.size();
  std::vector<char> on_boundary(nv, 0);
  for (const auto& f : m.boundary) on_boundary[static_cast<std::size_t>(f[0])] = 1;
  std::vector<std::size_t> start(nv + 1, 0);  // tets around each marked vertex (CSR)
  for (const auto& e : m.tets)
    for (int v : e)
      if (on_boundary[static_cast<std::size_t>(v)]) ++start[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::size_t> at(start.begin(), start.end() - 1);
  std::vector<std::size_t> around(start[nv]);
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int v : m.tets[t])
      if (on_boundary[static_cast<std::size_t>(v)]) around[at[static_cast<std::size_t>(v)]++] = t;
  std::vector<std::size_t> tet(m.boundary.size(), 0);
  for (std::size_t f = 0; f < m.boundary.size(); ++f) {
    const auto& b = m.boundary[f];
    const std::size_t v = static_cast<std::size_t>(b[0]);
    for (std::size_t k = start[v]; k < start[v + 1]; ++k) {
      const auto& e = m.tets[around[k]];
      auto has = [&](int x) { return e[0] == x || e[1] == x || e[2] == x || e[3] == x; };
      if (has(b[1]) && has(b[2])) {
        tet[f] = around[k];
        break;
      }
    }
  }
  return tet;
}

/// The node ids (0-based) of one element in writer order.
struct NodeList {
  std::array<int, 10> id{};
  std::size_t n = 0;
  const int* begin() const { return id.data(); }
  const int* end() const { return id.data() + n; }
};

/// Element t's nodes, first or second order; `gmsh` swaps the last two mid-edge nodes (Gmsh
/// numbers edge (2,3) before (1,3)).
NodeList tet_nodes(const VolumeOutput& v, std::size_t t, bool gmsh) {
  NodeList n;
  for (int k : v.mesh.tets[t]) n.id[n.n++] = k;
  if (!v.quadratic.empty()) {
    for (int k : v.quadratic.tet_edges[t]) n.id[n.n++] = k;
    if (gmsh) std::swap(n.id[8], n.id[9]);
  }
  return n;
}
NodeList face_nodes(const VolumeOutput& v, std::size_t f) {
  NodeList n;
  for (int k : v.mesh.boundary[f]) n.id[n.n++] = k;
  if (!v.quadratic.empty())
    for (int k : v.quadratic.face_edges[f]) n.id[n.n++] = k;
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

void write_physical_names(TextOut& out, const VolumeOutput& v, const std::vector<PieceInfo>& pieces) {
  const std::size_t nvol = v.materials.from_rules ? v.materials.materials.size() : pieces.size();
  out << "$PhysicalNames\n" << (2 + nvol) << "\n2 1 \"bark\"\n2 2 \"base\"\n";
  for (std::size_t i = 0; i < nvol; ++i)
    out << "3 " << i + 1 << ' ' << quoted(v.materials.from_rules ? v.materials.materials[i].name : pieces[i].name) << "\n";
  out << "$EndPhysicalNames\n";
}

/// The numbers of an MSH 4.1 section, ASCII or binary, from one description: in ASCII each
/// value is a token and line() ends the line; in binary the values are raw (sizes and tags of
/// nodes and elements as size_t, entity tags and data indices as int, reals as double) and
/// line() writes nothing. `inside_line` starts in the middle of a line (the next ASCII value
/// gets its separating space): the text of a few values to repeat with raw().
class MshNumbers {
 public:
  MshNumbers(TextOut& out, bool binary, bool inside_line = false)
      : out_(out), binary_(binary), first_(!inside_line) {}
  MshNumbers& size(std::uint64_t v) { return put(v); }
  MshNumbers& tag(int v) { return put(static_cast<std::int32_t>(v)); }
  MshNumbers& real(double v) { return put(v); }
  /// Values formatted beforehand by an `inside_line` MshNumbers of the same mode.
  MshNumbers& raw(std::string_view formatted) {
    out_ << formatted;
    first_ = false;
    return *this;
  }
  void line() {
    if (!binary_) out_ << '\n';
    first_ = true;
  }
  /// `$EndName`; binary data ends with a line break of its own before it.
  void end(const char* name) { out_ << (binary_ ? "\n$End" : "$End") << name << '\n'; }

 private:
  template <class T>
  MshNumbers& put(T v) {
    if (binary_) {
      out_.bytes(v);
    } else {
      if (!first_) out_ << ' ';
      out_ << v;
      first_ = false;
    }
    return *this;
  }
  TextOut& out_;
  bool binary_;
  bool first_;
};

/// Writes the lines [0, n) of a section (detail::write_lines_in_order): `lines(num, begin,
/// end)` writes lines [begin, end) through `num`.
template <class Lines>
void write_lines(TextOut& out, bool binary, std::size_t n, const Lines& lines) {
  detail::write_lines_in_order(out, n, [&](TextOut& text, std::size_t begin, std::size_t end) {
    MshNumbers num(text, binary);
    lines(num, begin, end);
  });
}

/// Element-ordered blocks (bark faces, base faces, then each piece's tetrahedra): the first
/// element of each and the block holding a given element.
struct ElementBlocks {
  std::vector<std::size_t> first;  // one per block, then the element count
  static constexpr int kBark = -1, kBase = -2;
  std::vector<int> piece;  // the piece of a block of tetrahedra, or kBark, kBase
  std::size_t block_of(std::size_t e) const {
    return static_cast<std::size_t>(std::upper_bound(first.begin(), first.end(), e) - first.begin()) - 1;
  }
};

void write_msh41(std::ostream& stream, const VolumeOutput& v, const std::vector<Eigen::Vector3d>& fibre,
                 const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
  const core::TetMesh& m = v.mesh;
  const Layout l = layout(m, pieces.size());
  const std::size_t np = pieces.size();
  const bool quad = !v.quadratic.empty();
  TextOut out(stream);
  MshNumbers num(out, o.binary);
  out << "$MeshFormat\n4.1 " << (o.binary ? 1 : 0) << " 8\n";
  if (o.binary) {
    out.bytes(std::int32_t(1));  // lets a reader detect the byte order
    out << '\n';
  }
  out << "$EndMeshFormat\n";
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
  // An entity: tag, bounding box, one physical tag, no bounding entities.
  auto entity = [&](int tag, const Bounds& b, int physical) {
    num.tag(tag);
    for (int k = 0; k < 3; ++k) num.real(b.lo[k]);
    for (int k = 0; k < 3; ++k) num.real(b.hi[k]);
    num.size(1).tag(physical).size(0).line();
  };
  const int n_surf = (l.bark.empty() ? 0 : 1) + (l.base.empty() ? 0 : 1);
  out << "$Entities\n";
  num.size(0).size(0).size(static_cast<std::uint64_t>(n_surf)).size(np).line();
  if (!l.bark.empty()) entity(1, bark_b, 1);
  if (!l.base.empty()) entity(2, base_b, 2);
  for (std::size_t i = 0; i < np; ++i) entity(static_cast<int>(i) + 1, vb[i], physical_volume(v, i));
  num.end("Entities");
  // All nodes in one block on the first volume entity: their tags, then their coordinates.
  const std::size_t nn = nodes.size();
  out << "$Nodes\n";
  num.size(1).size(nn).size(1).size(nn).line();
  num.tag(3).tag(1).tag(0).size(nn).line();
  write_lines(out, o.binary, 2 * nn, [&](MshNumbers& n, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (i < nn) n.size(i + 1).line();
      else n.real(nodes[i - nn]->x()).real(nodes[i - nn]->y()).real(nodes[i - nn]->z()).line();
    }
  });
  num.end("Nodes");
  // Elements in blocks: bark faces, base faces, then each piece's tetrahedra.
  ElementBlocks blocks;
  std::size_t nel = 0;
  auto add_block = [&](std::size_t count, int piece) {
    if (count == 0) return;
    blocks.first.push_back(nel);
    blocks.piece.push_back(piece);
    nel += count;
  };
  add_block(l.bark.size(), ElementBlocks::kBark);
  add_block(l.base.size(), ElementBlocks::kBase);
  for (std::size_t i = 0; i < np; ++i) add_block(l.tets_of_piece[i].size(), static_cast<int>(i));
  blocks.first.push_back(nel);
  // fn(e, b, j) for elements [begin, end): element e is the j-th of block b.
  auto each_element = [&](std::size_t begin, std::size_t end, const auto& fn) {
    if (begin == end) return;
    std::size_t b = blocks.block_of(begin);
    for (std::size_t e = begin; e < end; ++e) {
      while (e >= blocks.first[b + 1]) ++b;
      fn(e, b, e - blocks.first[b]);
    }
  };
  const std::vector<std::size_t> face_tet = boundary_tets(m);
  // The tetrahedron of element j of block b: itself, or the one a boundary face bounds.
  auto tet_of = [&](std::size_t b, std::size_t j) {
    const int p = blocks.piece[b];
    if (p == ElementBlocks::kBark) return face_tet[l.bark[j]];
    if (p == ElementBlocks::kBase) return face_tet[l.base[j]];
    return l.tets_of_piece[static_cast<std::size_t>(p)][j];
  };
  auto piece_of = [&](std::size_t b, std::size_t j) {
    const int p = blocks.piece[b];
    return p < 0 ? static_cast<std::size_t>(m.tet_tags[tet_of(b, j)]) : static_cast<std::size_t>(p);
  };
  out << "$Elements\n";
  num.size(blocks.piece.size()).size(nel).size(1).size(nel).line();
  write_lines(out, o.binary, nel, [&](MshNumbers& n, std::size_t begin, std::size_t end) {
    each_element(begin, end, [&](std::size_t e, std::size_t b, std::size_t j) {
      const int p = blocks.piece[b];
      const bool face = p < 0;
      if (j == 0) {
        const int entity = p == ElementBlocks::kBark ? 1 : p == ElementBlocks::kBase ? 2 : p + 1;
        n.tag(face ? 2 : 3).tag(entity).tag(face ? (quad ? 9 : 2) : (quad ? 11 : 4));
        n.size(blocks.first[b + 1] - blocks.first[b]).line();
      }
      const NodeList nl = p == ElementBlocks::kBark   ? face_nodes(v, l.bark[j])
                          : p == ElementBlocks::kBase ? face_nodes(v, l.base[j])
                                                      : tet_nodes(v, l.tets_of_piece[static_cast<std::size_t>(p)][j], true);
      n.size(e + 1);
      for (int k : nl) n.size(static_cast<std::uint64_t>(k) + 1);
      n.line();
    });
  });
  num.end("Elements");
  // Per-element data on every element, in element-tag order (readers such as meshio expect a
  // value for each element): a boundary face carries the data of the tetrahedron it bounds.
  // The values of the piece, formatted once per piece, and each element's own fibre.
  auto element_data = [&](const std::string& name, int comps, const auto& values) {
    out << "$ElementData\n1\n" << quoted(name) << "\n1\n0.0\n3\n0\n" << comps << '\n' << nel << '\n';
    std::vector<std::string> formatted(np);
    for (std::size_t i = 0; i < np; ++i) {
      TextOut text(formatted[i]);
      MshNumbers values_of(text, o.binary, /*inside_line=*/true);
      values(values_of, i);
    }
    write_lines(out, o.binary, nel, [&](MshNumbers& n, std::size_t begin, std::size_t end) {
      each_element(begin, end, [&](std::size_t e, std::size_t b, std::size_t j) {
        n.tag(static_cast<int>(e + 1)).raw(formatted[piece_of(b, j)]).line();
      });
    });
    num.end("ElementData");
  };
  auto own_element_data = [&](const std::string& name, int comps, const auto& values) {
    out << "$ElementData\n1\n" << quoted(name) << "\n1\n0.0\n3\n0\n" << comps << '\n' << nel << '\n';
    write_lines(out, o.binary, nel, [&](MshNumbers& n, std::size_t begin, std::size_t end) {
      each_element(begin, end, [&](std::size_t e, std::size_t b, std::size_t j) {
        n.tag(static_cast<int>(e + 1));
        values(n, tet_of(b, j));
        n.line();
      });
    });
    num.end("ElementData");
  };
  auto real = [](MshNumbers& n, double x) { n.real(x); };
  element_data("part_id", 1, [&](MshNumbers& n, std::size_t i) { real(n, static_cast<double>(i)); });
  element_data("part_kind", 1, [&](MshNumbers& n, std::size_t i) { real(n, static_cast<int>(pieces[i].kind)); });
  element_data("branch_order", 1, [&](MshNumbers& n, std::size_t i) { real(n, pieces[i].branch_order); });
  element_data("radius", 1, [&](MshNumbers& n, std::size_t i) { real(n, pieces[i].radius); });
  own_element_data("fibre", 3, [&](MshNumbers& n, std::size_t t) {
    const auto& f = fibre[t];
    n.real(f.x()).real(f.y()).real(f.z());
  });
  element_data("material_id", 1, [&](MshNumbers& n, std::size_t i) { real(n, material_of(v, i)); });
}

/// MSH 2.2 carries no element data: meshio 5's reader of 2.2 files fails on $ElementData
/// (it splits the data by the length of its (type, cells) pairs); the fibre and the piece
/// facts are in MSH 4.1, .vtu and .inp.
void write_msh22(std::ostream& stream, const VolumeOutput& v, const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
  const core::TetMesh& m = v.mesh;
  const Layout l = layout(m, pieces.size());
  const std::size_t np = pieces.size();
  const bool quad = !v.quadratic.empty();
  TextOut out(stream);
  out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  write_physical_names(out, v, pieces);
  const auto nodes = all_nodes(v);
  out << "$Nodes\n" << nodes.size() << "\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& p = *nodes[i];
    out << i + 1 << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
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
void write_vtu(std::ostream& stream, const VolumeOutput& v, const std::vector<Eigen::Vector3d>& fibre,
               const std::vector<PieceInfo>& pieces, const ExportOptions& o) {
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
  TextOut out(stream);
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
  auto block = [&](std::size_t bytes) { out.bytes(static_cast<std::uint64_t>(bytes)); };
  block(nv * 24);
  for (const auto* p : nodes)
    for (int k = 0; k < 3; ++k) out.bytes((*p)[k]);
  block(nt * npe * 8);
  for (std::size_t t : order)
    for (int n : tet_nodes(v, t, false)) out.bytes(static_cast<std::int64_t>(n));
  block(nt * 8);
  for (std::size_t i = 0; i < nt; ++i) out.bytes(static_cast<std::int64_t>(npe * (i + 1)));
  block(nt);
  for (std::size_t i = 0; i < nt; ++i) out.bytes(static_cast<std::uint8_t>(quad ? 24 : 10));  // VTK_QUADRATIC_TETRA / VTK_TETRA
  auto piece_of = [&](std::size_t t) { return static_cast<std::size_t>(m.tet_tags[t]); };
  auto info = [&](std::size_t t) -> const PieceInfo& { return pieces[piece_of(t)]; };
  block(nt * 4);
  for (std::size_t t : order) out.bytes(static_cast<std::int32_t>(m.tet_tags[t]));
  block(nt * 4);
  for (std::size_t t : order) out.bytes(static_cast<std::int32_t>(info(t).kind));
  block(nt * 4);
  for (std::size_t t : order) out.bytes(static_cast<std::int32_t>(info(t).branch_order));
  block(nt * 8);
  for (std::size_t t : order) out.bytes(info(t).radius);
  block(nt * 24);
  for (std::size_t t : order)
    for (int k = 0; k < 3; ++k) out.bytes(fibre[t][k]);
  block(nt * 4);
  for (std::size_t t : order) out.bytes(static_cast<std::int32_t>(material_of(v, piece_of(t))));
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
  if (e == ".msh" && o.binary && o.msh_version == 22)
    throw core::InputError(path, 0, "--binary is for MSH 4.1; MSH 2.2 is written as ASCII");
  if (!is_volume_format(path)) throw core::InputError(path, 0, "not a volume format (accepted: .msh, .vtu, .inp)");
  AM_ASSERT(v.materials.piece_material.empty() || v.materials.piece_material.size() == pieces.size(),
            "one material per piece");
  AM_ASSERT(v.fibre.empty() || v.fibre.size() == v.mesh.tets.size(), "one fibre per tetrahedron");
  std::vector<Eigen::Vector3d> computed;
  if (v.fibre.empty() && (e == ".vtu" || (e == ".msh" && o.msh_version != 22))) computed = fibre_field(v.mesh, pieces);
  const std::vector<Eigen::Vector3d>& fibre = v.fibre.empty() ? computed : v.fibre;
  write_atomically(path, [&](std::ostream& out) {
    if (e == ".msh" && o.msh_version == 22) write_msh22(out, v, pieces, o);
    else if (e == ".msh") write_msh41(out, v, fibre, pieces, o);
    else if (e == ".vtu") write_vtu(out, v, fibre, pieces, o);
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
