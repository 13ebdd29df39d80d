#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/core/port.h"
#include "arbormesh/volume/fibre_field.h"
#include "arbormesh/volume/inp.h"
#include "text_out.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::volume {

namespace tolerance = core::tolerance;
namespace {

using Vec = Eigen::Vector3d;

/// Coordinates with 14 significant digits: CalculiX reads at most 20 characters per number
/// (Fortran f20.0), and "-1.2345678901234e-18" is 20.
detail::Significant num(double v) { return {v, 14}; }
/// Nine digits for unit vectors: an element's frame line (id + 6 numbers) fits 132 characters.
detail::Significant dir(double v) { return {v, 9}; }

/// Eight digits for material constants: the first *ELASTIC line holds eight of them.
detail::Significant con(double v) { return {v, 8}; }

/// Letters, digits and '_' only, unique without regard to case.
class NameTable {
 public:
  std::string make(const std::string& wanted) {
    std::string s;
    for (char c : wanted) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) s = "N" + s;
    if (s.size() > 70) s.resize(70);
    std::string out = s;
    for (int k = 2; taken_.count(upper(out)); ++k) out = s + "_" + std::to_string(k);
    taken_.insert(upper(out));
    return out;
  }

 private:
  static std::string upper(std::string s) {
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
  }
  std::set<std::string> taken_;
};

/// Writes ids, 16 to a line (CalculiX reads at most 16 entries per data line).
void write_ids(detail::TextOut& out, const std::vector<std::size_t>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i) out << ids[i] << (i + 1 == ids.size() || i % 16 == 15 ? "\n" : ", ");
}

/// Contiguous runs [first, last] of sorted ids, as GENERATE lines.
void write_ranges(detail::TextOut& out, const std::vector<std::pair<std::size_t, std::size_t>>& runs) {
  for (const auto& [a, b] : runs) out << a << ", " << b << ", 1\n";
}

}  // namespace

void material_frame(const std::vector<AxisSegment>& axis, const Vec& centroid, const Vec& fibre, Vec& l, Vec& r) {
  l = fibre.norm() > 0 ? Vec(fibre.normalized()) : Vec::UnitZ();
  Vec radial = centroid - nearest_axis_point(axis, centroid);
  radial -= radial.dot(l) * l;
  r = radial.norm() > tolerance::kRounding * (1.0 + centroid.norm()) ? Vec(radial.normalized()) : core::any_perpendicular(l);
}

void material_frame(const PieceInfo& piece, const Vec& centroid, Vec& l, Vec& r) {
  const std::vector<AxisSegment> axis = piece_axis(piece);
  material_frame(axis, centroid, fibre_at(axis, centroid, piece.fibre, piece.radius), l, r);
}

void write_inp(std::ostream& stream, const VolumeOutput& v, const std::vector<PieceInfo>& pieces,
               const ExportOptions& o) {
  detail::TextOut out(stream);  // millions of lines: buffered, no stream call per number
  const core::TetMesh& m = v.mesh;
  const bool quad = !v.quadratic.empty();
  const std::size_t np = pieces.size();
  const std::size_t nv = m.positions.size();
  MaterialAssignment mats = v.materials;
  if (mats.piece_material.empty()) mats = default_materials(np);
  AM_ASSERT(v.fibre.empty() || v.fibre.size() == m.tets.size(), "one fibre per tetrahedron");
  std::vector<Vec> computed;
  if (v.fibre.empty()) computed = fibre_field(m, pieces);
  const std::vector<Vec>& fibre = v.fibre.empty() ? computed : v.fibre;
  std::vector<std::vector<AxisSegment>> axes(np);
  for (std::size_t i = 0; i < np; ++i) axes[i] = piece_axis(pieces[i]);

  // Elements grouped by piece, numbered from 1 in that order.
  std::vector<std::vector<std::size_t>> tets_of_piece(np);
  for (std::size_t t = 0; t < m.tets.size(); ++t) tets_of_piece.at(static_cast<std::size_t>(m.tet_tags[t])).push_back(t);
  std::vector<std::size_t> element_id(m.tets.size());
  std::vector<std::pair<std::size_t, std::size_t>> piece_run(np, {0, 0});
  std::size_t next = 1;
  for (std::size_t i = 0; i < np; ++i) {
    piece_run[i].first = next;
    for (std::size_t t : tets_of_piece[i]) element_id[t] = next++;
    piece_run[i].second = next - 1;
  }

  out << "** arbormesh tree mesh for Abaqus / CalculiX (model data; *INCLUDE it in an analysis deck)\n"
      << "** length unit: " << (o.unit.empty() ? "undeclared (the input's)" : o.unit)
      << "; material constants as given (SI: m, Pa, kg/m^3)\n"
      << "** elements: " << (quad ? "C3D10" : "C3D4") << " " << m.tets.size() << ", nodes "
      << nv + v.quadratic.positions.size() << ", pieces " << np << ", materials " << mats.materials.size() << "\n"
      << "** material axes: 1 = L (fibre, along the branch), 2 = R (radial), 3 = T (tangential)\n"
      << "*HEADING\narbormesh tree mesh\n";
  // The long sections are formatted in chunks on all threads (detail::write_lines_in_order).
  out << "*NODE, NSET=NALL\n";
  detail::write_lines_in_order(out, nv + v.quadratic.positions.size(), [&](detail::TextOut& text, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Vec& p = i < nv ? m.positions[i] : v.quadratic.positions[i - nv];
      text << i + 1 << ", " << num(p.x()) << ", " << num(p.y()) << ", " << num(p.z()) << "\n";
    }
  });

  NameTable names;
  std::vector<std::string> piece_set(np);
  for (std::size_t i = 0; i < np; ++i) piece_set[i] = names.make(pieces[i].name);
  // each_element(begin, end, fn): fn(t, piece, first) for elements [begin, end) (0-based ids),
  // `first` on the first element of its piece.
  auto each_element = [&](std::size_t begin, std::size_t end, const auto& fn) {
    std::size_t i = 0;
    for (std::size_t e = begin; e < end; ++e) {
      while (tets_of_piece[i].empty() || piece_run[i].second < e + 1) ++i;
      fn(tets_of_piece[i][e + 1 - piece_run[i].first], i, e + 1 == piece_run[i].first);
    }
  };
  detail::write_lines_in_order(out, m.tets.size(), [&](detail::TextOut& text, std::size_t begin, std::size_t end) {
    each_element(begin, end, [&](std::size_t t, std::size_t i, bool first) {
      if (first) text << "*ELEMENT, TYPE=" << (quad ? "C3D10" : "C3D4") << ", ELSET=" << piece_set[i] << "\n";
      text << element_id[t];
      for (int n : m.tets[t]) text << ", " << n + 1;
      if (quad)
        for (int n : v.quadratic.tet_edges[t]) text << ", " << n + 1;
      text << "\n";
    });
  });
  out << "*ELSET, ELSET=EALL, GENERATE\n1, " << m.tets.size() << ", 1\n";
  std::vector<std::string> mat_name(mats.materials.size()), mat_set(mats.materials.size());
  for (std::size_t k = 0; k < mats.materials.size(); ++k) {
    mat_name[k] = names.make(mats.materials[k].name);
    mat_set[k] = names.make("MAT_" + mats.materials[k].name);
    std::vector<std::pair<std::size_t, std::size_t>> runs;
    for (std::size_t i = 0; i < np; ++i)
      if (mats.piece_material[i] == static_cast<int>(k) && !tets_of_piece[i].empty()) runs.push_back(piece_run[i]);
    if (runs.empty()) continue;
    out << "*ELSET, ELSET=" << mat_set[k] << ", GENERATE\n";
    write_ranges(out, runs);
  }

  // Boundary faces: the element and its local face (CalculiX numbering, 0-based vertices):
  // S1 (0,1,2), S2 (0,3,1), S3 (1,3,2), S4 (2,3,0).
  static const int kFace[4][3] = {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {0, 2, 3}};
  auto key = [](std::array<int, 3> f) {
    std::sort(f.begin(), f.end());
    return f;
  };
  std::map<std::array<int, 3>, std::pair<std::size_t, int>> face_of;
  for (std::size_t f = 0; f < m.boundary.size(); ++f) face_of.emplace(key(m.boundary[f]), std::make_pair(std::size_t(0), 0));
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int s = 0; s < 4; ++s) {
      const auto& e = m.tets[t];
      const auto it = face_of.find(key({e[static_cast<std::size_t>(kFace[s][0])], e[static_cast<std::size_t>(kFace[s][1])],
                                        e[static_cast<std::size_t>(kFace[s][2])]}));
      if (it != face_of.end()) it->second = {element_id[t], s + 1};
    }
  std::set<std::size_t> base_nodes;
  std::vector<std::pair<std::size_t, int>> bark;
  for (std::size_t f = 0; f < m.boundary.size(); ++f) {
    const auto& ef = face_of.at(key(m.boundary[f]));
    if (ef.first == 0) throw core::LogicError("a boundary face bounds no element");
    if (m.boundary_tags[f] == SurfaceTag::base) {
      for (int n : m.boundary[f]) base_nodes.insert(static_cast<std::size_t>(n) + 1);
      if (quad)
        for (int n : v.quadratic.face_edges[f]) base_nodes.insert(static_cast<std::size_t>(n) + 1);
    } else {
      bark.push_back(ef);
    }
  }
  std::sort(bark.begin(), bark.end());
  if (!base_nodes.empty()) {
    out << "*NSET, NSET=BASE\n";
    write_ids(out, std::vector<std::size_t>(base_nodes.begin(), base_nodes.end()));
  }
  if (!bark.empty()) {
    out << "*SURFACE, NAME=BARK, TYPE=ELEMENT\n";
    for (const auto& [e, s] : bark) out << e << ", S" << s << "\n";
  }

  for (std::size_t k = 0; k < mats.materials.size(); ++k) {
    const Material& mt = mats.materials[k];
    out << "*MATERIAL, NAME=" << mat_name[k] << "\n"
        << "*ELASTIC, TYPE=ENGINEERING CONSTANTS\n"
        << con(mt.E_L) << ", " << con(mt.E_R) << ", " << con(mt.E_T) << ", " << con(mt.nu_LR) << ", " << con(mt.nu_LT)
        << ", " << con(mt.nu_RT) << ", " << con(mt.G_LR) << ", " << con(mt.G_LT) << "\n"
        << con(mt.G_RT) << "\n"
        << "*DENSITY\n"
        << con(mt.density) << "\n";
  }

  // NOTE: Abaqus also wants "*DISTRIBUTION TABLE, NAME=T / COORD3D, COORD3D" and TABLE=T here;
  // CalculiX 2.20 cannot interpret that card (a warning), so it is left to a comment.
  out << "** Abaqus: insert *DISTRIBUTION TABLE, NAME=FIBRE_TABLE / COORD3D, COORD3D and add TABLE=FIBRE_TABLE\n"
      << "*DISTRIBUTION, NAME=FIBRE_FRAMES, LOCATION=ELEMENT\n, 1., 0., 0., 0., 1., 0.\n";
  detail::write_lines_in_order(out, m.tets.size(), [&](detail::TextOut& text, std::size_t begin, std::size_t end) {
    each_element(begin, end, [&](std::size_t t, std::size_t i, bool) {
      Vec c = Vec::Zero();
      for (int n : m.tets[t]) c += m.positions[static_cast<std::size_t>(n)];
      c /= 4.0;
      Vec l, r;
      material_frame(axes[i], c, fibre[t], l, r);
      text << element_id[t] << ", " << dir(l.x()) << ", " << dir(l.y()) << ", " << dir(l.z()) << ", " << dir(r.x())
           << ", " << dir(r.y()) << ", " << dir(r.z()) << "\n";
    });
  });
  out << "*ORIENTATION, NAME=FIBRE, SYSTEM=RECTANGULAR\nFIBRE_FRAMES\n";
  for (std::size_t k = 0; k < mats.materials.size(); ++k) {
    bool used = false;
    for (std::size_t i = 0; i < np; ++i) used |= mats.piece_material[i] == static_cast<int>(k) && !tets_of_piece[i].empty();
    if (!used) continue;
    out << "*SOLID SECTION, ELSET=" << mat_set[k] << ", MATERIAL=" << mat_name[k] << ", ORIENTATION=FIBRE\n";
  }
}

}  // namespace arbormesh::volume
