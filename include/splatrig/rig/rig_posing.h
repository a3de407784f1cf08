// splatrig/rig/rig_posing.h — a whole rig at once: its smooth weights added, its avatar posed.
// What the CLI's bind, rig, pose and animate do with a RigData, for library users.
#pragma once

#include <Eigen/Core>
#include <array>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skeleton.h"
#include "splatrig/rig/skinning.h"

namespace splatrig::rig {

// Computes rig.weights (smooth_weights() with default options) from the rig's binding,
// skeleton and the parts contact-aware binding ruled out (rig.ruled_out, may be empty).
// thread_count <= 0: all cores; the weights do not depend on it. The smooth_weights() errors.
Status add_smooth_weights(RigData& rig, int thread_count = 0);

// Poses a copy of the rest avatar into `posed` (resized and overwritten): kHard through the
// binding (apply_pose), kLinear / kDualQuaternion through the rig's weights (apply_skinning).
// A rig without weights is posed hard in every mode. rest: the rest joint positions
// (rig_joint_positions(rig.skeleton); given so that a motion's frames compute them once).
Status pose_avatar(const RigData& rig, const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                   const Pose& pose, Skinning mode, int thread_count, GaussianCloud& posed);
// The same with the rest positions of rig.skeleton.
Status pose_avatar(const RigData& rig, const Pose& pose, Skinning mode, int thread_count,
                   GaussianCloud& posed);

}  // namespace splatrig::rig
