#pragma once
/// @file joint_skin.h
/// The closed skin of one joint and the projection onto the exact skin, for stages that build
/// their own surface on it (quadpatch's joint patches). The same skin build_joint_surface starts
/// from: the joint's active and dormant balls at the model's shrink (raised by max_skin_excess
/// where the skin bulges), with the collars that bend it onto each port circle.

#include <Eigen/Core>
#include <memory>

#include "arbormesh/core/surface_mesh.h"
#include "arbormesh/joints/skin_joint.h"
#include "arbormesh/skeleton/tree_model.h"

namespace arbormesh::joints {

class JointSkin {
 public:
  /// Builds the skin of joint `joint_id`. Uses JointOptions::max_skin_excess, max_shrink,
  /// subdivisions, collar_length, max_port_deviation and max_memory_mib.
  /// @throws core::InputError joint_id out of range; core::MeshingError a port circle far off
  ///         the skin (see JointOptions::max_port_deviation); core::ExternalToolError
  JointSkin(const skeleton::TreeModel& model, int joint_id, const JointOptions& options = {});
  ~JointSkin();
  JointSkin(const JointSkin&) = delete;
  JointSkin& operator=(const JointSkin&) = delete;

  /// The closed reference mesh of the skin, model coordinates, outward oriented; its vertices
  /// lie on the skin, its chords up to a fraction of a ball radius inside it.
  const core::SurfaceMesh& mesh() const;
  /// The shrink factor of the skin (the model's, or raised).
  double shrink() const;

  struct Hit {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< model coordinates
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, outward
    int hint = -1;       ///< reference face near the point, for the next projection nearby
    bool exact = false;  ///< on the exact (collared) skin; else on the reference mesh
  };
  /// The point of the exact skin (collared near the ports) near x: the closest point of the
  /// reference mesh, then Newton steps onto the skin (see JointSurface's vertices).
  Hit project(const Eigen::Vector3d& x, int hint = -1) const;
  /// How far x is off the exact (collared) skin, to first order: |q(x)| / |grad q(x)| for the
  /// quadric q of the mixed cell holding x (pulled back through the collar of its zone), model
  /// units; infinity when no cell holds it. For checks: 0 to rounding on the skin.
  double off_skin(const Eigen::Vector3d& x) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arbormesh::joints
