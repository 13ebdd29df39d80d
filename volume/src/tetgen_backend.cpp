// TetGen 1.5 behind volume::tetrahedralize. TetGen's types and its `throw int` stay in this file.

#ifndef TETLIBRARY
#define TETLIBRARY
#endif
#include <tetgen.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <functional>
#include <cmath>
#include <cstdio>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/log.h"
#include "arbormesh/volume/quality.h"
#include "tetgen_backend.h"
#include "arbormesh/core/tolerance.h"

namespace arbormesh::volume::detail {

namespace tolerance = core::tolerance;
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

/// The surface as a TetGen PLC, with `isolated` points after the surface's: points of the PLC
/// on no facet, which TetGen puts into its Delaunay tetrahedralization with the others and
/// keeps where they lie inside.
void surface_to_tetgenio(const core::SurfaceMesh& s, const std::vector<Eigen::Vector3d>& isolated,
                         tetgenio& in) {
  const std::size_t n = s.positions.size() + isolated.size();
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(n);
  in.pointlist = new REAL[3 * n];
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = i < s.positions.size() ? s.positions[i] : isolated[i - s.positions.size()];
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + static_cast<std::size_t>(k)] = p[k];
  }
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

RunResult checked_tet_mesh(const core::SurfaceMesh& s, std::vector<Eigen::Vector3d> points,
                           std::vector<std::array<int, 4>> tets, const std::string& mesher) {
  const std::size_t n_in = s.positions.size();
  if (points.size() < n_in || tets.empty()) {
    return RunResult::failed(FailureKind::no_tetrahedra, mesher + " produced no tetrahedra");
  }
  core::TetMesh m;
  m.positions = std::move(points);
  for (std::size_t i = 0; i < n_in; ++i)
    if (m.positions[i] != s.positions[i]) {
      return RunResult::failed(FailureKind::broke_contract, mesher + " moved input point " + std::to_string(i));
    }
  m.tets = std::move(tets);
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    auto& e = m.tets[t];
    for (int v : e)
      if (v < 0 || static_cast<std::size_t>(v) >= m.positions.size()) {
        return RunResult::failed(FailureKind::broke_contract, mesher + " returned a tetrahedron with an unknown node");
      }
    // Mesher orientation conventions differ (TetGen's fourth point lies below the first three).
    if (core::tet_volume(m, t) < 0) std::swap(e[2], e[3]);
    if (!(core::tet_volume(m, t) > 0)) {
      return RunResult::failed(FailureKind::broke_contract, mesher + " returned a flat tetrahedron");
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
    return RunResult::failed(FailureKind::broke_contract, mesher + " returned a face shared by more than two tetrahedra");
  }
  if (steiner) {
    return RunResult::failed(FailureKind::broke_contract, mesher + " inserted a Steiner point on the boundary");
  }
  std::vector<Face> input_faces;
  input_faces.reserve(s.triangles.size());
  for (const Face& t : s.triangles) input_faces.push_back(sorted(t));
  std::sort(input_faces.begin(), input_faces.end());
  if (!std::includes(free_faces.begin(), free_faces.end(), input_faces.begin(), input_faces.end())) {
    return RunResult::failed(FailureKind::broke_contract, "a boundary triangle is missing from " + mesher + "'s tetrahedralization");
  }
  if (free_faces.size() != input_faces.size()) {
    return RunResult::failed(FailureKind::broke_contract, mesher + "'s tetrahedralization has boundary faces that are not input triangles");
  }
  m.boundary = s.triangles;
  m.boundary_tags = s.face_tags.empty() ? std::vector<int>(s.triangles.size(), 0) : s.face_tags;
  return RunResult::of(std::move(m));
}

namespace {

/// A tetrahedron with a dihedral angle under this is a sliver (the volume issue: none below 5
/// degrees with the default settings).
constexpr double kSliverDeg = 5.0;
/// Re-runs of TetGen with points added at the slivers left by the previous run.
constexpr int kSliverRounds = 8;
/// Where an added point goes: this fraction of the sliver's mean edge length inside, halved
/// until the point lies in a tetrahedron around the sliver, at most kInsideTries times.
constexpr double kInwardOffset = 0.3;
constexpr int kInsideTries = 4;

std::vector<std::size_t> slivers_of(const core::TetMesh& m) {
  std::vector<std::size_t> out;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    double lo = 0.0, hi = 0.0;
    dihedral_range_deg(m, t, lo, hi);
    if (lo < kSliverDeg) out.push_back(t);
  }
  return out;
}

bool contains(const core::TetMesh& m, std::size_t t, const Eigen::Vector3d& x) {
  const auto& e = m.tets[t];
  const Eigen::Vector3d p[4] = {m.positions[static_cast<std::size_t>(e[0])], m.positions[static_cast<std::size_t>(e[1])],
                                m.positions[static_cast<std::size_t>(e[2])], m.positions[static_cast<std::size_t>(e[3])]};
  const double whole = (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0]));
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d q[4] = {p[0], p[1], p[2], p[3]};
    q[k] = x;
    if ((q[1] - q[0]).dot((q[2] - q[0]).cross(q[3] - q[0])) < tolerance::kOnGeometry * whole) return false;
  }
  return true;
}

/// Points just inside each sliver. With -Y TetGen may not split a boundary face, so a flat
/// tetrahedron whose corners all lie on the surface (two nearly coplanar bark triangles and
/// the tetrahedron between them, or four bark vertices across a thin part) survives its
/// refinement; a point inside it, given to the Delaunay tetrahedralization with the surface, is in its
/// circumsphere, so the surface triangles there are joined to that point instead. Each point
/// goes from the sliver's centroid inwards (along the inward normals of its bark faces, or of
/// the surface at its corners) and is kept only where it lies inside a tetrahedron around the
/// sliver, away from that tetrahedron's corners.
std::vector<Eigen::Vector3d> sliver_points(const core::TetMesh& m, const core::SurfaceMesh& s,
                                           const std::vector<std::size_t>& slivers) {
  const std::size_t n_in = s.positions.size();
  std::vector<Eigen::Vector3d> normal(n_in, Eigen::Vector3d::Zero());  // outward, area-weighted
  for (const auto& f : s.triangles) {
    const Eigen::Vector3d& a = s.positions[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d n = (s.positions[static_cast<std::size_t>(f[1])] - a).cross(s.positions[static_cast<std::size_t>(f[2])] - a);
    for (int v : f) normal[static_cast<std::size_t>(v)] += n;
  }
  // Tetrahedra around each vertex of a sliver.
  std::vector<char> wanted(m.positions.size(), 0);
  for (std::size_t t : slivers)
    for (int v : m.tets[t]) wanted[static_cast<std::size_t>(v)] = 1;
  std::vector<std::vector<std::size_t>> around(m.positions.size());
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int v : m.tets[t])
      if (wanted[static_cast<std::size_t>(v)]) around[static_cast<std::size_t>(v)].push_back(t);

  std::vector<Eigen::Vector3d> out;
  for (std::size_t t : slivers) {
    const auto& e = m.tets[t];
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), inward = Eigen::Vector3d::Zero();
    double length = 0.0;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& p = m.positions[static_cast<std::size_t>(e[static_cast<std::size_t>(i)])];
      centre += 0.25 * p;
      for (int j = i + 1; j < 4; ++j) length += (p - m.positions[static_cast<std::size_t>(e[static_cast<std::size_t>(j)])]).norm() / 6.0;
      if (static_cast<std::size_t>(e[static_cast<std::size_t>(i)]) < n_in) inward -= normal[static_cast<std::size_t>(e[static_cast<std::size_t>(i)])];
    }
    if (inward.norm() > 0.0) inward.normalize();
    std::vector<std::size_t> near;
    for (int v : e) near.insert(near.end(), around[static_cast<std::size_t>(v)].begin(), around[static_cast<std::size_t>(v)].end());
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    double offset = kInwardOffset * length;
    for (int attempt = 0; attempt < kInsideTries; ++attempt, offset *= 0.5) {
      const Eigen::Vector3d x = centre + offset * inward;
      const auto in = std::find_if(near.begin(), near.end(), [&](std::size_t k) { return contains(m, k, x); });
      if (in == near.end()) continue;
      bool clear = true;
      for (int v : m.tets[*in])
        clear = clear && (m.positions[static_cast<std::size_t>(v)] - x).norm() > 0.1 * length;
      if (clear) {
        out.push_back(x);
        break;
      }
    }
  }
  return out;
}

RunResult tetgen_once(const core::SurfaceMesh& s, const std::string& switches, bool unsorted,
                      const std::vector<Eigen::Vector3d>& added) {
  // The added points go in as isolated points of the PLC, not with -i: TetGen 1.5's insertion
  // of -i points after carving starts its point location from a tetrahedron that may have been
  // carved away, and crashes (seen on aRchi's joint_0 and branch_169).
  tetgenio in, out;
  surface_to_tetgenio(s, added, in);
  std::vector<char> sw(switches.begin(), switches.end());
  sw.push_back('\0');
  tetgenbehavior b;
  if (!b.parse_commandline(sw.data())) {
    return RunResult::failed(FailureKind::reported, "bad TetGen switches '" + switches + "'");
  }
  if (unsorted) b.no_sort = 1;
  try {
    ::tetrahedralize(&b, &in, &out);
  } catch (int code) {
    return RunResult::failed(FailureKind::reported, "TetGen: " + tetgen_error_text(code));
  }
  if (out.numberoftetrahedra <= 0) {
    return RunResult::failed(FailureKind::no_tetrahedra, "TetGen produced no tetrahedra");
  }
  std::vector<Eigen::Vector3d> points(static_cast<std::size_t>(out.numberofpoints));
  for (std::size_t i = 0; i < points.size(); ++i)
    points[i] = {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]};
  std::vector<std::array<int, 4>> tets(static_cast<std::size_t>(out.numberoftetrahedra));
  for (std::size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 4; ++k) tets[t][static_cast<std::size_t>(k)] = out.tetrahedronlist[4 * t + static_cast<std::size_t>(k)];
  return checked_tet_mesh(s, std::move(points), std::move(tets), "TetGen");
}

}  // namespace

RunResult mend_slivers(RunResult first, const core::SurfaceMesh& s,
                       const std::function<RunResult(const std::vector<Eigen::Vector3d>&)>& rerun) {
  if (!first) return first;
  std::optional<core::TetMesh> best = std::move(first.mesh);
  // Slivers the mesher leaves on the boundary: run again with points inside them (and inside
  // the slivers of that run, the points accumulating), keep the run with the fewest.
  // Deterministic: the points depend only on the previous run.
  std::vector<std::size_t> slivers = slivers_of(*best);
  std::size_t fewest = slivers.size();
  std::optional<core::TetMesh> last;  // the latest re-run when it is not the best (no copies)
  std::vector<Eigen::Vector3d> added;
  for (int round = 0; round < kSliverRounds && !slivers.empty(); ++round) {
    const std::vector<Eigen::Vector3d> more = sliver_points(last ? *last : *best, s, slivers);
    if (more.empty()) break;
    added.insert(added.end(), more.begin(), more.end());
    RunResult again = rerun(added);
    if (!again) {
      core::log_debug("volume", "sliver round " + std::to_string(round + 1) + ": " + again.why);
      break;
    }
    std::optional<core::TetMesh> next = std::move(again.mesh);
    slivers = slivers_of(*next);
    core::log_debug("volume", "sliver round " + std::to_string(round + 1) + ": " + std::to_string(added.size()) +
                                  " points added, " + std::to_string(slivers.size()) + " slivers left");
    if (slivers.size() < fewest) {
      fewest = slivers.size();
      best = std::move(next);
      last.reset();
    } else {
      last = std::move(next);
    }
  }
  return RunResult::of(std::move(*best));
}

RunResult run_tetgen(const core::SurfaceMesh& s, const std::string& switches, bool unsorted, bool mend) {
  RunResult first = tetgen_once(s, switches, unsorted, {});
  if (!mend) return first;
  return mend_slivers(std::move(first), s, [&](const std::vector<Eigen::Vector3d>& added) {
    return tetgen_once(s, switches, unsorted, added);
  });
}

}  // namespace arbormesh::volume::detail
