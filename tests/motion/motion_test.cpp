// motion.json round trips and errors, and interpolation (slerp and the paper's angular).
#include "splatrig/motion/motion.h"

#include <gtest/gtest.h>

#include <numbers>

#include "../rig/stick_figure.h"
#include "test_support.h"

namespace splatrig::motion {
namespace {

using namespace splatrig::rig;  // poses, commands and joints of the rig

using splatrig::testing::TempDir;

Motion two_frames() {
  Motion m;
  m.fps = 24;
  m.frames.push_back({{{13, Eigen::Vector3d::UnitY(), 0.0, 'y'}}});
  m.frames.push_back({{{13, Eigen::Vector3d::UnitY(), 90.0, 'y'},
                       {25, Eigen::Vector3d(1, 0.5, 0).normalized(), -30.0, 0}}});
  return m;
}

TEST(MotionJson, RoundTrip) {
  const TempDir dir;
  const Motion m = two_frames();
  ASSERT_TRUE(write_motion_json(m, dir.file("m.json")).is_ok());
  Result<Motion> back = read_motion_json(dir.file("m.json"));
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  EXPECT_EQ(back->fps, 24);
  ASSERT_EQ(back->frames.size(), 2u);
  ASSERT_EQ(back->frames[1].commands.size(), 2u);
  EXPECT_EQ(back->frames[1].commands[1].joint, 25);
  EXPECT_LT((back->frames[1].commands[1].axis - m.frames[1].commands[1].axis).norm(), 1e-15);
  EXPECT_EQ(back->frames[1].commands[1].angle_deg, -30);
  EXPECT_NE(motion_to_json(m).find("\"format\": \"splatrig.motion/1\""), std::string::npos);
}

TEST(MotionJson, BadInputsNameThePath) {
  auto error_of = [](const std::string& text) {
    Result<Motion> r = parse_motion_json(text, "m.json");
    EXPECT_FALSE(r.is_ok()) << text;
    if (r.is_ok()) return std::string();
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    return r.status().to_string();
  };
  auto has = [](const std::string& m, const char* what) {
    EXPECT_NE(m.find(what), std::string::npos) << m;
  };
  const std::string f = R"("format": "splatrig.motion/1", )";
  has(error_of(R"({"fps": 30, "frames": [{"commands": []}]})"), "'format': missing");
  has(error_of("{" + f + R"("frames": [{"commands": []}]})"), "'fps': missing");
  has(error_of("{" + f + R"("fps": 0, "frames": [{"commands": []}]})"), "'fps': must be > 0");
  has(error_of("{" + f + R"("fps": "x", "frames": [{"commands": []}]})"),
      "'fps': must be a number");
  has(error_of("{" + f + R"("fps": 30, "frames": []})"), "'frames': must not be empty");
  has(error_of("{" + f + R"("fps": 30, "frames": [{}]})"), "'frames[0].commands': missing");
  has(error_of("{" + f +
               R"("fps": 30, "frames": [{"commands": []}, )"
               R"({"commands": [{"joint": "left_hipp", "axis": "x", "angle": 1}]}]})"),
      "'frames[1].commands[0].joint': unknown joint \"left_hipp\"");
  has(error_of(
          "{" + f +
          R"("fps": 30, "frames": [{"commands": [{"joint": 1, "axis": [0, 0, 0], "angle": 1}]}]})"),
      "'frames[0].commands[0].axis'");
  has(error_of(
          "{" + f +
          R"("fps": 30, "frames": [{"commands": [{"joint": 1, "axis": "x", "angle": null}]}]})"),
      "'frames[0].commands[0].angle'");
  has(error_of("{\"format\": 3"), "not valid JSON");
  EXPECT_EQ(read_motion_json("/nonexistent/m.json").status().code(), ErrorCode::kUnreadable);
}

TEST(MotionJson, EveryPrefixIsRefused) {
  const std::string good = motion_to_json(two_frames());
  ASSERT_TRUE(parse_motion_json(good, "m.json").is_ok());
  for (std::size_t n = 0; n + 2 < good.size(); ++n) {
    Result<Motion> r = parse_motion_json(std::string_view(good).substr(0, n), "m.json");
    ASSERT_FALSE(r.is_ok()) << n;
  }
}

TEST(Interpolation, CountsAndEndpoints) {
  const Motion m = two_frames();
  for (Interpolation mode : {Interpolation::kSlerp, Interpolation::kAngular}) {
    Result<std::vector<Pose>> poses = interpolate_motion(m, 4, mode);
    ASSERT_TRUE(poses.is_ok());
    ASSERT_EQ(poses->size(), 5u);  // (2 - 1) * 4 + 1
    EXPECT_TRUE((*poses)[0].is_rest());
    const Pose last = *pose_from_commands(m.frames[1].commands);
    for (int j = 0; j < kRigJointCount; ++j)
      EXPECT_EQ((*poses)[4].local[j].coeffs(), last.local[j].coeffs());
    // Halfway: elbow at 45 degrees both ways (a single axis per joint: the modes agree).
    const RotationCommand half{13, Eigen::Vector3d::UnitY(), 45.0, 'y'};
    const Pose want = *pose_from_commands(std::span(&half, 1));
    EXPECT_LT((*poses)[2].local[13].angularDistance(want.local[13]), 1e-12)
        << interpolation_name(mode);
  }
  EXPECT_EQ(interpolate_motion(m, 1)->size(), 2u);
  EXPECT_FALSE(interpolate_motion(m, 0).is_ok());
  EXPECT_FALSE(interpolate_motion(Motion{}, 3).is_ok());
  EXPECT_EQ(*parse_interpolation("angular"), Interpolation::kAngular);
  EXPECT_FALSE(parse_interpolation("cubic").is_ok());
}

// The paper's angular interpolation: angles per command, missing = 0, matched by joint and axis.
TEST(Interpolation, AngularMatchesCommandsByJointAndAxis) {
  const std::vector<RotationCommand> a = {{13, Eigen::Vector3d::UnitY(), 20.0, 'y'},
                                          {11, Eigen::Vector3d::UnitZ(), 10.0, 'z'}};
  const std::vector<RotationCommand> b = {{11, Eigen::Vector3d::UnitZ(), 50.0, 'z'},
                                          {25, Eigen::Vector3d::UnitX(), 40.0, 'x'}};
  const std::vector<RotationCommand> c = interpolate_commands(a, b, 0.25);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].joint, 11);
  EXPECT_DOUBLE_EQ(c[0].angle_deg, 20.0);  // 10 -> 50
  EXPECT_EQ(c[1].joint, 25);
  EXPECT_DOUBLE_EQ(c[1].angle_deg, 10.0);  // missing (0) -> 40
  EXPECT_EQ(c[2].joint, 13);
  EXPECT_DOUBLE_EQ(c[2].angle_deg, 15.0);  // 20 -> missing (0)
  // Slerp and angular differ when a joint turns about two axes.
  Motion m;
  m.frames.push_back({});
  m.frames.push_back(
      {{{13, Eigen::Vector3d::UnitY(), 90.0, 'y'}, {13, Eigen::Vector3d::UnitX(), 90.0, 'x'}}});
  const Pose s = (*interpolate_motion(m, 2, Interpolation::kSlerp))[1];
  const Pose g = (*interpolate_motion(m, 2, Interpolation::kAngular))[1];
  EXPECT_GT(s.local[13].angularDistance(g.local[13]), 1e-3);
}

}  // namespace
}  // namespace splatrig::motion

namespace splatrig::motion {
namespace {

using namespace splatrig::rig;  // poses, commands and joints of the rig

// Timed motions (motion transfer): "t", "filled" and "source" round trip; times must rise.
TEST(MotionJson, TimedFramesRoundTripAndTimesMustRise) {
  Motion m = two_frames();
  m.source = "squat.mp4";
  m.frames[0].t_s = 0.5;
  m.frames[1].t_s = 0.5 + 1.0 / 30;
  m.frames[1].filled = true;
  Result<Motion> back = parse_motion_json(motion_to_json(m), "m.json");
  ASSERT_TRUE(back) << back.status().to_string();
  EXPECT_EQ(back->source, "squat.mp4");
  EXPECT_EQ(back->frames[0].t_s, 0.5);
  EXPECT_EQ(back->frames[1].t_s, 0.5 + 1.0 / 30);
  EXPECT_FALSE(back->frames[0].filled);
  EXPECT_TRUE(back->frames[1].filled);
  EXPECT_EQ(frame_time(*back, 1), 0.5 + 1.0 / 30);
  EXPECT_EQ(frame_time(two_frames(), 1), 1.0 / 24);  // untimed: index / fps

  const std::string falling =
      R"({"format": "splatrig.motion/1", "fps": 30, "frames": [{"t": 1, "commands": []},)"
      R"( {"t": 0.5, "commands": []}]})";
  Result<Motion> bad = parse_motion_json(falling, "m.json");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.status().message().find("frames[1].t"), std::string::npos) << bad.status().message();
  const std::string negative =
      R"({"format": "splatrig.motion/1", "fps": 30, "frames": [{"t": -1, "commands": []}]})";
  EXPECT_FALSE(parse_motion_json(negative, "m.json"));
  const std::string not_bool =
      R"({"format": "splatrig.motion/1", "fps": 30, "frames": [{"filled": 1, "commands": []}]})";
  EXPECT_FALSE(parse_motion_json(not_bool, "m.json"));
}

// Resampling: output frames at t0 + k / fps; on a key frame's time the pose is that frame's,
// between two the slerp at the right fraction.
TEST(MotionResample, SlerpsAtTheOutputTimes) {
  Motion m;
  m.fps = 10;
  m.frames.push_back({{}, 0.0});
  m.frames.push_back({{{13, Eigen::Vector3d::UnitY(), 90.0, 'y'}}, 0.1});
  m.frames.push_back({{{13, Eigen::Vector3d::UnitY(), 90.0, 'y'}}, 0.4});  // uneven spacing
  Result<std::vector<Pose>> poses = resample_motion(m, 20);
  ASSERT_TRUE(poses) << poses.status().to_string();
  ASSERT_EQ(poses->size(), 9u);  // 0, 0.05, ..., 0.4
  EXPECT_TRUE((*poses)[0].is_rest());
  const Result<Pose> key1 = pose_from_commands(m.frames[1].commands);
  const double half = (*poses)[1].local[13].angularDistance(Eigen::Quaterniond::Identity());
  EXPECT_NEAR(half, std::numbers::pi / 4, 1e-9);  // halfway to 90 degrees
  EXPECT_LT((*poses)[2].local[13].angularDistance(key1->local[13]), 1e-12);
  EXPECT_LT((*poses)[8].local[13].angularDistance(key1->local[13]), 1e-12);
  EXPECT_FALSE(resample_motion(m, 0));
  EXPECT_FALSE(resample_motion(Motion{}, 30));
}

}  // namespace
}  // namespace splatrig::motion
