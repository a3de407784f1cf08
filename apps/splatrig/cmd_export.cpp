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
#include "splatrig/handoff/web_viewer.h"
#include "rig_common.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/motion/motion.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::cli {

namespace {

struct ExportArgs {
  std::string rig, output, html, mode = "skin";
  std::vector<std::string> motions;
  double fps = 0;
};

// export --html DIR: the browser player's folder (handoff/web_viewer.h).
int run_export_html(const ExportArgs& a) {
  Result<rig::RigData> rig = rig::read_rig_dir(a.rig);
  if (!rig) return report(rig.status());
  Result<std::vector<handoff::NamedMotion>> motions = read_named_motions(a.motions);
  if (!motions) return report(motions.status());
  Result<std::uint64_t> bytes = handoff::write_viewer(*rig, *motions, a.html);
  if (!bytes) return report(bytes.status());
  std::fprintf(stderr,
               "splatrig: wrote the player to %s (%zu Gaussians, %zu motion%s, %.1f MB of rig "
               "data, %.1f bytes per Gaussian); serve the folder with any web server, e.g. "
               "`python3 -m http.server -d %s`, or use `splatrig view %s`\n",
               a.html.c_str(), rig->avatar.size(), motions->size(), motions->size() == 1 ? "" : "s",
               static_cast<double>(*bytes) / 1e6,
               static_cast<double>(*bytes) / static_cast<double>(std::max<std::size_t>(1, rig->avatar.size())),
               a.html.c_str(), a.rig.c_str());
  return kExitOk;
}

int run_export(const ExportArgs& a) {
  if (!a.html.empty() && !a.output.empty())
    return report(usage_error("give -o FILE.glb or --html DIR, not both"));
  if (!a.html.empty()) return run_export_html(a);
  if (a.output.empty()) return report(usage_error("give -o FILE.glb (or --html DIR)"));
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
  Result<std::vector<handoff::NamedMotion>> named = read_named_motions(a.motions);
  if (!named) return report(named.status());
  const std::vector<handoff::NamedMotion>& motions = *named;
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
  sub->add_option("-o,--output", args->output, "Output .glb (binary) or .gltf (embedded buffer)");
  sub->add_option("--html", args->html,
                  "Instead of -o: write the browser player and pose editor as a static folder "
                  "(index.html, the rig, three.js and Spark from the npm cache) that any web "
                  "server can host; `splatrig view` serves the same page");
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
