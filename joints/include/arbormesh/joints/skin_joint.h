#pragma once
/// @file skin_joint.h
/// The surface of one joint piece (paper §4, §6.2): the skin surface of the joint's active and
/// dormant balls, opened at every port so that each opening's boundary is that port's ring,
/// bit for bit, and remeshed with a size graded from the rings.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "arbormesh/core/error.h"
#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::joints {

/// Options of build_joint_surface. Lengths relative to a port are multiples of its radius.
///
/// The skin's shrink factor is not an option here: it is the one the ports were placed for,
/// TreeModel::skin_shrink (skeleton::TreeModelOptions::skin_shrink, paper §4.1.1: 0.25), so
/// that the port circles lie on the skin; only max_skin_excess may raise it for one joint.
struct JointOptions {
  /// Largest accepted excess of the closed skin's volume over the union of the joint's balls,
  /// as a fraction. Where many branches leave a merged joint close together, the skin at the
  /// paper's shrink fills the crotches between them into one lump (synthetic seed 27: 1.32 x
  /// its balls); beyond the bound the joint's shrink factor is raised (towards 1, the union of
  /// the balls itself) in steps of 0.1, up to max_shrink. 0 disables. [0, 10].
  double max_skin_excess = 0.2;
  /// Largest shrink factor max_skin_excess may raise a joint's to (none is raised when it is
  /// not above the model's). (0, 1).
  double max_shrink = 0.5;
  /// CGAL subdivision steps of the reference skin mesh the remesher projects onto; each step
  /// quarters the triangles and halves the chordal error (2 steps: ~1% of a ball radius).
  /// [0, 4]. 0 by default: the remesher's projection (closest point on this mesh) costs about
  /// as much as everything else together at 1 step, and the rings fix the openings anyway.
  int subdivisions = 0;
  /// Growth of the target edge length per unit distance away from a port ring (dimensionless):
  /// 0.25 lets the edge length double over four edge lengths. (0, 1].
  double size_gradation = 0.25;
  /// Longest target edge, as a multiple of the joint's longest port ring edge. >= 1 keeps the
  /// joint's bulk no coarser than its coarsest ring. [0.1, 10].
  double max_edge_ratio = 1.0;
  /// Curvature bound on the edge length: where the skin bends more tightly than a ring, edges
  /// keep the rings' angular resolution times this factor (curvature of the exact skin, from
  /// its mixed cells' quadrics). 0 disables. [0, 10].
  double curvature_ratio = 1.0;
  /// Remeshing rounds (split, collapse, flip, relax). [1, 50].
  int remesh_iterations = 6;
  /// Length of the collar behind each port plane over which the skin is bent onto the port
  /// circle when the ball layout does not put the circle on the skin exactly. x port radius.
  /// (0, 1].
  double collar_length = 1.0;
  /// Largest accepted gap between the skin's section at a port plane and the port circle,
  /// x port radius, before the collar is applied; beyond it build_joint_surface throws (the ball
  /// placement left the port inside another ball's blend). [0, 2].
  double max_port_deviation = 0.5;
  /// Most balls one (merged) joint may have. Work and memory grow with them (mappleT_F_0's
  /// largest, 1044 balls: 11 s and a few hundred MiB); a joint beyond this fails at once,
  /// naming its nodes and what to change, instead of running for minutes. [1, 10^6].
  int max_balls = 3000;
  /// Most memory one joint's skin may take, MiB: its triangulated mixed complex is estimated
  /// from the regular triangulation of its balls before it is built and counted while it is
  /// (about 0.2 KiB per complex cell, 70 to 90 cells per cell of the regular triangulation,
  /// which has about six per ball: mappleT_F_0's largest joint, 1044 balls, some 100 MiB);
  /// CGAL's skin, a fallback with exact constructions, is estimated at kCgalMemoryFactor times
  /// that and skipped past the bound. A joint past it fails in seconds, naming its nodes and
  /// what to change. [1, 10^7].
  double max_memory_mib = 4096;
  /// Keep the intermediate surfaces in JointSurfaceInfo (skin, cut) for --debug-dir.
  bool keep_stages = false;
  /// Compute JointSurfaceInfo::edge_nodes (points of the true surface on the edges, for
  /// second-order elements). Costs one projection per edge.
  bool edge_nodes = false;
};

/// What happened while building one joint surface (for reports and tests).
struct JointSurfaceInfo {
  int balls = 0;
  /// The shrink factor of the skin (JointOptions::shrink, or raised by max_skin_excess), and
  /// the closed skin's volume over its balls' union (CGAL's mesh against a Monte Carlo estimate).
  double shrink = 0.0;
  double skin_volume_ratio = 0.0;
  int skin_attempts = 0;          ///< skin complexes built (perturbation retries, raised shrinks)
  /// Of those, the ones CGAL's Skin_surface_3 built: each finer skin (subdivision), and layouts
  /// whose double-precision complex was broken by rounding (joints/README.md).
  int cgal_skins = 0;
  int skin_triangles = 0;         ///< triangles of the reference skin mesh
  /// Surfaces built and checked: 1 when the first remeshing route passes; more when the
  /// closed-first route or a finer skin had to be tried (each costs about a whole joint).
  int routes = 0;
  /// Per port (in ModelJoint::ports order): max |rho - r| / r of the skin's section at the port
  /// plane before the collar (0 when the ring lies on the skin).
  std::vector<double> port_deviation;
  int splits = 0, collapses = 0, flips = 0;
  int genus = 0;                  ///< handles of the surface (see SurfaceCheck::genus)
  /// Remeshed vertices of the result moved onto the exact skin (moved by its collar near a
  /// port), and those left on the reference mesh: where the snap did not settle, or all of
  /// them when the snapped surface failed its check and the unsnapped one passed (then
  /// edge_nodes is empty).
  int exact_vertices = 0, inexact_vertices = 0;
  /// With JointOptions::edge_nodes: per face of the result, the points of the true surface on
  /// its edges (0,1) (1,2) (2,0) (model coordinates); NaN where it gives none: the bands
  /// between the port rings and the first rows behind them, edges touching those rows, and
  /// edges too long for the surface's curvature there.
  std::vector<std::array<Eigen::Vector3d, 3>> edge_nodes;
  double seconds_skin = 0.0;      ///< skin complex, its mesh (and CGAL's subdivision)
  double seconds_opening = 0.0;   ///< sections, collars, clipping, strips, size field
  double seconds_remesh = 0.0;
  /// With JointOptions::keep_stages, in model coordinates: the closed skin surface CGAL meshed
  /// (the last one tried), and the surface after the openings were cut, before remeshing (the
  /// last route tried). Filled as far as the build got, also when it throws.
  core::SurfaceMesh skin;
  core::SurfaceMesh cut;
};

/// A joint past a bound on its work (JointOptions::max_balls, max_memory_mib): the message
/// names the joint, its skeleton nodes and the options that help. Never retried.
struct JointWorkLimitError : core::MeshingError {
  using core::MeshingError::MeshingError;
};

/// Checks the bounds on a joint's work (JointOptions::max_balls) before any of it is done.
/// @throws JointWorkLimitError naming the joint, its skeleton nodes and the options that help
void check_joint_work(const skeleton::TreeModel& model, int joint_id, const JointOptions& options);

/// The open surface of one joint and what the volume stage needs to know about it.
struct JointSurface {
  core::SurfaceMesh mesh;  ///< face_tags = the joint id; outward normals
  /// For each entry of ModelJoint::ports, the mesh vertex of ring point k (k = 0..N-1): the
  /// vertices the joint appended for the ring, so no one has to find them by coordinates.
  std::vector<std::vector<int>> port_rings;
  int genus = 0;        ///< handles (see SurfaceCheck::genus)
  double shrink = 0.0;  ///< the skin's shrink factor (the model's, or raised by max_skin_excess)
};

/// Builds the open surface of joint `joint_id`.
///
/// The result is an oriented 2-manifold with one boundary loop per port of the joint; the loop
/// of port p consists of p.ring's points, with exactly the same coordinates, in ring order
/// (counter-clockwise about p.axis), listed in JointSurface::port_rings. Faces are counter-clockwise seen from outside, and
/// `mesh.face_tags` holds `joint_id` for every face. The result is checked with
/// check_joint_surface (and rebuilt by a second, slower route when it fails); when neither
/// route gives a surface that passes (no self-intersections, < 1% of triangles under 20
/// degrees, ring normals within 10 degrees of the tube), the better one is returned and a
/// warning is logged (tag "joints").
///
/// @param[in] model     the tree model (balls of the joint, its ports and their rings)
/// @param[in] joint_id  index into model.joints
/// @param[in] options   see JointOptions
/// @param[out] info     optional figures about the run
/// @throws core::InputError      an option is out of range, the model's skin_shrink is not in
///                               (0, 1) or joint_id does not exist
/// @throws core::MeshingError    the joint cannot be meshed (the message names the joint, its
///                               skeleton nodes and the port)
/// @throws core::ExternalToolError CGAL failed on every perturbation of the balls
JointSurface build_joint_surface(const skeleton::TreeModel& model, int joint_id, const JointOptions& options = {},
                                 JointSurfaceInfo* info = nullptr);

}  // namespace arbormesh::joints
