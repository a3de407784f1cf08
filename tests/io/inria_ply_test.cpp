// INRIA 3DGS .ply: bit-exact round trips, every property layout the format allows, bad input.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include "splatrig/core/byte_codec.h"
#include "splatrig/core/synthetic_cloud.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/inria_ply.h"
#include "splatrig/io/splat_file.h"
#include "test_support.h"

namespace splatrig::io {
namespace {

using splatrig::testing::TempDir;

using splatrig::testing::bytes_of;

// A file exactly as the INRIA code (plyfile, binary little-endian, float32) writes it, built
// here by hand so the test does not lean on our writer. Values include -0, denormals and
// extremes, which must survive bit for bit.
std::vector<std::byte> inria_file(std::size_t n, int degree, std::uint32_t seed) {
  std::string h = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) + "\n";
  std::vector<std::string> names = {"x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2"};
  for (int k = 0; k < 3 * sh_rest_count(degree); ++k) names.push_back("f_rest_" + std::to_string(k));
  for (const char* s : {"opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2",
                        "rot_3"})
    names.push_back(s);
  for (const auto& name : names) h += "property float " + name + "\n";
  h += "end_header\n";
  std::vector<std::byte> out = bytes_of(h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-3, 3);
  const float specials[] = {-0.0f, 1e-40f, std::numeric_limits<float>::max(), 1.0f / 3};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t p = 0; p < names.size(); ++p) {
      float v = u(rng);
      if (names[p][0] == 'n') v = 0.0f;
      else if ((i * 7 + p) % 11 == 0) v = specials[(i + p) % 4];
      const auto bits = std::bit_cast<std::array<std::byte, 4>>(v);
      out.insert(out.end(), bits.begin(), bits.end());
    }
  return out;
}

TEST(InriaPly, RoundTripIsBitExactForEveryDegree) {
  TempDir tmp;
  for (int degree = 0; degree <= 3; ++degree) {
    const auto original = inria_file(37, degree, 11u + static_cast<unsigned>(degree));
    auto loaded = read_splat_bytes(original, "in.ply");
    ASSERT_TRUE(loaded) << loaded.status().to_string();
    EXPECT_EQ(loaded->cloud.sh_degree, degree);
    EXPECT_EQ(loaded->cloud.size(), 37u);
    EXPECT_TRUE(loaded->info.warnings.empty());
    const std::string out = tmp.file("out" + std::to_string(degree) + ".ply");
    ASSERT_TRUE(write_splat_file(loaded->cloud, out));
    EXPECT_EQ(splatrig::testing::read_bytes(out), original) << "degree " << degree;
  }
}

TEST(InriaPly, FRestIsChannelMajor) {
  // One SH1 Gaussian whose f_rest_k = k: channel-major means coefficient m of channel c is
  // f_rest_{c*3+m}, stored at sh_rest[m*3 + c].
  std::string h = "ply\nformat ascii 1.0\nelement vertex 1\n";
  for (const char* p : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2"}) h += std::string("property float ") + p + "\n";
  for (int k = 0; k < 9; ++k) h += "property float f_rest_" + std::to_string(k) + "\n";
  for (const char* p : {"opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"})
    h += std::string("property float ") + p + "\n";
  h += "end_header\n1 2 3 0.1 0.2 0.3 0 1 2 3 4 5 6 7 8 0.5 -1 -2 -3 1 0 0 0\n";
  auto r = read_splat_bytes(bytes_of(h), "a.ply");
  ASSERT_TRUE(r) << r.status().to_string();
  const auto& c = r->cloud;
  ASSERT_EQ(c.sh_degree, 1);
  for (int m = 0; m < 3; ++m)
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(c.sh_rest[m * 3 + ch], static_cast<float>(ch * 3 + m));
  EXPECT_EQ(c.pos, (FloatArray{1, 2, 3}));
  EXPECT_EQ(c.log_scale, (FloatArray{-1, -2, -3}));
  EXPECT_FLOAT_EQ(c.opacity_logit[0], 0.5f);
  EXPECT_TRUE(c.normal.empty());
}

// The same cloud in any property order, type, and endianness reads the same.
TEST(InriaPly, AnyOrderTypesAndEndianness) {
  const std::vector<std::pair<std::string, float>> props = {
      {"rot_3", 0.5f},  {"scale_1", -2.0f}, {"x", 1.25f},    {"opacity", 3.0f}, {"rot_0", 0.5f},
      {"f_dc_2", 0.75f}, {"y", -4.0f},     {"scale_0", -1.0f}, {"z", 8.0f},     {"rot_1", -0.5f},
      {"f_dc_0", 0.25f}, {"rot_2", 0.5f},  {"scale_2", -3.0f}, {"f_dc_1", 0.5f}, {"red", 200.0f}};
  auto build = [&](const std::string& format, bool as_double, bool big) {
    std::string h = "ply\nformat " + format + " 1.0\ncomment made by a test\nelement vertex 2\n";
    for (const auto& [name, v] : props)
      h += "property " + std::string(name == "red" ? "uchar" : as_double ? "double" : "float") +
           " " + name + "\n";
    h += "end_header\n";
    std::vector<std::byte> out = bytes_of(h);
    for (int row = 0; row < 2; ++row) {
      std::string line;
      for (const auto& [name, v] : props) {
        if (format == "ascii") {
          line += std::to_string(v) + " ";
          continue;
        }
        std::vector<std::byte> b;
        if (name == "red") b = {static_cast<std::byte>(v)};
        else if (as_double) { auto a = std::bit_cast<std::array<std::byte, 8>>(static_cast<double>(v)); b.assign(a.begin(), a.end()); }
        else { auto a = std::bit_cast<std::array<std::byte, 4>>(v); b.assign(a.begin(), a.end()); }
        if (big) std::reverse(b.begin(), b.end());
        out.insert(out.end(), b.begin(), b.end());
      }
      if (format == "ascii") {
        auto lb = bytes_of(line + "\n");
        out.insert(out.end(), lb.begin(), lb.end());
      }
    }
    return out;
  };
  for (const auto& [format, as_double, big] :
       {std::tuple{"binary_little_endian", false, false}, {"binary_little_endian", true, false},
        {"binary_big_endian", false, true}, {"binary_big_endian", true, true},
        {"ascii", false, false}}) {
    SCOPED_TRACE(std::string(format) + (as_double ? " double" : " float"));
    auto r = read_splat_bytes(build(format, as_double, big), "t.ply");
    ASSERT_TRUE(r) << r.status().to_string();
    const auto& c = r->cloud;
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(c.sh_degree, 0);
    for (int row = 0; row < 2; ++row) {
      EXPECT_EQ(c.pos[row * 3 + 0], 1.25f);
      EXPECT_EQ(c.pos[row * 3 + 1], -4.0f);
      EXPECT_EQ(c.pos[row * 3 + 2], 8.0f);
      EXPECT_EQ(c.quat_wxyz[row * 4 + 1], -0.5f);
      EXPECT_EQ(c.log_scale[row * 3 + 2], -3.0f);
      EXPECT_EQ(c.sh_dc[row * 3 + 0], 0.25f);
      EXPECT_EQ(c.opacity_logit[row], 3.0f);
    }
    ASSERT_EQ(r->info.warnings.size(), 1u);
    EXPECT_NE(r->info.warnings[0].find("red"), std::string::npos);
  }
}

// ---- bad input ----

std::string error_of(const std::vector<std::byte>& bytes, const std::string& name = "bad.ply") {
  auto r = read_splat_bytes(bytes, name);
  EXPECT_FALSE(r) << "accepted bad input";
  return r ? "" : r.status().to_string();
}

std::string with_header_edit(const std::string& from, const std::string& to) {
  auto f = inria_file(4, 1, 3);
  std::string s(reinterpret_cast<const char*>(f.data()), f.size());
  const auto at = s.find(from);
  if (at == std::string::npos) return s;
  s.replace(at, from.size(), to);
  return s;
}

TEST(InriaPlyBadInput, EveryTruncationFailsCleanly) {
  const auto full = inria_file(3, 1, 5);
  ASSERT_TRUE(read_splat_bytes(full, "ok.ply"));
  for (std::size_t len = 0; len < full.size(); ++len) {
    auto r = read_splat_bytes(std::span(full).first(len), "cut.ply");
    ASSERT_FALSE(r) << "prefix of " << len << " bytes was accepted";
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    EXPECT_EQ(r.status().file(), "cut.ply");
  }
}

TEST(InriaPlyBadInput, AsciiTruncationFailsCleanly) {
  std::string h = "ply\nformat ascii 1.0\nelement vertex 2\n";
  for (const char* p : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0",
                        "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"})
    h += std::string("property float ") + p + "\n";
  h += "end_header\n";
  const std::string row = "1.5 2.25 3.125 0.1 0.2 0.3 0.5 -1.5 -2.5 -3.5 1 0 0 0.25\n";
  const auto full = bytes_of(h + row + row);
  ASSERT_TRUE(read_splat_bytes(full, "ok.ply"));
  for (std::size_t len = 0; len < full.size(); ++len)
    ASSERT_FALSE(read_splat_bytes(std::span(full).first(len), "cut.ply")) << len;
}

TEST(InriaPlyBadInput, HeaderThatLiesAboutTheCount) {
  // More vertices than the data holds: truncated, with the byte where the data ends.
  const std::string more = error_of(bytes_of(with_header_edit("element vertex 4", "element vertex 5")));
  EXPECT_NE(more.find("bad.ply: byte "), std::string::npos) << more;
  EXPECT_NE(more.find("truncated"), std::string::npos) << more;
  // Fewer: the rest of the data is unaccounted for.
  const std::string fewer = error_of(bytes_of(with_header_edit("element vertex 4", "element vertex 3")));
  EXPECT_NE(fewer.find("bytes more"), std::string::npos) << fewer;
  // Absurd counts are refused before anything is allocated.
  const std::string huge = error_of(
      bytes_of(with_header_edit("element vertex 4", "element vertex 18446744073709551615")));
  EXPECT_NE(huge.find("truncated"), std::string::npos) << huge;
  const std::string overflow = error_of(
      bytes_of(with_header_edit("element vertex 4", "element vertex 99999999999999999999999")));
  EXPECT_NE(overflow.find("header line 3"), std::string::npos) << overflow;
  EXPECT_NE(error_of(bytes_of(with_header_edit("element vertex 4", "element vertex -4"))).find("non-negative"),
            std::string::npos);
}

TEST(InriaPlyBadInput, MissingOrMalformedProperties) {
  const std::string missing = error_of(bytes_of(with_header_edit("property float rot_3\n", "")));
  EXPECT_NE(missing.find("missing required vertex property 'rot_3'"), std::string::npos) << missing;
  EXPECT_NE(missing.find("header line 3"), std::string::npos) << missing;
  const std::string rest = error_of(bytes_of(with_header_edit("property float f_rest_8\n", "")));
  EXPECT_NE(rest.find("8 f_rest_* properties"), std::string::npos) << rest;
  const std::string gap =
      error_of(bytes_of(with_header_edit("property float f_rest_8\n", "property float f_rest_9\n")));
  EXPECT_NE(gap.find("not numbered"), std::string::npos) << gap;
  const std::string type = error_of(bytes_of(with_header_edit("property float x\n", "property half x\n")));
  EXPECT_NE(type.find("header line 4: unknown property type 'half'"), std::string::npos) << type;
  const std::string fmt = error_of(bytes_of(with_header_edit("binary_little_endian", "binary_middle_endian")));
  EXPECT_NE(fmt.find("header line 2"), std::string::npos) << fmt;
  const std::string list = error_of(
      bytes_of(with_header_edit("property float x\n", "property list uchar float x\n")));
  EXPECT_NE(list.find("list"), std::string::npos) << list;
  const std::string noend = error_of(bytes_of("ply\nformat ascii 1.0\nelement vertex 1\n"));
  EXPECT_NE(noend.find("no end_header"), std::string::npos) << noend;
}

TEST(InriaPlyBadInput, NonFiniteValuesAndZeroQuaternions) {
  const auto good = inria_file(4, 1, 3);
  auto header_end = [&] {
    std::string s(reinterpret_cast<const char*>(good.data()), good.size());
    return s.find("end_header\n") + 11;
  }();
  const std::size_t row = (3 + 3 + 3 + 9 + 1 + 3 + 4) * 4;
  auto poke = [&](std::size_t vertex, std::size_t prop, float v) {
    auto b = good;
    store_f32_le(b.data() + header_end + vertex * row + prop * 4, v);
    return b;
  };
  const std::string nan = error_of(poke(2, 1, std::nanf("")));
  EXPECT_NE(nan.find("byte " + std::to_string(header_end + 2 * row + 4) + ": vertex 2 has a non-finite"),
            std::string::npos) << nan;
  EXPECT_NE(error_of(poke(0, 20, INFINITY)).find("non-finite"), std::string::npos);
  auto zero_q = good;
  for (std::size_t p = 22; p < 26; ++p) {
    store_f32_le(zero_q.data() + header_end + 1 * row + p * 4, 0.0f);
  }
  const std::string zq = error_of(zero_q);
  EXPECT_NE(zq.find("vertex 1 has a zero-length rotation quaternion"), std::string::npos) << zq;
  EXPECT_NE(zq.find("byte " + std::to_string(header_end + row + 22 * 4)), std::string::npos) << zq;
}

TEST(InriaPlyBadInput, WrongFormatWithTheRightExtension) {
  const std::string png = error_of(bytes_of("\x89PNG\r\n\x1a\n...."));
  EXPECT_NE(png.find("not a PLY file"), std::string::npos) << png;
  EXPECT_NE(png.find("bad.ply: byte 0"), std::string::npos) << png;
  EXPECT_NE(error_of(bytes_of("")).find("not a PLY"), std::string::npos);
  // A PLY mesh (faces, no splat properties) is a PLY but not a splat file.
  const std::string mesh = error_of(bytes_of(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n"));
  EXPECT_NE(mesh.find("missing required vertex property"), std::string::npos) << mesh;
}

// The shared ground-truth avatars are checked in splat_file_test.cpp.

}  // namespace
}  // namespace splatrig::io
