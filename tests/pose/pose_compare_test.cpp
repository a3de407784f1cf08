// Reading reference pose files and the comparison metric.
#include "splatrig/pose/pose_compare.h"

#include <gtest/gtest.h>

#include <fstream>

#include "test_support.h"

namespace splatrig::pose {
namespace {

std::string landmarks_text(float x) {
  std::string s = "[";
  for (int i = 0; i < 33; ++i)
    s += std::string(i ? "," : "") + "{\"x\":" + std::to_string(x) + ",\"y\":0.5,\"z\":0,\"visibility\":1}";
  return s + "]";
}

TEST(PoseCompare, ReadsOfficialRunsAndMeasuresDifferences) {
  testing::TempDir tmp;
  std::ofstream(tmp.file("ref.json"))
      << "{\"runs\":[{\"modelComplexity\":1,\"results\":[{\"image\":\"a.jpg\",\"detected\":true,"
         "\"poseLandmarks\":" << landmarks_text(0.25f) << ",\"poseWorldLandmarks\":"
      << landmarks_text(0.0f) << "},{\"image\":\"b.jpg\",\"detected\":false}]}]}";
  auto runs = read_reference_poses(tmp.file("ref.json"));
  ASSERT_TRUE(runs) << runs.status().to_string();
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ((*runs)[0].model_complexity, 1);
  ASSERT_EQ((*runs)[0].results.size(), 2u);
  const ReferencePose& ref = (*runs)[0].results[0];
  EXPECT_EQ(ref.image, "a.jpg");
  EXPECT_FLOAT_EQ(ref.landmarks[5].x, 0.25f);
  EXPECT_FALSE((*runs)[0].results[1].detected);

  std::array<Landmark, kPoseLandmarkCount> lms{}, world{};
  for (auto& l : lms) {
    l.x = 0.25f;
    l.y = 0.5f;
  }
  for (auto& w : world) w.y = 0.5f;  // the reference's world landmarks are (0, 0.5, 0)
  lms[3].x = 0.27f;      // one landmark off by 0.02 in x
  world[0].x = 0.33f;    // and 0.33 m in the world: mean 1 cm
  const PoseDelta d = compare_poses(lms, world, ref);
  EXPECT_NEAR(d.max_xy, 0.02, 1e-6);
  EXPECT_NEAR(d.mean_xy, 0.02 / 66, 1e-6);
  EXPECT_NEAR(d.world_mean, 0.01, 1e-6);
  EXPECT_TRUE(within(d));
  lms[3].x = 0.30f;
  EXPECT_FALSE(within(compare_poses(lms, world, ref)));
}

TEST(PoseCompare, MalformedFilesSayWhere) {
  testing::TempDir tmp;
  std::ofstream(tmp.file("bad.json")) << "{\"runs\":[{\"modelComplexity\":0,\"results\":[{"
                                         "\"detected\":true,\"poseLandmarks\":[1,2]}]}]}";
  auto bad = read_reference_poses(tmp.file("bad.json"));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), ErrorCode::kBadFormat);
  EXPECT_NE(bad.status().to_string().find("$.runs[0].results[0]"), std::string::npos)
      << bad.status().to_string();
  std::ofstream(tmp.file("text.json")) << "not json";
  EXPECT_EQ(read_reference_poses(tmp.file("text.json")).status().code(), ErrorCode::kBadFormat);
  EXPECT_EQ(read_reference_poses(tmp.file("none.json")).status().code(), ErrorCode::kUnreadable);
  EXPECT_EQ(model_complexity(ModelKind::kPoseLandmarkHeavy), 2);
}

}  // namespace
}  // namespace splatrig::pose
