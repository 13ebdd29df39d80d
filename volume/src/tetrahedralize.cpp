#include "arbormesh/volume/tetrahedralize.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <optional>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "mesher_process.h"

namespace arbormesh::volume {
namespace {

/// Mean edge length of the surface (each edge once per incident face; good enough for sizing).
double mean_edge(const core::SurfaceMesh& s) {
  double sum = 0.0;
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k)
      sum += (s.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] -
              s.positions[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])])
                 .norm();
  return s.triangles.empty() ? 0.0 : sum / (3.0 * static_cast<double>(s.triangles.size()));
}

/// The bound on the points TetGen may add to a piece (its work and memory): four times the
/// points a uniform mesh at the boundary's mean edge length (or the interior size, with a size
/// factor below 1) would have inside, and ten per boundary vertex. A graded mesh needs far
/// fewer; a piece whose refinement runs away (a surface TetGen cannot meet the quality bound
/// on) stops there with the quality it has, and says so.
std::size_t steiner_bound(const core::SurfaceMesh& surface, const TetOptions& o, double edge) {
  if (o.max_added_points > 0) return o.max_added_points;
  const double h = std::min(1.0, o.size_factor) * edge;
  const double regular_tet = h * h * h / (6.0 * std::sqrt(2.0));
  const double volume = std::abs(core::enclosed_volume(surface));
  const double uniform_points = regular_tet > 0.0 ? volume / regular_tet / 5.0 : 0.0;  // ~5 tets per point
  const double bound = 4.0 * uniform_points + 10.0 * static_cast<double>(surface.positions.size()) + 1000.0;
  return bound < 1e9 ? static_cast<std::size_t>(bound) : std::size_t(1000000000);
}

/// `max_volume` > 0 adds TetGen's volume bound (-a), used to refine the interior below the
/// size graded from the boundary; `max_steiner` bounds the added points (-S).
std::string tetgen_switches(const TetOptions& o, int attempt, double max_volume, std::size_t max_steiner) {
  // p: piecewise linear complex; Y: keep the boundary as given (no Steiner points on it);
  // q: quality bound radius-edge / minimum dihedral; Q: quiet. Later attempts relax quality.
  char buf[96];
  if (attempt == 0)
    std::snprintf(buf, sizeof buf, "pYQq%.3g/%.3g", o.max_radius_edge, o.min_dihedral_deg);
  else if (attempt == 1)
    std::snprintf(buf, sizeof buf, "pYQq%.3g/%.3g", std::max(2.0, o.max_radius_edge), 5.0);
  else
    std::snprintf(buf, sizeof buf, "pYQ");
  std::string sw = buf;
  if (max_volume > 0.0 && attempt < 2) {
    std::snprintf(buf, sizeof buf, "a%.6g", max_volume);
    sw += buf;
  }
  if (attempt < 2) sw += "S" + std::to_string(max_steiner);
  return sw;
}

}  // namespace

core::TetMesh tetrahedralize(const core::SurfaceMesh& surface, const TetOptions& options,
                             const std::string& what, std::string* fallback) {
  // The attempts, in order: the chosen backend with the asked quality, then relaxed; then the
  // other backend. Every run happens in a process of its own (see mesher_process.h).
  struct Attempt {
    Mesher mesher;
    int level;
  };
  const Mesher other = options.mesher == Mesher::tetgen ? Mesher::gmsh : Mesher::tetgen;
  const std::vector<Attempt> attempts =
      options.mesher == Mesher::tetgen
          ? std::vector<Attempt>{{Mesher::tetgen, 0}, {Mesher::tetgen, 1}, {Mesher::tetgen, 2}, {other, 0}, {other, 1}}
          : std::vector<Attempt>{{Mesher::gmsh, 0}, {Mesher::gmsh, 1}, {other, 0}, {other, 1}, {other, 2}};
  // Interior size: graded from the boundary by the meshers; a size factor below 1 bounds the
  // element volume by that of a regular tetrahedron with edge factor x the boundary's mean edge.
  double max_volume = 0.0;
  const double edge = mean_edge(surface);
  if (options.size_factor < 1.0) {
    const double h = options.size_factor * edge;
    max_volume = h * h * h / (6.0 * std::sqrt(2.0));
  }
  const std::size_t max_steiner = steiner_bound(surface, options, edge);
  std::string why, first_why;
  auto run = [&](const detail::MeshJob& job, const std::string& label) {
    detail::RunResult r = detail::run_job(job, surface);
    if (!r) {
      why = r.why;
      if (first_why.empty()) first_why = why;
      core::log_debug("volume", what + ": " + label + " failed: " + why);
    }
    return r;
  };
  constexpr const char* kUnsortedLabel = " (points in input order)";
  bool unsorted = false;  // after a TetGen crash: TetGen inserts the points in input order
  for (std::size_t i = 0; i < attempts.size(); ++i) {
    const Attempt& a = attempts[i];
    detail::MeshJob job;
    job.mesher = a.mesher;
    job.size_factor = options.size_factor;
    job.mend_slivers = options.mend_slivers;
    std::string label;
    if (a.mesher == Mesher::tetgen) {
      job.tetgen_switches = tetgen_switches(options, a.level, max_volume, max_steiner);
      job.tetgen_unsorted = unsorted;
      label = "TetGen -" + job.tetgen_switches + (unsorted ? kUnsortedLabel : "");
    } else {
      job.gmsh_algorithm = a.level == 0 ? 1 : 10;  // Delaunay, then HXT
      label = std::string("Gmsh ") + (job.gmsh_algorithm == 1 ? "Delaunay" : "HXT");
    }
    detail::RunResult m = run(job, label);
    // A TetGen crash is most often TetGen 1.5.0's sorted point insertion (MeshJob): the same
    // attempt again with the points unsorted, before any relaxed one.
    if (!m && a.mesher == Mesher::tetgen && !unsorted && m.kind == detail::FailureKind::crashed) {
      unsorted = job.tetgen_unsorted = true;
      label += kUnsortedLabel;
      m = run(job, label);
    }
    if (m) {
      if (a.mesher == Mesher::tetgen && a.level < 2 && m.mesh->positions.size() >= surface.positions.size() + max_steiner)
        core::log_warning("volume", what + ": TetGen stopped at the bound on its work (" + std::to_string(max_steiner) +
                                        " added points): the quality bound may not be met in this piece");
      if (fallback) fallback->clear();
      if (i == 0 && unsorted)  // the asked quality all the same: not a fallback
        core::log_info("volume", what + ": meshed by " + label + " after: " + first_why);
      if (i > 0) {
        const std::string note = "meshed by " + label + " after: " + first_why;
        core::log_warning("volume", what + ": " + note);
        if (fallback) *fallback = note;
      }
      return std::move(*m.mesh);
    }
  }
  throw core::MeshingError(what + ": " + first_why + (first_why == why ? "" : "; last attempt: " + why));
}

}  // namespace arbormesh::volume
