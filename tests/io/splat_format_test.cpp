// antimatter15 .splat: exact decode of a hand-built record, exact encoder bytes, round trips
// within the byte quantization, order preserved, and hostile input.
#include "splatrig/io/splat_format.h"

#include <gtest/gtest.h>

#include "splatrig/core/byte_codec.h"
#include "test_support.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>

namespace splatrig::io {
namespace {

constexpr double kC0 = 0.28209479177387814;

void put_f32(std::vector<std::byte>& out, float v) {
  out.resize(out.size() + 4);
  store_f32_le(out.data() + out.size() - 4, v);
}

struct Record {
  float pos[3] = {0, 0, 0};
  float scale[3] = {1, 1, 1};
  std::uint8_t rgba[4] = {128, 128, 128, 255};
  std::uint8_t rot[4] = {255, 128, 128, 128};
};

std::vector<std::byte> file_of(const std::vector<Record>& records) {
  std::vector<std::byte> out;
  for (const Record& r : records) {
    for (float v : r.pos) put_f32(out, v);
    for (float v : r.scale) put_f32(out, v);
    for (std::uint8_t v : r.rgba) out.push_back(static_cast<std::byte>(v));
    for (std::uint8_t v : r.rot) out.push_back(static_cast<std::byte>(v));
  }
  return out;
}

using splatrig::testing::capture;

GaussianCloud random_cloud(std::size_t n, int degree, std::uint64_t seed) {
  return splatrig::testing::random_cloud(n, degree, seed, 1.0f);
}

TEST(SplatFormat, ExactDecodeOfHandBuiltRecord) {
  Record r;
  r.pos[0] = 1.5f;
  r.pos[1] = -2.0f;
  r.pos[2] = 3.25f;
  r.scale[0] = 0.5f;
  r.scale[1] = 1.0f;
  r.scale[2] = 2.0f;
  const std::uint8_t rgba[4] = {0, 128, 255, 64};
  const std::uint8_t rot[4] = {255, 128, 0, 192};
  for (int k = 0; k < 4; ++k) {
    r.rgba[k] = rgba[k];
    r.rot[k] = rot[k];
  }
  auto c = read_splat(file_of({r}));
  ASSERT_TRUE(c) << c.status().to_string();
  ASSERT_EQ(c->size(), 1u);
  EXPECT_EQ(c->sh_degree, 0);
  EXPECT_EQ(c->pos[0], 1.5f);
  EXPECT_EQ(c->pos[1], -2.0f);
  EXPECT_EQ(c->pos[2], 3.25f);
  EXPECT_NEAR(c->log_scale[0], std::log(0.5), 1e-6);
  EXPECT_NEAR(c->log_scale[1], 0.0, 1e-6);
  EXPECT_NEAR(c->log_scale[2], std::log(2.0), 1e-6);
  EXPECT_NEAR(c->sh_dc[0], (0.0 - 0.5) / kC0, 1e-5);
  EXPECT_NEAR(c->sh_dc[1], (128.0 / 255 - 0.5) / kC0, 1e-5);
  EXPECT_NEAR(c->sh_dc[2], (1.0 - 0.5) / kC0, 1e-5);
  const double a = 64.0 / 255;
  EXPECT_NEAR(c->opacity_logit[0], std::log(a / (1 - a)), 1e-5);
  EXPECT_FLOAT_EQ(c->quat_wxyz[0], 127.0f / 128);  // w first, kept as stored
  EXPECT_FLOAT_EQ(c->quat_wxyz[1], 0.0f);
  EXPECT_FLOAT_EQ(c->quat_wxyz[2], -1.0f);
  EXPECT_FLOAT_EQ(c->quat_wxyz[3], 0.5f);
}

TEST(SplatFormat, AlphaEndsGiveFiniteLogits) {
  Record r0, r1;
  r0.rgba[3] = 0;
  r1.rgba[3] = 255;
  auto c = read_splat(file_of({r0, r1}));
  ASSERT_TRUE(c);
  const double lo = 0.5 / 255;
  EXPECT_NEAR(c->opacity_logit[0], std::log(lo / (1 - lo)), 1e-5);
  EXPECT_NEAR(c->opacity_logit[1], -std::log(lo / (1 - lo)), 1e-5);
}

// Bytes the writer must produce for known values (rounding to nearest, ties to even, clamped).
TEST(SplatFormat, WriterExactBytes) {
  GaussianCloud c;
  c.resize(1);
  c.pos = {1, 2, 3};
  c.log_scale = {0, std::log(2.0f), -1};
  c.sh_dc = {0, 10, -10};      // colour 0.5 → 127.5 → 128 (even); out of range → 255, 0
  c.opacity_logit = {0};       // 0.5 → 128
  c.quat_wxyz = {2, 0, 0, 0};  // normalised to 1 → 256 → clamped 255
  const auto bytes = capture([&](std::FILE* f) { return write_splat(c, f); });
  ASSERT_EQ(bytes.size(), 32u);
  const auto f32 = [&](std::size_t off) { return load_f32_le(bytes.data() + off); };
  EXPECT_EQ(f32(0), 1.0f);
  EXPECT_EQ(f32(8), 3.0f);
  EXPECT_EQ(f32(12), 1.0f);
  EXPECT_NEAR(f32(16), 2.0f, 1e-6);
  EXPECT_NEAR(f32(20), std::exp(-1.0), 1e-6);
  const std::uint8_t want[8] = {128, 255, 0, 128, 255, 128, 128, 128};
  for (int k = 0; k < 8; ++k) EXPECT_EQ(static_cast<int>(bytes[24 + k]), want[k]) << k;
}

TEST(SplatFormat, RoundTripWithinByteQuantizationAndOrderKept) {
  const std::size_t n = 5000;  // more than one write batch
  const GaussianCloud in = random_cloud(n, 3, 77);
  const auto bytes = capture([&](std::FILE* f) { return write_splat(in, f); });
  ASSERT_EQ(bytes.size(), n * kSplatRecordBytes);
  auto out = read_splat(bytes);
  ASSERT_TRUE(out) << out.status().to_string();
  ASSERT_EQ(out->size(), n);
  EXPECT_EQ(out->sh_degree, 0);  // SH above band 0 dropped
  EXPECT_TRUE(out->sh_rest.empty());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_EQ(out->pos[i * 3 + a], in.pos[i * 3 + a]);  // float32 stored verbatim, in order
      EXPECT_NEAR(out->log_scale[i * 3 + a], in.log_scale[i * 3 + a], 1e-5);
      EXPECT_NEAR(out->sh_dc[i * 3 + a], in.sh_dc[i * 3 + a], 0.5 / 255 / kC0 + 1e-5);
    }
    EXPECT_NEAR(sigmoid(out->opacity_logit[i]), sigmoid(in.opacity_logit[i]), 0.5 / 255 + 1e-6);
    const auto q = unit_quat_of(in, i);
    for (int j = 0; j < 4; ++j) {
      // Half a step, or a whole one where +1 had to be clamped to 255/128 − 1.
      const double bound = q[j] > 1 - 1.0 / 256 ? 1.0 / 128 : 0.5 / 128;
      EXPECT_NEAR(out->quat_wxyz[i * 4 + j], q[j], bound + 1e-6);
    }
  }
}

TEST(SplatFormat, ExtremeScalesStayReadable) {
  GaussianCloud c = random_cloud(2, 0, 1);
  c.log_scale[0] = -200;
  c.log_scale[4] = 200;
  c.log_scale[5] = -std::numeric_limits<float>::infinity();
  auto out = read_splat(capture([&](std::FILE* f) { return write_splat(c, f); }));
  ASSERT_TRUE(out) << out.status().to_string();
  EXPECT_TRUE(std::isfinite(out->log_scale[0]));
  EXPECT_TRUE(std::isfinite(out->log_scale[4]));
}

TEST(SplatFormat, WriterRejectsBadClouds) {
  std::FILE* f = std::tmpfile();
  GaussianCloud c = random_cloud(3, 0, 1);
  c.pos[7] = std::numeric_limits<float>::infinity();
  Status s = write_splat(c, f);
  EXPECT_EQ(s.code(), ErrorCode::kUsage);
  EXPECT_NE(s.message().find("Gaussian 2"), std::string::npos) << s.message();
  EXPECT_EQ(std::ftell(f), 0);  // checked before anything is written
  c = random_cloud(3, 0, 1);
  for (int j = 0; j < 4; ++j) c.quat_wxyz[j] = 0;
  s = write_splat(c, f);
  EXPECT_NE(s.message().find("zero-length quaternion"), std::string::npos) << s.message();
  std::fclose(f);
  std::FILE* ro = std::fopen("/dev/null", "rb");
  ASSERT_NE(ro, nullptr);
  EXPECT_EQ(write_splat(random_cloud(3, 0, 1), ro).code(), ErrorCode::kWriteFailed);
  std::fclose(ro);
}

TEST(SplatFormat, SizeNotMultipleOf32) {
  auto bytes = file_of({Record{}, Record{}, Record{}});
  bytes.resize(100);
  auto r = read_splat(bytes);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
  EXPECT_NE(r.status().message().find("100 bytes is not a multiple of 32"), std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("4 trailing bytes"), std::string::npos);
  EXPECT_EQ(r.status().byte_offset(), 96u);
  EXPECT_FALSE(read_splat({}));
}

// A headerless format: a prefix that is a whole number of records is a valid smaller file,
// every other prefix must fail cleanly.
TEST(SplatFormat, TruncationSweep) {
  const auto full = capture([](std::FILE* f) { return write_splat(random_cloud(3, 0, 4), f); });
  auto whole = read_splat(full);
  ASSERT_TRUE(whole);
  for (std::size_t len = 0; len < full.size(); ++len) {
    auto r = read_splat(std::span<const std::byte>(full.data(), len));
    if (len == 0 || len % kSplatRecordBytes != 0) {
      ASSERT_FALSE(r) << len;
      EXPECT_EQ(r.status().byte_offset(), len / kSplatRecordBytes * kSplatRecordBytes);
    } else {
      ASSERT_TRUE(r) << len;
      ASSERT_EQ(r->size(), len / kSplatRecordBytes);
      for (std::size_t k = 0; k < r->pos.size(); ++k) EXPECT_EQ(r->pos[k], whole->pos[k]);
    }
  }
}

TEST(SplatFormat, NonFiniteOrNonPositiveValuesRejectedWithOffset) {
  struct Case {
    std::size_t record, float_index;
    float value;
    const char* message;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const Case cases[] = {
      {1, 1, nan, "Gaussian 1: position y is NaN"}, {2, 0, -inf, "Gaussian 2: position x is -inf"},
      {0, 5, 0.0f, "Gaussian 0: scale z is 0"},     {1, 3, -1.0f, "Gaussian 1: scale x is -1"},
      {2, 4, inf, "Gaussian 2: scale y is +inf"},
  };
  for (const Case& t : cases) {
    std::vector<Record> recs(3);
    float* fields = t.float_index < 3 ? recs[t.record].pos : recs[t.record].scale;
    fields[t.float_index % 3] = t.value;
    auto r = read_splat(file_of(recs));
    ASSERT_FALSE(r) << t.message;
    EXPECT_NE(r.status().message().find(t.message), std::string::npos) << r.status().message();
    EXPECT_EQ(r.status().byte_offset(), t.record * 32 + t.float_index * 4);
  }
}

TEST(SplatFormat, ZeroQuaternionRejected) {
  std::vector<Record> recs(3);
  for (auto& b : recs[2].rot) b = 128;
  auto r = read_splat(file_of(recs));
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("zero-length rotation"), std::string::npos);
  EXPECT_EQ(r.status().byte_offset(), 2u * 32 + 28);
}

}  // namespace
}  // namespace splatrig::io
