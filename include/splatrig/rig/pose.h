// splatrig/rig/pose.h — rotation commands, poses (per-joint local rotations), forward kinematics
// and posing a bound Gaussian cloud (paper §III-E).
//
// A command {joint j, axis, angle} rotates the subtree below j about j's CURRENT (posed) position,
// about an axis given in the rig frame (world axes: x = the avatar's left, y = up, z = facing),
// counter-clockwise looking down the axis towards the origin (right hand rule). Commands apply in
// order. j itself stays where it is; its descendants, and every bone carried by j or a descendant
// (see bone_carrier() in skeleton.h), turn.
//
// Internally a Pose keeps one local rotation per joint, relative to its parent, so poses compose,
// interpolate (slerp per joint) and serialise. With rest positions r_j, forward kinematics is
//   G_root = T(root_translation) * [L_root about r_root]
//   G_j    = G_parent(j) * [L_j about r_j]           (a rigid map x -> R_j x + t_j)
//   posed position of j = G_parent(j)(r_j)           (the root: root_translation + r_root)
// and bone (a, b) moves with G_{bone_carrier(a, b)}. A world command D on joint j becomes
// L_j <- (Q_p^-1 D Q_p) L_j, with Q_p the world rotation of j's parent.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig {

struct RotationCommand {
  int joint = 0;                                    // 0..40 (skeleton.h)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // rig frame, unit length after parsing
  double angle_deg = 0;                             // degrees, finite
  // How the axis was written, for writing it back: 'x', 'y', 'z', or 0 for a vector.
  char axis_name = 'x';
};

// Checks a command built in code: joint in 0..40, axis finite and non-zero, angle finite.
// usage_error saying which.
Status validate_command(const RotationCommand& command);

// The CLI form "JOINT:AXIS:ANGLE": JOINT an id 0..40 or a joint name ("left_hip"), AXIS x|y|z or
// "ax,ay,az" (normalised here), ANGLE degrees. "24:x:-75", "24:0.2,1,0:30", "left_knee:x:90".
// usage_error naming the part that is wrong (unknown joint, zero or non-numeric axis,
// non-numeric or non-finite angle, wrong number of ':' fields).
Result<RotationCommand> parse_command_string(std::string_view text);
std::string command_to_string(const RotationCommand& command);  // parses back to the same

// Commands in JSON: an array of {"joint": id or name, "axis": "x"|"y"|"z"|[x,y,z], "angle": deg},
// or an object {"commands": [...]} (a pose file; "format": "splatrig.pose/1" optional).
// kBadFormat with the JSON path ("pose.json: JSON field 'commands[2].axis': must not be zero").
Result<std::vector<RotationCommand>> parse_commands_json(std::string_view text,
                                                         const std::string& source_name);
Result<std::vector<RotationCommand>> read_commands_json(const std::string& path);
// {"format": "splatrig.pose/1", "commands": [...]}, atomic.
std::string commands_to_json(std::span<const RotationCommand> commands);
Status write_commands_json(std::span<const RotationCommand> commands, const std::string& path);

// Local rotations per joint id (identity = rest) plus a root translation (rig-frame metres).
struct Pose {
  std::array<Eigen::Quaterniond, kRigJointCount> local;
  Eigen::Vector3d root_translation = Eigen::Vector3d::Zero();

  Pose();  // the rest pose: every local rotation exactly the identity
  // True when every local rotation is exactly (bit for bit) the identity and there is no
  // translation.
  bool is_rest() const;
};

// Applies one command to a pose (see the header comment). A command whose angle is exactly a
// multiple of 360 degrees is a no-op (so zero angles keep the pose bit-exactly at rest). The
// command must pass validate_command() (returned otherwise, pose untouched).
Status apply_command(const RotationCommand& command, Pose& pose);
// The rest pose with the commands applied in order. Stops at the first invalid command.
Result<Pose> pose_from_commands(std::span<const RotationCommand> commands);

// Slerp of every local rotation (shortest arc) and lerp of the root translation; t in [0, 1].
// t == 0 returns a exactly, t == 1 returns b exactly.
Pose interpolate_poses(const Pose& a, const Pose& b, double t);

// A rigid map x -> rotation * x + translation.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Quaterniond quat = Eigen::Quaterniond::Identity();  // the same rotation, unit
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  bool identity = true;  // exactly the identity: applying it is skipped, so nothing changes

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation; }
};

// Forward kinematics result.
struct PosedSkeleton {
  std::array<Eigen::Vector3d, kRigJointCount> position;  // posed joint positions
  std::array<RigidTransform, kRigJointCount> transform;  // G_j, by joint id
};

// rest: the 41 rest positions (rig_joint_positions()). Plain double arithmetic, no allocation.
// A joint whose local rotation and whole parent chain are exactly the identity gets an exactly
// identity transform.
PosedSkeleton forward_kinematics(const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                                 const Pose& pose);

// The world transform of every bone of a set (bones_of(set) order): G of its carrier.
std::vector<RigidTransform> bone_transforms(const PosedSkeleton& posed, BoneSet set);

// Poses a bound cloud in place: each Gaussian bound to bone b gets bone b's rigid transform
//   pos <- R pos + t;  quat_wxyz <- q_R (x) quat_wxyz (norm kept);  SH bands 1..3 rotated by R
//   (core/sh_rotation.h, matrices built once per bone);  normal (if present) <- R normal;
// log_scale, opacity and sh_dc unchanged. Unbound Gaussians and Gaussians whose bone transform
// is exactly the identity are not touched (bit-exact). Arithmetic is float with matrices rounded
// once from double, per Gaussian; byte-identical results for every thread count.
//   cloud           must pass validate(); the rest-pose cloud the binding was made for.
//   binding         binding.size() == cloud.size(); binding.bone_count == bone_xf.size().
//   bone_xf         from bone_transforms() for the binding's bone set.
//   thread_count    <= 0: one per hardware thread.
// usage_error (cloud untouched) when the sizes disagree or a bone index is out of range.
Status apply_bone_transforms(GaussianCloud& cloud, const Binding& binding,
                             std::span<const RigidTransform> bone_xf, int thread_count = 0);

// Convenience: forward_kinematics + bone_transforms + apply_bone_transforms.
Status apply_pose(GaussianCloud& cloud, const Binding& binding,
                  const std::array<Eigen::Vector3d, kRigJointCount>& rest, const Pose& pose,
                  int thread_count = 0);

}  // namespace splatrig::rig
