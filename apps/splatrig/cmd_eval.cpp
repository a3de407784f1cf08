// splatrig eval RIG_DIR --gt GT.json [--json]
// splatrig eval --skinning GT_AVATAR_DIR... [--pictures DIR] [--json] [--threads N]
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "rig_common.h"
#include "splatrig/eval/gt_avatar.h"
#include "splatrig/eval/rig_eval.h"
#include "splatrig/eval/skinning_eval.h"
#include "splatrig/io/image.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::cli {

namespace {

struct EvalArgs {
  std::string rig, gt;
  bool json = false;
  std::vector<std::string> skinning;  // GT avatar folders
  std::string pictures;               // folder for the GT | hard | LBS | DQS pictures
  std::string binding = "contact";    // contact | nearest
  std::string bones = rig::bone_set_name(rig::kDefaultBoneSet);
  std::size_t prop_from = static_cast<std::size_t>(-1);
  int threads = 0;
};

// Errors are shown in cm when the ground truth is in metres, in its own units otherwise.
struct Display {
  double factor = 100.0;
  std::string unit = "cm";
};

// Column width of the error columns: wide enough for "mean <unit>".
int column_width(const Display& d) {
  return std::max(10, static_cast<int>(d.unit.size()) + 5);
}

void print_group(const char* name, const eval::ErrorSummary& s, const Display& d) {
  const int w = column_width(d);
  if (s.count == 0) {
    std::printf("%-12s %6d %*s %*s  %s\n", name, 0, w, "-", w, "-", "(no ground truth)");
    return;
  }
  std::printf("%-12s %6d %*.2f %*.2f  %s (%d)\n", name, s.count, w, d.factor * s.mean, w,
              d.factor * s.max, rig::joint_name(s.max_joint), s.max_joint);
}

void print_table(const eval::RigEvaluation& e, const EvalArgs& a, const Display& d) {
  std::printf("rig %s against %s: %zu joints, errors in %s (%s)\n", a.rig.c_str(), a.gt.c_str(),
              e.joints.size(), d.unit.c_str(),
              e.units == "m" ? "the ground truth's frame" : "the ground truth's units and frame");
  const int w = column_width(d);
  const std::string err_head = "error " + d.unit;
  std::printf("%4s  %-18s %-12s %*s\n", "id", "joint", "group", w, err_head.c_str());
  for (const eval::JointError& j : e.joints)
    std::printf("%4d  %-18s %-12s %*.2f\n", j.joint, rig::joint_name(j.joint),
                eval::joint_group_name(eval::joint_group(j.joint)), w, d.factor * j.error);
  const std::string mean_head = "mean " + d.unit, max_head = "max " + d.unit;
  std::printf("\n%-12s %6s %*s %*s  %s\n", "group", "joints", w, mean_head.c_str(), w,
              max_head.c_str(), "worst joint");
  print_group("core", e.core, d);
  print_group("extremities", e.extremities, d);
  print_group("hands", e.hands, d);
  print_group("face", e.face, d);
  print_group("all", e.all, d);
}

void print_skinning(const eval::SkinningEvaluation& e) {
  std::printf(
      "%s: %zu Gaussians (%zu unbound, %zu in contact, %zu moved by contact-aware "
      "binding); weight distance to GT: hard %.3f, smooth %.3f\n",
      e.avatar.c_str(), e.gaussians, e.unbound, e.contact, e.changed, e.weight_distance_hard,
      e.weight_distance_smooth);
  std::printf("  %-2s %-28s %7s | %-23s | %-23s | %-20s | %-15s | %-21s\n", "k", "pose", "near",
              "mean cm  hard/lbs/dqs", "near cm  hard/lbs/dqs", "gap %  hard/lbs/dqs",
              "contact dqs cm/%", "true w: mean/near/gap");
  for (const eval::PoseEvaluation& p : e.poses) {
    const auto& m = p.mode;
    const eval::ModeFigures& t = p.true_weights;
    std::printf(
        "  %-2d %-28s %7zu | %6.2f %6.2f %6.2f    | %6.2f %6.2f %6.2f    | %5.2f %5.2f %5.2f    "
        "| %6.2f %6.1f  | %5.2f %5.2f %5.2f\n",
        p.k, p.name.substr(0, 28).c_str(), p.near_count, 100 * m[0].mean_m, 100 * m[1].mean_m,
        100 * m[2].mean_m, 100 * m[0].near_mean_m, 100 * m[1].near_mean_m, 100 * m[2].near_mean_m,
        100 * m[0].gap_fraction, 100 * m[1].gap_fraction, 100 * m[2].gap_fraction,
        100 * m[2].contact_mean_m, 100 * m[2].contact_gap_share, 100 * t.mean_m,
        100 * t.near_mean_m, 100 * t.gap_fraction);
  }
  std::printf(
      "  (contact: Gaussians within 3 cm of a rival body region in the rest pose, their "
      "mean error and their share of the open pixels; true w: the GT weights moved onto "
      "our rig, LBS: the floor our joints allow)\n");
}

int run_skinning_eval(const EvalArgs& a) {
  if (!a.rig.empty() || !a.gt.empty())
    return report(usage_error(
        "eval: --skinning takes ground-truth avatar folders only, not RIG_DIR or --gt"));
  eval::SkinningEvalOptions o;
  o.weights.thread_count = a.threads;
  Result<bool> contact_aware = parse_binding_option(a.binding);
  if (!contact_aware) return report(contact_aware.status());
  o.contact_aware = *contact_aware;
  Result<rig::BoneSet> set = rig::parse_bone_set(a.bones);
  if (!set) return report(set.status());
  o.bone_set = *set;
  o.prop_first = a.prop_from;
  o.pictures = !a.pictures.empty();
  if (o.pictures) {
    std::error_code ec;
    std::filesystem::create_directories(a.pictures, ec);
    if (ec) return report(write_error(a.pictures + ": cannot create the folder: " + ec.message()));
  }
  std::vector<eval::SkinningEvaluation> all;
  for (const std::string& dir : a.skinning) {
    Result<eval::GtAvatar> avatar = eval::read_gt_avatar(dir);
    if (!avatar) return report(avatar.status());
    std::fprintf(stderr, "splatrig: evaluating skinning on %s (%zu Gaussians, %zu poses)\n",
                 dir.c_str(), avatar->cloud.size(), avatar->poses.size());
    Result<eval::SkinningEvaluation> e = eval::evaluate_skinning(*avatar, o);
    if (!e) return report(e.status());
    if (o.pictures) {
      const std::string base = std::filesystem::path(dir).filename().empty()
                                   ? std::filesystem::path(dir).parent_path().filename().string()
                                   : std::filesystem::path(dir).filename().string();
      for (const eval::PoseEvaluation& p : e->poses) {
        const std::string path =
            (std::filesystem::path(a.pictures) / (base + "_posed" + std::to_string(p.k) + ".png"))
                .string();
        if (Status s = io::write_image(p.picture, path); !s) return report(s);
      }
    }
    if (!a.json) print_skinning(*e);
    all.push_back(std::move(*e));
  }
  if (a.json) {
    const std::string text = eval::skinning_evaluation_to_json(all);
    std::fwrite(text.data(), 1, text.size(), stdout);
  }
  return kExitOk;
}

int run_eval(const EvalArgs& a) {
  if (!a.skinning.empty()) return run_skinning_eval(a);
  if (a.rig.empty() || a.gt.empty())
    return report(
        usage_error("eval: give RIG_DIR and --gt GT.json, or --skinning GT_AVATAR_DIR..."));
  // The ground truth first: it is small, and a bad one should not wait for the avatar to load.
  Result<eval::GroundTruthJoints> gt = eval::read_ground_truth_joints(a.gt);
  if (!gt) return report(gt.status());
  Result<rig::RigData> rig = rig::read_rig_dir(a.rig);
  if (!rig) return report(rig.status());
  Result<eval::RigEvaluation> e = eval::evaluate_rig(rig->skeleton, rig->alignment, *gt);
  if (!e) {
    // The rig reader checked its files, so an invalid alignment or skeleton is the rig's fault.
    const Status s = e.status();
    return report(
        Status(s.code() == ErrorCode::kUsage ? ErrorCode::kBadFormat : s.code(), s.message())
            .with_file(a.rig));
  }
  if (a.json) {
    const std::string text = eval::evaluation_to_json(*e, {a.rig, a.gt});
    std::fwrite(text.data(), 1, text.size(), stdout);
    return kExitOk;
  }
  Display d;
  if (e->units != "m") {
    d.factor = 1.0;
    d.unit = e->units;
  }
  print_table(*e, a, d);
  return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Rig accuracy against ground truth: compares the rig's 33 joints with ground-truth joints "
      "given in the INPUT avatar file's frame (the shared avatars' gt.json, any subset of the "
      "ids 0-32, or a skeleton JSON). Each rig joint is mapped back to that frame with the "
      "inverse of the rig's alignment (rig.json: x_rig = s R x_file + t, so x_file = R^T (x_rig "
      "- t) / s) and its distance to the truth is reported per joint and per group: core 11-16 "
      "and 23-26 (shoulders, elbows, wrists, hips, knees), extremities 27-32 (ankles, heels, "
      "foot index), hands 17-22 (pinky, index, thumb), face 0-10; mean, max and worst joint. "
      "Errors are in cm when the ground truth's \"units\" are \"m\", in its own units "
      "otherwise.\n\n"
      "With --skinning GT_AVATAR_DIR... (the shared avatars' folders: avatar.ply, gt.json, "
      "weights.bin, posed_<k>.json): skinning accuracy. The avatar is bound to its true skeleton "
      "(the default bone set unless --bones, smooth weights, as bind does), posed with each GT "
      "pose's joint rotations by "
      "hard binding, LBS and DQS, and compared with the GT posed Gaussians (the mesh's own LBS "
      "with the true weights): mean position error, the same within 10 cm of a bent joint, the "
      "fraction of GT-covered pixels (front + side renders) left uncovered, and the distance of "
      "our weights to the true ones (half L1 per Gaussian, 0 = equal, 1 = disjoint). The last "
      "columns pose the true weights themselves on our rig (LBS): the error our joints leave "
      "even with perfect weights.");
  sub->add_option("RIG_DIR", args->rig, "Rig directory (written by bind)");
  sub->add_option("--gt", args->gt,
                  "Ground-truth joints in the input avatar's frame: gt.json ({\"joints\": "
                  "{\"11\": {\"position\": [x,y,z]}, ...}}) or splatrig.skeleton/1 JSON");
  sub->add_option("--binding", args->binding,
                  "With --skinning: contact (contact-aware binding, as bind and rig make it) or "
                  "nearest (nearest bone only, for comparison)")
      ->capture_default_str();
  sub->add_option("--bones", args->bones,
                  "With --skinning: the bone set to bind to: tree, humanoid (with a spine chain "
                  "and clavicles) or mediapipe")
      ->capture_default_str();
  sub->add_option("--prop-from", args->prop_from,
                  "With --skinning: the Gaussians from this index on are a prop held in a hand "
                  "(relaxed.py --prop appends one); their mean error is reported apart");
  sub->add_option("--skinning", args->skinning,
                  "Ground-truth avatar folders to evaluate skinning on (instead of RIG_DIR)")
      ->expected(1, -1);
  sub->add_option("--pictures", args->pictures,
                  "With --skinning: write <avatar>_posed<k>.png here, GT | hard | LBS | DQS front "
                  "renders, pixels the GT covers and the pose leaves open in red");
  sub->add_option("--threads", args->threads, "Worker threads (0: one per core)");
  sub->add_flag("--json", args->json,
                "Print splatrig.eval/1 JSON on stdout instead of the table (per-joint error, "
                "estimate and truth; the groups; _cm figures when the units are metres); with "
                "--skinning, splatrig.skinning_eval/1");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_eval(*args); }; });
}

}  // namespace splatrig::cli
