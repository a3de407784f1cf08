// splatrig/rig/skeleton.h — the MediaPipe 33-joint skeleton, its rooted joint tree, and the two
// bone sets Gaussians are bound to.
//
// Joint ids 0..32 are MediaPipe BlazePose's landmark indices (odd = the person's left from 11 up).
// Two virtual joints complete a rooted tree for forward kinematics:
//   33 pelvis = midpoint of the hips 23, 24 (the root)
//   34 neck   = midpoint of the shoulders 11, 12
//   pelvis -> 23, 24, 34;  neck -> 11, 12, 0;  0 (nose, the head) -> 1..10 (face points);
//   11 -> 13 -> 15 -> 17, 19, 21 (left arm, hand); 12 -> 14 -> 16 -> 18, 20, 22 (right);
//   23 -> 25 -> 27 -> 29, 31 (left leg, foot);     24 -> 26 -> 28 -> 30, 32 (right).
// Rig frame (canonical): +y up, +z the avatar's facing direction, +x the avatar's left; metres.
//
// Raw vs runtime (ozz style): Skeleton is the editable form read from and written to JSON (33
// positions + the connection list); JointTree is the fixed runtime form (parent-index arrays in
// depth-first order) and rig_joint_positions() gives the 35 rest positions it works on.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/status.h"

namespace splatrig::rig {

inline constexpr int kMediaPipeJointCount = 33;
inline constexpr int kPelvis = 33;  // virtual root: midpoint of hips 23, 24
inline constexpr int kNeck = 34;    // virtual: midpoint of shoulders 11, 12
inline constexpr int kRigJointCount = 35;

// "nose", "left_eye_inner", ..., "right_foot_index" for 0..32, "pelvis", "neck" for 33, 34;
// nullptr for any other id.
const char* joint_name(int joint);
// The id of a joint name, or nullopt: our names (exact, lower case as above), or the standard
// name of the bone that starts at the joint, case-insensitively: VRM humanoid ("leftUpperArm" =
// 11 left_shoulder, "hips" = 33 pelvis, "neck" = 34) or Mixamo, with or without its prefix
// ("mixamorig:LeftArm" = 11, "LeftUpLeg" = 23). A clavicle (VRM leftShoulder, Mixamo
// LeftShoulder) or head bone is not a joint of this rig.
std::optional<int> joint_from_name(std::string_view name);
// The VRM humanoid / Mixamo (without "mixamorig:") name of the bone starting at a joint, or
// nullptr where the joint has none (face points, heels).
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

// The fixed joint tree, runtime form. Indexed by joint id 0..34 unless said otherwise.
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
  kTree = 1,       // the joint tree's 34 edges (parent, child), the default: gives the torso a
                   // spine (pelvis -> neck) and hip/shoulder bones from the virtual joints.
};
inline constexpr BoneSet kDefaultBoneSet = BoneSet::kTree;

const char* bone_set_name(BoneSet set);  // "mediapipe", "tree"
// Parses "mediapipe" or "tree"; anything else is a usage_error that lists both.
Result<BoneSet> parse_bone_set(std::string_view name);
// The bones of a set, each a sorted pair. Indices into this span are the bone indices that a
// Binding stores. mediapipe: 35 bones (== mediapipe_connections()); tree: 34 bones, in joint-tree
// depth-first order of their child joint. Note: the "37 bones" matches neither set; these
// counts are what the definitions above give.
std::span<const JointPair> bones_of(BoneSet set);

// The joint whose world transform moves bone (a, b) rigidly under forward kinematics: their
// lowest common ancestor in the tree. For a tree edge that is the parent end, so a rotation at
// joint j moves exactly the bones whose child end is a strict descendant of j: rotating the left
// hip 23 moves 23-25, 25-27, 27-29, 27-31 (thigh, shin, foot) but not pelvis-23. For a MediaPipe
// connection across branches it is the branching joint: 11-23 (torso side) moves with the pelvis,
// 11-12 with the neck, 17-19 with the wrist 15, 9-10 (mouth) with the nose.
int bone_carrier(const JointPair& bone);

// The raw skeleton: 33 MediaPipe joint positions in rig-frame metres.
struct Skeleton {
  std::array<Eigen::Vector3d, kMediaPipeJointCount> position{};  // by joint id
  // Connections as read or to be written; defaults to MediaPipe's 35. Used for drawing and
  // checked on read (ids in 0..32); binding uses bones_of(), not this list.
  std::vector<JointPair> connections;
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  std::string units = "m";

  // A skeleton with all positions zero and MediaPipe's connections.
  static Skeleton with_mediapipe_connections();

  // ok, or format_error naming the joint: a non-finite position, a connection with an id outside
  // 0..32 or a joint connected to itself, up not a finite non-zero vector.
  Status validate() const;
};

// The 35 rest positions of the rig joints: 0..32 from the skeleton, pelvis and neck as the
// midpoints defined above.
std::array<Eigen::Vector3d, kRigJointCount> rig_joint_positions(const Skeleton& skeleton);

// Skeleton JSON.
// Writes {"format": "splatrig.skeleton/1", "joints": [{"id", "name", "position": [x,y,z]}...],
//         "connections": [[a,b]...], "up": [0,1,0], "units": "m"}.
// Reads that, and the paper's plain form (no "format"; "joints" and "connections" only). Joints
// may also be given as an object keyed by the id string ({"11": {"position": [...]}, ...}, the
// shared avatars' gt.json form, whose "up": "+y" string is also accepted). Errors are kBadFormat
// with the JSON path
// ("skeleton.json: JSON field 'joints[3].position[1]': must be finite"): invalid JSON, a wrong
// "format", missing joints (all 33 are required), duplicate ids, ids outside 0..32, a name that
// contradicts the id, NaN/inf or non-numeric positions, connections to unknown joints, units other
// than "m". Safe for untrusted input.
Result<Skeleton> parse_skeleton_json(std::string_view text, const std::string& source_name);
Result<Skeleton> read_skeleton_json(const std::string& path);  // kUnreadable if it cannot open
std::string skeleton_to_json(const Skeleton& skeleton);        // the text written below
Status write_skeleton_json(const Skeleton& skeleton, const std::string& path);  // atomic

}  // namespace splatrig::rig
