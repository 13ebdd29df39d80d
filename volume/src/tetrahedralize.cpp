#include "arbormesh/volume/tetrahedralize.h"

#include <cmath>
#include <cstdio>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "tetgen_backend.h"

namespace arbormesh::volume {
namespace {

std::string tetgen_switches(const TetOptions& o, int attempt) {
  // p: piecewise linear complex; Y: keep the boundary as given (no Steiner points on it);
  // q: quality bound radius-edge / minimum dihedral; Q: quiet. Later attempts relax quality.
  char buf[96];
  if (attempt == 0)
    std::snprintf(buf, sizeof buf, "pYQq%.3g/%.3g", o.max_radius_edge, o.min_dihedral_deg);
  else if (attempt == 1)
    std::snprintf(buf, sizeof buf, "pYQq%.3g/%.3g", std::max(2.0, o.max_radius_edge), 5.0);
  else
    std::snprintf(buf, sizeof buf, "pYQ");
  return buf;
}

}  // namespace

core::TetMesh tetrahedralize(const core::SurfaceMesh& surface, const TetOptions& options, const std::string& what) {
  if (options.mesher == Mesher::gmsh)
    throw core::MeshingError(what + ": the gmsh backend is not available in this build yet; use --mesher tetgen");
  std::string why;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::string sw = tetgen_switches(options, attempt);
    if (auto m = detail::run_tetgen_isolated(surface, sw, why)) {
      if (attempt > 0) core::log_warning("volume", what + ": meshed with relaxed quality (TetGen -" + sw + ")");
      return std::move(*m);
    }
    core::log_debug("volume", what + ": TetGen -" + sw + " failed: " + why);
  }
  throw core::MeshingError(what + ": " + why);
}

}  // namespace arbormesh::volume
