#pragma once
/// @file joint_debug.h
/// --debug-dir output of the joint stage: what a user needs to see why a joint looks (or
/// fails) the way it does.

#include <string>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/joints/skin_joint.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::pipeline {

/// Writes, for joint `joint_id`, into `dir` (files named joint_<id>.*):
/// - balls.csv: every ball (active ones first, one per port, then the dormant ones) with its
///   centre, radius, kind, branch and port, 17 significant digits;
/// - balls.off: the balls as spheres (one icosphere of 162 vertices each);
/// - skin.off: the closed skin surface CGAL meshed, before cutting and remeshing;
/// - cut.off: the skin with its openings cut, before remeshing;
/// - surface.off: the final joint surface (when `surface` is given).
/// The stage meshes come from `info` (JointOptions::keep_stages); empty ones are skipped.
/// @throws core::InputError when a file cannot be written
void write_joint_debug(const std::string& dir, const skeleton::TreeModel& model, int joint_id,
                       const joints::JointSurfaceInfo& info, const core::SurfaceMesh* surface);

}  // namespace arbormesh::pipeline
