// A motion played on a rig: its output frames and rate, posing every frame, rendering them.
#include "splatrig/motion/animation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "../rig/stick_figure.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/rig_posing.h"
#include "test_support.h"

namespace splatrig::motion {
namespace {

Motion key_frames(double fps) {
  Motion m;
  m.fps = fps;
  m.frames.resize(3);
  m.frames[1].commands = {{11, Eigen::Vector3d::UnitZ(), 80, 'z'}};
  m.frames[2].commands = {{11, Eigen::Vector3d::UnitZ(), 120, 'z'}};
  return m;
}

TEST(AnimationFrames, KeyFramesGetStepsBetweenThem) {
  Result<AnimationFrames> f = animation_frames(key_frames(2));
  ASSERT_TRUE(f) << f.status().to_string();
  EXPECT_FALSE(f->resampled);
  EXPECT_EQ(f->steps, 10);
  EXPECT_EQ(f->poses.size(), 21u);  // (3 - 1) * 10 + 1
  EXPECT_DOUBLE_EQ(f->fps, 20);
  Result<AnimationFrames> g = animation_frames(key_frames(2), 4, Interpolation::kSlerp, 25);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->poses.size(), 9u);
  EXPECT_DOUBLE_EQ(g->fps, 25);
  // Halfway from the first key frame to the second: 40 degrees about z.
  const Eigen::Quaterniond half = g->poses[2].local[11];
  EXPECT_NEAR(Eigen::AngleAxisd(half).angle() * 180 / M_PI, 40, 1e-9);
}

TEST(AnimationFrames, TimedMotionsAreResampledAtTheirRate) {
  Motion m = key_frames(10);
  for (std::size_t k = 0; k < m.frames.size(); ++k) m.frames[k].t_s = 0.1 * static_cast<double>(k);
  Result<AnimationFrames> f = animation_frames(m);
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->resampled);
  EXPECT_DOUBLE_EQ(f->fps, 10);
  EXPECT_EQ(f->poses.size(), 3u);
  Result<AnimationFrames> doubled = animation_frames(m, 0, Interpolation::kSlerp, 20);
  ASSERT_TRUE(doubled);
  EXPECT_EQ(doubled->poses.size(), 5u);
}

TEST(AnimationFrames, RatesOutsideTheRangeAreRefused) {
  EXPECT_EQ(animation_frames(key_frames(200)).status().code(), ErrorCode::kUsage);  // 2000 fps
  EXPECT_EQ(animation_frames(key_frames(2), -1).status().code(), ErrorCode::kUsage);
  EXPECT_EQ(animation_frames(key_frames(2), 0, Interpolation::kSlerp, NAN).status().code(),
            ErrorCode::kUsage);
}

rig::RigData stick_rig() {
  const rig::Skeleton sk = rig::testing::t_pose_skeleton();
  rig::testing::StickCloud s = rig::testing::stick_cloud(sk, 30, 0.03, 0, 7);
  rig::RigData rig;
  rig.skeleton = sk;
  rig.binding = *rig::bind_gaussians(
      s.cloud.pos, rig::bone_segments(rig::rig_joint_positions(sk), rig::BoneSet::kTree),
      rig::BoneSet::kTree);
  rig.avatar = std::move(s.cloud);
  return rig;
}

// Every frame is posed from rest, and the rendered frames follow the arm: the first frame (rest)
// and the last (arm raised) differ, and each equals rendering pose_avatar's cloud directly.
TEST(RenderFrames, EachFrameIsThePosedRigRendered) {
  rig::RigData rig = stick_rig();
  ASSERT_TRUE(rig::add_smooth_weights(rig, 1).is_ok());
  Result<AnimationFrames> f = animation_frames(key_frames(2), 2);
  ASSERT_TRUE(f);
  const render::Camera camera = animation_camera(rig.avatar, 48, 64);
  render::RenderOptions options;
  options.thread_count = 2;
  std::vector<io::Image> images;
  ASSERT_TRUE(render_frames(rig, f->poses, rig::Skinning::kDualQuaternion, camera, options,
                            [&](std::size_t k, const io::Image& image) {
                              EXPECT_EQ(k, images.size());
                              images.push_back(image);
                              return Status::ok();
                            })
                  .is_ok());
  ASSERT_EQ(images.size(), f->poses.size());
  EXPECT_EQ(images[0].width, 48);
  EXPECT_NE(images.front().pixels, images.back().pixels);
  GaussianCloud posed;
  ASSERT_TRUE(rig::pose_avatar(rig, f->poses.back(), rig::Skinning::kDualQuaternion, 1, posed)
                  .is_ok());
  render::Renderer renderer;
  render::Frame frame;
  ASSERT_TRUE(renderer.render(posed, camera, options, &frame).is_ok());
  EXPECT_EQ(render::to_image(frame).pixels, images.back().pixels);
}

TEST(PoseFrames, TheCallbacksErrorStopsIt) {
  const rig::RigData rig = stick_rig();  // no weights: posed hard in every mode
  Result<AnimationFrames> f = animation_frames(key_frames(2), 3);
  ASSERT_TRUE(f);
  int calls = 0;
  const Status s = pose_frames(rig, f->poses, rig::Skinning::kLinear, 0,
                               [&](std::size_t k, const GaussianCloud& posed) {
                                 EXPECT_EQ(posed.size(), rig.avatar.size());
                                 ++calls;
                                 return k == 2 ? write_error("full disk") : Status::ok();
                               });
  EXPECT_EQ(s.code(), ErrorCode::kWriteFailed);
  EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace splatrig::motion
