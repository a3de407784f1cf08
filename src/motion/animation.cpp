// A motion played on a rig (animation.h): output frames, posing, rendering.
#include "splatrig/motion/animation.h"

#include <cmath>
#include <string>

#include "splatrig/rig/rig_posing.h"

namespace splatrig::motion {

render::Camera animation_camera(const GaussianCloud& rest_avatar, int width, int height,
                                double yaw_deg) {
  render::FramingOptions framing;
  framing.width = width;
  framing.height = height;
  framing.margin = 0.14;  // a kick or a raised arm stays in frame
  return render::orbit_camera(rest_avatar, yaw_deg, 0, framing);
}

Result<AnimationFrames> animation_frames(const Motion& motion, int steps, Interpolation mode,
                                         double fps) {
  if (steps < 0) return usage_error("steps must be >= 0 (0: the default)");
  if (!(fps >= 0) || !std::isfinite(fps)) return usage_error("fps must be >= 0 (0: the default)");
  bool timed = true;
  for (const MotionFrame& f : motion.frames) timed = timed && f.t_s >= 0;
  AnimationFrames out;
  out.resampled = timed && steps == 0;
  out.steps = steps > 0 ? steps : 10;
  out.fps = fps > 0 ? fps : out.resampled ? motion.fps : motion.fps * out.steps;
  if (out.resampled && !(out.fps > 0 && out.fps <= 1000))
    return usage_error("the motion's fps " + std::to_string(motion.fps) +
                       " is outside (0, 1000]; give --fps");
  Result<std::vector<rig::Pose>> poses = out.resampled
                                             ? resample_motion(motion, out.fps)
                                             : interpolate_motion(motion, out.steps, mode);
  if (!poses) return poses.status();
  if (!(out.fps > 0) || out.fps > 1000 || !std::isfinite(out.fps))
    return usage_error("the frame rate (motion fps " + std::to_string(motion.fps) +
                       " x --steps " + std::to_string(out.steps) +
                       ") is outside (0, 1000]; give --fps");
  out.poses = std::move(*poses);
  return out;
}

Status pose_frames(const rig::RigData& rig, std::span<const rig::Pose> poses,
                   rig::Skinning skinning, int thread_count,
                   const std::function<Status(std::size_t, const GaussianCloud&)>& on_posed) {
  const rig::Skinning used = rig.weights ? skinning : rig::Skinning::kHard;
  const auto rest = rig::rig_joint_positions(rig.skeleton);
  GaussianCloud posed;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (Status s = rig::pose_avatar(rig, rest, poses[k], used, thread_count, posed); !s) return s;
    if (Status s = on_posed(k, posed); !s) return s;
  }
  return Status::ok();
}

Status render_frames(const rig::RigData& rig, std::span<const rig::Pose> poses,
                     rig::Skinning skinning, const render::Camera& camera,
                     const render::RenderOptions& options,
                     const std::function<Status(std::size_t, const io::Image&)>& on_frame) {
  if (Status s = options.validate(); !s) return s;
  render::Renderer renderer;
  render::Frame frame;
  return pose_frames(rig, poses, skinning, options.thread_count,
                     [&](std::size_t k, const GaussianCloud& posed) {
                       if (Status s = renderer.render(posed, camera, options, &frame); !s)
                         return s;
                       return on_frame(k, render::to_image(frame));
                     });
}

}  // namespace splatrig::motion
