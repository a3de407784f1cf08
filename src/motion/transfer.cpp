#include "splatrig/motion/transfer.h"

#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "splatrig/core/landmark_ids.h"

namespace splatrig::motion {

SourceFrames frames_from_track(const PoseTrack& track) {
  SourceFrames s;
  s.source = track.source;
  s.fps = track.fps;
  for (const TrackedFrame& f : track.frames) {
    ObservedJoints o;
    for (std::size_t j = 0; j < 33; ++j) o[j] = f.world_rig[j];
    s.frames.push_back(o);
    s.t_s.push_back(f.t_s);
    s.filled.push_back(f.filled);
  }
  return s;
}

namespace {

// Rig axes for a source in its own frame: up is the axis nearest to hips -> shoulders in the
// rest pose (rest_lm; +y when the rest does not tell), left is the first frame's left hip minus
// right hip, made perpendicular to up; facing = left x up.
Result<Eigen::Matrix3d> source_to_rig(const MappedPositions& rest_lm,
                                      const MappedPositions& first,
                                      const std::string& source) {
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  namespace lm = landmark;
  if (rest_lm[lm::kLeftHip] && rest_lm[lm::kRightHip] && rest_lm[lm::kLeftShoulder] &&
      rest_lm[lm::kRightShoulder]) {
    const Eigen::Vector3d v = 0.5 * (*rest_lm[lm::kLeftShoulder] + *rest_lm[lm::kRightShoulder]) -
                              0.5 * (*rest_lm[lm::kLeftHip] + *rest_lm[lm::kRightHip]);
    Eigen::Index axis = 0;
    v.cwiseAbs().maxCoeff(&axis);
    if (v.norm() > 0) up = Eigen::Vector3d::Unit(axis) * (v[axis] > 0 ? 1.0 : -1.0);
  }
  if (!first[lm::kLeftHip] || !first[lm::kRightHip])
    return format_error(source + ": the hips (left_hip, right_hip) are not mapped");
  Eigen::Vector3d left = *first[lm::kLeftHip] - *first[lm::kRightHip];
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9)
    return format_error(source + ": the hips coincide in the first frame used");
  left.normalize();
  Eigen::Matrix3d to_rig;
  to_rig.row(0) = left.transpose();
  to_rig.row(1) = up.transpose();
  to_rig.row(2) = left.cross(up).transpose();
  return to_rig;
}

// Appends one frame of landmarks (source frame) at time t in rig axes, fixing the axes from the
// first frame appended (source_to_rig).
Status append_frame(SourceFrames& s, std::optional<Eigen::Matrix3d>& to_rig,
                    const MappedPositions& rest_lm,
                    const MappedPositions& lm, double t) {
  if (!to_rig) {
    Result<Eigen::Matrix3d> r = source_to_rig(rest_lm, lm, s.source);
    if (!r) return r.status();
    to_rig = *r;
  }
  ObservedJoints o;
  for (std::size_t j = 0; j < o.size(); ++j)
    if (lm[j]) o[j] = *to_rig * *lm[j];
  s.frames.push_back(o);
  s.t_s.push_back(t);
  s.filled.push_back(false);
  return Status::ok();
}

}  // namespace

Result<SourceFrames> frames_from_bvh(const BvhClip& clip, const BvhMapping& mapping, double start_s,
                                     double end_s, int every) {
  if (every < 1) return usage_error("--every must be >= 1");
  SourceFrames s;
  s.source = clip.source_name;
  s.fps = 1.0 / clip.frame_time_s / every;
  // Up: BVH files are usually +y up, but some (MakeHuman's, from Blender) are +z up. The rest
  // pose (every channel 0) stands the skeleton up in its file frame.
  BvhClip rest = clip;
  rest.frame_count = 1;
  rest.values.assign(static_cast<std::size_t>(clip.channel_count), 0.0);
  const auto rest_lm = bvh_landmarks(rest, mapping, 0);
  std::optional<Eigen::Matrix3d> to_rig;
  int in_range = 0;
  for (int f = 0; f < clip.frame_count; ++f) {
    const double t = f * clip.frame_time_s;
    if (t < start_s) continue;
    if (t >= end_s) break;
    if (in_range++ % every != 0) continue;
    if (Status st = append_frame(s, to_rig, rest_lm, bvh_landmarks(clip, mapping, f), t); !st)
      return st;
  }
  if (s.frames.empty())
    return format_error(clip.source_name + ": no frame in the requested time range");
  return s;
}

Result<SourceFrames> frames_from_gltf(const GltfClip& clip, int animation,
                                      const BvhMapping& mapping, double start_s, double end_s,
                                      double fps) {
  if (animation < 0 || static_cast<std::size_t>(animation) >= clip.animations.size())
    return usage_error("glTF: no animation " + std::to_string(animation));
  if (!(fps >= 0) || !std::isfinite(fps)) return usage_error("--fps must be > 0");
  const GltfAnimation& anim = clip.animations[static_cast<std::size_t>(animation)];
  std::vector<double> times;
  if (fps > 0) {
    const double t0 = std::max(start_s, anim.start_s);
    const double t1 = std::min(end_s, anim.end_s);
    for (std::int64_t k = 0;; ++k) {
      const double t = t0 + static_cast<double>(k) / fps;
      if (t > t1 + 1e-9 || t >= end_s || k > 10'000'000) break;
      times.push_back(t);
    }
  } else {
    for (const double t : anim.key_times)
      if (t >= start_s && t < end_s) times.push_back(t);
  }
  if (times.empty())
    return format_error(clip.source_name + ": no key time in the requested time range");
  SourceFrames s;
  s.source = clip.source_name;
  if (fps > 0) {
    s.fps = fps;
  } else {
    s.fps = times.size() > 1
                ? static_cast<double>(times.size() - 1) / (times.back() - times.front())
                : 30.0;
  }
  const auto rest_lm = gltf_landmarks(clip, mapping, gltf_world_transforms(clip, -1, 0));
  std::optional<Eigen::Matrix3d> to_rig;
  for (const double t : times) {
    const auto lm = gltf_landmarks(clip, mapping, gltf_world_transforms(clip, animation, t));
    if (Status st = append_frame(s, to_rig, rest_lm, lm, t); !st) return st;
  }
  return s;
}

Result<TransferResult> transfer(const rig::Skeleton& rest, const SourceFrames& source,
                                const RetargetOptions& options, bool keep_feet_on_floor) {
  Result<motion::Motion> m = retarget_sequence(rest, source.frames, source.fps, options);
  if (!m) return m.status();
  TransferResult r;
  r.motion = std::move(*m);
  r.motion.source = source.source;
  for (std::size_t k = 0; k < r.motion.frames.size() && k < source.t_s.size(); ++k) {
    r.motion.frames[k].t_s = source.t_s[k] - source.t_s.front();
    r.motion.frames[k].filled = source.filled[k];
  }
  // Feet on the floor: each frame's root is raised or lowered so that its lowest foot joint
  // (ankles, heels, toes) is as high as the rest pose's lowest; rotations alone would leave a
  // squatting avatar hanging from its hips.
  const auto rest_joints = rig::rig_joint_positions(rest);
  double rest_floor = rest_joints[landmark::kLeftAnkle].y();
  for (int j = landmark::kLeftAnkle; j <= landmark::kRightFootIndex; ++j)
    rest_floor = std::min(rest_floor, rest_joints[static_cast<std::size_t>(j)].y());
  for (motion::MotionFrame& f : r.motion.frames) {
    Result<rig::Pose> p = rig::pose_from_commands(f.commands);
    if (!p) return p.status();
    if (keep_feet_on_floor) {
      const rig::PosedSkeleton posed = rig::forward_kinematics(rest_joints, *p);
      double lowest = posed.position[landmark::kLeftAnkle].y();
      for (int j = landmark::kLeftAnkle; j <= landmark::kRightFootIndex; ++j)
        lowest = std::min(lowest, posed.position[static_cast<std::size_t>(j)].y());
      f.root_translation = Eigen::Vector3d(0, rest_floor - lowest, 0);
      p->root_translation = f.root_translation;
    }
    r.poses.push_back(*p);
  }
  Result<BoneAngleStats> e = bone_angle_errors(rest, r.poses, source.frames);
  if (!e) return e.status();
  r.limb_error = *e;
  Result<BoneAngleStats> torso = torso_angle_errors(rest, r.poses, source.frames);
  if (!torso) return torso.status();
  r.torso_error = *torso;
  return r;
}

std::string skeletons_json(const rig::Skeleton& rest, const SourceFrames& source,
                           const TransferResult& result) {
  nlohmann::ordered_json j;
  j["format"] = "splatrig.skeletons/2";
  j["fps"] = result.motion.fps;
  j["source"] = source.source;
  const auto rest_joints = rig::rig_joint_positions(rest);
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < result.poses.size(); ++k) {
    const rig::PosedSkeleton posed = rig::forward_kinematics(rest_joints, result.poses[k]);
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    for (const Eigen::Vector3d& p : posed.position) joints.push_back({p.x(), p.y(), p.z()});
    nlohmann::ordered_json observed = nlohmann::ordered_json::array();
    for (const auto& o : source.frames[k])
      observed.push_back(o ? nlohmann::ordered_json({o->x(), o->y(), o->z()})
                           : nlohmann::ordered_json());
    frames.push_back({{"t", motion::frame_time(result.motion, k)},
                      {"filled", k < source.filled.size() && source.filled[k]},
                      {"joints", joints},
                      {"source_joints", observed}});
  }
  j["frames"] = frames;
  return j.dump(1) + "\n";
}

}  // namespace splatrig::motion
