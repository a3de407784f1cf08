// What the rig commands (align, bind, pose, animate) share: output path checks, the fixed camera
// framed on the rest avatar, rotation commands from the command line, all-or-nothing outputs.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/handoff/gltf_avatar.h"
#include "splatrig/io/image.h"
#include "splatrig/motion/animation.h"
#include "splatrig/render/camera.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/rig_posing.h"
#include "splatrig/rig/skinning.h"

namespace splatrig::cli {

// kUsage naming `option` unless path ends in .ply or .splat (what write_splat_file writes;
// .compressed.ply ends in .ply).
Status check_splat_output(const std::string& path, const char* option);
// kUsage naming `option` unless path ends in .png, .jpg or .jpeg.
Status check_image_output(const std::string& path, const char* option);

// The commands of an optional commands file (pose.json, read first) followed by the --rotate
// strings in order ("24:x:-75"). kUsage for a bad --rotate (naming it), the reader's error for a
// bad file.
Result<std::vector<rig::RotationCommand>> gather_commands(const std::string& commands_file,
                                                          const std::vector<std::string>& rotate);

// Files written so far; removed again on destruction unless keep() was called, so a failed run
// leaves nothing behind.
class OutputGuard {
 public:
  OutputGuard() = default;
  OutputGuard(const OutputGuard&) = delete;
  OutputGuard& operator=(const OutputGuard&) = delete;
  ~OutputGuard();
  // Records path when s is ok (it was written); returns s.
  Status add(Status s, const std::string& path);
  void keep() { keep_ = true; }

 private:
  std::vector<std::string> paths_;
  bool keep_ = false;
};

// --weights hard|smooth: with smooth, rig::add_smooth_weights(); hard leaves rig.weights empty.
// kUsage for another word.
Status add_skin_weights(rig::RigData& rig, const std::string& weights_option, int threads);

// Weight pictures for inspection, when the rig has weights: "weights_<joint name>.png" for the
// shoulders, elbows, hips and knees (the weight of the bones each moves; heat colours), front
// view, `height` pixels high (width 3/4).
Result<std::vector<std::pair<std::string, io::Image>>> weight_pictures(const rig::RigData& rig,
                                                                       int height, int threads);

// Pictures of what moves with what, `height` pixels high (width 3/4 per view), named with
// `prefix` ("" for bind, "report/" for rig): segmentation_side.png and segmentation_back.png
// (bone colours as segmentation.png, from the avatar's left and from behind) and contact.png
// (front | left | back: orange where contact-aware binding ruled a touching body region out,
// magenta for Gaussians attached rigidly to a joint, grey elsewhere).
Result<std::vector<std::pair<std::string, io::Image>>> binding_pictures(const rig::RigData& rig,
                                                                        const std::string& prefix,
                                                                        int height, int threads);

// `video` (any channels, scaled to height h) on the left, `avatar` (RGB, at most h rows) on the
// right: transfer's source frame next to the avatar, pose's hard binding next to skinning.
io::Image side_by_side(const io::Image& video, const io::Image& avatar, int h);

// --weights VALUE: true for smooth, false for hard; kUsage else.
Result<bool> parse_weights_option(const std::string& value);

// --binding VALUE: true for contact (contact-aware binding), false for nearest; kUsage else.
Result<bool> parse_binding_option(const std::string& value);

// bind's and rig's --binding contact|nearest and repeatable --attach SELECTION:JOINT.
void add_binding_options(CLI::App* sub, std::string& binding, std::vector<std::string>& attach);

// Parses every --attach specification (rig/attachment.h); the first error.
Result<std::vector<rig::Attachment>> parse_attachments(const std::vector<std::string>& specs);

// The contact-aware binding's figures for reports: a line (and one per reach or prop), and a
// JSON object {"reached", "changed", "by_model", "by_patch", "normals_used", "flat_fraction",
// "normals_flipped", "normals_by_open_air", "normals_sure" (contact_binding.h), "model_ms",
// "patch_ms", "step_ms" (each step's wall time: nearest, normals, graph, orient, fit, decide,
// patches), "props"}.
std::string contact_summary(const rig::ContactBinding& contact);
nlohmann::ordered_json contact_json(const rig::ContactBinding& contact);

// The joints commands name, for --help: "Joints (id name = VRM humanoid = Mixamo): 0 nose, ...,
// 11 left_shoulder = leftUpperArm = mixamorig:LeftArm, ...".
std::string joint_names_help();

// --motion files (motions or poses, motion::read_motion_or_pose), each named after its file's stem
// (made unique with _<index>): what export and view play.
Result<std::vector<handoff::NamedMotion>> read_named_motions(const std::vector<std::string>& paths);

}  // namespace splatrig::cli
