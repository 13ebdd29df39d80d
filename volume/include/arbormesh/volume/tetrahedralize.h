#pragma once
/// @file tetrahedralize.h
/// Tetrahedralizing one closed piece with its boundary triangles kept exactly as given, so that
/// two pieces sharing an interface disk share its triangles (DESIGN.md, the port contract).

#include <cstddef>
#include <string>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/core/tet_mesh.h"

namespace arbormesh::volume {

enum class Mesher { tetgen, gmsh };

struct TetOptions {
  Mesher mesher = Mesher::tetgen;
  /// Radius-edge ratio bound of quality tetrahedra (TetGen -q), > 1.1.
  double max_radius_edge = 1.6;
  /// Minimum dihedral angle asked of quality tetrahedra, degrees (TetGen -q second value).
  double min_dihedral_deg = 12.0;
  /// Interior element size. 1: as the mesher grades it from the boundary (coarser than the
  /// surface inside thick pieces). Below 1: every element at most the volume of a regular
  /// tetrahedron whose edge is this factor times the piece's mean surface edge (TetGen -a;
  /// Gmsh Mesh.MeshSizeFactor). Steep: 0.7 gives about 14 times the elements on a trunk.
  double size_factor = 1.0;
  /// A run (TetGen's or Gmsh's) that leaves tetrahedra with a dihedral angle under 5 degrees is
  /// run again with points inside them, up to eight times, keeping the run with the fewest.
  /// Off: one mesher run per attempt (the benchmarks' reference of TetGen alone).
  bool mend_slivers = true;
  /// Most points TetGen may add inside one piece (its work and memory; TetGen -S). 0: four
  /// times what a uniform mesh at the boundary's edge length (or the interior size) would have
  /// inside, plus ten per boundary vertex: a graded mesh needs far fewer, a refinement that runs
  /// away stops there with the quality it has, and a warning names the piece.
  std::size_t max_added_points = 0;
};

/// Tetrahedralizes the solid bounded by `surface` (closed, outward, manifold). The first
/// surface.num_vertices() output positions are the input's, in order, and the boundary
/// triangles of the result are exactly surface.triangles (each boundary tag = the face tag).
/// No Steiner point is inserted on the boundary; a run that would need one is retried with
/// relaxed quality and then reported.
/// @param[in] what       names the piece and its skeleton nodes in error messages
/// @param[out] fallback  when not null: empty when the first attempt (the chosen mesher with the
///                       asked quality) gave the mesh, else which attempt did and why the first failed
/// @throws core::MeshingError naming `what` when the piece cannot be meshed as required
core::TetMesh tetrahedralize(const core::SurfaceMesh& surface, const TetOptions& options,
                             const std::string& what, std::string* fallback = nullptr);

/// Starts `count` mesher worker processes (0: one per core) to which tetrahedralize() hands
/// its runs. Every run is in a process of its own (TetGen 1.5 can bring its process down after
/// an error); without workers that process is a fork of this one, which on a large tree copies
/// gigabytes of page tables per piece. A worker is forked once and forks itself, small, per run.
/// Call it early, while this process is small and has no other threads (before reading the
/// input). The meshes are the same with or without workers. Later calls do nothing; the
/// workers end when this process does.
void start_mesher_workers(int count = 0);

/// The mesher workers in use: those started, less any that has died (its runs then fork this
/// process again).
int mesher_workers();

/// The peak resident memory of the largest mesher process so far (MiB): what a run of TetGen
/// or Gmsh took, which is not counted in this process's own peak.
double mesher_peak_memory_mib();

}  // namespace arbormesh::volume
