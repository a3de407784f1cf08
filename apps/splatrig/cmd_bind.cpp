// splatrig bind AVATAR SKELETON -o RIG_DIR [--bones tree|humanoid|mediapipe] [--no-align]
//   [--max-distance M] [--seg-size PX] [--json] [--threads N]
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "render_settings.h"
#include "rig_common.h"
#include "splatrig/core/transform.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/alignment.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::cli {

namespace {

struct BindArgs {
  std::string avatar, skeleton, output, bones = "humanoid", weights = "smooth", binding = "contact";
  std::vector<std::string> attach;
  bool no_align = false, json = false;
  float max_distance = 0.25f;
  int seg_size = 512;
  int threads = 0;
};

std::string bone_label(const rig::JointPair& b) {
  return std::string(rig::joint_name(b.a)) + "-" + rig::joint_name(b.b);
}

nlohmann::ordered_json report_json(const rig::RigData& r, const std::string& dir,
                                   const rig::Alignment* al,
                                   const std::optional<rig::ContactBinding>& contact) {
  nlohmann::ordered_json j;
  j["format"] = "splatrig.bind_report/1";
  j["rig"] = dir;
  j["bone_set"] = rig::bone_set_name(r.binding.bone_set);
  j["gaussians"] = r.binding.size();
  j["bones"] = r.binding.bone_count;
  j["unbound"] = r.binding.unbound_count();
  j["binding"] = contact ? "contact" : "nearest";
  if (contact) j["contact"] = contact_json(*contact);
  j["aligned"] = al != nullptr;
  if (al) {
    j["alignment_rms_m"] = al->fit.rms;
    j["alignment_scale"] = al->fit.transform.scale;
  }
  const auto bones = rig::bones_of(r.binding.bone_set);
  const std::vector<std::size_t> counts = r.binding.counts_per_bone();
  nlohmann::ordered_json per = nlohmann::ordered_json::array();
  for (std::size_t b = 0; b < bones.size(); ++b)
    per.push_back({{"bone", b},
                   {"joints", {bones[b].a, bones[b].b}},
                   {"name", bone_label(bones[b])},
                   {"gaussians", counts[b]}});
  j["per_bone"] = per;
  return j;
}

void print_report(const rig::RigData& r, const rig::Alignment* al,
                  const std::optional<rig::ContactBinding>& contact) {
  if (al)
    std::printf("aligned: scale %.6g, rms landmark residual %.4f m\n", al->fit.transform.scale,
                al->fit.rms);
  else
    std::printf("aligned: no (--no-align: the avatar is taken to be in the skeleton's frame)\n");
  const auto bones = rig::bones_of(r.binding.bone_set);
  const std::vector<std::size_t> counts = r.binding.counts_per_bone();
  for (std::size_t b = 0; b < bones.size(); ++b)
    std::printf("bone %2zu %-34s %8zu\n", b, bone_label(bones[b]).c_str(), counts[b]);
  std::printf("gaussians %zu, bones %u (%s), unbound %zu\n", r.binding.size(), r.binding.bone_count,
              rig::bone_set_name(r.binding.bone_set), r.binding.unbound_count());
  if (contact) std::printf("%s\n", contact_summary(*contact).c_str());
}

int run_bind(const BindArgs& a) {
  Result<rig::BoneSet> set = rig::parse_bone_set(a.bones);
  if (!set) return report(set.status());
  Result<bool> contact_aware = parse_binding_option(a.binding);
  if (!contact_aware) return report(contact_aware.status());
  if (!(a.max_distance > 0) || !std::isfinite(a.max_distance))
    return report(usage_error("--max-distance must be a finite distance > 0 (metres)"));

  Result<std::vector<rig::Attachment>> attachments = parse_attachments(a.attach);
  if (!attachments) return report(attachments.status());

  Result<GaussianCloud> cloud = load_avatar(a.avatar);
  if (!cloud) return report(cloud.status());
  Result<rig::Skeleton> skeleton = rig::read_skeleton_json(a.skeleton);
  if (!skeleton) return report(skeleton.status());
  Result<bool> smooth_weights = parse_weights_option(a.weights);
  if (!smooth_weights) return report(smooth_weights.status());
  rig::AvatarBindOptions options;
  options.bone_set = *set;
  options.align = !a.no_align;
  options.contact_aware = *contact_aware;
  options.max_distance_m = a.max_distance;
  options.attachments = std::move(*attachments);
  options.smooth_weights = *smooth_weights;
  options.thread_count = a.threads;
  Result<rig::BoundRig> bound = rig::bind_avatar(std::move(*cloud), std::move(*skeleton), options);
  if (!bound) {
    Status s = bound.status();
    return report(s.file().empty() ? std::move(s).with_file(a.avatar) : s);
  }
  rig::RigData& r = bound->rig;
  const std::optional<rig::ContactBinding>& contact = bound->contact;
  const rig::Alignment* alignment = bound->alignment ? &*bound->alignment : nullptr;

  // The segmentation picture: each bone's Gaussians in its colour, unbound ones grey.
  GaussianCloud painted = rig::paint_copy(r.avatar);
  if (Status s = rig::paint_segmentation(painted, r.binding); !s) return report(s);
  render::RenderOptions ro;
  ro.thread_count = a.threads;
  render::Renderer renderer;
  render::Frame frame;
  const render::Camera camera = motion::animation_camera(r.avatar, a.seg_size * 3 / 4, a.seg_size);
  if (Status s = renderer.render(painted, camera, ro, &frame); !s) return report(s);

  Result<std::vector<std::pair<std::string, io::Image>>> images =
      weight_pictures(r, a.seg_size, a.threads);
  if (!images) return report(images.status());
  images->emplace_back("segmentation.png", render::to_image(frame));
  Result<std::vector<std::pair<std::string, io::Image>>> views =
      binding_pictures(r, "", a.seg_size, a.threads);
  if (!views) return report(views.status());
  for (auto& v : *views) images->push_back(std::move(v));
  if (Status s = rig::write_rig_dir_atomic(r, a.output, *images); !s) return report(s);
  if (a.json)
    std::printf(
        "%s\n",
        report_json(r, a.output, alignment, contact).dump(2).c_str());
  else
    print_report(r, alignment, contact);
  std::fprintf(stderr,
               "splatrig: bound %zu Gaussians to %u bones (%zu unbound), wrote rig %s "
               "(with segmentation.png)\n",
               r.binding.size(), r.binding.bone_count, r.binding.unbound_count(), a.output.c_str());
  return kExitOk;
}

}  // namespace

void add_bind_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<BindArgs>();
  CLI::App* sub = app.add_subcommand(
      "bind",
      "Rig an avatar: align it to the skeleton (as `align`, unless --no-align), bind every "
      "Gaussian to a bone (contact-aware: the body part whose surface it lies on, see "
      "--binding; farther than --max-distance past every bone's thickness: unbound, it stays "
      "put when posed), and write the rig directory: avatar.ply (aligned), skeleton.json, "
      "binding.bin, rig.json, and segmentation.png (a front render, one colour per bone, "
      "unbound grey) with its side and back views and contact.png. Prints Gaussians per bone "
      "and the unbound count (--json: as JSON).");
  sub->add_option("AVATAR", args->avatar, "Input splat file (.ply, .compressed.ply, .splat, .glb, .gltf)")
      ->required();
  sub->add_option("SKELETON", args->skeleton,
                  "Skeleton JSON (splatrig.skeleton/1 or the paper's plain form)")
      ->required();
  sub->add_option("-o,--output", args->output,
                  "Rig directory to write (created; an existing rig in it is replaced; any other "
                  "non-empty directory is refused). All or nothing.")
      ->required();
  sub->add_option(
         "--bones", args->bones,
         "Bone set: humanoid (30 bones: a spine chain pelvis-spine-chest-upper_chest-neck, "
         "neck-head, clavicles; the default), tree (34 bones, a one-bone torso) or "
         "mediapipe (its 35 connections)")
      ->capture_default_str();
  add_binding_options(sub, args->binding, args->attach);
  sub->add_flag("--no-align", args->no_align,
                "Skip the alignment: the avatar is already in the skeleton's frame (e.g. `synth "
                "--skeleton`)");
  sub->add_option("--max-distance", args->max_distance,
                  "Gaussians farther than this from every bone, past the bone's thickness (the "
                  "median distance of its Gaussians: a big head's cap, a coat's hem stay on), "
                  "stay unbound, metres")
      ->capture_default_str();
  sub->add_option("--seg-size", args->seg_size, "Height of segmentation.png, pixels (width 3/4)")
      ->capture_default_str()
      ->check(CLI::Range(8, 8192));
  sub->add_flag("--json", args->json, "Print the report as JSON on stdout");
  sub->add_option("--threads", args->threads, "Threads (default 0: all cores)")
      ->check(CLI::Range(0, 1024));
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_bind(*args); }; });
}

}  // namespace splatrig::cli
