// splatrig synth [OUT | -o OUT] [--shape human|ellipsoid] [--pose a|t] [--gaussians N]
//   [--sh-degree D] [--seed S] [--skeleton SKELETON.json]
#include <cstdio>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "splatrig/core/synthetic_cloud.h"
#include "splatrig/core/synthetic_human.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::cli {

namespace {

constexpr std::size_t kDefaultHumanCount = 100'000;
constexpr std::size_t kDefaultEllipsoidCount = 1000;

struct SynthArgs {
  std::string positional_output, output, shape = "human", pose = "a", skeleton;
  std::size_t count = 0;  // 0: the shape's default
  int sh_degree = 3;
  std::uint32_t seed = 1;
};

int run_synth(const SynthArgs& a) {
  if (a.positional_output.empty() == a.output.empty())
    return report(usage_error("give the output file once, as OUT or as -o OUT"));
  const std::string& output = a.output.empty() ? a.positional_output : a.output;
  const bool human = a.shape == "human";
  if (!human && !a.skeleton.empty())
    return report(usage_error("--skeleton needs --shape human (the ellipsoid has no skeleton)"));
  if (!a.skeleton.empty() && io::lower_extension(a.skeleton) != ".json")
    return report(usage_error("--skeleton '" + a.skeleton + "': skeletons are written as .json"));

  GaussianCloud cloud;
  SyntheticHuman person;
  if (human) {
    SyntheticHumanOptions o;
    o.count = a.count > 0 ? a.count : kDefaultHumanCount;
    o.sh_degree = a.sh_degree;
    o.seed = a.seed;
    o.pose = a.pose == "t" ? SyntheticPose::kT : SyntheticPose::kA;
    if (Status s = o.validate(); !s) return report(s);
    person = make_synthetic_human(o);
    cloud = std::move(person.cloud);
  } else {
    SyntheticCloudOptions o;
    o.count = a.count > 0 ? a.count : kDefaultEllipsoidCount;
    o.sh_degree = a.sh_degree;
    o.seed = a.seed;
    cloud = make_synthetic_cloud(o);
  }
  if (Status s = io::write_splat_file(cloud, output); !s) return report(s);
  if (!a.skeleton.empty()) {
    rig::Skeleton skeleton = rig::Skeleton::with_mediapipe_connections();
    for (int j = 0; j < kSyntheticJointCount; ++j)
      skeleton.position[static_cast<std::size_t>(j)] =
          person.joints[static_cast<std::size_t>(j)].cast<double>();
    if (Status s = rig::write_skeleton_json(skeleton, a.skeleton); !s) {
      std::remove(output.c_str());  // all or nothing
      return report(s);
    }
  }
  std::fprintf(stderr, "splatrig: wrote %zu synthetic Gaussians (%s%s, SH degree %d) to %s%s%s\n",
               cloud.size(), human ? "humanoid, " : "ellipsoid",
               human ? (a.pose == "t" ? "T pose" : "A pose") : "", cloud.sh_degree, output.c_str(),
               a.skeleton.empty() ? "" : ", skeleton to ", a.skeleton.c_str());
  return kExitOk;
}

}  // namespace

void add_synth_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Write a deterministic synthetic avatar: by default a procedural humanoid of Gaussians "
      "(1.7 m, standing on y = 0, facing +z, its left on +x; face, hair, shirt, trousers, "
      "shoes, fingers) with its exact 33-joint MediaPipe skeleton (--skeleton); or, with "
      "--shape ellipsoid, a person-sized ellipsoid of random Gaussians (for benchmarks and "
      "fuzz seeds). The same options always give the same bytes.");
  sub->add_option("OUT", args->positional_output,
                  "Output splat file (.ply, .compressed.ply, .splat, .glb, .gltf)");
  sub->add_option("-o,--output", args->output, "Output splat file (instead of OUT)");
  sub->add_option("--shape", args->shape, "human (default) or ellipsoid")
      ->check(CLI::IsMember({"human", "ellipsoid"}));
  sub->add_option("--pose", args->pose,
                  "Humanoid rest pose: a (arms 45 degrees down, default) or t (arms horizontal)")
      ->check(CLI::IsMember({"a", "t"}));
  sub->add_option("--gaussians,--count", args->count,
                  "Number of Gaussians (default 100000 for the humanoid, 1000 for the ellipsoid)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{100'000'000}));
  sub->add_option("--sh-degree", args->sh_degree, "SH degree")
      ->capture_default_str()
      ->check(CLI::Range(0, 3));
  sub->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  sub->add_option("--skeleton", args->skeleton,
                  "Also write the humanoid's exact skeleton as splatrig.skeleton/1 JSON");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_synth(*args); }; });
}

}  // namespace splatrig::cli
