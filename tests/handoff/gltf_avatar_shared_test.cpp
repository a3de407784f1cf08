// `splatrig export` on the shared ground-truth avatars (../shared/data/avatars): each bound to its
// true skeleton as bind does (contact-aware binding, smooth weights), with two motions (a CMU
// BVH clip transferred onto it, and its own GT poses as key frames), in the three modes. Each
// file reads back (the rest avatar: exactly in skin and both, as a set in parts), holds both
// animations with their key counts, and in parts mode one primitive per bound joint.
// CI exports one avatar; SPLATRIG_EXPORT_AVATARS=all every avatar, and SPLATRIG_EXPORT_KEEP=DIR
// keeps the files there as <avatar>_<mode>.glb (bench/export_sweep.sh validates them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "splatrig/eval/gt_avatar.h"
#include "splatrig/eval/skinning_eval.h"
#include "splatrig/io/gltf_splats.h"
#include "splatrig/motion/retarget.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/motion/motion.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skin_weights.h"
#include "test_support.h"

namespace splatrig {
namespace {

using testing::run_cli;

std::vector<std::string> avatars_to_export(const std::filesystem::path& shared) {
  const char* all = std::getenv("SPLATRIG_EXPORT_AVATARS");
  if (all == nullptr || std::string(all) != "all") return {"quaternius_women_casual"};
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(shared / "data/avatars"))
    if (std::filesystem::exists(e.path() / "gt.json")) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Each coordinate's values, sorted on their own (robust to the float rounding of the parts'
// local frames, which can swap Gaussians that a lexicographic sort would then mispair).
std::array<std::vector<float>, 3> sorted_coordinates(const GaussianCloud& c) {
  std::array<std::vector<float>, 3> out;
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < c.size(); ++i) out[a].push_back(c.pos[3 * i + a]);
    std::sort(out[a].begin(), out[a].end());
  }
  return out;
}

TEST(GltfAvatarShared, EveryModeWithTwoMotionsOnTheSharedAvatars) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const std::string clip = (shared / "data/mocap/cmu/131_03.bvh").string();
  ASSERT_TRUE(std::filesystem::exists(clip)) << clip;
  for (const std::string& name : avatars_to_export(shared)) {
    SCOPED_TRACE(name);
    testing::TempDir dir;
    const std::filesystem::path folder = shared / "data/avatars" / name;
    motion::Motion poses;  // motion 2: the GT poses, one key frame per second, or a wave
    poses.fps = 1;
    poses.frames.push_back({});
    if (std::filesystem::exists(folder / "weights.bin")) {
      // A skinned GT avatar: true skeleton, contact-aware binding, smooth weights, as bind does.
      Result<eval::GtAvatar> gt = eval::read_gt_avatar(folder.string());
      ASSERT_TRUE(gt) << gt.status().to_string();
      rig::RigData rig;
      rig.avatar = gt->cloud;
      rig.skeleton = gt->skeleton;
      Result<rig::ContactBinding> bound =
          rig::bind_contact_aware(rig.avatar, rig.skeleton, rig::kDefaultBoneSet, {});
      ASSERT_TRUE(bound) << bound.status().to_string();
      rig.binding = bound->binding;
      Result<rig::SkinWeights> weights =
          rig::smooth_weights(rig.avatar.pos, rig.binding, rig.skeleton, {}, bound->ruled_out);
      ASSERT_TRUE(weights) << weights.status().to_string();
      rig.weights = std::move(*weights);
      ASSERT_TRUE(rig::write_rig_dir(rig, dir.file("rig")));
      for (const eval::GtPose& p : gt->poses)
        poses.frames.push_back({motion::pose_to_commands(eval::pose_from_gt(*gt, p))});
    } else {
      // A GT skeleton without a skin (the procedural humanoid): bound by the CLI.
      const auto run =
          run_cli({"bind", (folder / "avatar.ply").string(), (folder / "gt.json").string(), "-o",
                   dir.file("rig"), "--no-align"});
      ASSERT_EQ(run.exit_code, 0) << run.err;
      poses.frames.push_back(
          {{{.joint = 11, .axis = Eigen::Vector3d::UnitZ(), .angle_deg = 80, .axis_name = 'z'},
            {.joint = 26, .axis = Eigen::Vector3d::UnitX(), .angle_deg = 60, .axis_name = 'x'}}});
    }
    Result<rig::RigData> read = rig::read_rig_dir(dir.file("rig"));
    ASSERT_TRUE(read) << read.status().to_string();
    const rig::RigData& rig = *read;
    // Motion 1: the clip transferred.
    auto run = run_cli({"transfer", clip, "--rig", dir.file("rig"), "-o", dir.file("walk.json")});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    ASSERT_TRUE(motion::write_motion_json(poses, dir.file("gt_poses.json")));
    Result<motion::Motion> walk = motion::read_motion_json(dir.file("walk.json"));
    ASSERT_TRUE(walk);
    for (const char* mode : {"skin", "parts", "both"}) {
      SCOPED_TRACE(mode);
      const std::string out = dir.file(std::string(mode) + ".glb");
      run = run_cli({"export", dir.file("rig"), "-o", out, "--mode", mode, "--motion",
                     dir.file("walk.json"), "--motion", dir.file("gt_poses.json")});
      ASSERT_EQ(run.exit_code, 0) << run.err;
      const std::vector<std::byte> glb = testing::read_bytes(out);
      Result<tinygltf::Model> m = io::load_gltf(glb, out, "");
      ASSERT_TRUE(m) << m.status().to_string();
      ASSERT_EQ(m->animations.size(), 2u);
      EXPECT_EQ(m->animations[0].name, "walk");
      EXPECT_EQ(m->animations[1].name, "gt_poses");
      const auto keys = [&](int a) {
        return m
            ->accessors[static_cast<std::size_t>(
                m->animations[static_cast<std::size_t>(a)].samplers[0].input)]
            .count;
      };
      EXPECT_EQ(keys(0), walk->frames.size());
      EXPECT_EQ(keys(1), poses.frames.size());
      std::size_t splat_meshes = 0;
      for (const tinygltf::Mesh& mesh : m->meshes)
        splat_meshes += mesh.primitives[0].extensions.count("KHR_gaussian_splatting");
      std::size_t parts = 0;
      {
        std::vector<char> used(rig::kRigJointCount + 1, 0);
        const auto bones = rig::bones_of(rig.binding.bone_set);
        for (const std::uint16_t b : rig.binding.bone)
          used[b == rig::kUnbound ? rig::kRigJointCount
                                  : static_cast<std::size_t>(rig::bone_carrier(bones[b]))] = 1;
        parts = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
      }
      const std::string m_name = mode;
      EXPECT_EQ(splat_meshes, (m_name == "skin" ? 1 : m_name == "parts" ? parts : 1 + parts));
      Result<GaussianCloud> back = io::read_gltf_splats(glb, out, "");
      ASSERT_TRUE(back) << back.status().to_string();
      ASSERT_EQ(back->size(), rig.avatar.size());
      if (m_name != "parts") {
        EXPECT_EQ(back->pos, rig.avatar.pos);
      } else {
        const auto a = sorted_coordinates(rig.avatar), b = sorted_coordinates(*back);
        double worst = 0;
        for (std::size_t c = 0; c < 3; ++c)
          for (std::size_t i = 0; i < a[c].size(); ++i)
            worst = std::max<double>(worst, std::abs(a[c][i] - b[c][i]));
        EXPECT_LT(worst, 1e-6);
      }
      if (const char* keep = std::getenv("SPLATRIG_EXPORT_KEEP"))
        std::filesystem::copy_file(out, std::filesystem::path(keep) / (name + "_" + mode + ".glb"),
                                   std::filesystem::copy_options::overwrite_existing);
      std::printf("  %s %s: %zu Gaussians, %zu splat primitives, %zu + %zu keys, %.1f MB\n",
                  name.c_str(), mode, back->size(), splat_meshes, static_cast<std::size_t>(keys(0)),
                  static_cast<std::size_t>(keys(1)), static_cast<double>(glb.size()) / 1e6);
      std::fflush(stdout);  // before the next CLI run forks
    }
  }
}

}  // namespace
}  // namespace splatrig
