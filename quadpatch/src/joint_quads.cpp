#include "arbormesh/quadpatch/joint_quads.h"

#include "arbormesh/core/error.h"

namespace arbormesh::quadpatch {

JointQuads build_joint_quads(const skeleton::TreeModel& model, int joint_id, const JointQuadOptions&) {
  if (joint_id < 0 || static_cast<std::size_t>(joint_id) >= model.joints.size())
    throw core::InputError("joint " + std::to_string(joint_id) + " does not exist");
  throw core::MeshingError("joint_" + std::to_string(joint_id) + ": the joint quad stage is not implemented yet");
}

std::vector<std::string> write_joint_quad_debug(const JointQuads&, int, const std::string&) { return {}; }

}  // namespace arbormesh::quadpatch
