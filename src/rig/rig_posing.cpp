#include "splatrig/rig/rig_posing.h"

#include <utility>
#include <vector>

#include "splatrig/rig/skin_weights.h"

namespace splatrig::rig {

Status add_smooth_weights(RigData& rig, int thread_count) {
  SmoothWeightOptions o;
  o.thread_count = thread_count;
  Result<SkinWeights> w = smooth_weights(rig.avatar.pos, rig.binding, rig.skeleton, o, rig.ruled_out);
  if (!w) return w.status();
  rig.weights = std::move(*w);
  return Status::ok();
}

Status pose_avatar(const RigData& rig, const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                   const Pose& pose, Skinning mode, int thread_count, GaussianCloud& posed) {
  posed = rig.avatar;
  if (mode == Skinning::kHard || !rig.weights)
    return apply_pose(posed, rig.binding, rest, pose, thread_count);
  const PosedSkeleton skeleton = forward_kinematics(rest, pose);
  const std::vector<RigidTransform> xf = bone_transforms(skeleton, rig.binding.bone_set);
  return apply_skinning(posed, *rig.weights, xf, mode, thread_count);
}

Status pose_avatar(const RigData& rig, const Pose& pose, Skinning mode, int thread_count,
                   GaussianCloud& posed) {
  return pose_avatar(rig, rig_joint_positions(rig.skeleton), pose, mode, thread_count, posed);
}

}  // namespace splatrig::rig
