// splatrig/handoff/gltf_avatar.h — a rigged avatar as one glTF 2.0 file (.glb, .gltf): its splats
// (KHR_gaussian_splatting, io/gltf_splats.h), skinned over the rig's joints or split into rigid
// parts (or both), and its motions as glTF animations, for engines and viewers.
//
// Joints: the rig's 41 joints as nodes in tree order (the pelvis first, parents before
// children), each named with its VRM humanoid bone name where it has one ("hips", "spine",
// "leftUpperArm", ...) and its own name otherwise ("left_eye_inner"), under the root
// "splatrig_rest", a joint that never moves (the Gaussians the rig leaves unbound; the skin's
// common root). A joint's rest transform is a pure translation from its parent (the rig's rest
// rotations are the identity).
//
// Modes:
//   skin   the joints, then the node "splats" holding all the splats with skin 0: inverse bind
//          matrices translate by minus each joint's rest position; JOINTS_0 (unsigned short,
//          indices into the skin's joints) and WEIGHTS_0 (float, summing to 1) are the rig's
//          smooth weights (4 influences, each bone given to the joint that carries it). Needs
//          smooth weights. Scene roots: the splat node and the rest joint.
//   parts  the joints, each holding as its mesh the Gaussians whose bound bone (the hard binding)
//          it carries, in its own frame (its rest position subtracted); the unbound on the rest
//          joint. Any KHR_gaussian_splatting loader animates these through node transforms: the
//          look of `--skinning hard`.
//   both   skin, plus the parts on their own joint copy (names prefixed "parts_") whose root,
//          "splatrig_parts", is hidden with KHR_node_visibility {"visible": false}: users show
//          it (and hide "splats") where a loader cannot skin splats.
//
// Each motion is one animation named after it: per frame (at its own time, or resampled at
// ExportOptions::fps), LINEAR, a rotation channel for every joint whose local rotation ever
// differs from the rest, and a translation channel on the pelvis (its rest position plus the
// frame's root translation); in both, each sampler drives the same joint in both trees. Sampled
// by a glTF player, the skinning matrices (and the parts' node transforms) are exactly the rig's
// bone transforms at those frames.
#pragma once

#include <cstdio>
#include <span>
#include <string>
#include <string_view>

#include "splatrig/core/status.h"
#include "splatrig/motion/motion.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::handoff {

struct NamedMotion {
  std::string name;  // the animation's name (e.g. the motion file's stem)
  motion::Motion motion;
};

// The skin joints' node names, by rig joint id (vrm_bone_name, else joint_name).
std::string gltf_joint_name(int joint);

enum class ExportMode { kSkin, kParts, kBoth };
const char* export_mode_name(ExportMode mode);                // "skin", "parts", "both"
Result<ExportMode> parse_export_mode(std::string_view name);  // usage_error otherwise

struct ExportOptions {
  ExportMode mode = ExportMode::kSkin;
  double fps = 0;  // > 0: motions resampled at this rate (motion::resample_motion); 0: own frames
};

// Writes the avatar (rig.avatar, rig.skeleton, rig.binding, rig.weights) and the motions from
// the stream's current position. usage_error for a rig whose parts disagree in size, skin or
// both for a rig without smooth weights (naming --mode parts), an fps outside [0, 1000], a
// motion whose frame cannot be posed or whose times do not rise (naming the motion and frame);
// kWriteFailed when writing fails.
Status write_gltf_avatar(const rig::RigData& rig, std::span<const NamedMotion> motions,
                         const ExportOptions& options, std::FILE* out, bool binary);

}  // namespace splatrig::handoff
