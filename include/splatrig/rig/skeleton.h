// splatrig/rig/skeleton.h — the MediaPipe 33-joint skeleton, the humanoid joints that complete it
// into a rooted joint tree, and the bone sets Gaussians are bound to.
//
// Joint ids 0..32 are MediaPipe BlazePose's landmark indices (odd = the person's left from 11 up).
// Eight humanoid joints complete a rooted tree for forward kinematics (VRM humanoid hierarchy):
//   33 pelvis         midpoint of the hips 23, 24 (the root)
//   34 neck           the neck's base; by default the midpoint of the shoulders 11, 12
//   35 spine, 36 chest, 37 upper_chest   the spine chain between pelvis and neck; by default at
//                     0.2, 0.5, 0.8 of the way from the pelvis to the shoulders' midpoint
//   38 head           the skull's centre; by default 3/4 ears' midpoint + 1/4 nose
//   39 left_clavicle, 40 right_clavicle  the clavicles' inner ends; by default 1/4 of the way
//                     from the shoulders' midpoint to the shoulder
// Positions of 34..40 placed from the avatar (autorig) or known (a ground-truth rig) are carried
// in Skeleton::placed and replace the defaults.
//   pelvis -> 35, 23, 24;  35 -> 36 -> 37;  37 -> 34, 39, 40;  34 -> 38 -> 0 (nose) -> 1..10;
//   39 -> 11 -> 13 -> 15 -> 17, 19, 21 (left arm, hand); 40 -> 12 -> 14 -> 16 -> 18, 20, 22;
//   23 -> 25 -> 27 -> 29, 31 (left leg, foot);           24 -> 26 -> 28 -> 30, 32 (right).
// Rotating the neck turns the head; the shoulders and arms turn with the upper chest.
// Rig frame (canonical): +y up, +z the avatar's facing direction, +x the avatar's left; metres.
//
// Raw vs runtime (ozz style): Skeleton is the editable form read from and written to JSON (33
// positions, placed humanoid joints, the connection list); JointTree is the fixed runtime form
// (parent-index arrays in depth-first order) and rig_joint_positions() gives the 41 rest positions
// it works on.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/landmark_ids.h"
#include "splatrig/core/status.h"

namespace splatrig::rig {

inline constexpr int kMediaPipeJointCount = landmark::kCount;  // ids 0..32: landmark_ids.h
inline constexpr int kPelvis = 33;                             // the root: midpoint of hips 23, 24
inline constexpr int kNeck = 34;
inline constexpr int kSpine = 35;
inline constexpr int kChest = 36;
inline constexpr int kUpperChest = 37;
inline constexpr int kHeadJoint = 38;  // "head" (BodyRegion::kHead is the body part)
inline constexpr int kLeftClavicle = 39;
inline constexpr int kRightClavicle = 40;
inline constexpr int kRigJointCount = 41;
// Joints whose position a Skeleton may carry (Skeleton::placed): the neck 34 up to 40.
inline constexpr int kFirstPlacedJoint = kNeck;

// "nose", "left_eye_inner", ..., "right_foot_index" for 0..32, then "pelvis", "neck", "spine",
// "chest", "upper_chest", "head", "left_clavicle", "right_clavicle"; nullptr for any other id.
const char* joint_name(int joint);
// The id of a joint name, or nullopt: our names (exact, lower case as above), or the standard
// name of the bone that starts at the joint, case-insensitively: VRM humanoid ("leftUpperArm" =
// 11 left_shoulder, "hips" = 33 pelvis, "upperChest" = 37, "leftShoulder" = 39 left_clavicle) or
// Mixamo, with or without its prefix ("mixamorig:LeftArm" = 11, "Spine1" = 36 chest).
std::optional<int> joint_from_name(std::string_view name);
// The VRM humanoid / Mixamo (without "mixamorig:") name of the bone starting at a joint, or
// nullptr where the joint has none (face points other than the eyes, heels).
const char* vrm_bone_name(int joint);
const char* mixamo_bone_name(int joint);

// A joint pair. For bones of a bone set, a < b (sorted ascending), as the binding stores them.
struct JointPair {
  int a = 0;
  int b = 0;
  friend bool operator==(const JointPair&, const JointPair&) = default;
};

// MediaPipe's POSE_CONNECTIONS, 35 pairs of ids in 0..32, each sorted ascending, in MediaPipe's
// order (face, shoulders, arms and hands, torso, legs and feet).
std::span<const JointPair> mediapipe_connections();

// The fixed joint tree, runtime form. Indexed by joint id 0..40 unless said otherwise.
struct JointTree {
  std::array<int, kRigJointCount> parent{};  // parent id, -1 for the pelvis (root)
  // Joint ids in depth-first order, the pelvis first: every parent precedes its children, and
  // the subtree of order[k] is order[k .. subtree_end[order[k]]).
  std::array<int, kRigJointCount> order{};
  std::array<int, kRigJointCount> subtree_end{};        // by joint id: one past its last descendant
  std::array<int, kRigJointCount> depth{};              // 0 for the pelvis
  std::array<int, kRigJointCount> position_in_order{};  // by joint id: k with order[k] == id

  // True when `joint` lies in the subtree rooted at `root` (a joint is in its own subtree).
  // Both must be valid ids (asserted in debug builds).
  bool in_subtree(int joint, int root) const;
  // Lowest common ancestor of two joints.
  int common_ancestor(int a, int b) const;
};

// The one tree described above (built once, thread-safe).
const JointTree& joint_tree();

// Bone sets for binding. The numeric values are stored in binding.bin and rig.json.
enum class BoneSet : std::uint32_t {
  kMediaPipe = 0,  // MediaPipe's 35 connections
  kTree = 1,       // 34 bones, a one-bone torso (pelvis -> neck) with hip and shoulder bones
                   // from it (pelvis -> hips, neck -> shoulders), neck -> nose, the face, limbs,
                   // hands and feet (the joint tree of the 35-joint rig this was)
  kHumanoid = 2,   // the default: 30 bones, the joint tree's edges without the face points: the
                   // spine chain pelvis -> spine -> chest -> upper_chest -> neck, neck -> head ->
                   // nose, the clavicles upper_chest -> clavicle -> shoulder, limbs, hands, feet
};
inline constexpr BoneSet kDefaultBoneSet = BoneSet::kHumanoid;

const char* bone_set_name(BoneSet set);  // "mediapipe", "tree", "humanoid"
// True when a stored value (binding.bin, weights.bin, a BoneSet from anywhere) names a bone set.
bool is_bone_set(std::uint32_t value);
// Parses "mediapipe", "tree" or "humanoid"; anything else is a usage_error that lists them.
Result<BoneSet> parse_bone_set(std::string_view name);
// The bones of a set, each a sorted pair. Indices into this span are the bone indices that a
// Binding stores. mediapipe: 35 bones (== mediapipe_connections()); tree: 34 bones, in the order
// they always had (depth-first by child joint in the old tree: pelvis -> neck first); humanoid: 30
// bones, in joint-tree depth-first order of their child joint.
std::span<const JointPair> bones_of(BoneSet set);
// The index in `bones` of the bone joining joints a and b (either order), or -1.
int bone_index(std::span<const JointPair> bones, int a, int b);
// True when the set's bones bend with the spine chain 35..37 (humanoid). The other sets' torso
// is one rigid bone carried by the pelvis, so motion for them keeps the spine joints straight.
bool bone_set_has_spine(BoneSet set);

// The joint whose world transform moves bone (a, b) rigidly under forward kinematics: their
// lowest common ancestor in the tree. For a tree edge that is the parent end, so a rotation at
// joint j moves exactly the bones whose child end is a strict descendant of j: rotating the left
// hip 23 moves 23-25, 25-27, 27-29, 27-31 (thigh, shin, foot) but not pelvis-23. For a bone across
// branches it is the branching joint: 11-23 (torso side) moves with the pelvis, 11-12 and the
// tree set's neck-shoulder bones 34-11, 34-12 with the upper chest 37, 17-19 with the wrist 15,
// 9-10 (mouth) with the nose.
int bone_carrier(const JointPair& bone);

// The raw skeleton: 33 MediaPipe joint positions in rig-frame metres, and the humanoid joints
// placed from the avatar.
struct Skeleton {
  std::array<Eigen::Vector3d, kMediaPipeJointCount> position{};  // by joint id
  // Placed positions of joints 34..40 (index joint - kFirstPlacedJoint); nullopt: the default
  // (see the header comment).
  std::array<std::optional<Eigen::Vector3d>, kRigJointCount - kFirstPlacedJoint> placed{};
  // Connections as read or to be written; defaults to MediaPipe's 35. Used for drawing and
  // checked on read (ids in 0..32); binding uses bones_of(), not this list.
  std::vector<JointPair> connections;
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  std::string units = "m";

  // A skeleton with all positions zero and MediaPipe's connections.
  static Skeleton with_mediapipe_connections();

  // ok, or format_error naming the joint: a non-finite position (placed ones too), a connection
  // with an id outside 0..32 or a joint connected to itself, up not a finite non-zero vector.
  Status validate() const;
};

// The 41 rest positions of the rig joints: 0..32 from the skeleton, the pelvis as the hips'
// midpoint, 34..40 placed or by default (see the header comment).
std::array<Eigen::Vector3d, kRigJointCount> rig_joint_positions(const Skeleton& skeleton);
// The default position of a humanoid joint 34..40 from the 33 MediaPipe joints (what
// rig_joint_positions gives when the joint is not placed).
Eigen::Vector3d default_joint_position(const Skeleton& skeleton, int joint);

// Skeleton JSON.
// Writes {"format": "splatrig.skeleton/1", "joints": [{"id", "name", "vrm", "mixamo",
//         "position": [x,y,z]}...], "connections": [[a,b]...], "up": [0,1,0], "units": "m"}:
// the 33 joints, then the placed joints 34..40 ({"id", "name", ..., "position", "placed": true}).
// Reads that, and the paper's plain form (no "format"; "joints" and "connections" only). Joints
// may also be given as an object keyed by the id string ({"11": {"position": [...]}, ...}, the
// shared avatars' gt.json form, whose "up": "+y" string is also accepted). Errors are kBadFormat
// with the JSON path
// ("skeleton.json: JSON field 'joints[3].position[1]': must be finite"): invalid JSON, a wrong
// "format", missing joints (all 33 are required; 34..40 are optional, placed), duplicate ids, ids
// outside 0..32 and 34..40, a name that
// contradicts the id, NaN/inf or non-numeric positions, connections to unknown joints, units other
// than "m". Safe for untrusted input.
Result<Skeleton> parse_skeleton_json(std::string_view text, const std::string& source_name);
Result<Skeleton> read_skeleton_json(const std::string& path);  // kUnreadable if it cannot open
std::string skeleton_to_json(const Skeleton& skeleton);        // the text written below
Status write_skeleton_json(const Skeleton& skeleton, const std::string& path);  // atomic

}  // namespace splatrig::rig
