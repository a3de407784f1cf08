// splatrig/rig/body_regions.h — body regions (torso, head, limbs) of a bone set and where they
// meet.
//
// Contact-aware binding (contact_binding.h) decides between body parts, not bones: a Gaussian on
// the torso's flank under a hanging arm is nearer to the upper arm's bone than to the spine, but
// it lies on the torso's surface. Parts:
//   torso     bones carried by the pelvis 33, the spine chain 35..37 or the clavicles 39, 40
//             (spine, hips, shoulders)
//   head      bones carried by the neck 34, the head 38 or the face points 0..10 (the tree
//             set's neck -> nose bone, the humanoid neck -> head -> nose)
//   left_arm  bones carried by 11, 13, 15 (upper arm, forearm, hand); right_arm by 12, 14, 16
//   left_leg  bones carried by 23, 25, 27 (thigh, shin, foot); right_leg by 24, 26, 28
// Limbs and the head meet the torso at one joint each (attachment_joint()); two limbs never
// share a joint, so wherever they touch it is a contact, not a joint.
#pragma once

#include <cstdint>

#include "splatrig/rig/skeleton.h"

namespace splatrig::rig {

enum class BodyRegion : std::uint8_t {
  kTorso = 0,
  kHead = 1,
  kLeftArm = 2,
  kRightArm = 3,
  kLeftLeg = 4,
  kRightLeg = 5,
};
inline constexpr int kBodyRegionCount = 6;

// "torso", "head", "left_arm", "right_arm", "left_leg", "right_leg"; "?" out of range.
const char* body_region_name(BodyRegion part);
// The part a rig joint 0..40 belongs to (the neck, head and face points: head; the pelvis, spine
// chain and clavicles: torso). Torso for ids out of range.
BodyRegion body_region_of_joint(int joint);
// The part of a bone of any bone set: the part of its carrier (bone_carrier).
BodyRegion body_region_of_bone(const JointPair& bone);
// Where a limb or the head joins the torso: 11, 12, 23, 24, and the neck 34 for the head; -1 for
// the torso itself.
int attachment_joint(BodyRegion part);
// Parts whose Gaussians can lie on each other without a joint between them explaining it: any
// two of torso, arms and legs. The head takes no part in contact decisions (it meets the torso at
// the neck, and a hand on the face is not a rest pose).
bool are_rivals(BodyRegion a, BodyRegion b);

// A bit per part, for per-Gaussian part masks.
constexpr std::uint8_t region_bit(BodyRegion part) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(part));
}

}  // namespace splatrig::rig
