// TetGen 1.5 behind volume::tetrahedralize. TetGen's types and its `throw int` stay in this file.

#ifndef TETLIBRARY
#define TETLIBRARY
#endif
#include <tetgen.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "tetgen_backend.h"

namespace arbormesh::volume::detail {
namespace {

std::string tetgen_error_text(int code) {
  switch (code) {
    case 1: return "out of memory";
    case 2: return "internal error (please report)";
    case 3: return "a self-intersection was detected in the surface";
    case 4: return "a very small input feature size was detected";
    case 5: return "two very close input facets were detected";
    case 10: return "an input error was detected";
    default: return "error code " + std::to_string(code);
  }
}

/// Copies the surface into a tetgenio as a piecewise linear complex of triangles.
void surface_to_tetgenio(const core::SurfaceMesh& s, tetgenio& in) {
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(s.positions.size());
  in.pointlist = new REAL[3 * s.positions.size()];
  for (std::size_t i = 0; i < s.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + static_cast<std::size_t>(k)] = s.positions[i][k];
  in.numberoffacets = static_cast<int>(s.triangles.size());
  in.facetlist = new tetgenio::facet[s.triangles.size()];
  in.facetmarkerlist = new int[s.triangles.size()];
  for (std::size_t f = 0; f < s.triangles.size(); ++f) {
    tetgenio::facet& fc = in.facetlist[f];
    tetgenio::init(&fc);
    fc.numberofpolygons = 1;
    fc.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&fc.polygonlist[0]);
    fc.polygonlist[0].numberofvertices = 3;
    fc.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) fc.polygonlist[0].vertexlist[k] = s.triangles[f][static_cast<std::size_t>(k)];
    in.facetmarkerlist[f] = static_cast<int>(f) + 1;  // 1-based: 0 means "no marker" to TetGen
  }
}

using Face = std::array<int, 3>;
Face sorted(Face f) {
  std::sort(f.begin(), f.end());
  return f;
}

}  // namespace

std::optional<core::TetMesh> checked_tet_mesh(const core::SurfaceMesh& s, std::vector<Eigen::Vector3d> points,
                                              std::vector<std::array<int, 4>> tets, const std::string& mesher,
                                              std::string& why) {
  const std::size_t n_in = s.positions.size();
  if (points.size() < n_in || tets.empty()) {
    why = mesher + " produced no tetrahedra";
    return std::nullopt;
  }
  core::TetMesh m;
  m.positions = std::move(points);
  for (std::size_t i = 0; i < n_in; ++i)
    if (m.positions[i] != s.positions[i]) {
      why = mesher + " moved input point " + std::to_string(i);
      return std::nullopt;
    }
  m.tets = std::move(tets);
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    auto& e = m.tets[t];
    for (int v : e)
      if (v < 0 || static_cast<std::size_t>(v) >= m.positions.size()) {
        why = mesher + " returned a tetrahedron with an unknown node";
        return std::nullopt;
      }
    // Mesher orientation conventions differ (TetGen's fourth point lies below the first three).
    if (core::tet_volume(m, t) < 0) std::swap(e[2], e[3]);
    if (!(core::tet_volume(m, t) > 0)) {
      why = mesher + " returned a flat tetrahedron";
      return std::nullopt;
    }
  }
  // Boundary check: the tets' free faces must be exactly the input triangles.
  std::vector<Face> free_faces;  // in lexicographic order
  bool over_shared = false, steiner = false;
  core::visit_tet_faces(m.tets, m.positions.size(), [&](const Face& f, int count) {
    if (count > 2) over_shared = true;
    if (count != 1) return;
    if (f[2] >= static_cast<int>(n_in)) steiner = true;
    free_faces.push_back(f);
  });
  if (over_shared) {
    why = mesher + " returned a face shared by more than two tetrahedra";
    return std::nullopt;
  }
  if (steiner) {
    why = mesher + " inserted a Steiner point on the boundary";
    return std::nullopt;
  }
  std::vector<Face> input_faces;
  input_faces.reserve(s.triangles.size());
  for (const Face& t : s.triangles) input_faces.push_back(sorted(t));
  std::sort(input_faces.begin(), input_faces.end());
  if (!std::includes(free_faces.begin(), free_faces.end(), input_faces.begin(), input_faces.end())) {
    why = "a boundary triangle is missing from " + mesher + "'s tetrahedralization";
    return std::nullopt;
  }
  if (free_faces.size() != input_faces.size()) {
    why = mesher + "'s tetrahedralization has boundary faces that are not input triangles";
    return std::nullopt;
  }
  m.boundary = s.triangles;
  m.boundary_tags = s.face_tags.empty() ? std::vector<int>(s.triangles.size(), 0) : s.face_tags;
  return m;
}

std::optional<core::TetMesh> run_tetgen(const core::SurfaceMesh& s, const std::string& switches, std::string& why) {
  tetgenio in, out;
  surface_to_tetgenio(s, in);
  std::vector<char> sw(switches.begin(), switches.end());
  sw.push_back('\0');
  tetgenbehavior b;
  if (!b.parse_commandline(sw.data())) {
    why = "bad TetGen switches '" + switches + "'";
    return std::nullopt;
  }
  try {
    ::tetrahedralize(&b, &in, &out);
  } catch (int code) {
    why = "TetGen: " + tetgen_error_text(code);
    return std::nullopt;
  }
  if (out.numberoftetrahedra <= 0) {
    why = "TetGen produced no tetrahedra";
    return std::nullopt;
  }
  std::vector<Eigen::Vector3d> points(static_cast<std::size_t>(out.numberofpoints));
  for (std::size_t i = 0; i < points.size(); ++i)
    points[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
  std::vector<std::array<int, 4>> tets(static_cast<std::size_t>(out.numberoftetrahedra));
  for (std::size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 4; ++k) tets[t][static_cast<std::size_t>(k)] = out.tetrahedronlist[4 * t + static_cast<std::size_t>(k)];
  return checked_tet_mesh(s, std::move(points), std::move(tets), "TetGen", why);
}

}  // namespace arbormesh::volume::detail
