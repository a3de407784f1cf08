#include "splatrig/rig/rig_posing.h"

#include <cstdint>
#include <utility>
#include <vector>

#include "splatrig/core/transform.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::rig {

Status add_attachments(RigData& rig, std::vector<Attachment> detected,
                       std::vector<Attachment> user) {
  if (!user.empty())
    if (Status s = apply_attachments(user, rig.avatar, rig.binding, rig.ruled_out); !s) return s;
  // A detected prop keeps what the user did not select (the user's attachments came last).
  std::vector<std::uint8_t> taken(rig.avatar.size(), 0);
  for (const Attachment& u : user)
    for (const std::uint32_t i : selected_gaussians(u, rig.avatar)) taken[i] = 1;
  std::vector<Attachment> kept;
  for (Attachment& d : detected) {
    std::erase_if(d.indices, [&](std::uint32_t i) { return taken[i] != 0; });
    d.gaussians = d.indices.size();
    if (!d.indices.empty()) kept.push_back(std::move(d));
  }
  rig.attachments = std::move(kept);
  for (Attachment& u : user) rig.attachments.push_back(std::move(u));
  return Status::ok();
}

Result<BoundRig> bind_avatar(GaussianCloud avatar, Skeleton skeleton,
                             const AvatarBindOptions& options) {
  BoundRig out;
  RigData& r = out.rig;
  r.avatar = std::move(avatar);
  r.skeleton = std::move(skeleton);
  if (options.align) {
    Result<Alignment> al = align_avatar(r.avatar, r.skeleton);
    if (!al) return al.status();
    r.alignment = al->fit.transform;
    if (Status s = apply_similarity(r.avatar, r.alignment, options.thread_count); !s) return s;
    out.alignment = std::move(*al);
  }
  ContactBindOptions co;
  co.contact_aware = options.contact_aware;
  co.max_distance_m = options.max_distance_m;
  co.thread_count = options.thread_count;
  Result<ContactBinding> cb = bind_contact_aware(r.avatar, r.skeleton, options.bone_set, co);
  if (!cb) return cb.status();
  r.binding = std::move(cb->binding);
  r.ruled_out = std::move(cb->ruled_out);
  if (options.contact_aware) out.contact = std::move(*cb);
  if (Status s = add_attachments(r, out.contact ? out.contact->props : std::vector<Attachment>{},
                                 options.attachments);
      !s)
    return s;
  if (options.smooth_weights)
    if (Status s = add_smooth_weights(r, options.thread_count); !s) return s;
  return out;
}

Status add_smooth_weights(RigData& rig, int thread_count) {
  SmoothWeightOptions o;
  o.thread_count = thread_count;
  Result<SkinWeights> w =
      smooth_weights(rig.avatar.pos, rig.binding, rig.skeleton, o, rig.ruled_out);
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
