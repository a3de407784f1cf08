// splatrig export RIG -o avatar.glb [--motion M.json]... [--mode skin|parts|both] [--fps F]
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "splatrig/handoff/gltf_avatar.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::cli {

namespace {

struct ExportArgs {
  std::string rig, output, mode = "skin";
  std::vector<std::string> motions;
  double fps = 0;
};

// A motion file (splatrig.motion/1: an object with "frames"), or a pose file (commands, as
// `pose --save-commands` writes): one frame at t = 0.
Result<rig::Motion> read_motion_or_pose(const std::string& path) {
  Result<io::FileBytes> bytes = io::FileBytes::open(path);
  if (!bytes) return bytes.status();
  const auto span = bytes->bytes();
  const std::string_view text(reinterpret_cast<const char*>(span.data()), span.size());
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object() && j.contains("frames")) return rig::parse_motion_json(text, path);
  Result<std::vector<rig::RotationCommand>> commands = rig::parse_commands_json(text, path);
  if (!commands) return commands.status();
  rig::Motion m;
  m.frames.push_back({*commands});
  m.frames.back().t_s = 0;
  m.source = path;
  return m;
}

int run_export(const ExportArgs& a) {
  const std::string ext = io::lower_extension(a.output);
  if (ext != ".glb" && ext != ".gltf")
    return report(usage_error("-o must end in .glb or .gltf").with_file(a.output));
  Result<handoff::ExportMode> mode = handoff::parse_export_mode(a.mode);
  if (!mode) return report(mode.status());
  if (a.fps != 0 && !(a.fps > 0 && a.fps <= 1000))
    return report(usage_error("--fps must be in (0, 1000]"));
  Result<rig::RigData> rig = rig::read_rig_dir(a.rig);
  if (!rig) return report(rig.status());
  if (*mode != handoff::ExportMode::kParts && !rig->weights)
    return report(usage_error("the rig has no smooth weights (weights.bin), so it cannot be "
                              "skinned; --mode parts exports it as rigid parts")
                      .with_file(a.rig));
  std::vector<handoff::NamedMotion> motions;
  for (const std::string& path : a.motions) {
    Result<rig::Motion> m = read_motion_or_pose(path);
    if (!m) return report(m.status());
    std::string name = std::filesystem::path(path).stem().string();
    for (const handoff::NamedMotion& other : motions)
      if (other.name == name) name += "_" + std::to_string(motions.size());
    motions.push_back({name, std::move(*m)});
  }
  Status s = io::write_file_atomic(a.output, [&](std::FILE* out) {
    return handoff::write_gltf_avatar(*rig, motions, {.mode = *mode, .fps = a.fps}, out,
                                      ext == ".glb");
  });
  if (!s) return report(s.file().empty() ? std::move(s).with_file(a.output) : s);
  std::fprintf(stderr, "splatrig: wrote %s (%zu Gaussians, %s, %zu animation%s)\n",
               a.output.c_str(), rig->avatar.size(),
               *mode == handoff::ExportMode::kSkin    ? "skinned (smooth weights)"
               : *mode == handoff::ExportMode::kParts ? "rigid parts"
                                                      : "skinned, and rigid parts hidden",
               motions.size(), motions.size() == 1 ? "" : "s");
  return kExitOk;
}

}  // namespace

void add_export_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand(
      "export",
      "Write a rigged avatar as one glTF file for engines and viewers: its splats "
      "(KHR_gaussian_splatting) on the rig's joints (VRM humanoid names: hips, spine, "
      "leftUpperArm, ...) and each --motion as a glTF animation (joint rotations, LINEAR, at the "
      "motion's frame times or --fps; the root's travel on the hips). --mode skin: one skinned "
      "splat primitive (the rig's smooth weights as JOINTS_0/WEIGHTS_0, 4 influences), for "
      "loaders that skin splats. parts: the Gaussians split by their bone into one primitive per "
      "joint node, which every KHR_gaussian_splatting loader animates (the look of --skinning "
      "hard). both: skin, plus the parts under the node splatrig_parts, hidden "
      "(KHR_node_visibility) for users to switch.");
  sub->add_option("RIG", args->rig, "Rig directory (written by bind or rig)")->required();
  sub->add_option("-o,--output", args->output, "Output .glb (binary) or .gltf (embedded buffer)")
      ->required();
  sub->add_option("--motion", args->motions,
                  "Motion JSON (splatrig.motion/1, e.g. transfer output) or a pose (commands, "
                  "e.g. pose --save-commands: a one-frame animation); repeatable, each becomes an "
                  "animation named after its file");
  sub->add_option("--mode", args->mode, "skin (default), parts or both")
      ->check(CLI::IsMember({"skin", "parts", "both"}));
  sub->add_option("--fps", args->fps,
                  "Resample every motion at this rate (frames per second; default: the "
                  "motion's own frames)");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_export(*args); }; });
}

}  // namespace splatrig::cli
