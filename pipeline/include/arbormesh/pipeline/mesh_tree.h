#pragma once
/// @file mesh_tree.h
/// The whole pipeline of DESIGN.md as one library call: a skeleton in, typed results and a
/// report out. The command line, the Python package, the benchmarks and the tests all call
/// mesh_tree (or its named steps below) instead of ordering the stages themselves.
///
///   regularize -> tree model (ports, balls) -> collisions -> joint and branch surfaces
///   -> [whole surface] -> [tetrahedra, stitching, conformity check, quality]
///   -> [fibre of every element] -> [second order] -> materials
///
/// Every step is deterministic: the same tree and options give the same result on any number
/// of threads.

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arbormesh/branches/branch_surface.h"
#include "arbormesh/core/piece.h"
#include "arbormesh/joints/skin_joint.h"
#include "arbormesh/quadpatch/joint_quads.h"
#include "arbormesh/quadpatch/tree_quads.h"
#include "arbormesh/skeleton/collisions.h"
#include "arbormesh/skeleton/regularize.h"
#include "arbormesh/skeleton/tree.h"
#include "arbormesh/skeleton/tree_model.h"
#include "arbormesh/volume/assemble.h"
#include "arbormesh/volume/fibre_field.h"
#include "arbormesh/volume/materials.h"
#include "arbormesh/volume/piece_info.h"
#include "arbormesh/volume/quality.h"
#include "arbormesh/volume/second_order.h"
#include "arbormesh/volume/writers.h"

namespace arbormesh::pipeline {

/// Which pieces to build: all of them (a closed tree), or only the joints or only the branches
/// (open at their ports; surfaces only).
enum class Parts { all, joints, branches };

/// Every option of the pipeline, each owned once. The skin's shrink factor in particular is
/// model.skin_shrink: ball placement and the skin both use it.
struct MeshTreeOptions {
  bool regularize = true;                       ///< run skeleton::regularize_tree first
  skeleton::RegularizeOptions regularization;
  skeleton::TreeModelOptions model;             ///< sizing, ball placement, the shrink factor
  skeleton::CollisionPolicy on_collision = skeleton::CollisionPolicy::prune;
  joints::JointOptions joint;                   ///< edge_nodes is set from `order`
  branches::BranchOptions branch;               ///< edge_nodes is set from `order`
  Parts parts = Parts::all;
  bool build_surface = false;  ///< assemble the whole closed surface (or the chosen parts)
  bool build_volume = true;    ///< tetrahedralize, stitch and check (Parts::all only)
  /// Also build the all-quad surface (quadpatch; MeshTreeResult::quads) of the chosen parts:
  /// the joints' quad patches (open at their rings with Parts::joints) and the quad tubes. The
  /// model must have even ring counts (model.segment_multiple >= 2).
  bool quads = false;
  quadpatch::JointQuadOptions joint_quads;
  quadpatch::TubeQuadOptions tube_quads;
  volume::VolumeOptions volume;                 ///< threads is set from `threads`
  int order = 1;                                ///< 1: 4-node tetrahedra; 2: 10-node
  /// Material rules (volume::read_material_rules); null: the default green wood everywhere.
  std::shared_ptr<const volume::MaterialRules> materials;
  int threads = 0;        ///< worker threads of every stage; 0 = all cores
  /// Per joint its balls and its surface at each stage, and every piece that failed to
  /// tetrahedralize, are written here (empty: nowhere).
  std::string debug_dir;
};

/// Seconds of one stage, in the order the stages ran.
struct StageTime {
  std::string stage;
  double seconds = 0.0;
  /// The process's peak resident memory at the end of the stage, MiB (the high-water mark
  /// since the process started, so never below the previous stage's: a stage that raised it
  /// is one that needed more; TetGen and Gmsh run in processes of their own and are not in it).
  double peak_memory_mib = 0.0;
};

/// What the pipeline did, as typed figures (serialized by report_json).
struct MeshReport {
  std::string unit;                          ///< length unit of the mesh ("" = undeclared)
  skeleton::TreeStats input;                 ///< the tree as given
  std::vector<std::string> input_warnings;   ///< the reader's warnings about this tree
  std::vector<std::string> regularization;   ///< what regularization changed, one line each
  std::size_t regularized_nodes = 0;
  std::vector<std::string> collisions;       ///< branches pruned for collisions, one line each
  struct Pieces {
    std::size_t joints = 0, branches = 0, ports = 0, surface_triangles = 0;
    int handles = 0;  ///< the whole surface's genus: the sum of its joints'
    std::vector<std::string> joints_with_handles;
    std::vector<std::string> joints_with_raised_shrink;  ///< their skins would have bulged
  } pieces;
  struct Surface {
    std::size_t vertices = 0, triangles = 0;
    bool closed = false;  ///< Parts::all: the closed tree; the volume figures below are set
    double enclosed_volume = 0.0, skeleton_union_volume = 0.0, volume_ratio = 0.0;
  };
  std::optional<Surface> surface;
  struct Volume {
    std::size_t nodes = 0, tetrahedra = 0, boundary_faces = 0;
    double volume = 0.0;
    std::vector<std::string> pieces_meshed_after_a_failure;
    volume::QualityReport quality;
    std::vector<std::string> piece_names;  ///< index = tet tag, for quality.tets_per_tag
  };
  std::optional<Volume> volume;
  std::optional<volume::SecondOrderReport> second_order;  ///< with order 2
  /// The all-quad surface (MeshTreeOptions::quads).
  struct Quads {
    std::size_t vertices = 0, quads = 0, components = 0, boundary_loops = 0;
    bool closed = false;  ///< a closed, oriented 2-manifold
    long genus = 0;
    std::map<int, std::size_t> irregular_by_valence;  ///< interior vertices of valence != 4
    double min_scaled_jacobian = 0.0;
    double scaled_jacobian_p1 = 0.0, scaled_jacobian_p5 = 0.0, scaled_jacobian_p50 = 0.0;
    std::size_t below_0_3 = 0, inverted = 0;
    /// Parts::all: the quads' enclosed volume and the triangle surface's.
    double enclosed_volume = 0.0, triangle_volume = 0.0;
    struct Joint {
      std::string name;
      int patches = 0, six_sided = 0, two_fives = 0;
      std::string layout;
      std::map<int, std::size_t> singularities_by_valence;
      double min_scaled_jacobian = 0.0, seconds = 0.0;
    };
    std::vector<Joint> joints;
    /// The quad stage's parts: joint patches, tubes, the checks and figures above.
    double seconds_joints = 0.0, seconds_tubes = 0.0, seconds_check = 0.0;
  };
  std::optional<Quads> quads;
  /// With a volume: per part kind, the share of the volume whose element fibre is within 15
  /// and 30 degrees of the nearest segment of the (regularized) skeleton.
  std::optional<volume::FibreAgreement> fibre;
  struct MaterialUse {
    std::string name;
    std::size_t pieces = 0;
    double E_L = 0.0, density = 0.0;
  };
  std::vector<MaterialUse> materials;
  int order = 1;
  std::vector<StageTime> seconds;
};

/// The model of a tree ready for its pieces: regularized, decomposed, collisions resolved.
struct PreparedTree {
  skeleton::Tree tree;  ///< regularized (node ids of the model refer to it)
  skeleton::TreeModel model;
  skeleton::RegularizeReport regularization;
  skeleton::CollisionReport collisions;
};

/// Everything mesh_tree made. Shared pointers so that several outputs (and the Python
/// package) can hold the results without copies.
struct MeshTreeResult {
  skeleton::Tree tree;          ///< the tree meshed (regularized)
  skeleton::TreeModel model;
  std::vector<core::Piece> pieces;  ///< joints first, then branches; index = tet tag
  std::shared_ptr<const std::vector<volume::PieceInfo>> piece_info;
  std::shared_ptr<const volume::AssembledSurface> surface;  ///< with build_surface
  std::shared_ptr<const volume::VolumeOutput> volume;       ///< with build_volume
  std::shared_ptr<const quadpatch::TreeQuads> quads;        ///< with MeshTreeOptions::quads
  MeshReport report;
};

/// Step 1: regularization, the tree model and collisions.
/// @throws core::InputError for options out of range or a tree that cannot be decomposed;
///         core::MeshingError for a collision with CollisionPolicy::fail
PreparedTree prepare_tree(const skeleton::Tree& tree, const MeshTreeOptions& options,
                          std::vector<StageTime>* times = nullptr);

/// Step 2: the pieces of one tree (joints first, then branches), built in parallel.
/// @throws the first failing piece's own error (its class kept: an input error stays one),
///         with the piece and its skeleton nodes named
std::vector<core::Piece> build_pieces(const skeleton::TreeModel& model, const MeshTreeOptions& options,
                                      std::vector<StageTime>* times = nullptr);

/// Every step: meshes one tree.
/// @throws core::InputError (bad options; an input error raised inside a stage),
///         core::MeshingError naming the piece and skeleton nodes, core::ExternalToolError
MeshTreeResult mesh_tree(const skeleton::Tree& tree, const MeshTreeOptions& options);

/// The report as JSON text (the `trees[k]` object of `arbormesh mesh --report`).
std::string report_json(const MeshReport& report, int indent = -1);

/// Writes the outputs of one or more results, all or nothing: every file is written to a
/// temporary first and renamed only when all have been written (core::AtomicFileSet).
/// Output format by extension (.msh .vtu .inp: volume; .obj .ply .stl .off: surface; .png: the
/// shaded front and side views, render_preview in render.h); beside the first volume output of
/// each result, its parts sidecar (`NAME.parts.json`).
struct Output {
  const MeshTreeResult* result = nullptr;
  std::string path;
};
/// What made the outputs, recorded in every parts sidecar so that the mesh can be made again.
struct Provenance {
  std::string version;             ///< the arbormesh version ("" = not recorded)
  std::string configuration_json;  ///< the effective options, one JSON object ("" = not recorded)
};
/// @throws core::InputError for an output the result cannot give (a volume file without a
///         volume mesh, an unknown extension); core::OutputError for a file that cannot be written
void write_outputs(const std::vector<Output>& outputs, const volume::ExportOptions& options,
                   const Provenance& provenance = {});

/// True for .png (write_outputs draws the result: render_preview).
bool is_preview_format(const std::string& path);

/// `mesh.msh` -> `mesh.parts.json` (same folder, extension replaced).
std::string sidecar_path(const std::string& mesh_path);

}  // namespace arbormesh::pipeline
