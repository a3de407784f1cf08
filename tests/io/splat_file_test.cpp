// The format dispatcher on real avatars (../shared, when present): every ground-truth avatar
// round-trips bit-exactly through .ply, and reads back through .compressed.ply and .splat
// within those formats' quantization.
#include "splatrig/io/splat_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_support.h"

namespace splatrig::io {
namespace {

using splatrig::testing::TempDir;

std::vector<std::filesystem::path> shared_avatars(const std::filesystem::path& shared) {
  std::vector<std::filesystem::path> out;
  const auto dir = shared / "data/avatars";
  if (!std::filesystem::is_directory(dir)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (std::filesystem::exists(e.path() / "avatar.ply")) out.push_back(e.path() / "avatar.ply");
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SplatFile, SharedAvatarsRoundTripInEveryFormat) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const auto avatars = shared_avatars(shared);
  if (avatars.empty()) GTEST_SKIP() << "no avatars under " << shared / "data/avatars";
  TempDir tmp;
  for (const auto& path : avatars) {
    SCOPED_TRACE(path.string());
    auto in = read_splat_file(path.string());
    ASSERT_TRUE(in) << in.status().to_string();
    const GaussianCloud& c = in->cloud;
    EXPECT_EQ(in->info.format, SplatFormat::kInriaPly);
    EXPECT_EQ(c.sh_degree, 3);
    EXPECT_GE(c.size(), 10000u);
    EXPECT_TRUE(in->info.warnings.empty());

    // .ply: bit-exact.
    ASSERT_TRUE(write_splat_file(c, tmp.file("a.ply")));
    EXPECT_TRUE(splatrig::testing::read_bytes(tmp.file("a.ply")) ==
                splatrig::testing::read_bytes(path.string()));

    // .compressed.ply: positions within the chunk's 11/10-bit step; SH degree kept.
    ASSERT_TRUE(write_splat_file(c, tmp.file("a.compressed.ply")));
    auto cp = read_splat_file(tmp.file("a.compressed.ply"));
    ASSERT_TRUE(cp) << cp.status().to_string();
    EXPECT_EQ(cp->info.format, SplatFormat::kCompressedPly);
    ASSERT_EQ(cp->cloud.size(), c.size());
    EXPECT_EQ(cp->cloud.sh_degree, 3);
    const Aabb box = bounding_box(c);
    double max_pos_err = 0, max_dc_err = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      for (int a = 0; a < 3; ++a)
        max_pos_err = std::max(max_pos_err, static_cast<double>(std::abs(
                                                cp->cloud.pos[i * 3 + a] - c.pos[i * 3 + a])));
      for (int a = 0; a < 3; ++a)
        max_dc_err = std::max(max_dc_err, static_cast<double>(std::abs(
                                              cp->cloud.sh_dc[i * 3 + a] - c.sh_dc[i * 3 + a])));
    }
    // A chunk spans at most the whole box: half a 10-bit step of the largest side bounds it.
    const double side = std::max({box.max[0] - box.min[0], box.max[1] - box.min[1],
                                  box.max[2] - box.min[2]});
    EXPECT_LE(max_pos_err, side / 1023.0 / 2.0 + 1e-6);
    EXPECT_LE(max_dc_err, 0.5 / 255.0 / 0.28209479 * 1.01 + 1e-6);  // an 8-bit colour step

    // .splat: float positions (exact), 8-bit colour, no SH above degree 0.
    ASSERT_TRUE(write_splat_file(c, tmp.file("a.splat")));
    auto sp = read_splat_file(tmp.file("a.splat"));
    ASSERT_TRUE(sp) << sp.status().to_string();
    EXPECT_EQ(sp->info.format, SplatFormat::kSplat);
    ASSERT_EQ(sp->cloud.size(), c.size());
    EXPECT_EQ(sp->cloud.sh_degree, 0);
    EXPECT_TRUE(sp->cloud.pos == c.pos);
  }
}

TEST(SplatFile, ExtensionIsCheckedAgainstContent) {
  TempDir tmp;
  GaussianCloud c;
  c.resize(2);
  for (std::size_t i = 0; i < 2; ++i) c.quat_wxyz[i * 4] = 1;
  ASSERT_TRUE(write_splat_file(c, tmp.file("x.splat")));
  std::filesystem::copy_file(tmp.file("x.splat"), tmp.file("x.ply"));
  auto r = read_splat_file(tmp.file("x.ply"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().to_string().find("x.ply: byte 0: has a .ply extension but is not a PLY"),
            std::string::npos) << r.status().to_string();
  auto u = read_splat_file(tmp.file("x.txt"));
  ASSERT_FALSE(u);
  EXPECT_EQ(u.status().code(), ErrorCode::kUnreadable);
  std::filesystem::copy_file(tmp.file("x.splat"), tmp.file("y.txt"));
  auto t = read_splat_file(tmp.file("y.txt"));
  ASSERT_FALSE(t);
  EXPECT_NE(t.status().message().find("unknown splat file extension '.txt'"), std::string::npos);
  EXPECT_EQ(write_splat_file(c, tmp.file("z.obj")).code(), ErrorCode::kUsage);
}

// `info` shows each format's own header fields (spz: tests/io/spz_test.cpp).
TEST(SplatFile, ReadersReportTheirFormatsFields) {
  TempDir dir;
  const GaussianCloud c = testing::random_cloud(50, 1, 4, 0.5f);
  const auto field = [](const LoadedSplats& l, const std::string& name) {
    for (const auto& [k, v] : l.info.fields)
      if (k == name) return v;
    return std::string("(absent)");
  };
  for (const char* name : {"a.ply", "a.compressed.ply", "a.glb"})
    ASSERT_TRUE(write_splat_file(c, dir.file(name))) << name;
  Result<LoadedSplats> ply = read_splat_file(dir.file("a.ply"));
  ASSERT_TRUE(ply);
  EXPECT_EQ(field(*ply, "encoding"), "binary_little_endian");
  EXPECT_EQ(field(*ply, "elements"), "vertex:50");
  Result<LoadedSplats> compressed = read_splat_file(dir.file("a.compressed.ply"));
  ASSERT_TRUE(compressed);
  EXPECT_EQ(field(*compressed, "elements"), "chunk:1,vertex:50,sh:50");
  Result<LoadedSplats> glb = read_splat_file(dir.file("a.glb"));
  ASSERT_TRUE(glb);
  EXPECT_EQ(field(*glb, "generator"), "splatrig");
  EXPECT_EQ(field(*glb, "splat_primitives"), "1");
  EXPECT_EQ(field(*glb, "kernel"), "ellipse");
  EXPECT_EQ(field(*glb, "color_space"), "srgb_rec709_display");
}

}  // namespace
}  // namespace splatrig::io
