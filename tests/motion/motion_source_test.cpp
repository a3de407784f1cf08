// Motion sources told apart by extension and read into frames; options that do not apply refused.
#include "splatrig/motion/motion_source.h"

#include <gtest/gtest.h>

#include "test_support.h"
#include "tiny_bvh.h"

namespace splatrig::motion {
namespace {

using splatrig::testing::TempDir;

TEST(MotionSource, KindsByExtension) {
  EXPECT_EQ(source_kind("a/clip.BVH"), SourceKind::kBvh);
  EXPECT_EQ(source_kind("walk.glb"), SourceKind::kGltf);
  EXPECT_EQ(source_kind("walk.gltf"), SourceKind::kGltf);
  EXPECT_EQ(source_kind("squat.mp4"), SourceKind::kVideo);
}

TEST(MotionSource, BvhFramesEveryNth) {
  const TempDir dir;
  test_clips::write_text(dir.file("clip.bvh"), test_clips::tiny_bvh("LeftUpLeg"));
  Result<SourceRead> all = read_motion_source(dir.file("clip.bvh"), {});
  ASSERT_TRUE(all) << all.status().to_string();
  EXPECT_EQ(all->kind, SourceKind::kBvh);
  EXPECT_EQ(all->frames.frames.size(), 3u);
  EXPECT_EQ(all->every, 1);
  SourceOptions o;
  o.fps = 15;  // the clip is at 30 fps
  Result<SourceRead> half = read_motion_source(dir.file("clip.bvh"), o);
  ASSERT_TRUE(half);
  EXPECT_EQ(half->every, 2);
  EXPECT_EQ(half->frames.frames.size(), 2u);
}

TEST(MotionSource, OptionsThatDoNotApplyAreRefused) {
  const TempDir dir;
  test_clips::write_text(dir.file("clip.bvh"), test_clips::tiny_bvh("LeftUpLeg"));
  SourceOptions o;
  o.animation = "walk";
  EXPECT_EQ(read_motion_source(dir.file("clip.bvh"), o).status().code(), ErrorCode::kUsage);
  o = {};
  o.map = dir.file("map.json");
  EXPECT_EQ(read_motion_source(dir.file("v.mp4"), o).status().code(), ErrorCode::kUsage);
  o = {};
  o.every = 2;
  EXPECT_EQ(read_motion_source(dir.file("c.glb"), o).status().code(), ErrorCode::kUsage);
  o = {};
  o.start_s = 2;
  o.end_s = 1;
  EXPECT_EQ(read_motion_source(dir.file("clip.bvh"), o).status().code(), ErrorCode::kUsage);
  // A file that is not there is named.
  const Status missing = read_motion_source(dir.file("none.bvh"), {}).status();
  EXPECT_FALSE(missing.is_ok());
  EXPECT_NE(missing.to_string().find("none.bvh"), std::string::npos) << missing.to_string();
}

}  // namespace
}  // namespace splatrig::motion
