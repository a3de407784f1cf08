#include "rig_common.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "splatrig/io/file_bytes.h"
#include "splatrig/motion/motion.h"
#include "splatrig/render/renderer.h"

namespace splatrig::cli {

namespace fs = std::filesystem;

Status check_splat_output(const std::string& path, const char* option) {
  const std::string ext = io::lower_extension(path);
  if (ext == ".ply" || ext == ".splat") return Status::ok();
  return usage_error(std::string(option) + " '" + path +
                     "': avatars are written as .ply, .compressed.ply or .splat");
}

Status check_image_output(const std::string& path, const char* option) {
  const std::string ext = io::lower_extension(path);
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") return Status::ok();
  return usage_error(std::string(option) + " '" + path +
                     "': images are written as .png, .jpg or .jpeg");
}

Result<std::vector<rig::RotationCommand>> gather_commands(const std::string& commands_file,
                                                          const std::vector<std::string>& rotate) {
  std::vector<rig::RotationCommand> commands;
  if (!commands_file.empty()) {
    Result<std::vector<rig::RotationCommand>> read = rig::read_commands_json(commands_file);
    if (!read) return read.status();
    commands = std::move(*read);
  }
  for (const std::string& text : rotate) {
    Result<rig::RotationCommand> c = rig::parse_command_string(text);
    if (!c) return usage_error("--rotate: " + c.status().message());
    commands.push_back(*c);
  }
  return commands;
}

OutputGuard::~OutputGuard() {
  if (keep_) return;
  for (const auto& p : paths_) std::remove(p.c_str());
}

Status OutputGuard::add(Status s, const std::string& path) {
  if (s) paths_.push_back(path);
  return s;
}

Status add_skin_weights(rig::RigData& rig, const std::string& weights_option, int threads) {
  if (weights_option == "hard") {
    rig.weights.reset();
    return Status::ok();
  }
  if (Result<bool> smooth = parse_weights_option(weights_option); !smooth) return smooth.status();
  return rig::add_smooth_weights(rig, threads);
}

Result<std::vector<std::pair<std::string, io::Image>>> weight_pictures(const rig::RigData& rig,
                                                                       int height, int threads) {
  std::vector<std::pair<std::string, io::Image>> out;
  if (!rig.weights) return out;
  const render::Camera camera = motion::animation_camera(rig.avatar, height * 3 / 4, height);
  render::RenderOptions ro;
  ro.thread_count = threads;
  render::Renderer renderer;
  render::Frame frame;
  GaussianCloud painted = rig::paint_copy(rig.avatar);
  for (const int joint : {11, 12, 13, 14, 23, 24, 25, 26}) {
    if (Status s = rig::paint_weight(painted, *rig.weights, joint); !s) return s;
    if (Status s = renderer.render(painted, camera, ro, &frame); !s) return s;
    out.emplace_back(std::string("weights_") + rig::joint_name(joint) + ".png",
                     render::to_image(frame));
  }
  return out;
}

Result<std::vector<std::pair<std::string, io::Image>>> binding_pictures(const rig::RigData& rig,
                                                                        const std::string& prefix,
                                                                        int height, int threads) {
  std::vector<std::pair<std::string, io::Image>> out;
  render::RenderOptions ro;
  ro.thread_count = threads;
  render::Renderer renderer;
  render::Frame frame;
  const int width = height * 3 / 4;
  GaussianCloud painted = rig::paint_copy(rig.avatar);
  if (Status s = rig::paint_segmentation(painted, rig.binding); !s) return s;
  for (const auto& [name, yaw] : {std::pair<const char*, double>{"segmentation_side.png", 90.0},
                                  {"segmentation_back.png", 180.0}}) {
    if (Status s = renderer.render(
            painted, motion::animation_camera(rig.avatar, width, height, yaw), ro, &frame);
        !s)
      return s;
    out.emplace_back(prefix + name, render::to_image(frame));
  }
  // contact.png: three views side by side.
  for (std::size_t i = 0; i < painted.size(); ++i) {
    const std::uint8_t m = rig.ruled_out.empty() ? 0 : rig.ruled_out[i];
    const std::array<float, 3> rgb = (m & rig::kRigidBit) ? std::array<float, 3>{0.9f, 0.2f, 0.9f}
                                     : m != 0             ? std::array<float, 3>{1.0f, 0.55f, 0.1f}
                                              : std::array<float, 3>{0.55f, 0.55f, 0.55f};
    rig::paint_flat_colour(painted, i, rgb);
  }
  io::Image sheet;
  sheet.width = 3 * width;
  sheet.height = height;
  sheet.channels = 3;
  sheet.pixels.assign(static_cast<std::size_t>(sheet.width) * height * 3, 0);
  int slot = 0;
  for (const double yaw : {0.0, 90.0, 180.0}) {
    if (Status s = renderer.render(
            painted, motion::animation_camera(rig.avatar, width, height, yaw), ro, &frame);
        !s)
      return s;
    const io::Image img = render::to_image(frame);
    for (int y = 0; y < height; ++y)
      std::copy(img.row(y), img.row(y) + width * 3, sheet.row(y) + slot * width * 3);
    ++slot;
  }
  out.emplace_back(prefix + "contact.png", std::move(sheet));
  return out;
}

io::Image side_by_side(const io::Image& video, const io::Image& avatar, int h) {
  const int vw = std::max(
      1, static_cast<int>(std::lround(static_cast<double>(video.width) * h / video.height)));
  io::Image out;
  out.width = vw + avatar.width;
  out.height = h;
  out.pixels.assign(static_cast<std::size_t>(out.width) * h * 3, 0);
  for (int y = 0; y < h; ++y) {
    const int sy = std::min(video.height - 1, y * video.height / h);
    for (int x = 0; x < vw; ++x) {
      const int sx = std::min(video.width - 1, x * video.width / vw);
      const std::uint8_t* s = video.row(sy) + sx * video.channels;
      std::uint8_t* d = out.row(y) + x * 3;
      d[0] = s[0];
      d[1] = s[1];
      d[2] = s[2];
    }
    if (y < avatar.height)
      std::copy(avatar.row(y), avatar.row(y) + avatar.width * 3, out.row(y) + vw * 3);
  }
  return out;
}

Result<bool> parse_weights_option(const std::string& value) {
  if (value != "smooth" && value != "hard")
    return usage_error("--weights '" + value + "': expected smooth or hard");
  return value == "smooth";
}

Result<bool> parse_binding_option(const std::string& value) {
  if (value != "contact" && value != "nearest")
    return usage_error("--binding '" + value + "': expected contact or nearest");
  return value == "contact";
}

void add_binding_options(CLI::App* sub, std::string& binding, std::vector<std::string>& attach) {
  sub->add_option("--binding", binding,
                  "Which bone each Gaussian follows: contact (default: the body part whose "
                  "surface it lies on, so arms resting on the torso, thighs together or a hand on "
                  "the thigh stay apart when posed) or nearest (the nearest bone segment only)")
      ->capture_default_str();
  sub->add_option("--attach", attach,
                  "Bind a selection rigidly to a joint (a prop held in a hand): SELECTION:JOINT "
                  "with SELECTION a sphere x,y,z,r or a box x0,y0,z0,x1,y1,z1 in the rig frame "
                  "(the rig's avatar.ply, metres), or a file of Gaussian indices (the avatar's "
                  "order); JOINT an id or name (right_wrist). Repeatable; recorded in rig.json. A "
                  "negative first number needs '=': --attach=-0.2,1,0.1,0.1:16")
      ->allow_extra_args(false);
}

Result<std::vector<rig::Attachment>> parse_attachments(const std::vector<std::string>& specs) {
  std::vector<rig::Attachment> out;
  for (const std::string& spec : specs) {
    Result<rig::Attachment> a = rig::parse_attachment(spec);
    if (!a) return a.status();
    out.push_back(std::move(*a));
  }
  return out;
}

std::string contact_summary(const rig::ContactBinding& c) {
  if (!c.normals_used) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "binding: nearest bone (only %.1f %% of the Gaussians are flat: no usable "
                  "normals for contact-aware binding)",
                  100.0 * c.flat_fraction);
    return line;
  }
  char line[300];
  std::snprintf(line, sizeof line,
                "binding: contact-aware, %zu Gaussians moved to another body part than the "
                "nearest bone's (%zu by the part surfaces, %zu by surface patches; %.0f + %.0f ms)",
                c.changed, c.by_model, c.by_patch, c.model_ms, c.patch_ms);
  std::string out = line;
  if (c.reached > 0)
    out += "\nreach: " + std::to_string(c.reached) +
           " Gaussians farther than --max-distance from every bone, but within a bone's reach "
           "(max distance + its thickness), are bound to it";
  for (const rig::Attachment& a : c.props)
    out += "\nprop: " + std::to_string(a.gaussians) + " Gaussians held by the " +
           rig::joint_name(a.joint) + " (a compact cluster off every body surface), rigid with it";
  return out;
}

namespace {
nlohmann::ordered_json props_json(const std::vector<rig::Attachment>& props) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const rig::Attachment& p : props)
    a.push_back(
        {{"joint", p.joint}, {"joint_name", rig::joint_name(p.joint)}, {"gaussians", p.gaussians}});
  return a;
}
}  // namespace

nlohmann::ordered_json contact_json(const rig::ContactBinding& c) {
  return {{"reached", c.reached},
          {"changed", c.changed},
          {"by_model", c.by_model},
          {"by_patch", c.by_patch},
          {"normals_used", c.normals_used},
          {"flat_fraction", c.flat_fraction},
          {"normals_flipped", c.flipped},
          {"normals_by_open_air", c.open_air},
          {"normals_sure", c.oriented},
          {"model_ms", c.model_ms},
          {"patch_ms", c.patch_ms},
          {"step_ms",
           {{"nearest", c.nearest_ms},
            {"normals", c.normals_ms},
            {"graph", c.graph_ms},
            {"orient", c.orient_ms},
            {"fit", c.fit_ms},
            {"decide", c.decide_ms},
            {"patches", c.patch_ms}}},
          {"props", props_json(c.props)}};
}

std::string joint_names_help() {
  std::string out =
      "Joints (id name, and the standard bone names commands also take, VRM humanoid = "
      "Mixamo):";
  for (int j = 0; j < rig::kRigJointCount; ++j) {
    out += (j ? ", " : " ") + std::to_string(j) + " " + rig::joint_name(j);
    if (const char* vrm = rig::vrm_bone_name(j))
      out += std::string(" = ") + vrm + " = mixamorig:" + rig::mixamo_bone_name(j);
  }
  return out + ".";
}

Result<std::vector<handoff::NamedMotion>> read_named_motions(
    const std::vector<std::string>& paths) {
  std::vector<handoff::NamedMotion> motions;
  for (const std::string& path : paths) {
    Result<motion::Motion> m = motion::read_motion_or_pose(path);
    if (!m) return m.status();
    std::string name = std::filesystem::path(path).stem().string();
    for (const handoff::NamedMotion& other : motions)
      if (other.name == name) name += "_" + std::to_string(motions.size());
    motions.push_back({name, std::move(*m)});
  }
  return motions;
}

}  // namespace splatrig::cli
