// splatrig/handoff/gltf_avatar.h — a rigged avatar as one glTF 2.0 file (.glb, .gltf): its splats
// (KHR_gaussian_splatting, io/gltf_splats.h), a skin over the rig's joints, and its motions as
// glTF animations, for engines and viewers.
//
// Nodes: 0 the splats (mesh 0, skin 0); then the rig's 41 joints in tree order (the pelvis
// first, parents before children), each named with its VRM humanoid bone name where it has one
// ("hips", "spine", "leftUpperArm", ...) and its own name otherwise ("left_eye_inner"); then
// "splatrig_rest", a joint that never moves (the Gaussians the rig leaves unbound). The scene's
// roots are the splat node, the pelvis and the rest joint. A joint's rest transform is a pure
// translation from its parent (the rig's rest rotations are the identity), so its inverse bind
// matrix translates by minus its rest position. The splat primitive carries JOINTS_0 (unsigned
// short, indices into the skin's joints) and WEIGHTS_0 (float, summing to 1): the rig's smooth
// weights (4 influences, each bone given to the joint that carries it), or its hard binding.
//
// Each motion is one animation named after it: per frame (at its own time, LINEAR), a rotation
// channel for every joint whose local rotation ever differs from the rest, and a translation
// channel on the pelvis (its rest position plus the frame's root translation). Sampled by a glTF
// player, the skinning matrices are exactly the rig's bone transforms at those frames.
#pragma once

#include <cstdio>
#include <span>
#include <string>

#include "splatrig/core/status.h"
#include "splatrig/rig/motion.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::handoff {

struct NamedMotion {
  std::string name;  // the animation's name (e.g. the motion file's stem)
  rig::Motion motion;
};

// The skin joints' node names, by rig joint id (vrm_bone_name, else joint_name).
std::string gltf_joint_name(int joint);

// Writes the avatar (rig.avatar, rig.skeleton, rig.weights or else rig.binding) and the motions.
// usage_error for a rig whose parts disagree in size or a motion whose frame cannot be posed
// (naming the motion and frame); kWriteFailed when writing fails.
Status write_gltf_avatar(const rig::RigData& rig, std::span<const NamedMotion> motions,
                         std::FILE* out, bool binary);

}  // namespace splatrig::handoff
