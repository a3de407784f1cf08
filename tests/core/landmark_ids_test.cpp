// Landmark ids: the names stand for MediaPipe's numbers (and the rig's joint names), sides pair
// as documented, and mirroring is the left/right swap MediaPipe's labelling needs.
#include "splatrig/core/landmark_ids.h"

#include <gtest/gtest.h>

#include <array>
#include <string>
#include <utility>

#include "splatrig/rig/skeleton.h"

namespace splatrig::landmark {
namespace {

// MediaPipe's left/right pairs, as triangulation used to spell them out.
constexpr std::array<int, kCount> kMirror = {0,  4,  5,  6,  1,  2,  3,  8,  7,  10, 9,
                                             12, 11, 14, 13, 16, 15, 18, 17, 20, 19, 22,
                                             21, 24, 23, 26, 25, 28, 27, 30, 29, 32, 31};

TEST(LandmarkIds, NamesMatchTheRigJointNames) {
  const std::array<std::pair<int, const char*>, kCount> named = {{
      {kNose, "nose"},
      {kLeftEyeInner, "left_eye_inner"},
      {kLeftEye, "left_eye"},
      {kLeftEyeOuter, "left_eye_outer"},
      {kRightEyeInner, "right_eye_inner"},
      {kRightEye, "right_eye"},
      {kRightEyeOuter, "right_eye_outer"},
      {kLeftEar, "left_ear"},
      {kRightEar, "right_ear"},
      {kMouthLeft, "mouth_left"},
      {kMouthRight, "mouth_right"},
      {kLeftShoulder, "left_shoulder"},
      {kRightShoulder, "right_shoulder"},
      {kLeftElbow, "left_elbow"},
      {kRightElbow, "right_elbow"},
      {kLeftWrist, "left_wrist"},
      {kRightWrist, "right_wrist"},
      {kLeftPinky, "left_pinky"},
      {kRightPinky, "right_pinky"},
      {kLeftIndex, "left_index"},
      {kRightIndex, "right_index"},
      {kLeftThumb, "left_thumb"},
      {kRightThumb, "right_thumb"},
      {kLeftHip, "left_hip"},
      {kRightHip, "right_hip"},
      {kLeftKnee, "left_knee"},
      {kRightKnee, "right_knee"},
      {kLeftAnkle, "left_ankle"},
      {kRightAnkle, "right_ankle"},
      {kLeftHeel, "left_heel"},
      {kRightHeel, "right_heel"},
      {kLeftFootIndex, "left_foot_index"},
      {kRightFootIndex, "right_foot_index"},
  }};
  for (int i = 0; i < kCount; ++i) {
    EXPECT_EQ(named[static_cast<std::size_t>(i)].first, i);
    EXPECT_EQ(rig::joint_name(i), std::string(named[static_cast<std::size_t>(i)].second));
  }
  EXPECT_EQ(kCount, rig::kMediaPipeJointCount);
  EXPECT_EQ(kLeftShoulder + 1, kRightShoulder);
  EXPECT_EQ(kLeftFootIndex + 1, kRightFootIndex);
}

TEST(LandmarkIds, MirroringSwapsSides) {
  for (int i = 0; i < kCount; ++i) {
    EXPECT_EQ(mirrored(i), kMirror[static_cast<std::size_t>(i)]) << i;
    EXPECT_EQ(mirrored(mirrored(i)), i);
  }
  static_assert(mirrored(kLeftWrist) == kRightWrist && mirrored(kRightEyeOuter) == kLeftEyeOuter);
}

}  // namespace
}  // namespace splatrig::landmark
