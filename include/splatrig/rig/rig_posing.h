// splatrig/rig/rig_posing.h — a whole rig at once: an avatar bound to a skeleton, attachments and
// smooth weights added, the avatar posed. What the CLI's bind, rig, pose and animate do with a
// RigData, for library users.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/alignment.h"
#include "splatrig/rig/attachment.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skeleton.h"
#include "splatrig/rig/skinning.h"

namespace splatrig::rig {

// Puts the rig's attachments in place after its binding: `detected` props (from contact-aware
// binding, may be empty) give way where the user's attachments select the same Gaussians; the
// user's are applied (apply_attachments: errors when one selects nothing or two overlap);
// rig.attachments lists both, detected first.
Status add_attachments(RigData& rig, std::vector<Attachment> detected,
                       std::vector<Attachment> user);

struct AvatarBindOptions {
  BoneSet bone_set = BoneSet::kHumanoid;
  bool align = true;  // fit the avatar to the skeleton (align_avatar); false: already in its frame
  bool contact_aware = true;     // bind_contact_aware; false: the nearest bone
  float max_distance_m = 0.25f;  // farther past every bone's thickness stays unbound
  std::vector<Attachment> attachments;  // the user's (attachment.h)
  bool smooth_weights = true;           // add_smooth_weights
  int thread_count = 0;                 // <= 0: all cores; results do not depend on it
};

struct BoundRig {
  RigData rig;
  std::optional<Alignment> alignment;   // when aligned
  std::optional<ContactBinding> contact;  // when contact-aware: its figures and detected props
};

// What `splatrig bind` does: aligns the avatar to the skeleton (rig.alignment maps the avatar's
// file frame to the rig frame), binds every Gaussian to a bone, adds attachments and smooth
// weights. Errors: align_avatar's, bind_contact_aware's, add_attachments', smooth_weights'.
Result<BoundRig> bind_avatar(GaussianCloud avatar, Skeleton skeleton, const AvatarBindOptions& options);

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
