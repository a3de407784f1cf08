// Motion transfer end to end: a synthetic clip (generated poses of the synthetic human: their
// posed joints are the observation) always; with ../shared, the CMU BVH clips (limb and torso
// bones within 3 deg mean of the clip's own joints) and the squat video (limb and torso bones,
// each within 5 deg mean, 15 deg at the 95th percentile of the world landmarks'); the CLI's happy
// path and bad inputs.
#include "splatrig/motion/transfer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "splatrig/core/synthetic_human.h"
#include "splatrig/pose/model_files.h"
#include "splatrig/rig/pose.h"
#include "test_support.h"
#include "tiny_bvh.h"

namespace splatrig::motion {
namespace {

namespace fs = std::filesystem;
using splatrig::testing::run_cli;

using splatrig::testing::kSanitized;
using splatrig::testing::TempDir;
using test_clips::tiny_bvh;
using test_clips::write_text;

rig::Skeleton synthetic_rest() {
  rig::Skeleton s = rig::Skeleton::with_mediapipe_connections();
  const auto j = synthetic_human_joints(SyntheticPose::kA);
  for (std::size_t k = 0; k < 33; ++k) s.position[k] = j[k].cast<double>();
  return s;
}

// A squat-and-wave clip: frame k's pose from smooth joint rotations.
rig::Pose generated_pose(int k) {
  const double t = k / 30.0;
  const double s = std::sin(2 * std::numbers::pi * 0.5 * t);  // one cycle in 2 s
  std::vector<rig::RotationCommand> c = {
      {33, Eigen::Vector3d::UnitY(), 20 * s, 'y'},        // the body turns
      {23, Eigen::Vector3d::UnitX(), -60 * std::abs(s), 'x'},  // hips flex
      {24, Eigen::Vector3d::UnitX(), -60 * std::abs(s), 'x'},
      {25, Eigen::Vector3d::UnitX(), 90 * std::abs(s), 'x'},  // knees bend
      {26, Eigen::Vector3d::UnitX(), 90 * std::abs(s), 'x'},
      {11, Eigen::Vector3d::UnitZ(), 70 * s, 'z'},   // left arm up and down
      {13, Eigen::Vector3d::UnitX(), -50 * std::abs(s), 'x'},  // elbow flexes
      {12, Eigen::Vector3d::UnitX(), -40 * s, 'x'},  // right arm swings
  };
  return *rig::pose_from_commands(c);
}

TEST(Transfer, GeneratedClipIsFollowed) {
  const rig::Skeleton rest = synthetic_rest();
  const auto rest_joints = rig::rig_joint_positions(rest);
  SourceFrames src;
  src.source = "generated";
  src.fps = 30;
  for (int k = 0; k < 60; ++k) {
    const rig::PosedSkeleton posed = rig::forward_kinematics(rest_joints, generated_pose(k));
    ObservedJoints o;
    // A different performer: half the size, elsewhere.
    for (std::size_t j = 0; j < 33; ++j) o[j] = 0.5 * posed.position[j] + Eigen::Vector3d(3, 1, -2);
    src.frames.push_back(o);
    src.t_s.push_back(k / 30.0);
    src.filled.push_back(false);
  }
  Result<TransferResult> r = transfer(rest, src, RetargetOptions{});
  ASSERT_TRUE(r) << r.status().to_string();
  ASSERT_EQ(r->motion.frames.size(), 60u);
  EXPECT_EQ(r->motion.frames[59].t_s, 59 / 30.0);
  EXPECT_LT(r->limb_error.mean_deg, 1e-3);
  EXPECT_LT(r->limb_error.p95_deg, 1e-3);
  EXPECT_EQ(r->limb_error.bones, 60 * 8);
  // Feet on the floor: every frame's lowest foot joint at the rest pose's lowest (the squat
  // lowers the root instead of lifting the feet).
  double rest_floor = 1e9;
  for (int j = 27; j <= 32; ++j) rest_floor = std::min(rest_floor, rest_joints[static_cast<std::size_t>(j)].y());
  double max_drop = 0;
  for (const rig::Pose& p : r->poses) {
    const rig::PosedSkeleton posed = rig::forward_kinematics(rest_joints, p);
    double lowest = 1e9;
    for (int j = 27; j <= 32; ++j) lowest = std::min(lowest, posed.position[static_cast<std::size_t>(j)].y());
    EXPECT_NEAR(lowest, rest_floor, 1e-9);
    max_drop = std::max(max_drop, -p.root_translation.y());
  }
  EXPECT_GT(max_drop, 0.1);  // the deepest squat lowers the hips by more than 10 cm
  // The motion file round trips to the same poses, root included.
  Result<motion::Motion> back =
      motion::parse_motion_json(motion::motion_to_json(r->motion), "m.json");
  ASSERT_TRUE(back) << back.status().to_string();
  for (std::size_t k = 0; k < back->frames.size(); ++k) {
    Result<rig::Pose> p = motion::frame_pose(back->frames[k]);
    ASSERT_TRUE(p);
    EXPECT_LT((p->root_translation - r->poses[k].root_translation).norm(), 1e-12);
  }
  const std::string sk = skeletons_json(rest, src, *r);
  EXPECT_NE(sk.find("\"format\": \"splatrig.skeletons/2\""), std::string::npos);
}

TEST(Transfer, CmuClipsFollowTheirBvh) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const rig::Skeleton rest = synthetic_rest();
  for (const char* name : {"01_01.bvh", "131_01.bvh", "131_03.bvh"}) {
    const std::string path = (shared / "data" / "mocap" / "cmu" / name).string();
    Result<BvhClip> clip = read_bvh(path);
    ASSERT_TRUE(clip) << clip.status().to_string();
    Result<BvhMapping> map = map_bvh_joints(*clip);
    ASSERT_TRUE(map) << map.status().to_string();
    Result<SourceFrames> f = frames_from_bvh(*clip, *map, 0, 1e9, 4);
    ASSERT_TRUE(f) << f.status().to_string();
    Result<TransferResult> r = transfer(rest, *f, RetargetOptions{});
    ASSERT_TRUE(r) << r.status().to_string();
    std::printf("  %-11s %4zu frames: limb bones mean %.3f deg, p95 %.3f deg, max %.3f deg; torso mean %.3f, p95 %.3f, max %.3f deg (%d)\n", name,
                r->motion.frames.size(), r->limb_error.mean_deg, r->limb_error.p95_deg,
                r->limb_error.max_deg, r->torso_error.mean_deg, r->torso_error.p95_deg, r->torso_error.max_deg, r->torso_error.bones);
    // Limbs and the torso's bones against the clip's own joints after its FK: within 3 deg on
    // average (the issue's bound), through the clip's own spine chain (chest, upper chest, neck, head).
    for (int id : {rig::kChest, rig::kUpperChest, rig::kNeck, rig::kHeadJoint})
      EXPECT_GE(map->joint[static_cast<std::size_t>(id)], 0) << name << " " << rig::joint_name(id);
    EXPECT_LE(r->limb_error.mean_deg, 3.0) << name;
    EXPECT_LE(r->limb_error.p95_deg, 15.0) << name;
    EXPECT_GT(r->limb_error.bones, 0);
    EXPECT_LE(r->torso_error.mean_deg, 3.0) << name;
    EXPECT_EQ(r->torso_error.bones, 3 * static_cast<int>(f->frames.size())) << name;
  }
}

TEST(Transfer, SquatVideoFollowsTheWorldLandmarks) {
  SPLATRIG_REQUIRE_SHARED(shared);
  if (!pose::model_path(pose::ModelKind::kPoseLandmarkFull).is_ok())
    GTEST_SKIP() << "models not fetched (scripts/fetch_models.sh)";
  TrackOptions o;
  if (kSanitized) o.end_s = 4;  // the first squat (the clip is 5 fps)
  Result<PoseTrack> track = track_video((shared / "data" / "pose" / "pose_squats.mp4").string(), o);
  ASSERT_TRUE(track) << track.status().to_string();
  const SourceFrames src = frames_from_track(*track);
  Result<TransferResult> r = transfer(synthetic_rest(), src, RetargetOptions{});
  ASSERT_TRUE(r) << r.status().to_string();
  std::printf("  squat clip %zu frames: limb bones mean %.3f deg, p95 %.3f deg, max %.3f deg; torso mean %.3f, p95 %.3f, max %.3f deg (%d)\n",
              r->motion.frames.size(), r->limb_error.mean_deg, r->limb_error.p95_deg,
              r->limb_error.max_deg, r->torso_error.mean_deg, r->torso_error.p95_deg, r->torso_error.max_deg, r->torso_error.bones);
  EXPECT_LE(r->limb_error.mean_deg, 5.0);
  EXPECT_LE(r->limb_error.p95_deg, 15.0);
  // The torso's bones against the landmarks' chord (pelvis -> chest -> neck) and head point.
  EXPECT_LE(r->torso_error.mean_deg, 5.0);
  EXPECT_LE(r->torso_error.p95_deg, 15.0);
  EXPECT_EQ(r->torso_error.bones, 3 * static_cast<int>(src.frames.size()));
  // The squat is there: the knees bend (thigh-shin angle) by more than 60 deg at the deepest frame.
  double deepest = 0;
  for (const ObservedJoints& f : src.frames) {
    const Eigen::Vector3d thigh = (*f[25] - *f[23]).normalized(), shin = (*f[27] - *f[25]).normalized();
    deepest = std::max(deepest, std::acos(std::clamp(thigh.dot(shin), -1.0, 1.0)) * 180 / std::numbers::pi);
  }
  EXPECT_GT(deepest, 60.0);
}

TEST(TransferCli, BvhToMotionAndBadInputs) {
  const TempDir dir;
  ASSERT_EQ(run_cli({"synth", "-o", dir.file("a.ply"), "--gaussians", "3000", "--skeleton", dir.file("s.json")}).exit_code, 0);
  ASSERT_EQ(run_cli({"bind", dir.file("a.ply"), dir.file("s.json"), "-o", dir.file("rig"), "--no-align"}).exit_code, 0);
  write_text(dir.file("clip.bvh"), tiny_bvh("LeftUpLeg"));
  auto run = run_cli({"transfer", dir.file("clip.bvh"), "--rig", dir.file("rig"), "-o", dir.file("m.json"),
                      "--skeletons", dir.file("sk.json")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("frames 3"), std::string::npos) << run.out;
  Result<motion::Motion> m = motion::read_motion_json(dir.file("m.json"));
  ASSERT_TRUE(m) << m.status().to_string();
  EXPECT_EQ(m->frames.size(), 3u);
  EXPECT_NEAR(m->fps, 30, 0.01);
  EXPECT_TRUE(fs::exists(dir.file("sk.json")));
  // animate renders the timed motion, resampled.
  run = run_cli({"animate", dir.file("rig"), dir.file("m.json"), "-o", dir.file("frames/"), "--width", "64", "--height", "64"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  // Unknown joints: the message names what is missing and suggests --map; nothing written.
  write_text(dir.file("odd.bvh"), tiny_bvh("Thigh_L_custom"));
  run = run_cli({"transfer", dir.file("odd.bvh"), "--rig", dir.file("rig"), "-o", dir.file("m2.json")});
  EXPECT_EQ(run.exit_code, 4) << run.err;
  EXPECT_NE(run.err.find("left_hip"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("--map"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir.file("m2.json")));
  // ... and a map fixes it.
  write_text(dir.file("map.json"), R"({"format": "splatrig.bvh_map/1", "joints": {"left_hip": "Thigh_L_custom"}})");
  run = run_cli({"transfer", dir.file("odd.bvh"), "--rig", dir.file("rig"), "-o", dir.file("m2.json"), "--map", dir.file("map.json")});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  // Unreadable video, bad output names, side-by-side with a BVH.
  write_text(dir.file("junk.mp4"), "not a video");
  run = run_cli({"transfer", dir.file("junk.mp4"), "--rig", dir.file("rig"), "-o", dir.file("m3.json")});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_EQ(splatrig::testing::count_lines(run.err), 1) << run.err;
  EXPECT_FALSE(fs::exists(dir.file("m3.json")));
  EXPECT_EQ(run_cli({"transfer", dir.file("clip.bvh"), "--rig", dir.file("rig"), "-o", dir.file("m.txt")}).exit_code, 2);
  EXPECT_EQ(run_cli({"transfer", dir.file("clip.bvh"), "--rig", dir.file("rig"), "-o", dir.file("m4.json"),
                     "--side-by-side", dir.file("s.mp4")}).exit_code, 2);
}

}  // namespace
}  // namespace splatrig::motion
