// Body parts of the joint tree and of the bone sets.
#include "splatrig/rig/body_regions.h"

#include "splatrig/core/landmark_ids.h"

namespace splatrig::rig {

const char* body_region_name(BodyRegion part) {
  static constexpr const char* kNames[kBodyRegionCount] = {"torso",     "head",     "left_arm",
                                                           "right_arm", "left_leg", "right_leg"};
  const auto i = static_cast<unsigned>(part);
  return i < kBodyRegionCount ? kNames[i] : "?";
}

BodyRegion body_region_of_joint(int joint) {
  if (joint < 0 || joint >= kRigJointCount) return BodyRegion::kTorso;
  const JointTree& tree = joint_tree();
  for (int j = joint; j >= 0; j = tree.parent[static_cast<std::size_t>(j)]) {
    switch (j) {
      case kNeck:  // the neck, the head and the face
        return BodyRegion::kHead;
      case landmark::kLeftShoulder:
        return BodyRegion::kLeftArm;
      case landmark::kRightShoulder:
        return BodyRegion::kRightArm;
      case landmark::kLeftHip:
        return BodyRegion::kLeftLeg;
      case landmark::kRightHip:
        return BodyRegion::kRightLeg;
      default:
        break;
    }
  }
  return BodyRegion::kTorso;
}

BodyRegion body_region_of_bone(const JointPair& bone) {
  return body_region_of_joint(bone_carrier(bone));
}

int attachment_joint(BodyRegion part) {
  switch (part) {
    case BodyRegion::kHead:
      return kNeck;
    case BodyRegion::kLeftArm:
      return landmark::kLeftShoulder;
    case BodyRegion::kRightArm:
      return landmark::kRightShoulder;
    case BodyRegion::kLeftLeg:
      return landmark::kLeftHip;
    case BodyRegion::kRightLeg:
      return landmark::kRightHip;
    default:
      return -1;
  }
}

bool are_rivals(BodyRegion a, BodyRegion b) {
  return a != b && a != BodyRegion::kHead && b != BodyRegion::kHead;
}

}  // namespace splatrig::rig
