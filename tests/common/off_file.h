#pragma once
/// @file off_file.h
/// Reads the ASCII OFF files arbormesh writes (core::write_off: "OFF", the counts, vertices,
/// triangles), for the tests that check written surfaces.

#include <fstream>
#include <string>

#include "arbormesh/core/surface_mesh.h"

namespace arbormesh::test {

/// The triangles of `path`; an empty mesh when the file is not an OFF of triangles or is cut short.
inline core::SurfaceMesh read_off(const std::string& path) {
  std::ifstream in(path);
  std::string magic;
  std::size_t nv = 0, nf = 0, ne = 0;
  in >> magic >> nv >> nf >> ne;
  core::SurfaceMesh m;
  if (magic != "OFF" || !in) return m;
  m.positions.resize(nv);
  for (auto& p : m.positions) in >> p.x() >> p.y() >> p.z();
  m.triangles.resize(nf);
  bool triangles = true;
  for (auto& t : m.triangles) {
    int k = 0;
    in >> k >> t[0] >> t[1] >> t[2];
    triangles = triangles && k == 3;
  }
  if (!in || !triangles) return core::SurfaceMesh();
  return m;
}

}  // namespace arbormesh::test
