// `splatrig detect` end to end: JSON output in MediaPipe's conventions, overlay PNGs, the
// --compare table, video mode, and bad inputs (one line, distinct exit codes, no output).
// Real-model runs need the models (scripts/fetch_models.sh) and ../shared; they skip otherwise.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "splatrig/io/image.h"
#include "splatrig/pose/model_files.h"
#include "test_support.h"

namespace splatrig {
namespace {

using testing::count_lines;
using testing::run_cli;
using testing::TempDir;

bool models_present() {
  return pose::model_path(pose::ModelKind::kPoseDetection).is_ok() &&
         pose::model_path(pose::ModelKind::kPoseLandmarkLite).is_ok();
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

TEST(DetectCli, UsageErrorsComeFirst) {
  TempDir tmp;
  auto none = run_cli({"detect"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("IMAGE... or --video"), std::string::npos);
  auto ext = run_cli({"detect", "a.png", "-o", tmp.file("out.txt")});
  EXPECT_EQ(ext.exit_code, 2);
  auto model = run_cli({"detect", "a.png", "--model", "huge"});
  EXPECT_EQ(model.exit_code, 2);
  EXPECT_TRUE(tmp.entries().empty());
}

TEST(DetectCli, MissingModelsSayHowToFetch) {
  TempDir tmp;
  io::Image im{8, 8, 3, std::vector<std::uint8_t>(8 * 8 * 3, 0)};
  ASSERT_TRUE(io::write_image(im, tmp.file("a.png")));
  auto r = run_cli({"detect", tmp.file("a.png"), "--model-dir", tmp.file("nomodels"), "-o",
                    tmp.file("out.json")});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("scripts/fetch_models.sh"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("out.json")));
}

TEST(DetectCli, UnreadableAndCorruptImages) {
  if (!models_present()) GTEST_SKIP() << "models not fetched (scripts/fetch_models.sh)";
  TempDir tmp;
  auto missing = run_cli({"detect", tmp.file("missing.png"), "-o", tmp.file("out.json")});
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_EQ(count_lines(missing.err), 1) << missing.err;
  std::ofstream(tmp.file("empty.png"));
  auto empty = run_cli({"detect", tmp.file("empty.png"), "-o", tmp.file("out.json")});
  EXPECT_NE(empty.exit_code, 0);
  EXPECT_EQ(count_lines(empty.err), 1) << empty.err;
  std::ofstream(tmp.file("junk.jpg")) << "\xff\xd8\xff garbage";
  auto junk = run_cli({"detect", tmp.file("junk.jpg"), "-o", tmp.file("out.json")});
  EXPECT_EQ(junk.exit_code, 4);
  EXPECT_NE(junk.err.find("junk.jpg"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("out.json")));
  // A good image first, then the corrupt one: its overlay is removed again, nothing is left.
  io::Image blank{64, 64, 3, std::vector<std::uint8_t>(64 * 64 * 3, 30)};
  ASSERT_TRUE(io::write_image(blank, tmp.file("blank.png")));
  auto partial = run_cli({"detect", tmp.file("blank.png"), tmp.file("junk.jpg"), "--model", "lite",
                          "--overlay", tmp.file("ov"), "-o", tmp.file("out.json")});
  EXPECT_EQ(partial.exit_code, 4) << partial.err;
  EXPECT_TRUE(std::filesystem::is_empty(tmp.file("ov")));
  EXPECT_FALSE(std::filesystem::exists(tmp.file("out.json")));
}

TEST(DetectCli, NoPersonIsReportedNotInvented) {
  if (!models_present()) GTEST_SKIP() << "models not fetched (scripts/fetch_models.sh)";
  TempDir tmp;
  io::Image im{160, 120, 3, std::vector<std::uint8_t>(160 * 120 * 3, 90)};
  ASSERT_TRUE(io::write_image(im, tmp.file("empty_room.png")));
  auto r = run_cli({"detect", tmp.file("empty_room.png"), "--model", "lite", "-o",
                    tmp.file("out.json")});
  EXPECT_EQ(r.exit_code, 6) << r.err;
  const auto j = read_json(tmp.file("out.json"));
  EXPECT_EQ(j["format"], "splatrig.landmarks/1");
  EXPECT_EQ(j["images"][0]["detected"], false);
  EXPECT_FALSE(j["images"][0].contains("poseLandmarks"));
}

TEST(DetectCli, ImageModeJsonOverlayAndCompare) {
  if (!models_present()) GTEST_SKIP() << "models not fetched (scripts/fetch_models.sh)";
  SPLATRIG_REQUIRE_SHARED(shared);
  TempDir tmp;
  const std::string image = (shared / "data/pose/pose.jpg").string();
  auto r = run_cli({"detect", image, "--model", "lite", "-o", tmp.file("out.json"), "--overlay",
                    tmp.file("overlay")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = read_json(tmp.file("out.json"));
  EXPECT_EQ(j["format"], "splatrig.landmarks/1");
  const auto& p = j["images"][0];
  EXPECT_EQ(p["detected"], true);
  EXPECT_EQ(p["width"], 1000);
  ASSERT_EQ(p["poseLandmarks"].size(), 33u);
  ASSERT_EQ(p["poseWorldLandmarks"].size(), 33u);
  EXPECT_GT(p["detectionScore"].get<double>(), 0.5);
  // Nose above the hips (y down), hips at the world origin.
  EXPECT_LT(p["poseLandmarks"][0]["y"].get<double>(), p["poseLandmarks"][23]["y"].get<double>());
  const double hip_x = (p["poseWorldLandmarks"][23]["x"].get<double>() +
                        p["poseWorldLandmarks"][24]["x"].get<double>()) / 2;
  EXPECT_NEAR(hip_x, 0.0, 0.05);
  auto overlay = io::read_image(tmp.file("overlay/pose.png"));
  ASSERT_TRUE(overlay) << overlay.status().to_string();
  auto original = io::read_image(image);
  ASSERT_TRUE(original);
  EXPECT_EQ(overlay->width, original->width);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < overlay->pixels.size(); ++i)
    changed += std::abs(overlay->pixels[i] - original->pixels[i]) > 40;
  EXPECT_GT(changed, 1000u);  // the skeleton was drawn

  auto cmp = run_cli({"detect", image, "--model", "lite", "--compare",
                      (shared / "data/pose/official/static_official.json").string()});
  EXPECT_EQ(cmp.exit_code, 0) << cmp.out << cmp.err;
  EXPECT_NE(cmp.out.find("PASS"), std::string::npos) << cmp.out;
  // Our own output as the reference matches itself exactly.
  auto self = run_cli({"detect", image, "--model", "lite", "--compare", tmp.file("out.json")});
  EXPECT_EQ(self.exit_code, 0) << self.out << self.err;
  EXPECT_NE(self.out.find("0.000000   0.000000"), std::string::npos) << self.out;
}

TEST(DetectCli, VideoModeGivesTimestampedFrames) {
  if (!models_present()) GTEST_SKIP() << "models not fetched (scripts/fetch_models.sh)";
  SPLATRIG_REQUIRE_SHARED(shared);
  TempDir tmp;
  // The first 4 frames of pose_1.mp4: detected on frame 0, then tracked, timestamped i/30 s.
  auto r = run_cli({"detect", "--video", (shared / "data/pose/pose_1.mp4").string(), "--model",
                    "lite", "--fps", "30", "--frames", "4", "-o", tmp.file("v.json")});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 6) << r.err;
  const auto j = read_json(tmp.file("v.json"));
  ASSERT_EQ(j["frames"].size(), 4u);
  EXPECT_EQ(j["frames"][0]["timestamp_ms"], 0.0);
  EXPECT_NEAR(j["frames"][1]["timestamp_ms"].get<double>(), 1000.0 / 30, 1e-3);  // whole µs
  EXPECT_EQ(j["frames"][0]["ranDetector"], true);
  auto bad = run_cli({"detect", "--video", tmp.file("v.json")});
  EXPECT_EQ(bad.exit_code, 4) << bad.err;
  EXPECT_EQ(count_lines(bad.err), 1) << bad.err;
  auto missing = run_cli({"detect", "--video", tmp.file("missing.mp4")});
  EXPECT_EQ(missing.exit_code, 3) << missing.err;
}

}  // namespace
}  // namespace splatrig
