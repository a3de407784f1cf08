// motion.json and interpolation between frames.
#include "splatrig/motion/motion.h"

#include <cmath>

#include "splatrig/io/file_bytes.h"

// Rotation commands in JSON, shared with pose files (private to src/rig).
#include "../rig/command_json.h"

namespace splatrig::motion {

namespace detail = rig::detail;
using rig::Pose;
using rig::RotationCommand;

namespace {

using detail::field_error;
using detail::Json;

constexpr const char* kMotionFormat = "splatrig.motion/1";

Result<Motion> parse_document(const Json& root) {
  if (!root.is_object()) return format_error("not a motion (expected a JSON object)");
  if (Status s = detail::check_format(root, kMotionFormat, true); !s) return s;
  Motion m;
  Result<const Json*> fps = detail::member(root, "", "fps");
  if (!fps) return fps.status();
  Result<double> f = detail::finite_number(**fps, "fps");
  if (!f) return f.status();
  if (!(*f > 0)) return field_error("fps", "must be > 0");
  m.fps = *f;
  Result<const Json*> frames = detail::member(root, "", "frames");
  if (!frames) return frames.status();
  if (!(*frames)->is_array()) return field_error("frames", "must be an array");
  if ((*frames)->empty()) return field_error("frames", "must not be empty");
  for (std::size_t i = 0; i < (*frames)->size(); ++i) {
    const std::string path = detail::index_path("frames", i);
    const Json& frame = (**frames)[i];
    Result<const Json*> list = detail::member(frame, path, "commands");
    if (!list) return list.status();
    auto commands = detail::parse_command_list(**list, detail::child_path(path, "commands"));
    if (!commands) return commands.status();
    MotionFrame mf{std::move(*commands)};
    if (frame.is_object()) {
      if (const auto t = frame.find("t"); t != frame.end()) {
        Result<double> v = detail::finite_number(*t, detail::child_path(path, "t"));
        if (!v) return v.status();
        if (!(*v >= 0)) return field_error(detail::child_path(path, "t"), "must be >= 0");
        if (!m.frames.empty() && m.frames.back().t_s >= 0 && !(*v > m.frames.back().t_s))
          return field_error(detail::child_path(path, "t"), "times must rise from frame to frame");
        mf.t_s = *v;
      }
      if (const auto rt = frame.find("root"); rt != frame.end()) {
        const std::string rp = detail::child_path(path, "root");
        if (!rt->is_array() || rt->size() != 3) return field_error(rp, "must be [x, y, z]");
        for (int a = 0; a < 3; ++a) {
          Result<double> v = detail::finite_number((*rt)[static_cast<std::size_t>(a)], detail::index_path(rp, static_cast<std::size_t>(a)));
          if (!v) return v.status();
          mf.root_translation[a] = *v;
        }
      }
      if (const auto fl = frame.find("filled"); fl != frame.end()) {
        if (!fl->is_boolean()) return field_error(detail::child_path(path, "filled"), "must be true or false");
        mf.filled = fl->get<bool>();
      }
    }
    m.frames.push_back(std::move(mf));
  }
  if (const auto src = root.find("source"); src != root.end()) {
    if (!src->is_string()) return field_error("source", "must be a string");
    m.source = src->get<std::string>();
  }
  return m;
}

bool same_axis(const RotationCommand& a, const RotationCommand& b) {
  return a.joint == b.joint && a.axis == b.axis;
}

}  // namespace

Result<Motion> parse_motion_json(std::string_view text, const std::string& source_name) {
  Result<Json> root = detail::parse_json_text(text, source_name);
  if (!root) return root.status();
  Result<Motion> m = parse_document(*root);
  if (!m) return m.status().with_file(source_name);
  return m;
}

Result<Motion> read_motion_json(const std::string& path) {
  Result<Json> root = detail::read_json_file(path);
  if (!root) return root.status();
  Result<Motion> m = parse_document(*root);
  if (!m) return m.status().with_file(path);
  return m;
}

Result<Motion> read_motion_or_pose(const std::string& path) {
  Result<Json> root = detail::read_json_file(path);
  if (!root) return root.status();
  if (root->is_object() && root->contains("frames")) {
    Result<Motion> m = parse_document(*root);
    if (!m) return m.status().with_file(path);
    return m;
  }
  Result<std::vector<RotationCommand>> commands = rig::read_commands_json(path);
  if (!commands) return commands.status();
  Motion m;
  m.frames.push_back({*commands});
  m.frames.back().t_s = 0;
  m.source = path;
  return m;
}

std::string motion_to_json(const Motion& motion) {
  nlohmann::ordered_json j;
  j["format"] = kMotionFormat;
  j["fps"] = motion.fps;
  if (!motion.source.empty()) j["source"] = motion.source;
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const MotionFrame& f : motion.frames) {
    nlohmann::ordered_json e;
    if (f.t_s >= 0) e["t"] = f.t_s;
    e["commands"] = detail::commands_array(f.commands);
    if (!f.root_translation.isZero(0))
      e["root"] = {f.root_translation.x(), f.root_translation.y(), f.root_translation.z()};
    if (f.filled) e["filled"] = true;
    frames.push_back(e);
  }
  j["frames"] = frames;
  return j.dump(2) + "\n";
}

Status write_motion_json(const Motion& motion, const std::string& path) {
  if (!(motion.fps > 0) || !std::isfinite(motion.fps))
    return usage_error("motion: fps must be a finite number > 0");
  if (motion.frames.empty()) return usage_error("motion: no frames");
  for (const MotionFrame& f : motion.frames)
    for (const RotationCommand& c : f.commands)
      if (Status s = validate_command(c); !s) return s;
  return io::write_text_file_atomic(path, motion_to_json(motion), "motion JSON");
}

const char* interpolation_name(Interpolation mode) {
  return mode == Interpolation::kSlerp ? "slerp" : "angular";
}

Result<Interpolation> parse_interpolation(std::string_view name) {
  if (name == "slerp") return Interpolation::kSlerp;
  if (name == "angular") return Interpolation::kAngular;
  return usage_error("unknown interpolation \"" + std::string(name) +
                     "\" (expected \"slerp\" or \"angular\")");
}

std::vector<RotationCommand> interpolate_commands(std::span<const RotationCommand> a,
                                                  std::span<const RotationCommand> b, double t) {
  std::vector<bool> used(a.size(), false);
  std::vector<RotationCommand> out;
  out.reserve(a.size() + b.size());
  for (const RotationCommand& cb : b) {
    double from = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!used[i] && same_axis(a[i], cb)) {
        used[i] = true;
        from = a[i].angle_deg;
        break;
      }
    }
    RotationCommand c = cb;
    c.angle_deg = (1.0 - t) * from + t * cb.angle_deg;
    out.push_back(c);
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (used[i]) continue;
    RotationCommand c = a[i];
    c.angle_deg = (1.0 - t) * a[i].angle_deg;
    out.push_back(c);
  }
  return out;
}

namespace {

// Every frame's pose (frame_pose), usage_error naming a bad frame.
Result<std::vector<Pose>> key_poses(const Motion& motion) {
  std::vector<Pose> keys;
  keys.reserve(motion.frames.size());
  for (std::size_t f = 0; f < motion.frames.size(); ++f) {
    Result<Pose> p = frame_pose(motion.frames[f]);
    if (!p) return usage_error("frame " + std::to_string(f) + ": " + p.status().message());
    keys.push_back(*p);
  }
  return keys;
}

}  // namespace

Result<std::vector<Pose>> interpolate_motion(const Motion& motion, int steps, Interpolation mode) {
  if (steps < 1) return usage_error("interpolation: steps must be >= 1");
  if (motion.frames.empty()) return usage_error("interpolation: the motion has no frames");
  Result<std::vector<Pose>> key_result = key_poses(motion);
  if (!key_result) return key_result.status();
  const std::vector<Pose>& keys = *key_result;
  std::vector<Pose> out;
  out.reserve((keys.size() - 1) * static_cast<std::size_t>(steps) + 1);
  for (std::size_t f = 0; f + 1 < keys.size(); ++f) {
    for (int s = 0; s < steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      if (s == 0) {
        out.push_back(keys[f]);
      } else if (mode == Interpolation::kSlerp) {
        out.push_back(interpolate_poses(keys[f], keys[f + 1], t));
      } else {
        const std::vector<RotationCommand> c =
            interpolate_commands(motion.frames[f].commands, motion.frames[f + 1].commands, t);
        Result<Pose> p = rig::pose_from_commands(c);
        if (!p) return p.status();
        p->root_translation = (1 - t) * keys[f].root_translation + t * keys[f + 1].root_translation;
        out.push_back(*p);
      }
    }
  }
  out.push_back(keys.back());
  return out;
}

Result<Pose> frame_pose(const MotionFrame& frame) {
  Result<Pose> p = rig::pose_from_commands(frame.commands);
  if (!p) return p.status();
  p->root_translation += frame.root_translation;
  return p;
}

double frame_time(const Motion& motion, std::size_t k) {
  if (k < motion.frames.size() && motion.frames[k].t_s >= 0) return motion.frames[k].t_s;
  return static_cast<double>(k) / motion.fps;
}

Result<std::vector<Pose>> resample_motion(const Motion& motion, double out_fps) {
  if (!(out_fps > 0 && out_fps <= 1000)) return usage_error("resampling: fps must be in (0, 1000]");
  if (motion.frames.empty()) return usage_error("resampling: the motion has no frames");
  Result<std::vector<Pose>> key_result = key_poses(motion);
  if (!key_result) return key_result.status();
  const std::vector<Pose>& keys = *key_result;
  const double t0 = frame_time(motion, 0), t1 = frame_time(motion, keys.size() - 1);
  std::vector<Pose> out;
  std::size_t f = 0;
  for (std::size_t k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) / out_fps;
    if (t > t1 + 1e-9 || out.size() > 10'000'000) break;
    while (f + 1 < keys.size() && frame_time(motion, f + 1) <= t) ++f;
    if (f + 1 >= keys.size()) {
      out.push_back(keys.back());
      continue;
    }
    const double ta = frame_time(motion, f), tb = frame_time(motion, f + 1);
    const double u = tb > ta ? (t - ta) / (tb - ta) : 0;
    out.push_back(u <= 0 ? keys[f] : interpolate_poses(keys[f], keys[f + 1], u));
  }
  return out;
}

}  // namespace splatrig::motion
