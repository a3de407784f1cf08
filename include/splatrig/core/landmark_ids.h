// splatrig/core/landmark_ids.h — MediaPipe BlazePose's 33 body landmarks by name. Their ids are
// also the rig's first 33 joint ids (rig/skeleton.h adds the humanoid joints 33..40) and the
// synthetic human's joints, so every module names them from here.
//
// Sides are the person's own. From 7 on, odd ids are on the left and left + 1 is the same
// landmark on the right, so `kLeftShoulder + side` (side 0 left, 1 right) names a side's
// shoulder; the face's first six are three per eye (1-3 left, 4-6 right). Ids from
// kLeftShoulder on are the body below the face.
#pragma once

namespace splatrig::landmark {

inline constexpr int kNose = 0;
inline constexpr int kLeftEyeInner = 1;
inline constexpr int kLeftEye = 2;
inline constexpr int kLeftEyeOuter = 3;
inline constexpr int kRightEyeInner = 4;
inline constexpr int kRightEye = 5;
inline constexpr int kRightEyeOuter = 6;
inline constexpr int kLeftEar = 7;
inline constexpr int kRightEar = 8;
inline constexpr int kMouthLeft = 9;
inline constexpr int kMouthRight = 10;
inline constexpr int kLeftShoulder = 11;
inline constexpr int kRightShoulder = 12;
inline constexpr int kLeftElbow = 13;
inline constexpr int kRightElbow = 14;
inline constexpr int kLeftWrist = 15;
inline constexpr int kRightWrist = 16;
inline constexpr int kLeftPinky = 17;  // the knuckles: pinky, index (MCP), thumb (tip)
inline constexpr int kRightPinky = 18;
inline constexpr int kLeftIndex = 19;
inline constexpr int kRightIndex = 20;
inline constexpr int kLeftThumb = 21;
inline constexpr int kRightThumb = 22;
inline constexpr int kLeftHip = 23;
inline constexpr int kRightHip = 24;
inline constexpr int kLeftKnee = 25;
inline constexpr int kRightKnee = 26;
inline constexpr int kLeftAnkle = 27;
inline constexpr int kRightAnkle = 28;
inline constexpr int kLeftHeel = 29;
inline constexpr int kRightHeel = 30;
inline constexpr int kLeftFootIndex = 31;  // the toe tip
inline constexpr int kRightFootIndex = 32;
inline constexpr int kCount = 33;

// The same landmark on the other side (the nose is its own): 1-3 <-> 4-6, then odd <-> odd + 1.
// id must be in [0, kCount).
constexpr int mirrored(int id) {
  if (id == kNose) return id;
  if (id <= kLeftEyeOuter) return id + 3;
  if (id <= kRightEyeOuter) return id - 3;
  return id % 2 == 1 ? id + 1 : id - 1;
}

}  // namespace splatrig::landmark
