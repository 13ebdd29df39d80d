#pragma once
// Private to volume/: one TetGen or Gmsh run, checked for boundary preservation. Each returns
// the mesh or a typed failure (RunResult): the retry policy (tetrahedralize.cpp) switches on
// the kind, never on the text.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <cstdint>
#include <optional>
#include <vector>
#include <string>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/core/tet_mesh.h"

namespace arbormesh::volume::detail {

/// Why a mesher run gave no mesh.
enum class FailureKind : std::uint8_t {
  reported = 1,        ///< the mesher reported an error (TetGen's error codes, Gmsh's messages)
  broke_contract = 2,  ///< a mesh came back but broke a rule of checked_tet_mesh
  crashed = 3,         ///< the mesher's process died (a crash or an assertion in the mesher)
  no_tetrahedra = 4,   ///< the mesher ran and made no tetrahedra
};

/// What one mesher run gives: a mesh, or a failure of a known kind with its reason.
struct RunResult {
  std::optional<core::TetMesh> mesh;
  FailureKind kind = FailureKind::reported;  ///< when !mesh
  std::string why;                           ///< when !mesh: names the mesher
  explicit operator bool() const { return mesh.has_value(); }
  static RunResult failed(FailureKind kind, std::string why) {
    RunResult r;
    r.kind = kind;
    r.why = std::move(why);
    return r;
  }
  static RunResult of(core::TetMesh mesh) {
    RunResult r;
    r.mesh = std::move(mesh);
    return r;
  }
};

/// Turns a mesher's output into a TetMesh, positively oriented, after checking the rules of
/// the port contract: the first surface.positions.size() points are the input's, unmoved; no
/// flat tetrahedron; the free faces are exactly surface.triangles (so no Steiner point on the
/// boundary). A broken rule is a broke_contract failure naming `mesher` (no_tetrahedra for none).
RunResult checked_tet_mesh(const core::SurfaceMesh& surface, std::vector<Eigen::Vector3d> points,
                           std::vector<std::array<int, 4>> tets, const std::string& mesher);

/// Gmsh 4.8: the surface as a discrete entity, a built-in-kernel volume bounded by it, 3D Delaunay
/// (algorithm 1) or HXT (10), optimized (Gmsh's own optimizer), checked with
/// checked_tet_mesh; `mend_slivers`: then the sliver rounds of mend_slivers, the added points
/// embedded in the volume. Gmsh's global state is created and destroyed inside the call; run
/// it in a process of its own (run_job) when running several at once.
RunResult run_gmsh(const core::SurfaceMesh& surface, int algorithm, double size_factor, bool mend_slivers);

/// Sliver rounds after a mesher's run `first`: while the best run so far has tetrahedra with
/// a dihedral angle under 5 degrees, `rerun` meshes the surface again with points just inside
/// them added (accumulating, up to 8 rounds); the run with the fewest is returned. A failed
/// `first` is returned as it is.
RunResult mend_slivers(RunResult first, const core::SurfaceMesh& surface,
                       const std::function<RunResult(const std::vector<Eigen::Vector3d>&)>& rerun);

/// TetGen on `surface` with `switches` (its boundary kept: -Y); `unsorted`: points inserted in
/// input order (MeshJob::tetgen_unsorted); `mend_slivers`: run again with points inside the
/// slivers it leaves (TetOptions::mend_slivers).
RunResult run_tetgen(const core::SurfaceMesh& surface, const std::string& switches, bool unsorted,
                     bool mend_slivers);

}  // namespace arbormesh::volume::detail
