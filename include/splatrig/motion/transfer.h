// splatrig/motion/transfer.h — motion transfer: a source (a video's pose track, a BVH or glTF
// clip) as observed joints per frame in rig axes, and the retargeted motion for a rig.
//
// Rig axes are +y up, +z the performer's facing, +x their left. A video track is already in
// them (pose_track.h: the performer faces the camera). A BVH clip is in the file's frame: its up
// is the axis nearest to hips → shoulders in the rest pose (every channel 0; +y for most files,
// +z for MakeHuman's, written from Blender); its facing is read from the first frame used
// (left = left hip − right hip, ⊥ up; facing = left × up), and that one rotation is applied to
// every frame, so the performer starts facing +z and later turns are kept. A glTF clip likewise
// (its rest: every node's own transform).
#pragma once

#include <string>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/motion/bvh.h"
#include "splatrig/motion/gltf_clip.h"
#include "splatrig/motion/pose_track.h"
#include "splatrig/motion/retarget.h"
#include "splatrig/motion/motion.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::motion {

struct SourceFrames {
  std::string source;
  double fps = 30;
  std::vector<ObservedJoints> frames;
  std::vector<double> t_s;   // per frame, seconds from the source's start
  std::vector<bool> filled;  // per frame: no person there, interpolated (video)
};

SourceFrames frames_from_track(const PoseTrack& track);

// Frames of the clip with time in [start_s, end_s), every N-th. kBadFormat when none, or when the
// first frame's hips (23, 24) are unmapped or coincide (no facing).
Result<SourceFrames> frames_from_bvh(const BvhClip& clip, const BvhMapping& mapping, double start_s,
                                     double end_s, int every);

// Frames of a glTF clip's animation (gltf_clip.h) with time in [start_s, end_s): at its key
// times (fps 0) or every 1/fps seconds from the animation's start, in rig axes as a BVH clip's
// (up from the rest pose, facing from the first frame). Errors as frames_from_bvh's.
Result<SourceFrames> frames_from_gltf(const GltfClip& clip, int animation,
                                      const BvhMapping& mapping, double start_s, double end_s,
                                      double fps);

struct TransferResult {
  motion::Motion motion;            // times, filled flags and source carried over
  std::vector<rig::Pose> poses;  // per frame
  BoneAngleStats limb_error;     // all frames pooled: rig limb bones vs the source's
  BoneAngleStats torso_error;    // the same for the torso's bones (torso_angle_errors)
};

// Retargets every frame onto the rig's rest skeleton. keep_feet_on_floor: each frame's root
// translation (vertical only) puts its lowest foot joint (27–32) at the rest pose's lowest, so a
// squat bends the knees instead of lifting the feet. Errors: retarget_sequence's.
Result<TransferResult> transfer(const rig::Skeleton& rest, const SourceFrames& source,
                                const RetargetOptions& options, bool keep_feet_on_floor = true);

// {"format": "splatrig.skeletons/2", "fps", "source", "frames": [{"t", "filled", "joints":
// [[x, y, z] × 41 (ids 0..40: the rig's posed joints, rig frame)], "source_joints": [[x, y, z]
// or null × 41 (the observation by rig id: landmarks, a clip's spine chain; rig axes, its own
// units)]}]}, for checking a transfer.
std::string skeletons_json(const rig::Skeleton& rest, const SourceFrames& source,
                           const TransferResult& result);

}  // namespace splatrig::motion
