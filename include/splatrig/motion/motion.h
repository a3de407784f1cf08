// splatrig/motion/motion.h — motions: frames of rotation commands, motion.json, interpolation.
//
// A frame is a pose given as a list of commands applied to the rest pose (pose.h).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/rig/pose.h"

namespace splatrig::motion {

struct MotionFrame {
  std::vector<rig::RotationCommand> commands;
  double t_s = -1;      // the frame's time in seconds (>= 0), or -1: frame index / fps
  bool filled = false;  // motion transfer: no person at this frame, interpolated from neighbours
  // Added to the root after the commands (rig-frame metres): motion transfer keeps the feet on
  // the floor with it. Zero: none.
  Eigen::Vector3d root_translation = Eigen::Vector3d::Zero();
};

// The frame's pose: its commands applied to the rest pose, then its root translation.
Result<rig::Pose> frame_pose(const MotionFrame& frame);

struct Motion {
  double fps = 30;  // > 0, finite
  std::vector<MotionFrame> frames;
  std::string source;  // where it came from (a video, a BVH file), optional
};

// Frame k's time: its t_s, or k / fps.
double frame_time(const Motion& motion, std::size_t k);

// {"format": "splatrig.motion/1", "fps": F, "source": "...", "frames": [{"t": seconds,
// "commands": [...], "root": [x, y, z], "filled": bool}, ...]}; "source", "t", "root" and
// "filled" are optional (times, when given, must be finite, >= 0 and rising; root finite). "format" is required on read. Commands as in
// parse_commands_json. kBadFormat with the JSON path
// ("walk.json: JSON field 'frames[3].commands[0].joint': unknown joint \"left_hipp\""): fps
// missing, not > 0 or not finite; no frames; any bad command. Safe for untrusted input.
Result<Motion> parse_motion_json(std::string_view text, const std::string& source_name);
Result<Motion> read_motion_json(const std::string& path);
std::string motion_to_json(const Motion& motion);
// A motion file (an object with "frames"), or a pose file (splatrig.pose/1 or a bare command
// list, as `pose --save-commands` writes): one frame at t = 0, source = path. The readers' errors.
Result<Motion> read_motion_or_pose(const std::string& path);
Status write_motion_json(const Motion& motion, const std::string& path);  // atomic

enum class Interpolation {
  kSlerp,    // per joint quaternion slerp between the frames' poses (the default)
  kAngular,  // the paper's: each command's angle linearly from the previous frame's value
};
const char* interpolation_name(Interpolation mode);                // "slerp", "angular"
Result<Interpolation> parse_interpolation(std::string_view name);  // usage_error otherwise

// Poses at `steps` sub-steps between consecutive frames: for frames k and k+1, t = s / steps for
// s = 0..steps-1, then the last frame alone; (frames - 1) * steps + 1 poses. steps == 1 gives one
// pose per frame. A single frame gives one pose.
//   kAngular: for frames A -> B the commands interpolated are B's commands in B's order, each
//   matched with the first not yet matched command of A with the same joint and axis (missing:
//   angle 0), then A's unmatched commands going to 0; angle(t) = (1-t) angle_A + t angle_B
//   (interpolate_commands). The poses at t = 0 are always the frames' own poses.
// usage_error for steps < 1, no frames, or an invalid command.
Result<std::vector<rig::Pose>> interpolate_motion(const Motion& motion, int steps,
                                             Interpolation mode = Interpolation::kSlerp);

// Poses resampled at out_fps over the motion's time span (frame times, frame_time()): output
// frame k is at time t0 + k / out_fps, up to the last frame's time, each the slerp of the two
// frames around it (a time on a frame gives that frame's pose exactly). usage_error for out_fps
// not in (0, 1000], no frames, or an invalid command.
Result<std::vector<rig::Pose>> resample_motion(const Motion& motion, double out_fps);

// The commands of the angular interpolation between two frames at t (exposed for tests and for
// writing interpolated command lists).
std::vector<rig::RotationCommand> interpolate_commands(std::span<const rig::RotationCommand> a,
                                                       std::span<const rig::RotationCommand> b,
                                                       double t);

}  // namespace splatrig::motion
