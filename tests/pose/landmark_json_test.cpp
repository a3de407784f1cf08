// BlazePose results as JSON: the fields MediaPipe's results use, read back by pose_compare.h.
#include "splatrig/pose/landmark_json.h"

#include <gtest/gtest.h>

#include <string>

#include "splatrig/io/file_bytes.h"
#include "splatrig/pose/pose_compare.h"
#include "test_support.h"

namespace splatrig::pose {
namespace {

PoseResult detected_result() {
  PoseResult p;
  p.detected = true;
  p.ran_detector = true;
  p.detection_score = 0.75f;
  p.pose_flag = 0.9f;
  p.roi = {.x_center = 0.5f, .y_center = 0.4f, .width = 0.6f, .height = 0.6f, .rotation = 0.1f};
  for (int i = 0; i < kPoseLandmarkCount; ++i) {
    const float f = static_cast<float>(i);
    p.landmarks[i] = {0.01f * f, 0.02f * f, -0.5f + 0.03f * f, 0.5f + 0.01f * f};
    p.world[i] = {0.125f * f, 0.05f * f, 0.02f * f, 0.9f};
  }
  return p;
}

TEST(LandmarkJson, HoldsMediaPipesFields) {
  const nlohmann::ordered_json j = pose_result_json(detected_result());
  EXPECT_EQ(j["detected"], true);
  EXPECT_EQ(j["ranDetector"], true);
  EXPECT_FLOAT_EQ(j["detectionScore"].get<float>(), 0.75f);
  EXPECT_FLOAT_EQ(j["roi"]["rotation"].get<float>(), 0.1f);
  ASSERT_EQ(j["poseLandmarks"].size(), 33u);
  EXPECT_FLOAT_EQ(j["poseLandmarks"][32]["z"].get<float>(), -0.5f + 0.03f * 32);
  EXPECT_FLOAT_EQ(j["poseWorldLandmarks"][10]["x"].get<float>(), 1.25f);
}

TEST(LandmarkJson, NoPersonHasNoLandmarksOrScore) {
  PoseResult p;
  p.ran_detector = true;
  const nlohmann::ordered_json j = pose_result_json(p);
  EXPECT_EQ(j["detected"], false);
  EXPECT_FALSE(j.contains("detectionScore"));
  EXPECT_FALSE(j.contains("poseLandmarks"));
  EXPECT_FALSE(j.contains("roi"));
}

// A splatrig.landmarks/1 document made of these results reads back with the same landmarks.
TEST(LandmarkJson, RoundTripsThroughTheComparisonReader) {
  const PoseResult p = detected_result();
  nlohmann::ordered_json doc;
  doc["format"] = kLandmarksFormat;
  doc["modelComplexity"] = 1;
  nlohmann::ordered_json one = {{"image", "a.png"}};
  one.update(pose_result_json(p));
  doc["images"] = nlohmann::ordered_json::array({one});
  testing::TempDir tmp;
  ASSERT_TRUE(io::write_text_file_atomic(tmp.file("l.json"), doc.dump(1)).is_ok());
  Result<std::vector<ReferenceRun>> runs = read_reference_poses(tmp.file("l.json"));
  ASSERT_TRUE(runs.is_ok()) << runs.status().message();
  ASSERT_EQ(runs->size(), 1u);
  ASSERT_EQ((*runs)[0].results.size(), 1u);
  const ReferencePose& r = (*runs)[0].results[0];
  EXPECT_TRUE(r.detected);
  EXPECT_EQ(r.image, "a.png");
  for (int i = 0; i < kPoseLandmarkCount; ++i) {
    EXPECT_FLOAT_EQ(r.landmarks[i].y, p.landmarks[i].y) << i;
    EXPECT_FLOAT_EQ(r.world[i].x, p.world[i].x) << i;
  }
}

}  // namespace
}  // namespace splatrig::pose
