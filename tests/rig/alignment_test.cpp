// Alignment: Umeyama recovers a known similarity from noisy landmarks, degenerate landmark sets
// are errors, and the landmarks of a stick figure with floaters land on its hands and feet.
#include "splatrig/rig/alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "splatrig/io/splat_file.h"
#include "stick_figure.h"
#include "test_support.h"

namespace splatrig::rig {
namespace {

Similarity known_similarity() {
  Similarity xf;
  xf.scale = 1.37;
  xf.rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, -0.3).normalized()).toRotationMatrix();
  xf.translation = {0.4, -1.2, 2.5};
  return xf;
}

TEST(SolveSimilarity, RecoversAKnownTransformFromNoisyLandmarks) {
  const Skeleton sk = testing::t_pose_skeleton();
  std::array<Eigen::Vector3d, kLandmarkCount> src, dst;
  const Similarity xf = known_similarity();
  splatrig::testing::TestRng rng{9};
  for (int i = 0; i < kLandmarkCount; ++i) {
    src[i] = sk.position[kLandmarkJoints[i]];
    const Eigen::Vector3d noise(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    dst[i] = transform_point(xf, src[i]) + 0.002 * noise;  // 2 mm
  }
  Result<SimilarityFit> fit = solve_similarity(src, dst);
  ASSERT_TRUE(fit.is_ok()) << fit.status().to_string();
  EXPECT_NEAR(fit->transform.scale, xf.scale, 0.01);
  EXPECT_LT((fit->transform.rotation - xf.rotation).norm(), 0.01);
  EXPECT_LT((fit->transform.translation - xf.translation).norm(), 0.01);
  for (double r : fit->residual) EXPECT_LT(r, 0.006);
  EXPECT_GT(fit->rms, 0.0);
  // Without noise it is exact to rounding.
  for (int i = 0; i < kLandmarkCount; ++i) dst[i] = transform_point(xf, src[i]);
  fit = solve_similarity(src, dst);
  ASSERT_TRUE(fit.is_ok());
  EXPECT_NEAR(fit->transform.scale, xf.scale, 1e-12);
  EXPECT_LT((fit->transform.rotation - xf.rotation).norm(), 1e-12);
  EXPECT_LT(fit->rms, 1e-12);
}

TEST(SolveSimilarity, DegenerateLandmarksAreErrors) {
  std::array<Eigen::Vector3d, kLandmarkCount> good = {
      Eigen::Vector3d(0.8, 1.4, 0), Eigen::Vector3d(-0.8, 1.4, 0), Eigen::Vector3d(0.1, 0, 0.1),
      Eigen::Vector3d(-0.1, 0, 0.1)};
  ASSERT_TRUE(solve_similarity(good, good).is_ok());
  std::array<Eigen::Vector3d, kLandmarkCount> same;
  same.fill(Eigen::Vector3d(1, 2, 3));
  std::array<Eigen::Vector3d, kLandmarkCount> line;
  for (int i = 0; i < kLandmarkCount; ++i) line[i] = Eigen::Vector3d(0.1, 0.2, 0.3) * (i + 1);
  for (const auto* bad : {&same, &line}) {
    Result<SimilarityFit> a = solve_similarity(*bad, good);
    ASSERT_FALSE(a.is_ok());
    EXPECT_EQ(a.status().code(), ErrorCode::kBadFormat);
    EXPECT_NE(a.status().message().find("avatar landmarks are degenerate"), std::string::npos);
    Result<SimilarityFit> b = solve_similarity(good, *bad);
    ASSERT_FALSE(b.is_ok());
    EXPECT_NE(b.status().message().find("skeleton landmarks are degenerate"), std::string::npos);
  }
  std::array<Eigen::Vector3d, kLandmarkCount> nan = good;
  nan[2].y() = NAN;
  EXPECT_FALSE(solve_similarity(nan, good).is_ok());
}

TEST(Landmarks, StickFigureWithFloatersFindsHandsAndFeet) {
  const Skeleton sk = testing::t_pose_skeleton();
  testing::StickCloud s = testing::stick_cloud(sk, 400, 0.02, 0, 21);
  // A handful of floaters far out on both sides and below the floor, fully opaque.
  const std::size_t n0 = s.cloud.size();
  GaussianCloud& c = s.cloud;
  GaussianCloud extra = splatrig::testing::random_cloud(6, 0, 3, 0.0f);
  c.resize(n0 + 6);
  const float floaters[6][3] = {{3, 1, 0},        {2.5f, 1.2f, 0.3f}, {-3, 1, 0},
                                {-2.2f, 0.4f, 0}, {0.1f, -1, 0},      {-0.1f, -0.8f, 0}};
  for (int i = 0; i < 6; ++i) {
    for (int a = 0; a < 3; ++a) c.pos[(n0 + i) * 3 + a] = floaters[i][a];
    c.opacity_logit[n0 + i] = 4.0f;
    for (int a = 0; a < 4; ++a) c.quat_wxyz[(n0 + i) * 4 + a] = extra.quat_wxyz[i * 4 + a];
  }
  Result<AvatarLandmarks> lm = find_avatar_landmarks(c);
  ASSERT_TRUE(lm.is_ok()) << lm.status().to_string();
  // Hands: the tips of the hand bones (+-0.84 m); feet: the soles near y = 0.02.
  EXPECT_GT(lm->position[0].x(), 0.74);
  EXPECT_LT(lm->position[0].x(), 0.90);
  EXPECT_LT(lm->position[1].x(), -0.74);
  EXPECT_GT(lm->position[1].x(), -0.90);
  for (int f = 2; f < 4; ++f) {
    EXPECT_LT(lm->position[f].y(), 0.08) << f;
    EXPECT_GT(lm->position[f].y(), -0.02) << f;
    EXPECT_NEAR(std::abs(lm->position[f].x()), 0.10, 0.03) << f;
  }
  EXPECT_GT(lm->position[2].x(), 0);
  EXPECT_LT(lm->position[3].x(), 0);
  for (int k : lm->cluster_size) EXPECT_GE(k, 16);
}

// The stick figure moved by a known similarity aligns back onto its skeleton.
TEST(Align, UndoesAKnownSimilarity) {
  const Skeleton sk = testing::t_pose_skeleton();
  const testing::StickCloud s = testing::stick_cloud(sk, 400, 0.01, 0, 22);
  // Landmark-to-joint offsets of the stick figure itself (the cluster medians are not exactly
  // the joints): align the untouched cloud first, then the moved one, and compare.
  Result<Alignment> base = align_avatar(s.cloud, sk);
  ASSERT_TRUE(base.is_ok()) << base.status().to_string();
  EXPECT_LT(base->fit.rms, 0.08);  // cluster medians vs joints: a few cm on this sparse figure
  EXPECT_NEAR(base->fit.transform.scale, 1.0, 0.05);
  GaussianCloud moved = s.cloud;
  // A rotation about y only keeps "left" along +-x well enough for the lateral heuristic.
  Similarity xf;
  xf.scale = 0.5;
  xf.rotation = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  xf.translation = {1, 2, 3};
  ASSERT_TRUE(apply_similarity(moved, xf).is_ok());
  Result<Alignment> a = align_avatar(moved, sk);
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  const Similarity undo = compose(a->fit.transform, xf);  // should be close to base
  EXPECT_NEAR(undo.scale, base->fit.transform.scale, 0.02);
  EXPECT_LT((undo.rotation - base->fit.transform.rotation).norm(), 0.05);
  EXPECT_LT((undo.translation - base->fit.transform.translation).norm(), 0.03);
}

TEST(Align, SwappedSidesAndTinyCloudsAreErrors) {
  Skeleton sk = testing::t_pose_skeleton();
  const testing::StickCloud s = testing::stick_cloud(sk, 100, 0.01, 0, 23);
  Skeleton mirrored = sk;
  for (auto& p : mirrored.position) p.x() = -p.x();  // left joints on -x: sides swapped
  Result<Alignment> a = align_avatar(s.cloud, mirrored);
  // A proper rotation cannot mirror, so either the fit turns the avatar round (and the check
  // catches the swap) or it fails; it must not succeed silently.
  if (a.is_ok()) {
    const Eigen::Vector3d l = transform_point(a->fit.transform, a->landmarks.position[0]);
    EXPECT_LT((l - a->targets[0]).norm(), (l - a->targets[1]).norm());
  } else {
    EXPECT_EQ(a.status().code(), ErrorCode::kBadFormat);
  }
  GaussianCloud tiny = splatrig::testing::random_cloud(10, 0, 1, 0.0f);
  Result<Alignment> t = align_avatar(tiny, sk);
  ASSERT_FALSE(t.is_ok());
  EXPECT_NE(t.status().message().find("too few"), std::string::npos);
}

// The shared avatars and their GT skeletons share a frame, so the fit must be near the identity;
// what is left is the offset between the landmark heuristics and the joints they stand for.
TEST(Align, SharedAvatarsAreAlreadyInTheSkeletonFrame) {
  SPLATRIG_REQUIRE_SHARED(shared);
  int measured = 0;
  // CesiumMan has no finger joints (19/20), so it cannot be aligned this way.
  for (const char* name :
       {"quaternius_men_casual", "quaternius_men_suit", "quaternius_women_casual",
        "quaternius_women_suit", "animeboy_vroid", "procedural_humanoid"}) {
    const std::filesystem::path dir = shared / "data" / "avatars" / name;
    if (!std::filesystem::exists(dir / "gt.json")) continue;
    Result<Skeleton> sk = read_skeleton_json((dir / "gt.json").string());
    ASSERT_TRUE(sk.is_ok()) << sk.status().to_string();
    Result<io::LoadedSplats> avatar = io::read_splat_file((dir / "avatar.ply").string());
    ASSERT_TRUE(avatar.is_ok());
    for (FootTarget feet : {FootTarget::kFootIndex, FootTarget::kHeelToeMidpoint}) {
      LandmarkOptions options;
      options.foot_target = feet;
      Result<Alignment> a = align_avatar(avatar->cloud, *sk, options);
      ASSERT_TRUE(a.is_ok()) << a.status().to_string();
      const double angle =
          Eigen::AngleAxisd(a->fit.transform.rotation).angle() * 180 / 3.14159265358979;
      std::printf(
          "%-24s feet->%-9s scale %.4f  rotation %5.2f deg  translation %.3f m  "
          "residuals %.3f %.3f %.3f %.3f m\n",
          name, feet == FootTarget::kFootIndex ? "31/32" : "29-31 mid", a->fit.transform.scale,
          angle, a->fit.transform.translation.norm(), a->fit.residual[0], a->fit.residual[1],
          a->fit.residual[2], a->fit.residual[3]);
      if (feet == FootTarget::kHeelToeMidpoint) {
        EXPECT_NEAR(a->fit.transform.scale, 1.0, 0.1) << name;
        EXPECT_LT(angle, 5.0) << name;
        EXPECT_LT(a->fit.rms, 0.06) << name;
        ++measured;
      }
    }
  }
  EXPECT_EQ(measured, 6);
}

}  // namespace
}  // namespace splatrig::rig
