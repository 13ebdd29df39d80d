#pragma once
// Private to volume/: every mesher run happens in a process of its own (TetGen 1.5 double-frees
// after its errors and may abort on assertions; Gmsh keeps global state). Mesher workers are
// forked once, before the tree is read (start_mesher_workers), and take closed pieces over a
// socket; a worker hands TetGen runs to a runner child that meshes piece after piece and is
// replaced after a failed or crashed run; a Gmsh run gets a child of its own. Why (forking a
// large process per run costs a third of the CPU time in page tables): docs/architecture.md,
// "Volume".

#include <optional>
#include <string>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/core/tet_mesh.h"
#include "arbormesh/volume/tetrahedralize.h"
#include "tetgen_backend.h"

namespace arbormesh::volume::detail {

/// One mesher run, as it is sent to a worker.
struct MeshJob {
  Mesher mesher = Mesher::tetgen;
  std::string tetgen_switches;  ///< TetGen's command line switches
  /// TetGen inserts the points in input order instead of sorting them along a Hilbert curve:
  /// TetGen 1.5.0's sorted insertion trips an assertion in its point location on some small
  /// pieces with many cocircular points (a short branch of two rings: agraf's branch_88).
  bool tetgen_unsorted = false;
  bool mend_slivers = true;     ///< TetOptions::mend_slivers, for either mesher
  int gmsh_algorithm = 1;       ///< Gmsh's Mesh.Algorithm3D (1 Delaunay, 10 HXT)
  double size_factor = 1.0;     ///< Gmsh's Mesh.MeshSizeFactor
};

/// Runs `job` on `surface` in a process of its own: in a mesher worker when workers were
/// started, else in a child forked from this process. A failure says its kind: the mesher
/// reported one, broke a rule of checked_tet_mesh, made no tetrahedra, or its process died
/// (FailureKind::crashed).
RunResult run_job(const MeshJob& job, const core::SurfaceMesh& surface);

/// The same run in this process, unprotected (what the child process does).
RunResult run_job_here(const MeshJob& job, const core::SurfaceMesh& surface);

}  // namespace arbormesh::volume::detail
