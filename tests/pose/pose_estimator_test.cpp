// Landmark post-processing without models, and the estimator's behaviour with real models
// (skipped when they are not fetched) and with missing or corrupt ones.
#include "splatrig/pose/pose_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "test_support.h"

namespace splatrig::pose {
namespace {

TEST(RefineFromHeatmap, MovesToTheWeightedPeakOnlyWhenConfident) {
  constexpr int kSide = 64, kChannels = 2;
  std::vector<float> hm(kSide * kSide * kChannels, -20.0f);
  hm[(10 * kSide + 20) * kChannels + 0] = 20.0f;  // a sharp confident peak, channel 0
  hm[(10 * kSide + 20) * kChannels + 1] = -0.5f;  // channel 1: sigmoid < 0.5 everywhere
  std::vector<float> xy = {21.5f / kSide, 11.5f / kSide, 21.5f / kSide, 11.5f / kSide};
  refine_from_heatmap(hm, kSide, kSide, kChannels, 7, 0.5f, xy);
  EXPECT_NEAR(xy[0], 20.0f / kSide, 1e-5);
  EXPECT_NEAR(xy[1], 10.0f / kSide, 1e-5);
  EXPECT_FLOAT_EQ(xy[2], 21.5f / kSide);  // not refined
  std::vector<float> outside = {1.5f, -0.2f};
  refine_from_heatmap(hm, kSide, kSide, kChannels, 7, 0.5f, outside);
  EXPECT_FLOAT_EQ(outside[0], 1.5f);
}

TEST(DecodeLandmarks, ProjectsCropPixelsThroughTheRoiAndRotatesWorld) {
  std::vector<float> lm(kModelLandmarkCount * 5, 0.0f), world(kModelLandmarkCount * 3, 0.0f);
  lm[0] = 128;  // landmark 0 at the crop's top centre
  lm[1] = 0;
  lm[2] = 64;   // z: a quarter of the crop
  lm[3] = 0;    // visibility logit 0 → 0.5
  lm[4] = 100;  // presence → 1
  world[0] = 1;  // world landmark 0 along +x of the crop
  const Roi roi{0.5f, 0.5f, 0.4f, 0.4f, std::numbers::pi_v<float> / 2};
  PoseResult out;
  decode_landmarks({lm, world, {}, 0.9f}, roi, out);
  EXPECT_NEAR(out.landmarks[0].x, 0.7f, 1e-6);  // up in the crop = right in the image
  EXPECT_NEAR(out.landmarks[0].y, 0.5f, 1e-6);
  EXPECT_NEAR(out.landmarks[0].z, 0.25f * 0.4f, 1e-6);
  EXPECT_FLOAT_EQ(out.landmarks[0].visibility, 0.5f);
  EXPECT_NEAR(out.landmarks[0].presence, 1.0f, 1e-6);
  EXPECT_NEAR(out.world[0].x, 0.0f, 1e-6);
  EXPECT_NEAR(out.world[0].y, 1.0f, 1e-6);
  EXPECT_FLOAT_EQ(out.pose_flag, 0.9f);
  // Landmark 1 at crop pixel (0, 0): the crop's top-left corner, rotated to the top-right.
  EXPECT_NEAR(out.landmarks[1].x, 0.7f, 1e-6);
  EXPECT_NEAR(out.landmarks[1].y, 0.3f, 1e-6);
}

TEST(PoseEstimator, MissingModelsSayHowToFetchThem) {
  testing::TempDir dir;
  PoseEstimatorOptions o;
  o.model_dir = dir.path().string();
  auto est = PoseEstimator::create(o);
  ASSERT_FALSE(est);
  EXPECT_EQ(est.status().code(), ErrorCode::kUnreadable);
  EXPECT_NE(est.status().message().find("scripts/fetch_models.sh"), std::string::npos);
}

TEST(PoseEstimator, CorruptModelIsABadFormatError) {
  testing::TempDir dir;
  for (const char* name : {"pose_detection.tflite", "pose_landmark_full.tflite"})
    std::ofstream(dir.file(name)) << "not a tflite model";
  PoseEstimatorOptions o;
  o.model_dir = dir.path().string();
  auto est = PoseEstimator::create(o);
  ASSERT_FALSE(est);
  EXPECT_EQ(est.status().code(), ErrorCode::kBadFormat);
  EXPECT_NE(est.status().to_string().find("pose_detection.tflite"), std::string::npos);
}

TEST(PoseEstimator, NoPersonInABlankImageAndBadImagesAreRefused) {
  PoseEstimatorOptions o;
  o.landmark_model = ModelKind::kPoseLandmarkLite;
  auto est = PoseEstimator::create(o);
  if (!est) GTEST_SKIP() << "models not fetched: " << est.status().to_string();
  io::Image grey{320, 240, 3, std::vector<std::uint8_t>(320 * 240 * 3, 128)};
  auto r = (*est)->detect(grey);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_FALSE(r->detected);
  EXPECT_TRUE(r->ran_detector);
  EXPECT_EQ(r->landmarks[0].x, 0.0f);  // nothing invented
  auto t = (*est)->track(grey, 0);
  ASSERT_TRUE(t);
  EXPECT_FALSE(t->detected);
  io::Image bad{4, 4, 3, {}};
  EXPECT_EQ((*est)->detect(bad).status().code(), ErrorCode::kUsage);
  io::Image grey1{4, 4, 1, std::vector<std::uint8_t>(16)};
  EXPECT_EQ((*est)->detect(grey1).status().code(), ErrorCode::kUsage);
}

}  // namespace
}  // namespace splatrig::pose

namespace splatrig::pose {
namespace {

TEST(PoseEstimator, TrackingRedetectsOnlyAfterThePoseFlagDrops) {
  SPLATRIG_REQUIRE_SHARED(shared);
  PoseEstimatorOptions o;
  o.landmark_model = ModelKind::kPoseLandmarkLite;
  auto est = PoseEstimator::create(o);
  if (!est) GTEST_SKIP() << "models not fetched: " << est.status().to_string();
  auto person = io::read_image((shared / "data/pose/pose.jpg").string());
  ASSERT_TRUE(person) << person.status().to_string();
  io::Image blank{person->width, person->height, 3, std::vector<std::uint8_t>(person->pixels.size(), 128)};
  auto step = [&](const io::Image& im, std::int64_t t) {
    auto r = (*est)->track(im, t);
    EXPECT_TRUE(r) << r.status().to_string();
    return r ? *r : PoseResult{};
  };
  const PoseResult a = step(*person, 0);
  EXPECT_TRUE(a.detected);
  EXPECT_TRUE(a.ran_detector);
  EXPECT_GT(a.pose_flag, 0.9f);  // a probability, as MediaPipe thresholds it
  const PoseResult b = step(*person, 33333);
  EXPECT_TRUE(b.detected);
  EXPECT_FALSE(b.ran_detector);  // tracked from a's landmarks
  const PoseResult c = step(blank, 66666);
  EXPECT_FALSE(c.detected);      // the person left the tracked ROI: flag drops
  EXPECT_FALSE(c.ran_detector);
  EXPECT_LT(c.pose_flag, 0.5f);
  const PoseResult d = step(blank, 99999);
  EXPECT_TRUE(d.ran_detector);   // so the next frame runs the detector (and finds nobody)
  EXPECT_FALSE(d.detected);
  const PoseResult e = step(*person, 133332);
  EXPECT_TRUE(e.ran_detector);
  EXPECT_TRUE(e.detected);
  // Image mode on the same frame gives the unsmoothed result of a fresh detection.
  auto img = (*est)->detect(*person);
  ASSERT_TRUE(img);
  EXPECT_NEAR(img->landmarks[0].x, a.landmarks[0].x, 1e-6);
}

}  // namespace
}  // namespace splatrig::pose
