#pragma once
// The meshing pipeline of `arbormesh mesh`, stage by stage: tree model, joint surfaces, branch
// surfaces, pieces. Each stage is a library call; this file only orders them and times them.

#include <map>
#include <string>
#include <vector>

#include "arbormesh/branches/branch_surface.h"
#include "arbormesh/core/piece.h"
#include "arbormesh/joints/skin_joint.h"
#include "arbormesh/skeleton/tree.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::app {

enum class Parts { all, joints, branches };

struct PipelineOptions {
  skeleton::TreeModelOptions model;
  joints::JointOptions joint;
  branches::BranchOptions branch;
  Parts parts = Parts::all;
  int threads = 0;  ///< 0 = all cores
  /// --debug-dir: per joint, its balls and its surface at each stage (app/joint_debug.h).
  std::string debug_dir;
};

struct StageTimes {
  std::vector<std::pair<std::string, double>> seconds;  ///< in stage order
  void add(const std::string& stage, double s) { seconds.emplace_back(stage, s); }
};

/// The pieces of one tree (joints first, then branches), built in parallel; the result does not
/// depend on the number of threads.
/// @throws core::MeshingError naming the piece and skeleton nodes that failed
std::vector<core::Piece> build_pieces(const skeleton::Tree& tree, const skeleton::TreeModel& model,
                                      const PipelineOptions& options, StageTimes& times);

}  // namespace arbormesh::app
