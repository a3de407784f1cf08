// splatrig/motion/retarget.h — retargeting observed joint positions (video tracking, mocap) onto
// the rig: the rotations that turn each rig bone to the observed bone's direction.
//
// Only directions are used, never lengths or the absolute position: a child's motion drives an
// adult avatar, observations in any units or scale give the same pose, and the rig keeps its own
// bone lengths. The root translation of the result is zero (motion.json frames carry rotations
// only).
//
// How each joint's world rotation W_j is chosen (the bones a joint carries, see bone_carrier()):
//   pelvis 33  the rotation taking the rest (hip line 24->23, chord pelvis -> shoulders'
//              midpoint; a clip's own lowest spine joint instead of the chord where it has one)
//              to the observed pair; the two are fitted symmetrically (frames built from their
//              bisectors), so yaw and lean are both recovered and an observed hip/chord angle
//              that differs from the rig's splits its error between them.
//   upper chest 37  the shoulder line 12->11 exactly, rolled about it by the chord (the
//              shortest arc after the pelvis without a chord). With `spine`, the turn from the
//              pelvis to it is spread evenly over spine 35, chest 36 and upper chest 37 (1/3,
//              2/3, all; quaternion slerp), and then the four are turned together about the
//              pelvis so that the posed shoulders' midpoint lies on the observed chord: a bend,
//              lean or twist of the trunk bends the chain. Without (a rig whose torso is one
//              rigid bone), spine and chest keep the pelvis's rotation.
//   a clip's chain  with `spine` and observed spine-chain joints (a BVH or glTF skeleton's own
//              spine, chest, upper chest, neck, head; bvh.h), the upper chest fits the shoulder
//              line and its upper chest -> neck direction symmetrically; the spread above is the
//              first guess, and then each run of rig joints between two consecutive observed
//              chain points turns together (a shortest arc) so that the posed direction between
//              the points is the observed one. From the pelvis (not turned: it has its fit) the
//              joints above turn so that the upper point lands on the observed ray. A clip whose
//              skeleton is the rig's own is then reproduced exactly, and for any skeleton the
//              torso's bones (torso_angle_errors) point as observed.
//   head 38    the ear line 8->7 exactly, rolled so that the ears->nose direction matches.
//   neck 34    with `spine`, half way (slerp) from the upper chest to the head, then turned so
//              that the neck -> head bone points at the observed head (a clip's head joint, else
//              3/4 of the ears' midpoint + 1/4 nose) from the observed neck (a clip's, else the
//              shoulders' midpoint); without `spine`, the shoulder line exactly, rolled so that
//              the shoulders' midpoint -> nose direction matches (the tree set's neck -> nose
//              bone).
//   clavicles 39/40 and the nose 0 keep their parent's rotation.
//   shoulders 11/12, hips 23/24 (the upper arm 11->13, the thigh 23->25): the bone's direction
//              exactly; its ROLL is chosen from the bend plane of the limb (upper arm + forearm,
//              thigh + shin) so that the elbow / knee below bends about a fixed hinge axis of the
//              segment. The rig's hinge is the normal of the plane the rest limb bends in when it
//              is bent by roll_full_bend_deg or more, else (a nearly straight rest limb, the usual
//              A/T pose) the anatomical one: elbows flex towards the front (+z), knees towards the
//              back (-z). The roll is solved so that the observed lower segment is reachable by a
//              rotation about the rolled hinge (it makes the rest angle with the hinge), which
//              stays exact when the rest lower segment sits slightly off its hinge plane. When the
//              observed limb is nearly straight its bend plane is noise, so the roll blends
//              (quaternion slerp, which keeps the bone's direction) from the hinge roll at
//              roll_full_bend_deg and above to the parent-relative shortest arc (no twist relative
//              to the neck / pelvis) at roll_min_bend_deg and below: the roll changes
//              continuously as an arm straightens and bends again.
//   elbows 13/14, knees 25/26 (forearm 13->15, shin 25->27): the rotation about the (rolled)
//              hinge that brings the rest lower segment nearest the observed one, then the
//              shortest arc for what a hinge cannot do (zero for a hinge pose), so the direction
//              is always exact. Forearms and shins get no twist of their own and cannot spin from
//              frame to frame. (Without limb_roll, or for a lower segment pointing along the hinge,
//              the shortest arc relative to the upper segment.)
//   wrists 15/16: the hand, from the wrist to the mean of the index 19 and pinky 17 knuckles,
//              exactly, rolled so that the knuckle line 17->19 matches (all the forearm's
//              pronation is given to the wrist). ankles 27/28: the foot 27->31 exactly, rolled so
//              that the heel 27->29 matches.
// A bone whose observed end (or start) is missing, or has zero length, cannot be aligned: its
// carrier keeps its parent's world rotation (local rotation identity) and is reported. A missing
// roll reference (forearm, nose, heel...) only falls back to the shortest arc relative to the
// parent. With limb_roll off every segment is the shortest arc relative to its parent and hands
// and feet follow their main direction only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/motion/motion.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::motion {

// Observed positions by rig joint id, in the rig's axes convention (+y up, +z the person's facing
// direction, +x the person's left), any units and origin; nullopt = not seen: the 33 MediaPipe
// landmarks (a video gives only these), and a clip's own spine chain (spine 35, chest 36, upper
// chest 37, neck 34, head 38) where its skeleton has one. The pelvis (33) and clavicles (39, 40)
// are ignored: the pelvis is always the hips' midpoint.
using ObservedJoints = std::array<std::optional<Eigen::Vector3d>, rig::kRigJointCount>;

enum class RotationSmoothing {
  kNone,           // the default: every frame is retargeted on its own
  kExponential,    // causal: q_t = slerp(q_{t-1}, raw_t, smoothing_alpha) per joint (lags)
  kMovingAverage,  // centred: normalised mean of the raw quaternions of frames t-r..t+r (clipped
                   // at the ends), each sign-aligned with frame t's; no lag
};

struct RetargetOptions {
  bool torso = true;      // pelvis, spine chain, neck and head follow the observed torso; false:
                          // they stay at rest (the limbs are still aligned in world axes)
  bool spine = true;      // the trunk's bend and twist spread over the spine chain; false: one
                          // rigid trunk (rigs of the tree and mediapipe bone sets: set it from
                          // rig::bone_set_has_spine)
  bool limb_roll = true;  // hinge roll for upper arms / thighs, hands and feet rolled by their
                          // landmarks; false: shortest arc relative to the parent everywhere
  double roll_min_bend_deg = 10;   // observed bend below this: shortest-arc roll only
  double roll_full_bend_deg = 30;  // observed bend above this: hinge roll only
  RotationSmoothing smoothing = RotationSmoothing::kNone;  // retarget_sequence only
  double smoothing_alpha = 0.5;  // kExponential: weight of the new frame, in (0, 1]
  int smoothing_radius = 2;      // kMovingAverage: frames each side, >= 1

  // usage_error saying which: bend thresholds not finite or not 0 <= min < full <= 90, alpha
  // outside (0, 1], radius < 1.
  Status validate() const;
};

// What a frame could not align.
struct RetargetReport {
  // Rig joints (ascending ids) whose bone could not be aligned for want of an observed joint (or
  // because it has zero length): they kept their parent's world rotation.
  std::vector<int> unaligned;
};

// Retargets one frame. rest: the rig's rest skeleton (must validate()). observed: see
// ObservedJoints; every present position must be finite (usage_error naming the joint). The
// returned pose has unit local quaternions and zero root translation. report: optional, filled
// when given.
Result<rig::Pose> retarget_frame(const rig::Skeleton& rest, const ObservedJoints& observed,
                                 const RetargetOptions& options, RetargetReport* report = nullptr);

// One world-axis command per joint whose local rotation is not exactly the identity, in joint-tree
// depth-first order (the pelvis first, every parent before its children), such that
// rig::pose_from_commands(commands) reproduces pose.local (to rounding). The root translation is
// not representable as commands and is dropped.
std::vector<rig::RotationCommand> pose_to_commands(const rig::Pose& pose);

// Retargets every frame (each frame's commands apply to the REST pose, not to the previous
// frame), smoothing the per-joint local quaternions across frames when options.smoothing says
// so. usage_error for no frames, fps not finite and > 0, invalid options or a bad frame (the
// message names the frame). reports: optional, one per frame.
Result<motion::Motion> retarget_sequence(const rig::Skeleton& rest,
                                      std::span<const ObservedJoints> frames, double fps,
                                      const RetargetOptions& options,
                                      std::vector<RetargetReport>* reports = nullptr);

// Angle between each posed limb bone and the observed bone, over the bones 11-13, 13-15, 12-14,
// 14-16, 23-25, 25-27, 24-26, 26-28 whose two observed ends are present (and distinct).
struct BoneAngleStats {
  double mean_deg = 0;
  double p95_deg = 0;  // nearest rank
  double max_deg = 0;
  int bones = 0;  // bones measured; the other fields are 0 when none
};
BoneAngleStats bone_angle_errors(const rig::Skeleton& rest, const rig::Pose& pose,
                                 const ObservedJoints& observed);
// All frames pooled. poses.size() must equal observed.size() (usage_error otherwise).
Result<BoneAngleStats> bone_angle_errors(const rig::Skeleton& rest,
                                         std::span<const rig::Pose> poses,
                                         std::span<const ObservedJoints> observed);

// The same for the torso's bones: pelvis -> chest (33 -> 36), chest -> neck (36 -> 34) and
// neck -> head (34 -> 38), the rig's posed joints against the source's points: the hips'
// midpoint; the chest where a clip maps one, else a point of the chord from the hips' midpoint to
// the shoulders' (a video sees no spine: both trunk bones are measured against the chord); the
// neck where mapped, else the shoulders' midpoint; the head where mapped, else 3/4 of the ears'
// midpoint plus 1/4 of the nose. usage_error as bone_angle_errors.
Result<BoneAngleStats> torso_angle_errors(const rig::Skeleton& rest,
                                          std::span<const rig::Pose> poses,
                                          std::span<const ObservedJoints> observed);

// MediaPipe BlazePose world landmarks (metres, origin at the hips' centre, +x towards image
// right, +y DOWN, +z AWAY from the camera) to the rig's axes, for a person facing the camera: the
// rig's up is -y; the person faces the camera, i.e. towards -z, so the rig's +z (facing) is -z;
// and a person facing the camera has their left side on the image's right (MediaPipe's left
// landmarks, odd ids, are the person's own left), so the rig's +x (the person's left) is +x.
// (x, -y, -z) is a proper rotation (180 degrees about x), so handedness is kept.
inline Eigen::Vector3d mediapipe_world_to_rig(const Eigen::Vector3d& w) {
  return {w.x(), -w.y(), -w.z()};
}

}  // namespace splatrig::motion
