// splatrig/core/synthetic_human.h — a procedural humanoid avatar made of Gaussians, with its
// exact skeleton: test material with ground truth for alignment, binding and animation.
//
// The body is a union of simple solids (tapered capsules and ellipsoids: head with eyes, brows,
// nose, mouth and ears; neck, chest, waist, pelvis; upper and lower arms, palms, fingers and
// thumbs; thighs, shins, feet) in human proportions: 1.7 m tall, standing on y = 0, in the rig
// frame (+y up, +z the avatar's facing direction, +x its left). Gaussians are flat discs on the
// visible surface (samples inside another solid are dropped), tangent to it, coloured as skin,
// shirt, belt, trousers, shoes, hair, eyes and lips with a little baked light so that the shape
// reads in a render.
//
// The skeleton uses MediaPipe BlazePose's 33 landmark ids (0 nose, 1-6 eyes, 7/8 ears, 9/10
// mouth, 11/12 shoulders, 13/14 elbows, 15/16 wrists, 17/18 pinky, 19/20 index, 21/22 thumb,
// 23/24 hips, 25/26 knees, 27/28 ankles, 29/30 heels, 31/32 foot index; odd ids are the left
// side, +x). Limb joints lie on the limb axes inside the body, face landmarks on the face.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/landmark_ids.h"
#include "splatrig/core/status.h"

namespace splatrig {

inline constexpr int kSyntheticJointCount = landmark::kCount;  // MediaPipe BlazePose landmarks

enum class SyntheticPose {
  kA,  // arms ~45° below horizontal, palms towards the thighs
  kT,  // arms horizontal, palms down
};

// The body part each Gaussian was sampled on (ground-truth segmentation for binding tests).
// Left parts are on +x.
enum class BodyPart : std::uint8_t {
  kHead,
  kNeck,
  kTorso,
  kPelvis,
  kLeftUpperArm,
  kRightUpperArm,
  kLeftForearm,
  kRightForearm,
  kLeftHand,
  kRightHand,
  kLeftThigh,
  kRightThigh,
  kLeftShin,
  kRightShin,
  kLeftFoot,
  kRightFoot,
};
inline constexpr int kBodyPartCount = 16;
const char* body_part_name(BodyPart part);  // "head", "left_upper_arm", ...

struct SyntheticHumanOptions {
  std::size_t count = 100'000;  // Gaussians, exactly; >= 1
  int sh_degree = 3;            // 0..3; bands above 0 carry a small view dependence
  SyntheticPose pose = SyntheticPose::kA;
  std::uint32_t seed = 1;    // only the sampling and colour jitter change with it
  bool with_normals = true;  // zero normals, as INRIA files carry
  // Says why the options are unusable (kUsage): count 0 or above 100 million, degree outside 0..3.
  Status validate() const;
};

struct SyntheticHuman {
  GaussianCloud cloud;
  std::array<Eigen::Vector3f, kSyntheticJointCount> joints;  // metres, rig frame
  std::vector<BodyPart> part;                                // [N] part of each Gaussian
};

// Builds the avatar. Deterministic: the same options give the same bytes on every run (it runs
// on the calling thread only). Gaussian log-scales follow the density: ~5 mm discs at 100k.
// options must validate() (checked in debug builds); use validate() for untrusted values.
SyntheticHuman make_synthetic_human(const SyntheticHumanOptions& options);

// Only the skeleton of make_synthetic_human for a pose (no sampling).
std::array<Eigen::Vector3f, kSyntheticJointCount> synthetic_human_joints(SyntheticPose pose);

}  // namespace splatrig
