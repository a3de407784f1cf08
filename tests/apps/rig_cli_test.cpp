// The rig commands end to end (synth --skeleton, align, bind, pose, animate) on a small
// synthetic humanoid whose ground truth (skeleton, body part of every Gaussian) is known: happy
// paths check the outputs against it, bad inputs give their exit code, one line, and no files.
// With ../shared, bind and pose one shared avatar with its GT skeleton (gt.json's joints are
// converted to our skeleton JSON here; the rig reader does not take gt.json's "up": "+y").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "splatrig/core/synthetic_human.h"
#include "splatrig/io/image.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/pose/model_files.h"
#include "splatrig/render/camera.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skeleton.h"
#include "test_support.h"

namespace splatrig {
namespace {

namespace fs = std::filesystem;
using testing::count_lines;
using testing::run_cli;
using testing::TempDir;

constexpr std::size_t kCount = 3000;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The avatar the CLI writes for `synth --gaussians 3000` (default seed, SH degree, A pose).
SyntheticHuman expected_human() {
  SyntheticHumanOptions o;
  o.count = kCount;
  return make_synthetic_human(o);
}

Eigen::Vector3d mean_of(const GaussianCloud& c, const SyntheticHuman& h, BodyPart part) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (h.part[i] == part) {
      sum += Eigen::Vector3d(c.pos[i * 3], c.pos[i * 3 + 1], c.pos[i * 3 + 2]);
      ++n;
    }
  return n > 0 ? Eigen::Vector3d(sum / n) : sum;
}

const char* kFig6Motion = R"({"format": "splatrig.motion/1", "fps": 2, "frames": [
  {"commands": []},
  {"commands": [{"joint": 24, "axis": "x", "angle": -75}]},
  {"commands": [{"joint": 24, "axis": "x", "angle": -75}, {"joint": 26, "axis": "x", "angle": 45},
                {"joint": "left_shoulder", "axis": "y", "angle": 45}]}]})";

class RigCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto r = run_cli(
        {"synth", "-o", avatar, "--gaussians", std::to_string(kCount), "--skeleton", skeleton});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  void make_rig() {
    const auto r = run_cli({"bind", avatar, skeleton, "-o", rig, "--no-align", "--seg-size", "64"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  // The directory holds exactly these entries (plus the avatar and skeleton).
  void expect_entries(std::vector<std::string> also) {
    auto names = tmp.entries();
    std::sort(names.begin(), names.end());
    also.push_back("avatar.ply");
    also.push_back("skeleton.json");
    std::sort(also.begin(), also.end());
    EXPECT_EQ(names, also);
  }
  // A failed run: the exit code, one line on stderr naming `needle`, nothing new written.
  void expect_failure(const std::vector<std::string>& args, int code, const std::string& needle,
                      const std::vector<std::string>& present) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    expect_entries(present);
  }
  TempDir tmp;
  std::string avatar = tmp.file("avatar.ply"), skeleton = tmp.file("skeleton.json");
  std::string rig = tmp.file("rig");
};

TEST_F(RigCli, SynthWritesTheHumanoidAndItsExactSkeleton) {
  const SyntheticHuman want = expected_human();
  Result<io::LoadedSplats> got = io::read_splat_file(avatar);
  ASSERT_TRUE(got) << got.status().to_string();
  EXPECT_EQ(got->cloud.pos, want.cloud.pos);
  EXPECT_EQ(got->cloud.sh_dc, want.cloud.sh_dc);
  Result<rig::Skeleton> sk = rig::read_skeleton_json(skeleton);
  ASSERT_TRUE(sk) << sk.status().to_string();
  for (int j = 0; j < kSyntheticJointCount; ++j)
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(static_cast<float>(sk->position[static_cast<std::size_t>(j)][a]),
                want.joints[static_cast<std::size_t>(j)][a]);
  // T pose, and the ellipsoid still there; positional OUT keeps working.
  ASSERT_EQ(run_cli({"synth", tmp.file("t.ply"), "--pose", "t", "--count", "100"}).exit_code, 0);
  ASSERT_EQ(
      run_cli({"synth", tmp.file("e.ply"), "--shape", "ellipsoid", "--count", "100"}).exit_code, 0);
  fs::remove(tmp.file("t.ply"));
  fs::remove(tmp.file("e.ply"));
  // Bad combinations are usage errors and write nothing.
  expect_failure(
      {"synth", "--shape", "ellipsoid", "-o", tmp.file("x.ply"), "--skeleton", tmp.file("x.json")},
      2, "--skeleton needs --shape human", {});
  expect_failure({"synth", tmp.file("x.ply"), "-o", tmp.file("y.ply")}, 2, "once", {});
  expect_failure({"synth", "-o", tmp.file("x.ply"), "--skeleton", tmp.file("x.txt")}, 2,
                 "skeletons are written as .json", {});
  expect_failure({"synth", "-o", tmp.file("x.ply"), "--pose", "q"}, 2, "--pose", {});
  // The skeleton cannot be written: the avatar is removed again.
  expect_failure({"synth", "-o", tmp.file("x.ply"), "--count", "50", "--skeleton",
                  tmp.file("no/such/dir/s.json")},
                 5, "s.json", {});
}

TEST_F(RigCli, AlignPrintsResidualsAndWritesTheAlignedAvatar) {
  const auto r = run_cli({"align", avatar, skeleton, "-o", tmp.file("aligned.ply")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* mark : {"left_hand", "right_hand", "left_foot", "right_foot"})
    EXPECT_NE(r.out.find(mark), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rms residual"), std::string::npos) << r.out;
  const auto j = run_cli({"align", avatar, skeleton, "-o", tmp.file("aligned.ply"), "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["format"], "splatrig.alignment/1");
  // The avatar already is in its skeleton's frame: a near-identity fit, residuals of centimetres
  // (the landmarks are extreme Gaussians, the joints knuckles and toes).
  EXPECT_NEAR(doc["scale"].get<double>(), 1.0, 0.05);
  EXPECT_LT(doc["rms_m"].get<double>(), 0.06);
  ASSERT_EQ(doc["landmarks"].size(), 4u);
  Result<io::LoadedSplats> aligned = io::read_splat_file(tmp.file("aligned.ply"));
  ASSERT_TRUE(aligned);
  EXPECT_EQ(aligned->cloud.size(), kCount);

  fs::remove(tmp.file("aligned.ply"));
  expect_failure({"align", avatar, tmp.file("none.json"), "-o", tmp.file("a.ply")}, 3, "none.json",
                 {});
  write_text(tmp.file("bad.json"), "{\"joints\": [");
  expect_failure({"align", avatar, tmp.file("bad.json"), "-o", tmp.file("a.ply")}, 4, "bad.json",
                 {"bad.json"});
  expect_failure({"align", avatar, skeleton, "-o", tmp.file("a.obj")}, 2, "a.obj", {"bad.json"});
}

TEST_F(RigCli, BindWritesARigWhoseBonesMatchTheBodyParts) {
  const auto r =
      run_cli({"bind", avatar, skeleton, "-o", rig, "--no-align", "--json", "--seg-size", "64"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["gaussians"], kCount);
  EXPECT_EQ(doc["bones"], 30);
  EXPECT_EQ(doc["bone_set"], "humanoid");
  EXPECT_EQ(doc["unbound"], 0);
  // The normals were turned outwards, most of them told by the open air around the person.
  EXPECT_GT(doc["contact"]["normals_by_open_air"].get<std::size_t>(), kCount / 2);
  EXPECT_GE(doc["contact"]["normals_sure"], doc["contact"]["normals_by_open_air"]);
  std::size_t total = 0;
  for (const auto& b : doc["per_bone"]) total += b["gaussians"].get<std::size_t>();
  EXPECT_EQ(total, kCount);
  for (const char* f :
       {"rig.json", "avatar.ply", "skeleton.json", "binding.bin", "segmentation.png"})
    EXPECT_TRUE(fs::exists(fs::path(rig) / f)) << f;
  Result<io::Image> seg = io::read_image((fs::path(rig) / "segmentation.png").string());
  ASSERT_TRUE(seg);
  EXPECT_EQ(seg->height, 64);
  EXPECT_EQ(seg->width, 48);

  // Against the ground truth: thigh, shin and forearm Gaussians go to their own bone.
  Result<rig::RigData> data = rig::read_rig_dir(rig);
  ASSERT_TRUE(data) << data.status().to_string();
  const SyntheticHuman h = expected_human();
  const auto bones = rig::bones_of(data->binding.bone_set);
  auto bone_index = [&](int a, int b) {
    for (std::size_t k = 0; k < bones.size(); ++k)
      if (bones[k] == rig::JointPair{std::min(a, b), std::max(a, b)}) return static_cast<int>(k);
    return -1;
  };
  const std::pair<BodyPart, int> limbs[] = {
      {BodyPart::kLeftThigh, bone_index(23, 25)},   {BodyPart::kRightThigh, bone_index(24, 26)},
      {BodyPart::kLeftShin, bone_index(25, 27)},    {BodyPart::kRightShin, bone_index(26, 28)},
      {BodyPart::kLeftForearm, bone_index(13, 15)}, {BodyPart::kRightForearm, bone_index(14, 16)}};
  for (const auto& [part, bone] : limbs) {
    ASSERT_GE(bone, 0);
    int in_part = 0, on_bone = 0;
    for (std::size_t i = 0; i < kCount; ++i)
      if (h.part[i] == part) {
        ++in_part;
        on_bone += data->binding.bone[i] == bone;
      }
    ASSERT_GT(in_part, 20);
    EXPECT_GT(on_bone, in_part * 85 / 100) << body_part_name(part);
  }

  // MediaPipe bones; binding again replaces the rig in place.
  const auto mp = run_cli({"bind", avatar, skeleton, "-o", rig, "--no-align", "--bones",
                           "mediapipe", "--json", "--seg-size", "64"});
  ASSERT_EQ(mp.exit_code, 0) << mp.err;
  EXPECT_EQ(nlohmann::json::parse(mp.out)["bones"], 35);
  Result<rig::RigData> again = rig::read_rig_dir(rig);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->binding.bone_set, rig::BoneSet::kMediaPipe);
  // With alignment (the default) it works too, and says so.
  const auto al = run_cli({"bind", avatar, skeleton, "-o", tmp.file("rig2"), "--seg-size", "64"});
  ASSERT_EQ(al.exit_code, 0) << al.err;
  EXPECT_NE(al.out.find("aligned: scale"), std::string::npos) << al.out;
  EXPECT_NE(al.out.find("unbound 0"), std::string::npos) << al.out;
}

// A tight --max-distance leaves Gaussians beyond it; those within a bone's reach (that distance
// plus the bone's thickness) are bound after all, and bind says how many, in text and JSON.
TEST_F(RigCli, BindReportsTheGaussiansABoneReachedPastTheMaxDistance) {
  const auto d = run_cli({"bind", avatar, skeleton, "-o", rig, "--no-align", "--json", "--seg-size",
                          "64", "--max-distance", "0.05"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const auto doc = nlohmann::json::parse(d.out);
  const std::size_t reached = doc["contact"]["reached"].get<std::size_t>();
  const std::size_t unbound = doc["unbound"].get<std::size_t>();
  EXPECT_GT(reached, 0u);  // 691 measured
  EXPECT_GT(unbound, 0u);  // 1451: the synthetic torso is wider than 5 cm + its median
  EXPECT_LT(unbound + reached, kCount);
  const auto text = run_cli({"bind", avatar, skeleton, "-o", rig, "--no-align", "--seg-size", "64",
                             "--max-distance", "0.05"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("reach: " + std::to_string(reached) + " Gaussians"), std::string::npos)
      << text.out;
  // At the default 0.25 m nothing is that far: no reach line, 0 in JSON.
  const auto def =
      run_cli({"bind", avatar, skeleton, "-o", rig, "--no-align", "--json", "--seg-size", "64"});
  ASSERT_EQ(def.exit_code, 0) << def.err;
  EXPECT_EQ(nlohmann::json::parse(def.out)["contact"]["reached"], 0);
}

TEST_F(RigCli, BindRefusesBadInputsAndWritesNothing) {
  expect_failure({"bind", tmp.file("none.ply"), skeleton, "-o", rig}, 3, "none.ply", {});
  expect_failure({"bind", avatar, skeleton, "-o", rig, "--bones", "spine"}, 2, "spine", {});
  expect_failure({"bind", avatar, skeleton, "-o", rig, "--max-distance", "0"}, 2, "--max-distance",
                 {});
  write_text(tmp.file("file"), "x");
  expect_failure({"bind", avatar, skeleton, "-o", tmp.file("file"), "--no-align"}, 2,
                 "not a directory", {"file"});
  fs::create_directory(tmp.file("mine"));
  write_text(tmp.file("mine/notes.txt"), "keep me");
  expect_failure({"bind", avatar, skeleton, "-o", tmp.file("mine"), "--no-align"}, 2,
                 "not a rig directory", {"file", "mine"});
  EXPECT_EQ(fs::file_size(tmp.file("mine/notes.txt")), 7u);
}

TEST_F(RigCli, PoseKicksTheRightLegForward) {
  make_rig();
  const auto r = run_cli({"pose", rig, "--rotate", "24:x:-75", "--rotate", "right_knee:x:45", "-o",
                          tmp.file("posed.ply"), "--png", tmp.file("posed.png"), "--width", "48",
                          "--height", "64", "--save-commands", tmp.file("pose.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Result<io::LoadedSplats> posed = io::read_splat_file(tmp.file("posed.ply"));
  ASSERT_TRUE(posed);
  const SyntheticHuman h = expected_human();
  const GaussianCloud& rest = h.cloud;
  // The right foot swings forward and up; the left foot and the head do not move at all.
  const Eigen::Vector3d foot0 = mean_of(rest, h, BodyPart::kRightFoot);
  const Eigen::Vector3d foot1 = mean_of(posed->cloud, h, BodyPart::kRightFoot);
  EXPECT_GT(foot1.z() - foot0.z(), 0.4);
  EXPECT_GT(foot1.y() - foot0.y(), 0.2);
  for (std::size_t i = 0; i < kCount; ++i)
    if (h.part[i] == BodyPart::kLeftFoot || h.part[i] == BodyPart::kHead) {
      for (int a = 0; a < 3; ++a) ASSERT_EQ(posed->cloud.pos[i * 3 + a], rest.pos[i * 3 + a]);
    }
  Result<io::Image> png = io::read_image(tmp.file("posed.png"));
  ASSERT_TRUE(png);
  EXPECT_EQ(png->width, 48);

  // The saved commands reproduce the pose bit for bit.
  const auto again =
      run_cli({"pose", rig, "--commands", tmp.file("pose.json"), "-o", tmp.file("again.ply")});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(testing::read_bytes(tmp.file("again.ply")), testing::read_bytes(tmp.file("posed.ply")));
}

TEST_F(RigCli, PoseComparesHardBindingWithSkinning) {
  make_rig();
  const auto r = run_cli({"pose", rig, "--rotate", "24:x:-75", "--rotate", "26:x:60", "-o",
                          tmp.file("posed.ply"), "--compare-png", tmp.file("cmp.png"), "--width",
                          "48", "--height", "64"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Result<io::Image> png = io::read_image(tmp.file("cmp.png"));
  ASSERT_TRUE(png);
  EXPECT_EQ(png->width, 96);  // hard | dqs
  EXPECT_EQ(png->height, 64);
  // The two halves differ (the rig has smooth weights, so DQS bends the joints differently).
  std::size_t differ = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 48 * 3; ++x) differ += png->row(y)[x] != png->row(y)[48 * 3 + x];
  EXPECT_GT(differ, 10u);
  const auto bad = run_cli({"pose", rig, "--rotate", "24:x:-75", "-o", tmp.file("p2.ply"),
                            "--compare-png", tmp.file("cmp.gif")});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(tmp.file("p2.ply")));
}

TEST_F(RigCli, PoseRefusesBadInputsAndWritesNothing) {
  make_rig();
  const std::string out = tmp.file("posed.ply");
  expect_failure({"pose", rig, "--rotate", "99:x:10", "-o", out}, 2, "99:x:10", {"rig"});
  expect_failure({"pose", rig, "--rotate", "left_hipp:x:10", "-o", out}, 2, "left_hipp", {"rig"});
  expect_failure({"pose", rig, "--rotate", "24:0,0,0:10", "-o", out}, 2, "24:0,0,0:10", {"rig"});
  expect_failure({"pose", rig, "--rotate", "24:x:ten", "-o", out}, 2, "24:x:ten", {"rig"});
  expect_failure({"pose", rig, "-o", out}, 2, "no rotation", {"rig"});
  expect_failure({"pose", rig, "--rotate", "24:x:10", "-o", tmp.file("posed.obj")}, 2, "posed.obj",
                 {"rig"});
  expect_failure({"pose", rig, "--rotate", "24:x:10", "-o", out, "--png", tmp.file("p.gif")}, 2,
                 "p.gif", {"rig"});
  expect_failure({"pose", tmp.file("nothing"), "--rotate", "24:x:10", "-o", out}, 3, "nothing",
                 {"rig"});
  expect_failure({"pose", rig, "--commands", tmp.file("none.json"), "-o", out}, 3, "none.json",
                 {"rig"});
  // A rig whose avatar does not match its binding (another Gaussian count).
  ASSERT_EQ(
      run_cli({"synth", "-o", (fs::path(rig) / "avatar.ply").string(), "--count", "500"}).exit_code,
      0);
  expect_failure({"pose", rig, "--rotate", "24:x:10", "-o", out}, 4, "500", {"rig"});
  // A rig with a file missing.
  make_rig();
  fs::remove(fs::path(rig) / "binding.bin");
  expect_failure({"pose", rig, "--rotate", "24:x:10", "-o", out}, 3, "binding.bin", {"rig"});
}

TEST_F(RigCli, AnimateRendersEveryInterpolatedStep) {
  make_rig();
  write_text(tmp.file("motion.json"), kFig6Motion);
  const auto r =
      run_cli({"animate", rig, tmp.file("motion.json"), "-o", tmp.file("anim.gif"), "--steps", "2",
               "--frames-dir", tmp.file("frames"), "--width", "40", "--height", "48"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("5 frames at 40x48"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(tmp.file("anim.gif")));
  std::vector<std::string> frames;
  for (const auto& e : fs::directory_iterator(tmp.file("frames")))
    frames.push_back(e.path().filename().string());
  std::sort(frames.begin(), frames.end());
  ASSERT_EQ(frames.size(), 5u);
  // Frame 0 is the rest pose, the last one differs from it.
  Result<io::Image> first = io::read_image(tmp.file("frames/frame_00000.png"));
  Result<io::Image> last = io::read_image(tmp.file("frames/frame_00004.png"));
  ASSERT_TRUE(first && last);
  EXPECT_NE(first->pixels, last->pixels);
  // Same rest frame as `pose`'s render with no rotation would be: identical first frames for
  // both interpolations; the MP4 has the frame count.
  const auto mp4 =
      run_cli({"animate", rig, tmp.file("motion.json"), "-o", tmp.file("anim.mp4"), "--steps", "3",
               "--interp", "angle", "--width", "40", "--height", "48"});
  ASSERT_EQ(mp4.exit_code, 0) << mp4.err;
  EXPECT_NE(mp4.err.find("angular interpolation"), std::string::npos) << mp4.err;
  if (testing::have_program("ffprobe")) {
    EXPECT_EQ(testing::probe_video(tmp.file("anim.mp4")), "40,48,7");
  }
}

// --ply / --spz / --sog: every interpolated pose as a splat file (frame 0 the rest avatar exactly, the
// last one moved); nothing rendered, nothing left on failure.
TEST_F(RigCli, AnimateWritesASplatSequence) {
  make_rig();
  write_text(tmp.file("motion.json"), kFig6Motion);
  auto r = run_cli({"animate", rig, tmp.file("motion.json"), "-o", tmp.file("seq/"), "--steps", "2",
                    "--ply", "--skinning", "hard"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> frames;
  for (const auto& e : fs::directory_iterator(tmp.file("seq")))
    frames.push_back(e.path().filename().string());
  std::sort(frames.begin(), frames.end());
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_EQ(frames.front(), "frame_00000.ply");
  EXPECT_EQ(frames.back(), "frame_00004.ply");
  // Frame 0 is the rest pose: the rig's avatar as it is.
  Result<io::LoadedSplats> first = io::read_splat_file(tmp.file("seq/frame_00000.ply"));
  Result<io::LoadedSplats> rest = io::read_splat_file((fs::path(rig) / "avatar.ply").string());
  ASSERT_TRUE(first && rest);
  EXPECT_EQ(first->cloud.pos, rest->cloud.pos);
  Result<io::LoadedSplats> last = io::read_splat_file(tmp.file("seq/frame_00004.ply"));
  ASSERT_TRUE(last);
  EXPECT_NE(last->cloud.pos, rest->cloud.pos);
  // .spz frames read back with the same count.
  r = run_cli(
      {"animate", rig, tmp.file("motion.json"), "-o", tmp.file("spz"), "--steps", "1", "--spz"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Result<io::LoadedSplats> spz = io::read_splat_file(tmp.file("spz/frame_00002.spz"));
  ASSERT_TRUE(spz) << spz.status().to_string();
  EXPECT_EQ(spz->cloud.size(), rest->cloud.size());
  // .sog frames too; SOG reorders texels spatially, so compare the sets of opacities.
  r = run_cli(
      {"animate", rig, tmp.file("motion.json"), "-o", tmp.file("sog"), "--steps", "1", "--sog"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Result<io::LoadedSplats> sog = io::read_splat_file(tmp.file("sog/frame_00002.sog"));
  ASSERT_TRUE(sog) << sog.status().to_string();
  EXPECT_EQ(sog->cloud.size(), rest->cloud.size());
  EXPECT_EQ(sog->info.format, io::SplatFormat::kSog);
  // A file as the output, or two flags: refused, nothing written.
  const std::vector<std::string> present = {"motion.json", "rig", "seq", "sog", "spz"};
  expect_failure({"animate", rig, tmp.file("motion.json"), "-o", tmp.file("a.gif"), "--ply"}, 2,
                 "directory", present);
  expect_failure({"animate", rig, tmp.file("motion.json"), "-o", tmp.file("x/"), "--ply", "--spz"},
                 2, "--spz", present);
  expect_failure({"animate", rig, tmp.file("motion.json"), "-o", tmp.file("x/"), "--spz", "--sog"},
                 2, "--sog", present);
}

TEST_F(RigCli, AnimateRefusesBadInputsAndWritesNothing) {
  make_rig();
  write_text(tmp.file("motion.json"), kFig6Motion);
  write_text(tmp.file("empty.json"), R"({"format": "splatrig.motion/1", "fps": 2, "frames": []})");
  const std::string out = tmp.file("anim.gif");
  const std::vector<std::string> present = {"empty.json", "motion.json", "rig"};
  expect_failure({"animate", rig, tmp.file("none.json"), "-o", out}, 3, "none.json", present);
  expect_failure({"animate", rig, tmp.file("empty.json"), "-o", out}, 4, "empty.json", present);
  expect_failure({"animate", rig, tmp.file("motion.json"), "-o", out, "--interp", "cubic"}, 2,
                 "cubic", present);
  expect_failure({"animate", rig, tmp.file("motion.json"), "-o", tmp.file("anim.txt")}, 2, ".txt",
                 present);
  expect_failure({"animate", tmp.file("nothing"), tmp.file("motion.json"), "-o", out}, 3, "nothing",
                 present);
  expect_failure({"animate", rig, tmp.file("motion.json"), "-o", out, "--steps", "0"}, 2, "--steps",
                 present);
}

// BlazePose (lite) finds the synthetic person in a front render, its landmarks near the
// projected ground-truth joints: the avatar reads as a person, limbs and face in place.
TEST(RigCliDetect, BlazePoseFindsTheSyntheticHumanWhereItsSkeletonIs) {
  if (!pose::model_path(pose::ModelKind::kPoseDetection).is_ok() ||
      !pose::model_path(pose::ModelKind::kPoseLandmarkLite).is_ok())
    GTEST_SKIP() << "pose models not fetched (scripts/fetch_models.sh)";
  TempDir tmp;
  ASSERT_EQ(run_cli({"synth", "-o", tmp.file("a.ply"), "--gaussians", "30000", "--skeleton",
                     tmp.file("s.json")})
                .exit_code,
            0);
  const auto render = run_cli({"render", tmp.file("a.ply"), "-o", tmp.file("a.png"), "--width",
                               "256", "--height", "256", "--save-camera"});
  ASSERT_EQ(render.exit_code, 0) << render.err;
  const auto det =
      run_cli({"detect", tmp.file("a.png"), "--model", "lite", "-o", tmp.file("pose.json")});
  ASSERT_EQ(det.exit_code, 0) << det.err;
  Result<render::Camera> cam = render::read_camera_json(tmp.file("a.camera.json"));
  Result<rig::Skeleton> sk = rig::read_skeleton_json(tmp.file("s.json"));
  ASSERT_TRUE(cam && sk);
  std::ifstream in(tmp.file("pose.json"));
  const auto doc = nlohmann::json::parse(in);
  const auto& image = doc["images"][0];
  ASSERT_TRUE(image["detected"].get<bool>());
  const auto& lm = image["poseLandmarks"];
  ASSERT_EQ(lm.size(), 33u);
  double sum = 0, worst = 0;
  for (int j = 0; j < 33; ++j) {
    Eigen::Vector2d px;
    ASSERT_TRUE(cam->project(sk->position[static_cast<std::size_t>(j)], &px));
    const Eigen::Vector2d got(lm[j]["x"].get<double>() * cam->width,
                              lm[j]["y"].get<double>() * cam->height);
    const double e = (got - px).norm();
    sum += e;
    worst = std::max(worst, e);
  }
  // The person is ~230 px tall here; measured: mean 3.2 px, worst 7.2 px (a mouth corner).
  EXPECT_LT(sum / 33, 8.0);
  EXPECT_LT(worst, 18.0);
}

TEST(RigCliShared, BindAndPoseASharedAvatarWithItsGroundTruthSkeleton) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const fs::path dir = shared / "data/avatars/quaternius_women_casual";
  if (!fs::exists(dir / "gt.json")) GTEST_SKIP() << "no " << (dir / "gt.json");
  TempDir tmp;
  // gt.json's joints ({"11": {"name", "position", ...}}) as our skeleton JSON.
  std::ifstream in(dir / "gt.json");
  const auto gt = nlohmann::json::parse(in);
  nlohmann::json sk = {{"format", "splatrig.skeleton/1"}, {"joints", nlohmann::json::array()}};
  for (int j = 0; j < 33; ++j)
    sk["joints"].push_back({{"id", j}, {"position", gt["joints"][std::to_string(j)]["position"]}});
  write_text(tmp.file("skeleton.json"), sk.dump());

  const std::string avatar = (dir / "avatar.ply").string();
  const auto bind = run_cli({"bind", avatar, tmp.file("skeleton.json"), "-o", tmp.file("rig"),
                             "--no-align", "--json", "--seg-size", "64"});
  ASSERT_EQ(bind.exit_code, 0) << bind.err;
  const auto doc = nlohmann::json::parse(bind.out);
  const auto n = doc["gaussians"].get<std::size_t>();
  EXPECT_GT(n, 1000u);
  EXPECT_LT(doc["unbound"].get<std::size_t>(), n / 100);

  const auto pose = run_cli({"pose", tmp.file("rig"), "--rotate", "24:x:-75", "--rotate", "26:x:45",
                             "-o", tmp.file("posed.ply")});
  ASSERT_EQ(pose.exit_code, 0) << pose.err;
  Result<rig::RigData> rig = rig::read_rig_dir(tmp.file("rig"));
  Result<io::LoadedSplats> posed = io::read_splat_file(tmp.file("posed.ply"));
  ASSERT_TRUE(rig && posed);
  // Gaussians below the right knee (x < 0 side, under the knee joint) end up well in front.
  const auto& knee = rig->skeleton.position[26];
  double dz = 0;
  int moved = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &rig->avatar.pos[i * 3];
    if (p[0] < -0.02f && p[1] < knee.y() - 0.1) {
      dz += posed->cloud.pos[i * 3 + 2] - p[2];
      ++moved;
    }
  }
  ASSERT_GT(moved, 100);
  EXPECT_GT(dz / moved, 0.3);
}

}  // namespace
}  // namespace splatrig
