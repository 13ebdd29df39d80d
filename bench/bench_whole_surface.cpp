// The reference for arbormesh's volume throughput: TetGen meshing a tree's finished outer
// surface in one call, with the switches and checks arbormesh uses for each piece (no interface
// disks, no stitching, no export). bench/bench_mesh.sh runs it on the surface that arbormesh
// wrote and compares tetrahedra per second.
// Usage: arbormesh_bench_whole_surface SURFACE.off   (ASCII OFF, triangles, closed and outward)
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/volume/tetrahedralize.h"

namespace {

/// An ASCII OFF surface of triangles ('#' comment lines allowed); throws on anything else.
arbormesh::core::SurfaceMesh read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw arbormesh::core::InputError(path, 0, "cannot read the file");
  std::stringstream text;
  for (std::string line; std::getline(in, line);)
    if (line.empty() || line[0] != '#') text << line << '\n';
  std::string magic;
  std::size_t nv = 0, nf = 0, ne = 0;
  text >> magic >> nv >> nf >> ne;
  if (magic != "OFF") throw arbormesh::core::InputError(path, 1, "not an OFF file");
  arbormesh::core::SurfaceMesh s;
  s.positions.resize(nv);
  for (auto& p : s.positions) text >> p.x() >> p.y() >> p.z();
  s.triangles.resize(nf);
  for (auto& t : s.triangles) {
    int corners = 0;
    text >> corners >> t[0] >> t[1] >> t[2];
    if (corners != 3) throw arbormesh::core::InputError(path, 0, "a face is not a triangle");
  }
  if (!text) throw arbormesh::core::InputError(path, 0, "the file ends early");
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SURFACE.off\n", argv[0]);
    return 1;
  }
  try {
    const arbormesh::core::SurfaceMesh s = read_off(argv[1]);
    arbormesh::volume::start_mesher_workers(1);  // before the big allocation, as arbormesh does
    const auto t0 = std::chrono::steady_clock::now();
    const arbormesh::core::TetMesh m = arbormesh::volume::tetrahedralize(s, {}, "the whole surface");
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("triangles %zu tetrahedra %zu seconds %.2f tets_per_second %.0f\n", s.triangles.size(), m.tets.size(),
                sec, static_cast<double>(m.tets.size()) / sec);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arbormesh_bench_whole_surface: %s\n", e.what());
    return 2;
  }
}
