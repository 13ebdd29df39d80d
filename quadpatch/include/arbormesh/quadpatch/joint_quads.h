#pragma once
/// @file joint_quads.h
/// The quad patches of one joint (paper §5): tip points on the closed skin, their geodesic
/// Voronoi decomposition and its dual (the intrinsic Delaunay graph of the tips), geodesic
/// paths between connected tips trimmed at the port rings into 6-sided patches, each patch
/// split into quad regions around one valence-6 singularity (or two valence-5 ones when it is
/// skewed) and gridded, every vertex on the exact skin. The result is open exactly at the
/// joint's port rings, so that part 2 (tube_quads.h, tree_quads.h) welds the tubes to it node
/// for node.
///
/// Ring counts: every ring of the joint must have an even number of points
/// (skeleton::TreeModelOptions::segment_multiple = 2 or 4): the joint's patches together have
/// an even boundary only then. build_joint_quads throws core::InputError otherwise.

#include <array>
#include <map>
#include <string>
#include <vector>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/quadpatch/quad_mesh.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::quadpatch {

/// Options of build_joint_quads. Lengths are relative to the joint's longest ring edge h (the
/// triangle joint's bulk edge length at its default JointOptions::max_edge_ratio = 1).
struct JointQuadOptions {
  /// Target edge length along the geodesic paths and the patches' spokes, x h. The counts are
  /// then made to agree between patches (integer constraints), so edges end up within about a
  /// factor 2 of this. [0.25, 4].
  double edge_ratio = 1.0;
  /// Skew of a 6-sided patch above which it is split around two valence-5 singularities instead
  /// of one valence-6 (when that layout is less skewed): the skew is 1 - (smallest / largest)
  /// of the six side splits of the valence-6 layout (the spoke lengths; 0 for a regular
  /// hexagon; the layout does not exist when one ring arc is longer than the other two
  /// together, or one path longer than the other two). [0, 1].
  double max_skew = 0.6;
  /// Relaxation rounds over the whole joint's quads (each vertex but the rings moved to the
  /// mean of its neighbours, then projected onto the exact skin). [0, 200].
  int relax_iterations = 30;
  /// The skin (joints::JointSkin): CGAL subdivision steps of the reference mesh the Voronoi
  /// decomposition and the projection use. 1 by default: on the unsubdivided mesh (chords up to
  /// a fifth of a ball radius inside the skin) the Newton steps onto the exact skin miss from
  /// some points (ring points among them). [0, 3].
  int skin_subdivisions = 1;
  /// Keep the layout stages (Voronoi regions, Delaunay graph, paths, patches) in
  /// JointQuads::stages, for write_joint_quad_debug.
  bool keep_stages = false;
};

/// What happened while building one joint's quads (for reports and tests).
struct JointQuadInfo {
  int tips = 0;        ///< tip points (one per port, the active balls)
  int patches = 0;     ///< patches of the layout (6-sided; and 4-sided in the special case)
  int six_sided = 0;   ///< of those, split around one valence-6 singularity
  int two_fives = 0;   ///< of those, split around two valence-5 singularities (skewed)
  int delaunay_edges = 0;  ///< edges of the tips' Delaunay graph (= geodesic paths)
  /// Where the Delaunay graph came from: "voronoi" (the geodesic Voronoi regions' adjacency),
  /// or "hull" (the convex hull of the tips' directions from the joint centre, where the
  /// discrete Voronoi dual was not a triangulation of the sphere).
  std::string layout;
  /// Interior singular vertices of the joint's quads by valence (ring vertices not counted).
  std::map<int, std::size_t> singularities_by_valence;
  std::size_t quads = 0;
  double min_scaled_jacobian = 1.0;
  std::size_t below_0_3 = 0;  ///< quads with scaled Jacobian < 0.3
  /// Largest distance of a vertex to the exact skin (joints::JointSkin::off_skin), x the
  /// smallest port radius of the joint.
  double max_skin_distance_rel = 0.0;
  double seconds_skin = 0.0;    ///< the closed skin and its projector (joints::JointSkin)
  double seconds_layout = 0.0;  ///< Voronoi, Delaunay, paths, counts
  double seconds_grid = 0.0;    ///< gridding, relaxation, projection
  double seconds = 0.0;         ///< all of build_joint_quads
};

/// The layout stages of one joint (with JointQuadOptions::keep_stages), model coordinates.
struct JointQuadStages {
  core::SurfaceMesh skin;               ///< the closed skin mesh the decomposition ran on
  std::vector<int> voronoi_label;       ///< per skin vertex, the tip whose region it is in
  std::vector<Eigen::Vector3d> tips;    ///< tip points on the skin
  std::vector<std::array<int, 2>> delaunay_edges;      ///< pairs of tips
  std::vector<std::array<int, 3>> delaunay_triangles;  ///< triples of tips, one per patch
  std::vector<std::vector<Eigen::Vector3d>> paths;     ///< per Delaunay edge, tip to tip
  std::vector<std::vector<Eigen::Vector3d>> trimmed_paths;  ///< ring vertex to ring vertex
  /// Per patch, its boundary polygon (ring arcs and trimmed paths, resampled at the counts).
  std::vector<std::vector<Eigen::Vector3d>> patch_boundaries;
  std::vector<int> quad_patch;          ///< per quad of JointQuads::mesh, its patch
};

/// The quads of one joint.
struct JointQuads {
  /// Quads counter-clockwise seen from outside, face_tags = the joint id. An oriented
  /// 2-manifold with one boundary loop per port: the loop of port p consists of p.ring's
  /// points, the exact same coordinates, in ring order.
  QuadMesh mesh;
  /// For each entry of ModelJoint::ports, the mesh vertex of ring point k (k = 0..N-1).
  std::vector<std::vector<int>> port_rings;
  /// The layout's singular vertices (patch centres: valence 6, or 5 in pairs), ascending.
  std::vector<int> centres;
  JointQuadInfo info;
  JointQuadStages stages;  ///< filled with JointQuadOptions::keep_stages
};

/// Builds the quad patches of joint `joint_id`.
///
/// @param[in] model     the tree model (balls, ports and rings of the joint; even ring counts)
/// @param[in] joint_id  index into model.joints
/// @param[in] options   see JointQuadOptions
/// @throws core::InputError    an option out of range, joint_id out of range, an odd ring count
/// @throws core::MeshingError  no quad layout found for the joint, or quads that would fail
///                             their check (an inverted quad, scaled Jacobian <= 0.1 or under
///                             0.3 on more than 1%, a vertex off the exact skin); the message
///                             names the joint, its skeleton nodes and the reason (a handle, the
///                             patches' edge counts, the check's figures)
JointQuads build_joint_quads(const skeleton::TreeModel& model, int joint_id, const JointQuadOptions& options = {});

/// Writes the layout stages of `quads` (built with keep_stages) into `directory` as files
/// ParaView opens: joint_<id>_voronoi.vtk (the skin with a point field "region"),
/// joint_<id>_delaunay.vtk (tips and Delaunay edges as lines), joint_<id>_paths.vtk (geodesic
/// and trimmed paths as polylines), joint_<id>_patches.vtk (the quads with a cell field
/// "patch"). Returns the paths written.
/// @throws core::Error when a file cannot be written
std::vector<std::string> write_joint_quad_debug(const JointQuads& quads, int joint_id, const std::string& directory);

}  // namespace arbormesh::quadpatch
