// The skinning evaluation: exact on a synthetic GT made by our own rig (always), and the table
// on the shared GT avatars (when present), with the bounds they reach today.
#include "splatrig/eval/skinning_eval.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "synthetic_gt.h"
#include "test_support.h"

namespace splatrig::eval {
namespace {

namespace fs = std::filesystem;

TEST(SkinningEval, OurOwnRigReproducesASyntheticGroundTruth) {
  testing::TempDir dir;
  synthetic_gt::write_folder(dir.path());
  Result<GtAvatar> a = read_gt_avatar(dir.path().string());
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  SkinningEvalOptions o;
  o.render_size = 128;
  o.pictures = true;
  o.contact_aware = false;  // the synthetic GT's weights are nearest-bone binding's
  Result<SkinningEvaluation> e = evaluate_skinning(*a, o);
  ASSERT_TRUE(e.is_ok()) << e.status().to_string();
  // The GT weights are ours per carrier joint, so the weight distance is 0 for smooth weights.
  EXPECT_LT(e->weight_distance_smooth, 1e-6);
  EXPECT_GT(e->weight_distance_hard, 0.01);
  ASSERT_EQ(e->poses.size(), 3u);
  for (const PoseEvaluation& p : e->poses) {
    const ModeFigures& hard = p.mode[0];
    const ModeFigures& lbs = p.mode[1];
    const ModeFigures& dqs = p.mode[2];
    // The GT is LBS with these weights and our FK's matrices: LBS is exact up to float rounding.
    EXPECT_LT(lbs.max_m, 1e-4) << p.name;
    EXPECT_LT(lbs.gap_fraction, 1e-3) << p.name;
    // The GT weights moved onto our rig are the same skin: exact as well.
    EXPECT_LT(p.true_weights.max_m, 1e-4) << p.name;
    EXPECT_LT(p.true_weights.gap_fraction, 1e-3) << p.name;
    EXPECT_GT(p.near_count, 100u) << p.name;
    EXPECT_GT(hard.near_mean_m, 20 * lbs.near_mean_m) << p.name;
    EXPECT_LT(dqs.near_mean_m, hard.near_mean_m) << p.name;
    EXPECT_GT(hard.max_m, 0.005) << p.name;
    EXPECT_GT(p.covered_px, 1000u);
    EXPECT_EQ(p.picture.width, 4 * 128);
    EXPECT_EQ(p.picture.height, 128);
  }
  const std::string json = skinning_evaluation_to_json({*e});
  EXPECT_NE(json.find("\"format\": \"splatrig.skinning_eval/1\""), std::string::npos);
  EXPECT_NE(json.find("\"near_ratio_hard_over_lbs\""), std::string::npos);
  EXPECT_NE(json.find("\"true_weights_lbs\""), std::string::npos);
}

TEST(SkinningEval, TrueWeightsOnOurRigAreValidAndFollowTheCarriers) {
  testing::TempDir dir;
  synthetic_gt::write_folder(dir.path());
  Result<GtAvatar> a = read_gt_avatar(dir.path().string());
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  const rig::SkinWeights w = gt_weights_on_rig(*a);
  ASSERT_TRUE(w.validate().is_ok()) << w.validate().to_string();
  ASSERT_EQ(w.size(), a->cloud.size());
  // Per rig joint the moved weights sum to the GT's: weight distance 0.
  EXPECT_LT(weight_distance(*a, w), 1e-6);
  // Everything on one joint that carries no bone (a leaf) goes to its ancestor's bone.
  GtAvatar leaf = *a;
  for (auto& b : leaf.weights.bone) b = {0, 0, 0, 0};
  for (auto& x : leaf.weights.weight) x = {1, 0, 0, 0};
  leaf.rig_joint_of_model.assign(leaf.rig_joint_of_model.size(), 31);  // left foot index
  const rig::SkinWeights lw = gt_weights_on_rig(leaf);
  ASSERT_TRUE(lw.validate().is_ok()) << lw.validate().to_string();
  const int carrier = rig::bone_carrier(rig::bones_of(rig::kDefaultBoneSet)[lw.bone[0][0]]);
  EXPECT_EQ(carrier, rig::joint_tree().parent[31]);
  EXPECT_EQ(lw.weight[0][0], 1.0f);
}

TEST(SkinningEval, PoseFromGtGivesOurForwardKinematicsBack) {
  testing::TempDir dir;
  synthetic_gt::write_folder(dir.path(), 1000);
  Result<GtAvatar> a = read_gt_avatar(dir.path().string());
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  const auto rest = rig::rig_joint_positions(a->skeleton);
  const auto poses = synthetic_gt::synthetic_poses();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const rig::PosedSkeleton want =
        rig::forward_kinematics(rest, *rig::pose_from_commands(poses[k]));
    const rig::PosedSkeleton got = rig::forward_kinematics(rest, pose_from_gt(*a, a->poses[k]));
    for (int j = 0; j < rig::kRigJointCount; ++j) {
      EXPECT_LT(
          (got.position[static_cast<std::size_t>(j)] - want.position[static_cast<std::size_t>(j)])
              .norm(),
          1e-9)
          << k << " " << j;
      EXPECT_LT((got.transform[static_cast<std::size_t>(j)].rotation -
                 want.transform[static_cast<std::size_t>(j)].rotation)
                    .norm(),
                1e-9);
    }
  }
}

TEST(SkinningEval, RejectsBadOptions) {
  SkinningEvalOptions o;
  o.render_size = 8;
  EXPECT_EQ(o.validate().code(), ErrorCode::kUsage);
  o = {};
  o.near_joint_m = 0;
  EXPECT_EQ(o.validate().code(), ErrorCode::kUsage);
  o = {};
  o.covered_alpha = 1;
  EXPECT_EQ(o.validate().code(), ErrorCode::kUsage);
}

// The accuracy table of issue 8 on every shared GT avatar and pose. The bounds asserted are the
// ones reached today (see the printed table); the goals are in the comments.
TEST(SkinningEvalShared, TableOnTheSharedAvatars) {
  SPLATRIG_REQUIRE_SHARED(shared);
  std::vector<SkinningEvaluation> all;
  // Under the sanitizers (about 7x slower) two avatars cover every code path.
  std::vector<const char*> names = {"quaternius_men_casual",   "quaternius_men_suit",
                                    "quaternius_women_casual", "quaternius_women_suit",
                                    "animeboy_vroid",          "cesiumman"};
  if (testing::kSanitized) names = {"quaternius_men_casual", "cesiumman"};
  for (const char* name : names) {
    const fs::path dir = shared / "data" / "avatars" / name;
    Result<GtAvatar> a = read_gt_avatar(dir.string());
    ASSERT_TRUE(a.is_ok()) << a.status().to_string();
    Result<SkinningEvaluation> e = evaluate_skinning(*a);
    ASSERT_TRUE(e.is_ok()) << e.status().to_string();
    std::printf("%-24s weights: hard %.3f smooth %.3f\n", name, e->weight_distance_hard,
                e->weight_distance_smooth);
    EXPECT_LT(e->weight_distance_smooth, e->weight_distance_hard) << name;
    const bool mesh_tpose = std::string(name) != "cesiumman";
    for (const PoseEvaluation& p : e->poses) {
      const auto& m = p.mode;
      const ModeFigures& t = p.true_weights;
      std::printf(
          "  %-28s mean %.2f/%.2f/%.2f cm  near %.2f/%.2f/%.2f cm  gap %.2f/%.2f/%.2f %%  "
          "true weights %.2f cm %.2f %%\n",
          p.name.c_str(), 100 * m[0].mean_m, 100 * m[1].mean_m, 100 * m[2].mean_m,
          100 * m[0].near_mean_m, 100 * m[1].near_mean_m, 100 * m[2].near_mean_m,
          100 * m[0].gap_fraction, 100 * m[1].gap_fraction, 100 * m[2].gap_fraction, 100 * t.mean_m,
          100 * t.gap_fraction);
      // The GT weights on our (humanoid) rig reproduce every pose of the T-pose avatars exactly,
      // the torso twist inside the spine included: this checks the pose mapping, and says the
      // error left in those poses is the weights' alone. Measured: max 1e-6 m. CesiumMan's walk
      // also bends its toes (1.5-20 degrees against the ankle), which our rig has no joint for:
      // 0.14-0.25 cm mean.
      if (mesh_tpose) {
        EXPECT_LT(t.max_m, 1e-5) << name << " " << p.name;
      } else {
        EXPECT_GT(t.mean_m, 1e-3) << name << " " << p.name;
        EXPECT_LE(t.mean_m, 3e-3) << name << " " << p.name;
      }
      // Goal: <= 1 cm mean for LBS/DQS, reached on every avatar: CesiumMan's walk 0.80-0.99 cm
      // since its cap is bound (the bones' reach) and blend zones may reach 3/4 of a bone
      // (0.94-1.16 before).
      EXPECT_LE(m[1].mean_m, 0.01) << name << " " << p.name;
      EXPECT_LE(m[2].mean_m, 0.01) << name << " " << p.name;
      // Goal: <= 0.5 % open (DQS). Reached on every T-pose avatar pose (0.05-0.44 %; animeboy's
      // arms overhead 0.44 % since the armpits blend along the torso's side, 1.69 % before);
      // CesiumMan's walk 1.57-1.94 %, where even the true weights leave 0.62-1.09 % (the clip's
      // joint translations, its toes).
      if (mesh_tpose) {
        EXPECT_LE(m[2].gap_fraction, 0.005) << name << " " << p.name;
      }
      // Near bent joints smooth skinning is closer than hard binding (goal: 2x).
      EXPECT_LT(m[1].near_mean_m, m[0].near_mean_m) << name << " " << p.name;
      EXPECT_LT(m[2].near_mean_m, m[0].near_mean_m) << name << " " << p.name;
      // DQS opens fewer pixels than hard binding (goal: <= 0.5 %).
      EXPECT_LE(m[2].gap_fraction, m[0].gap_fraction) << name << " " << p.name;
    }
    all.push_back(std::move(*e));
  }
  const std::string json = skinning_evaluation_to_json(all);
  const nlohmann::json j = nlohmann::json::parse(json);
  const auto& s = j["summary"];
  std::printf(
      "summary over %d poses: mean cm hard %.3f lbs %.3f dqs %.3f; near cm hard %.3f lbs %.3f dqs "
      "%.3f; "
      "near ratio hard/lbs %.2f hard/dqs %.2f; worst gap %% hard %.2f lbs %.2f dqs %.2f\n",
      s["poses"].get<int>(), s["hard"]["mean_cm"].get<double>(), s["lbs"]["mean_cm"].get<double>(),
      s["dqs"]["mean_cm"].get<double>(), s["hard"]["near_mean_cm"].get<double>(),
      s["lbs"]["near_mean_cm"].get<double>(), s["dqs"]["near_mean_cm"].get<double>(),
      s["near_ratio_hard_over_lbs"].get<double>(), s["near_ratio_hard_over_dqs"].get<double>(),
      s["hard"]["gap_percent_max"].get<double>(), s["lbs"]["gap_percent_max"].get<double>(),
      s["dqs"]["gap_percent_max"].get<double>());
  EXPECT_EQ(s["poses"].get<int>(), static_cast<int>(5 * names.size()));
  EXPECT_GT(s["near_ratio_hard_over_lbs"].get<double>(), 1.3);
  EXPECT_GT(s["near_ratio_hard_over_dqs"].get<double>(), 1.15);
}

}  // namespace
}  // namespace splatrig::eval
