// splatrig pose RIG_DIR [--rotate J:AXIS:DEG]... [--commands pose.json] -o posed.ply
//   [--png posed.png] [--compare-png hard_vs_smooth.png] [--save-commands pose.json]
//   [--width W --height H] [--background R,G,B]
//   [--sh-degree N] [--threads N]
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "render_settings.h"
#include "rig_common.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::cli {

namespace {

constexpr int kDefaultSide = 768;

struct PoseArgs {
  std::string rig, output, png, compare_png, commands_file, save_commands, skinning = "dqs";
  std::vector<std::string> rotate;
  double yaw = 0;
  RenderSettings settings;
};

int run_pose(const PoseArgs& a) {
  if (Status s = check_splat_output(a.output, "-o"); !s) return report(s);
  if (!a.png.empty())
    if (Status s = check_image_output(a.png, "--png"); !s) return report(s);
  if (!a.compare_png.empty())
    if (Status s = check_image_output(a.compare_png, "--compare-png"); !s) return report(s);
  Result<render::RenderOptions> options = render_options(a.settings);
  if (!options) return report(options.status());
  if (!std::isfinite(a.yaw)) return report(usage_error("--yaw must be a finite angle in degrees"));
  int width = 0, height = 0;
  resolve_size(a.settings, kDefaultSide, &width, &height);
  // --rotate strings are checked before anything is read.
  if (Result<std::vector<rig::RotationCommand>> c = gather_commands("", a.rotate); !c)
    return report(c.status());
  Result<std::vector<rig::RotationCommand>> commands = gather_commands(a.commands_file, a.rotate);
  if (!commands) return report(commands.status());
  if (commands->empty())
    return report(usage_error("no rotation: give --rotate JOINT:AXIS:DEG or --commands FILE"));
  Result<rig::Pose> pose = rig::pose_from_commands(*commands);
  if (!pose) return report(pose.status());

  Result<rig::Skinning> mode = rig::parse_skinning(a.skinning);
  if (!mode) return report(mode.status());
  Result<rig::RigData> r = rig::read_rig_dir(a.rig);
  if (!r) return report(r.status());
  GaussianCloud posed;
  if (Status s = rig::pose_avatar(*r, rig::rig_joint_positions(r->skeleton), *pose, *mode,
                             a.settings.threads, posed);
      !s)
    return report(s);

  // The posed avatar is rendered once, for --png and for the right half of --compare-png.
  render::Frame frame;
  const render::Camera camera = motion::animation_camera(r->avatar, width, height, a.yaw);
  render::Renderer renderer;
  if (!a.png.empty() || !a.compare_png.empty())
    if (Status s = renderer.render(posed, camera, *options, &frame); !s) return report(s);
  // Hard binding on the left, the chosen skinning on the right, same camera.
  io::Image compare;
  if (!a.compare_png.empty()) {
    GaussianCloud hard;
    if (Status s = rig::pose_avatar(*r, rig::rig_joint_positions(r->skeleton), *pose,
                               rig::Skinning::kHard, a.settings.threads, hard);
        !s)
      return report(s);
    render::Frame left;
    if (Status s = renderer.render(hard, camera, *options, &left); !s) return report(s);
    compare = side_by_side(render::to_image(left), render::to_image(frame), frame.height);
  }
  OutputGuard written;
  if (Status s = written.add(io::write_splat_file(posed, a.output), a.output); !s) return report(s);
  if (!a.png.empty())
    if (Status s = written.add(io::write_image(render::to_image(frame), a.png), a.png); !s)
      return report(s);
  if (!a.compare_png.empty())
    if (Status s = written.add(io::write_image(compare, a.compare_png), a.compare_png); !s)
      return report(s);
  if (!a.save_commands.empty())
    if (Status s =
            written.add(rig::write_commands_json(*commands, a.save_commands), a.save_commands);
        !s)
      return report(s);
  written.keep();
  for (const auto& c : *commands) std::printf("%s\n", rig::command_to_string(c).c_str());
  std::fprintf(stderr, "splatrig: posed %zu Gaussians with %zu rotations, wrote %s%s%s\n",
               posed.size(), commands->size(), a.output.c_str(), a.png.empty() ? "" : " and ",
               a.png.c_str());
  return kExitOk;
}

}  // namespace

void add_pose_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<PoseArgs>();
  CLI::App* sub = app.add_subcommand(
      "pose",
      "Pose a rig: apply rotation commands in order (each turns the subtree below a joint "
      "about that joint's current position, about an axis of the rig frame: x = the avatar's "
      "left, y = up, z = facing; right-hand rule, degrees) and write the posed avatar, and "
      "optionally a front render from the camera framed on the rest avatar. Example: --rotate "
      "24:x:-75 --rotate 26:x:45 kicks the right leg forward and bends its knee.");
  sub->add_option("RIG_DIR", args->rig, "Rig directory written by `bind`")->required();
  sub->add_option("--rotate", args->rotate,
                  "JOINT:AXIS:DEG, repeatable, applied in order after --commands. JOINT: id 0..40 "
                  "(33 pelvis, 34 neck) or name (right_hip, or the standard rightUpperLeg, "
                  "mixamorig:RightUpLeg: listed below); AXIS: x, y, z or ax,ay,az")
      ->allow_extra_args(false);
  sub->add_option("--commands", args->commands_file,
                  "Commands JSON (an array of {joint, axis, angle} or splatrig.pose/1)");
  sub->add_option("-o,--output", args->output, "Posed avatar, .ply or .splat (atomic)")->required();
  sub->add_option("--skinning", args->skinning,
                  "hard (each Gaussian follows its bone), lbs (linear blend) or dqs (dual "
                  "quaternions, default) with the rig's smooth weights; a rig without weights.bin "
                  "is posed hard")
      ->capture_default_str();
  sub->add_option("--png", args->png, "Also render the posed avatar (front, rest framing)");
  sub->add_option("--compare-png", args->compare_png,
                  "Also render hard binding (left) next to --skinning (right), same camera: "
                  "where the joints tear and where they don't");
  sub->add_option("--save-commands", args->save_commands,
                  "Also write the commands used as splatrig.pose/1 JSON");
  sub->add_option("--yaw", args->yaw,
                  "Turn the camera about +y towards the avatar's left, degrees (default 0: front)");
  add_render_settings(sub, &args->settings, kDefaultSide);
  sub->footer(joint_names_help() + "\n\n" + kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_pose(*args); }; });
}

}  // namespace splatrig::cli
