// splatrig align AVATAR SKELETON -o ALIGNED.ply [--json] [--threads N]
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "render_settings.h"
#include "rig_common.h"
#include "splatrig/core/transform.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/rig/alignment.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::cli {

namespace {

struct AlignArgs {
  std::string avatar, skeleton, output;
  bool json = false;
  int threads = 0;
};

nlohmann::ordered_json alignment_json(const rig::Alignment& al) {
  nlohmann::ordered_json j;
  j["format"] = "splatrig.alignment/1";
  const Similarity& xf = al.fit.transform;
  j["scale"] = xf.scale;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    rows.push_back({xf.rotation(r, 0), xf.rotation(r, 1), xf.rotation(r, 2)});
  j["rotation"] = rows;
  j["translation"] = {xf.translation.x(), xf.translation.y(), xf.translation.z()};
  nlohmann::ordered_json marks = nlohmann::ordered_json::array();
  for (int k = 0; k < rig::kLandmarkCount; ++k) {
    const Eigen::Vector3d& p = al.landmarks.position[static_cast<std::size_t>(k)];
    marks.push_back({{"landmark", rig::landmark_name(k)},
                     {"joint", rig::kLandmarkJoints[static_cast<std::size_t>(k)]},
                     {"avatar_position", {p.x(), p.y(), p.z()}},
                     {"cluster_size", al.landmarks.cluster_size[static_cast<std::size_t>(k)]},
                     {"residual_m", al.fit.residual[static_cast<std::size_t>(k)]}});
  }
  j["landmarks"] = marks;
  j["rms_m"] = al.fit.rms;
  return j;
}

void print_alignment(const rig::Alignment& al) {
  for (int k = 0; k < rig::kLandmarkCount; ++k) {
    const int joint = rig::kLandmarkJoints[static_cast<std::size_t>(k)];
    std::printf("%-10s -> joint %2d %-16s residual %.4f m\n", rig::landmark_name(k), joint,
                rig::joint_name(joint), al.fit.residual[static_cast<std::size_t>(k)]);
  }
  std::printf("rms residual %.4f m, scale %.6g\n", al.fit.rms, al.fit.transform.scale);
}

int run_align(const AlignArgs& a) {
  if (Status s = check_splat_output(a.output, "-o"); !s) return report(s);
  Result<GaussianCloud> cloud = load_avatar(a.avatar);
  if (!cloud) return report(cloud.status());
  Result<rig::Skeleton> skeleton = rig::read_skeleton_json(a.skeleton);
  if (!skeleton) return report(skeleton.status());
  Result<rig::Alignment> al = rig::align_avatar(*cloud, *skeleton);
  if (!al) return report(Status(al.status()).with_file(a.avatar));
  if (Status s = apply_similarity(*cloud, al->fit.transform, a.threads); !s) return report(s);
  if (Status s = io::write_splat_file(*cloud, a.output); !s) return report(s);
  if (a.json)
    std::printf("%s\n", alignment_json(*al).dump(2).c_str());
  else
    print_alignment(*al);
  std::fprintf(stderr, "splatrig: aligned %zu Gaussians to %s (rms %.4f m), wrote %s\n",
               cloud->size(), a.skeleton.c_str(), al->fit.rms, a.output.c_str());
  return kExitOk;
}

}  // namespace

void add_align_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<AlignArgs>();
  CLI::App* sub = app.add_subcommand(
      "align",
      "Align an avatar to a skeleton: find four landmarks on the avatar (the left and right hand "
      "and foot: clusters of the most extreme Gaussians, +x being the avatar's left), pair them "
      "with the skeleton's joints 19, 20 (index knuckles) and 31, 32 (foot index), solve the "
      "least-squares similarity (scale, rotation, translation) and write the transformed avatar. "
      "Prints each landmark's residual after the fit (--json: as JSON).");
  sub->add_option("AVATAR", args->avatar, "Input splat file (.ply, .compressed.ply, .splat, .glb, .gltf)")
      ->required();
  sub->add_option("SKELETON", args->skeleton,
                  "Skeleton JSON (splatrig.skeleton/1 or the paper's plain form)")
      ->required();
  sub->add_option("-o,--output", args->output, "Aligned avatar, .ply or .splat (atomic)")
      ->required();
  sub->add_flag("--json", args->json, "Print the alignment as JSON on stdout");
  sub->add_option("--threads", args->threads, "Threads (default 0: all cores)")
      ->check(CLI::Range(0, 1024));
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_align(*args); }; });
}

}  // namespace splatrig::cli
