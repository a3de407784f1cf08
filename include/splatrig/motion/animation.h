// splatrig/motion/animation.h — a motion played on a rig: the poses of its output frames and their
// rate, the rig posed at each, each rendered from one fixed camera. What `splatrig animate` does,
// for library users (writing the frames is io/animation_writers' job: open_animation()).
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/io/image.h"
#include "splatrig/motion/motion.h"
#include "splatrig/render/camera.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skinning.h"

namespace splatrig::motion {

// The camera every frame of a pose or an animation is rendered from: framed on the rest avatar
// with room (a 14 % margin) for limbs that move out of its silhouette. yaw_deg 0 is the front
// view; the camera orbits about +y towards the avatar's left (render::orbit_camera).
render::Camera animation_camera(const GaussianCloud& rest_avatar, int width, int height,
                                double yaw_deg = 0);

struct AnimationFrames {
  std::vector<rig::Pose> poses;  // one per output frame
  double fps = 0;                // the output rate
  bool resampled = false;        // a timed motion resampled on quaternions at fps
  int steps = 0;                 // key-frame motions: interpolated steps between key frames
};

// The output frames of a motion. A timed motion (every frame has "t", as transfer writes) is
// resampled on quaternions at fps (0: the motion's own) unless steps > 0; a key-frame motion gets
// steps (0: 10) interpolated poses from one key frame to the next (mode), at fps (0: the motion's
// fps x steps). usage_error when the rate is outside (0, 1000]; interpolate_motion's and
// resample_motion's errors.
Result<AnimationFrames> animation_frames(const Motion& motion, int steps = 0,
                                         Interpolation mode = Interpolation::kSlerp,
                                         double fps = 0);

// Poses the rig at each pose in turn (rig::pose_avatar: `skinning`, or hard for a rig without
// weights) and hands each posed cloud to on_posed (frame index, cloud); the first error, the
// callback's included, stops it. thread_count <= 0: all cores (results do not depend on it).
Status pose_frames(const rig::RigData& rig, std::span<const rig::Pose> poses,
                   rig::Skinning skinning, int thread_count,
                   const std::function<Status(std::size_t, const GaussianCloud&)>& on_posed);

// pose_frames, each posed cloud rendered from `camera` and handed to on_frame as an RGB image.
// Hard posing is about twice as fast on a rig sorted by bone (rig::sort_by_bone on its avatar and
// binding; the images are the same). Errors: pose_frames', the renderer's, the callback's.
Status render_frames(const rig::RigData& rig, std::span<const rig::Pose> poses,
                     rig::Skinning skinning, const render::Camera& camera,
                     const render::RenderOptions& options,
                     const std::function<Status(std::size_t, const io::Image&)>& on_frame);

}  // namespace splatrig::motion
