// The rig directory: round trip, missing files, mismatched counts; segmentation colours.
#include "splatrig/rig/rig_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "splatrig/core/sh.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/splat_file.h"
#include "stick_figure.h"
#include "test_support.h"

namespace splatrig::rig {
namespace {

using splatrig::testing::TempDir;

RigData sample_rig() {
  const Skeleton sk = testing::t_pose_skeleton();
  testing::StickCloud s = testing::stick_cloud(sk, 20, 0.03, 3, 31);
  RigData rig;
  rig.skeleton = sk;
  rig.binding = *bind_gaussians(s.cloud.pos, bone_segments(rig_joint_positions(sk), BoneSet::kTree),
                                BoneSet::kTree);
  rig.avatar = std::move(s.cloud);
  rig.alignment.scale = 1.25;
  rig.alignment.translation = {0.5, 0, -1};
  return rig;
}

TEST(RigDir, RoundTrip) {
  const TempDir dir;
  const RigData rig = sample_rig();
  const std::string d = dir.file("RIG");
  ASSERT_TRUE(write_rig_dir(rig, d).is_ok());
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(d))
    names.insert(e.path().filename().string());
  EXPECT_EQ(names,
            (std::set<std::string>{"avatar.ply", "binding.bin", "rig.json", "skeleton.json"}));
  Result<RigData> back = read_rig_dir(d);
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  // The PLY writer adds zero normals (INRIA layout) when the cloud has none; the rest is exact.
  GaussianCloud avatar = back->avatar;
  EXPECT_TRUE(avatar.normal.empty() || avatar.normal.size() == avatar.size() * 3);
  avatar.normal.clear();
  EXPECT_TRUE(testing::same_bytes(avatar, rig.avatar));
  EXPECT_EQ(back->binding.bone, rig.binding.bone);
  EXPECT_EQ(back->skeleton.position, rig.skeleton.position);
  EXPECT_EQ(back->alignment.scale, 1.25);
  EXPECT_EQ(back->alignment.translation, rig.alignment.translation);
}

// All or nothing: a new directory appears whole; an existing rig is replaced, its old report and
// weights going; a directory that is not a rig is refused untouched; a failed write leaves no
// temporary directory.
TEST(RigDir, AtomicWriteReplacesRigsOnly) {
  const TempDir dir;
  RigData rig = sample_rig();
  const std::string d = dir.file("RIG/");
  io::Image picture;
  picture.width = picture.height = 2;
  picture.channels = 3;
  picture.pixels.assign(12, 200);
  ASSERT_TRUE(write_rig_dir_atomic(rig, d, {{"report/view.png", picture}}, {{"notes.txt", "a"}})
                  .is_ok());
  EXPECT_TRUE(std::filesystem::exists(dir.file("RIG/report/view.png")));
  ASSERT_TRUE(read_rig_dir(d).is_ok());
  ASSERT_TRUE(io::write_text_file_atomic(dir.file("RIG/weights.bin"), "stale").is_ok());
  ASSERT_TRUE(io::write_text_file_atomic(dir.file("RIG/report/old.png"), "stale").is_ok());
  rig.alignment.scale = 2;
  ASSERT_TRUE(write_rig_dir_atomic(rig, d, {{"report/view.png", picture}}).is_ok());
  EXPECT_FALSE(std::filesystem::exists(dir.file("RIG/weights.bin")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("RIG/report/old.png")));
  EXPECT_EQ(read_rig_dir(d)->alignment.scale, 2);

  std::filesystem::create_directory(dir.file("mine"));
  ASSERT_TRUE(io::write_text_file_atomic(dir.file("mine/keep.txt"), "keep me").is_ok());
  const Status refused = write_rig_dir_atomic(rig, dir.file("mine"));
  EXPECT_EQ(refused.code(), ErrorCode::kUsage);
  EXPECT_NE(refused.message().find("not a rig directory"), std::string::npos) << refused.message();
  EXPECT_TRUE(check_rig_dir_output(dir.file("new")).is_ok());
  EXPECT_EQ(check_rig_dir_output(dir.file("mine/keep.txt")).code(), ErrorCode::kUsage);

  RigData bad = rig;
  bad.binding.bone.pop_back();  // sizes disagree
  EXPECT_FALSE(write_rig_dir_atomic(bad, dir.file("other")).is_ok());
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"RIG", "mine"}));
}

TEST(RigDir, MissingAndMismatchedFilesAreNamed) {
  const TempDir dir;
  const RigData rig = sample_rig();
  const std::string d = dir.file("RIG");
  ASSERT_TRUE(write_rig_dir(rig, d).is_ok());
  EXPECT_EQ(read_rig_dir(dir.file("nothing")).status().code(), ErrorCode::kUnreadable);
  // A binding for a different count.
  {
    Binding other = rig.binding;
    other.bone.pop_back();
    ASSERT_TRUE(write_binding_bin(other, d + "/binding.bin").is_ok());
    Result<RigData> r = read_rig_dir(d);
    ASSERT_FALSE(r.is_ok());
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    EXPECT_NE(r.status().to_string().find("binding.bin"), std::string::npos)
        << r.status().to_string();
    EXPECT_NE(r.status().message().find("rig.json says"), std::string::npos);
    ASSERT_TRUE(write_binding_bin(rig.binding, d + "/binding.bin").is_ok());
  }
  // An avatar with another count.
  {
    GaussianCloud small = rig.avatar;
    small.resize(small.size() - 3);
    ASSERT_TRUE(io::write_splat_file(small, d + "/avatar.ply").is_ok());
    Result<RigData> r = read_rig_dir(d);
    ASSERT_FALSE(r.is_ok());
    EXPECT_NE(r.status().to_string().find("avatar.ply"), std::string::npos);
    ASSERT_TRUE(io::write_splat_file(rig.avatar, d + "/avatar.ply").is_ok());
  }
  ASSERT_TRUE(read_rig_dir(d).is_ok());
  for (const char* name : {"skeleton.json", "binding.bin", "avatar.ply"}) {
    const std::string p = d + "/" + name;
    std::filesystem::rename(p, p + ".away");
    Result<RigData> r = read_rig_dir(d);
    ASSERT_FALSE(r.is_ok()) << name;
    EXPECT_EQ(r.status().code(), ErrorCode::kUnreadable) << name;
    EXPECT_NE(r.status().to_string().find(name), std::string::npos) << r.status().to_string();
    std::filesystem::rename(p + ".away", p);
  }
  std::filesystem::remove(d + "/rig.json");
  Result<RigData> r = read_rig_dir(d);
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.status().to_string().find("rig.json"), std::string::npos);
}

TEST(RigDir, RejectsInconsistentInput) {
  const TempDir dir;
  RigData rig = sample_rig();
  rig.binding.bone.pop_back();
  EXPECT_EQ(write_rig_dir(rig, dir.file("RIG")).code(), ErrorCode::kUsage);
  EXPECT_FALSE(std::filesystem::exists(dir.file("RIG") + "/rig.json"));
}

TEST(Segmentation, ColoursPerBoneAndGreyForUnbound) {
  RigData rig = sample_rig();
  rig.binding.bone[0] = kUnbound;
  ASSERT_TRUE(paint_segmentation(rig.avatar, rig.binding).is_ok());
  for (float v : rig.avatar.sh_rest) ASSERT_EQ(v, 0.0f);
  auto colour = [&](std::size_t i) {
    return eval_sh_color(3, &rig.avatar.sh_dc[i * 3], &rig.avatar.sh_rest[i * 45], {0, 0, 1});
  };
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(colour(0)[c], 0.5f, 1e-6);
  for (std::size_t i = 1; i < rig.avatar.size(); ++i) {
    const auto want = bone_colour(rig.binding.bone[i]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(colour(i)[c], want[c], 1e-6);
  }
  // Distinct colours for all bones of either set, none of them the unbound grey.
  std::set<std::array<float, 3>> seen;
  for (std::uint32_t b = 0; b < 35; ++b) {
    const auto c = bone_colour(b);
    EXPECT_TRUE(seen.insert(c).second) << b;
    EXPECT_NE(c, unbound_colour());
    for (float v : c) EXPECT_TRUE(v >= 0 && v <= 1);
  }
}

}  // namespace
}  // namespace splatrig::rig
