// TetGen 1.5 behind volume::tetrahedralize. TetGen's types and its `throw int` stay in this file.

#ifndef TETLIBRARY
#define TETLIBRARY
#endif
#include <tetgen.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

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
  const std::size_t n_in = s.positions.size();
  if (out.numberofpoints < static_cast<int>(n_in) || out.numberoftetrahedra <= 0) {
    why = "TetGen produced no tetrahedra";
    return std::nullopt;
  }
  core::TetMesh m;
  m.positions.resize(static_cast<std::size_t>(out.numberofpoints));
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    m.positions[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
  for (std::size_t i = 0; i < n_in; ++i)
    if (m.positions[i] != s.positions[i]) {
      why = "TetGen moved input point " + std::to_string(i);
      return std::nullopt;
    }
  m.tets.resize(static_cast<std::size_t>(out.numberoftetrahedra));
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    auto& e = m.tets[t];
    for (int k = 0; k < 4; ++k) e[static_cast<std::size_t>(k)] = out.tetrahedronlist[4 * t + static_cast<std::size_t>(k)];
    // TetGen's orientation is the opposite of ours (its fourth point lies below the first three).
    if (core::tet_volume(m, t) < 0) std::swap(e[2], e[3]);
  }
  // Boundary check: the tets' free faces must be exactly the input triangles.
  std::map<Face, int> face_count;
  for (const auto& e : m.tets) {
    const Face fs[4] = {{e[0], e[1], e[2]}, {e[0], e[1], e[3]}, {e[0], e[2], e[3]}, {e[1], e[2], e[3]}};
    for (const Face& f : fs) ++face_count[sorted(f)];
  }
  std::size_t free_faces = 0;
  for (const auto& [f, c] : face_count) {
    if (c == 1) {
      ++free_faces;
      if (f[2] >= static_cast<int>(n_in)) {
        why = "TetGen inserted a Steiner point on the boundary";
        return std::nullopt;
      }
    }
  }
  for (const Face& t : s.triangles) {
    const auto it = face_count.find(sorted(t));
    if (it == face_count.end() || it->second != 1) {
      why = "a boundary triangle is missing from the tetrahedralization";
      return std::nullopt;
    }
  }
  if (free_faces != s.triangles.size()) {
    why = "the tetrahedralization has boundary faces that are not input triangles";
    return std::nullopt;
  }
  m.boundary = s.triangles;
  m.boundary_tags = s.face_tags.empty() ? std::vector<int>(s.triangles.size(), 0) : s.face_tags;
  return m;
}

}  // namespace arbormesh::volume::detail
