// The reference for arbormesh's volume throughput: TetGen meshing a tree's finished outer
// surface in one call, with the switches and checks arbormesh uses for each piece (no interface
// disks, no stitching, no export). bench/bench_mesh.sh runs it on the surface that arbormesh
// wrote and compares tetrahedra per second.
// Usage: arbormesh_bench_whole_surface [--tetgen-direct] SURFACE.off
//   (ASCII OFF, triangles, closed and outward)
// --tetgen-direct calls TetGen in this process with the default piece switches minus Q (quiet),
// so that TetGen prints its own "Total running seconds" and "Mesh tetrahedra" before it
// returns: on walnut's surface TetGen 1.5 crashes while freeing its memory at the very end, and
// its own figures are then the only ones there are.
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "arbormesh/core/error.h"
#include "arbormesh/volume/tetrahedralize.h"
#include "tetgen_backend.h"  // volume/src: the piece backend's TetGen call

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

/// TetGen on `s` in this process through the piece backend's own call, with arbormesh's
/// first-attempt switches (quality bound of the default TetOptions), verbose.
void tetgen_direct(const arbormesh::core::SurfaceMesh& s) {
  const arbormesh::volume::TetOptions defaults;
  char switches[64];
  std::snprintf(switches, sizeof switches, "pYq%.3g/%.3g", defaults.max_radius_edge, defaults.min_dihedral_deg);
  std::printf("tetgen -%s\n", switches);
  std::setvbuf(stdout, nullptr, _IONBF, 0);  // TetGen's own lines survive a crash
  const auto t0 = std::chrono::steady_clock::now();
  const auto m = arbormesh::volume::detail::run_tetgen(s, switches, false, false);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!m) throw std::runtime_error(m.why);
  std::printf("triangles %zu tetrahedra %zu seconds %.2f tets_per_second %.0f\n", s.triangles.size(),
              m.mesh->tets.size(), sec, static_cast<double>(m.mesh->tets.size()) / sec);
}

int main(int argc, char** argv) {
  const bool direct = argc == 3 && std::string(argv[1]) == "--tetgen-direct";
  if (argc != 2 && !direct) {
    std::fprintf(stderr, "usage: %s [--tetgen-direct] SURFACE.off\n", argv[0]);
    return 1;
  }
  try {
    const arbormesh::core::SurfaceMesh s = read_off(argv[argc - 1]);
    if (direct) {
      tetgen_direct(s);
      return 0;
    }
    arbormesh::volume::start_mesher_workers(1);  // before the big allocation, as arbormesh does
    const auto t0 = std::chrono::steady_clock::now();
    arbormesh::volume::TetOptions one_call;  // TetGen alone: no re-runs for its slivers
    one_call.mend_slivers = false;
    const arbormesh::core::TetMesh m = arbormesh::volume::tetrahedralize(s, one_call, "the whole surface");
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("triangles %zu tetrahedra %zu seconds %.2f tets_per_second %.0f\n", s.triangles.size(), m.tets.size(),
                sec, static_cast<double>(m.tets.size()) / sec);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arbormesh_bench_whole_surface: %s\n", e.what());
    return 2;
  }
}
