// Parts that touch, on the shared GT avatars: a relaxed-rest variant made at test time by
// ../shared/tools/gt-avatars/relaxed.py (arms hanging against the torso, elbows bent, thighs
// together, a ball held in the right hand), scored with nearest-bone and with contact-aware
// binding; and the T-pose avatar, which contact-aware binding must leave as it was. The full
// sweep (every avatar, arms 60-88 degrees, elbows 0-60) is bench/contact_sweep.sh. Skips with a
// message without ../shared or python3 with numpy.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "splatrig/eval/gt_avatar.h"
#include "splatrig/eval/skinning_eval.h"
#include "test_support.h"

namespace splatrig::eval {
namespace {

namespace fs = std::filesystem;

bool have_numpy() {
  return std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0;
}

SkinningEvaluation evaluate(const GtAvatar& a, bool contact) {
  SkinningEvalOptions o;
  o.contact_aware = contact;
  o.render_size = 256;
  o.prop_first = 100'000;
  Result<SkinningEvaluation> e = evaluate_skinning(a, o);
  EXPECT_TRUE(e.is_ok()) << e.status().to_string();
  return e ? *e : SkinningEvaluation{};
}

const PoseEvaluation* pose_named(const SkinningEvaluation& e, const std::string& prefix) {
  for (const PoseEvaluation& p : e.poses)
    if (p.name.rfind(prefix, 0) == 0) return &p;
  return nullptr;
}

TEST(ContactEvalShared, RelaxedRestWithAPropKeepsThePartsApart) {
  SPLATRIG_REQUIRE_SHARED(shared);
  if (!have_numpy()) GTEST_SKIP() << "python3 with numpy is missing (relaxed.py needs it)";
  testing::TempDir dir;
  const fs::path out = dir.path() / "men_casual_relaxed";
  const std::string cmd = "/usr/bin/python3 '" + (shared / "tools/gt-avatars/relaxed.py").string() +
                          "' '" + (shared / "data/avatars/quaternius_men_casual").string() + "' '" +
                          out.string() + "' --arm 82 --elbow 30 --thigh 4 --prop 0.12 >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  Result<GtAvatar> a = read_gt_avatar(out.string());
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  const SkinningEvaluation nearest = evaluate(*a, false);
  const SkinningEvaluation contact = evaluate(*a, true);
  EXPECT_GT(contact.contact, 3000u);  // arms against the flanks, hands by the thighs
  EXPECT_GT(contact.changed, 3000u);
  const PoseEvaluation* up_n = pose_named(nearest, "arms_overhead");
  const PoseEvaluation* up_c = pose_named(contact, "arms_overhead");
  ASSERT_TRUE(up_n && up_c);
  const ModeFigures& n = up_n->mode[2];  // DQS, the default skinning
  const ModeFigures& c = up_c->mode[2];
  std::printf(
      "arms overhead from the relaxed rest (DQS), nearest -> contact-aware: mean %.2f -> "
      "%.2f cm, near %.2f -> %.2f cm, open %.2f -> %.2f %%, contact %.2f -> %.2f cm\n",
      100 * n.mean_m, 100 * c.mean_m, 100 * n.near_mean_m, 100 * c.near_mean_m,
      100 * n.gap_fraction, 100 * c.gap_fraction, 100 * n.contact_mean_m, 100 * c.contact_mean_m);
  // Measured 2.43 -> 0.66 cm, 6.93 -> 1.56 %, contact 12.8 -> 6.5 cm.
  EXPECT_LT(c.mean_m, 0.35 * n.mean_m);
  EXPECT_LT(c.gap_fraction, 0.35 * n.gap_fraction);
  EXPECT_LT(c.contact_mean_m, 0.6 * n.contact_mean_m);
  // Every pose: better than nearest-bone binding, and the ball follows the hand.
  for (std::size_t k = 0; k < contact.poses.size(); ++k) {
    EXPECT_LT(contact.poses[k].mode[2].mean_m, nearest.poses[k].mode[2].mean_m) << k;
    EXPECT_LT(contact.poses[k].mode[2].gap_fraction, nearest.poses[k].mode[2].gap_fraction) << k;
    EXPECT_LT(contact.poses[k].mode[2].prop_mean_m, 0.005) << k;
  }
}

TEST(ContactEvalShared, TPoseAvatarStaysAsItWas) {
  SPLATRIG_REQUIRE_SHARED(shared);
  Result<GtAvatar> a = read_gt_avatar((shared / "data/avatars/quaternius_men_casual").string());
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  const SkinningEvaluation nearest = evaluate(*a, false);
  const SkinningEvaluation contact = evaluate(*a, true);
  ASSERT_EQ(nearest.poses.size(), contact.poses.size());
  // The skinned modes (smooth weights) are as before; hard posing follows the binding, which
  // moves some Gaussians across the shoulders and hips (between bones that share a joint).
  for (std::size_t k = 0; k < contact.poses.size(); ++k)
    for (int m = 0; m < kModeCount; ++m) {
      const ModeFigures& n = nearest.poses[k].mode[static_cast<std::size_t>(m)];
      const ModeFigures& c = contact.poses[k].mode[static_cast<std::size_t>(m)];
      // Hard: measured up to 0.2 cm near the joints (pose 3, the hip: 1.64 against 1.62 cm).
      const double slack = m == 0 ? 2.5e-3 : 2e-4;
      EXPECT_LE(c.mean_m, n.mean_m + slack) << k << " " << mode_name(m);
      EXPECT_LE(c.near_mean_m, n.near_mean_m + slack) << k << " " << mode_name(m);
      EXPECT_LE(c.gap_fraction, n.gap_fraction + 5e-4) << k << " " << mode_name(m);
    }
}

}  // namespace
}  // namespace splatrig::eval
