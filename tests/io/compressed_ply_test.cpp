// PlayCanvas / SuperSplat compressed .ply: exact decode of hand-packed bytes (pins the bit
// layout independently of our encoder), encoder round trips within the quantization steps,
// and hostile input (every truncation, bad counts, NaN bounds, wrong types).
#include "splatrig/io/compressed_ply.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "splatrig/core/byte_codec.h"
#include "splatrig/io/ply_header.h"
#include "test_support.h"

namespace splatrig::io {
namespace {

constexpr double kC0 = 0.28209479177387814;
constexpr double kSqrt2 = 1.4142135623730951;

// ----- byte helpers ---------------------------------------------------------------------------

using splatrig::testing::bytes_of;

void put_u32(std::vector<std::byte>& out, std::uint32_t v) {
  out.resize(out.size() + 4);
  store_u32_le(out.data() + out.size() - 4, v);
}
void put_f32(std::vector<std::byte>& out, float v) {
  put_u32(out, std::bit_cast<std::uint32_t>(v));
}

using splatrig::testing::capture;

Result<GaussianCloud> decode(std::span<const std::byte> bytes,
                             std::vector<std::string>* warnings = nullptr) {
  auto header = parse_ply_header(bytes);
  if (!header) return header.status();
  return read_compressed_ply(*header, bytes, warnings);
}

// ----- hand-built files -----------------------------------------------------------------------

const char* const kBoundProps[] = {"min_x",       "min_y",       "min_z",       "max_x",
                                   "max_y",       "max_z",       "min_scale_x", "min_scale_y",
                                   "min_scale_z", "max_scale_x", "max_scale_y", "max_scale_z"};
const char* const kColorProps[] = {"min_r", "min_g", "min_b", "max_r", "max_g", "max_b"};

struct HandFile {
  std::size_t chunks = 1, vertices = 1;
  bool color_bounds = true;
  std::string extra_chunk_props;  // appended after the bounds
  std::string format = "binary_little_endian";
  std::string vertex_props =  // in file order
      "property uint packed_position\nproperty uint packed_rotation\n"
      "property uint packed_scale\nproperty uint packed_color\n";
  int sh_props = 0;  // f_rest_0..sh_props-1 in an `sh` element when > 0
  std::vector<float> chunk_data;
  std::vector<std::uint32_t> vertex_data;
  std::vector<std::uint8_t> sh_data;

  std::string header() const {
    std::string h =
        "ply\nformat " + format + " 1.0\nelement chunk " + std::to_string(chunks) + "\n";
    for (const char* p : kBoundProps) h += std::string("property float ") + p + "\n";
    if (color_bounds)
      for (const char* p : kColorProps) h += std::string("property float ") + p + "\n";
    h += extra_chunk_props;
    h += "element vertex " + std::to_string(vertices) + "\n" + vertex_props;
    if (sh_props > 0) {
      h += "element sh " + std::to_string(vertices) + "\n";
      for (int k = 0; k < sh_props; ++k) h += "property uchar f_rest_" + std::to_string(k) + "\n";
    }
    return h + "end_header\n";
  }
  std::vector<std::byte> bytes() const {
    auto out = bytes_of(header());
    for (float v : chunk_data) put_f32(out, v);
    for (std::uint32_t v : vertex_data) put_u32(out, v);
    for (std::uint8_t v : sh_data) out.push_back(static_cast<std::byte>(v));
    return out;
  }
};

std::uint32_t pack_rot_bits(std::uint32_t which, std::uint32_t a, std::uint32_t b,
                            std::uint32_t c) {
  return (which << 30) | (a << 20) | (b << 10) | c;
}
double rot_value(std::uint32_t bits) {
  return (bits / 1023.0 - 0.5) * kSqrt2;
}
double lerp(double lo, double hi, double t) {
  return lo * (1 - t) + hi * t;
}

// One Gaussian, every field a known packed value: the expected floats are computed here from
// the format description, so a wrong shift, bit width or component order fails.
TEST(CompressedPly, ExactDecodeOfHandPackedGaussian) {
  HandFile f;
  f.chunk_data = {-1, 2, 10, 3, 4, 10.5f, -5, -4, -3, -1, 0, 1, 0.1f, 0.2f, 0.3f, 0.9f, 0.8f, 0.7f};
  const std::uint32_t position = (1023u << 21) | (511u << 11) | 2047u;
  const std::uint32_t rotation = pack_rot_bits(0, 700, 300, 512);
  const std::uint32_t scale = (0u << 21) | (1023u << 11) | 100u;
  const std::uint32_t color = (255u << 24) | (0u << 16) | (51u << 8) | 128u;
  f.vertex_data = {position, rotation, scale, color};
  auto c = decode(f.bytes());
  ASSERT_TRUE(c) << c.status().to_string();
  ASSERT_EQ(c->size(), 1u);
  EXPECT_EQ(c->sh_degree, 0);
  const double tol = 1e-6;
  EXPECT_NEAR(c->pos[0], lerp(-1, 3, 1023.0 / 2047), tol);
  EXPECT_NEAR(c->pos[1], lerp(2, 4, 511.0 / 1023), tol);
  EXPECT_NEAR(c->pos[2], 10.5, tol);
  EXPECT_NEAR(c->log_scale[0], -5, tol);
  EXPECT_NEAR(c->log_scale[1], 0, tol);
  EXPECT_NEAR(c->log_scale[2], lerp(-3, 1, 100.0 / 2047), tol);
  EXPECT_NEAR(c->sh_dc[0], (0.9 - 0.5) / kC0, 1e-5);
  EXPECT_NEAR(c->sh_dc[1], (0.2 - 0.5) / kC0, 1e-5);
  EXPECT_NEAR(c->sh_dc[2], (lerp(0.3, 0.7, 51.0 / 255) - 0.5) / kC0, 1e-5);
  const double a = 128.0 / 255;
  EXPECT_NEAR(c->opacity_logit[0], std::log(a / (1 - a)), tol);
  const double x = rot_value(700), y = rot_value(300), z = rot_value(512);
  EXPECT_NEAR(c->quat_wxyz[0], std::sqrt(1 - x * x - y * y - z * z), tol);
  EXPECT_NEAR(c->quat_wxyz[1], x, tol);
  EXPECT_NEAR(c->quat_wxyz[2], y, tol);
  EXPECT_NEAR(c->quat_wxyz[3], z, tol);
}

// The 2-bit index names the dropped (largest) component in w x y z order; the three 10-bit
// fields are the others in that order, the first in bits 20..29.
TEST(CompressedPly, RotationEachLargestComponent) {
  const double r[3] = {rot_value(900), rot_value(100), rot_value(600)};
  const double m = std::sqrt(1 - r[0] * r[0] - r[1] * r[1] - r[2] * r[2]);
  for (std::uint32_t which = 0; which < 4; ++which) {
    HandFile f;
    f.chunk_data = std::vector<float>(18, 0.0f);
    f.vertex_data = {0, pack_rot_bits(which, 900, 100, 600), 0, 0};
    auto c = decode(f.bytes());
    ASSERT_TRUE(c) << c.status().to_string();
    int k = 0;
    for (std::uint32_t j = 0; j < 4; ++j)
      EXPECT_NEAR(c->quat_wxyz[j], j == which ? m : r[k++], 1e-6)
          << "which " << which << " j " << j;
  }
}

TEST(CompressedPly, WithoutColourBoundsColourIsRawUnitRange) {
  HandFile f;
  f.color_bounds = false;
  f.chunk_data = std::vector<float>(12, 0.0f);
  f.vertex_data = {0, 0, 0, (0u << 24) | (51u << 16) | (255u << 8) | 255u};
  auto c = decode(f.bytes());
  ASSERT_TRUE(c) << c.status().to_string();
  EXPECT_NEAR(c->sh_dc[0], (0.0 - 0.5) / kC0, 1e-5);
  EXPECT_NEAR(c->sh_dc[1], (51.0 / 255 - 0.5) / kC0, 1e-5);
  EXPECT_NEAR(c->sh_dc[2], (1.0 - 0.5) / kC0, 1e-5);
}

// Alpha bytes 0 and 255 would be ±inf logits; they are read half a step inside.
TEST(CompressedPly, AlphaEndsGiveFiniteLogits) {
  HandFile f;
  f.chunks = 1;
  f.vertices = 2;
  f.chunk_data = std::vector<float>(18, 0.0f);
  f.vertex_data = {0, 0, 0, 0u, 0, 0, 0, 255u};
  auto c = decode(f.bytes());
  ASSERT_TRUE(c) << c.status().to_string();
  const double lo = 0.5 / 255;
  EXPECT_NEAR(c->opacity_logit[0], std::log(lo / (1 - lo)), 1e-5);
  EXPECT_NEAR(c->opacity_logit[1], -std::log(lo / (1 - lo)), 1e-5);
}

// Bytes are bin centres ((b + 0.5)/256 − 0.5)·8 with 0 → −4 and 255 → +4; the file is
// channel-major (f_rest_0..2 red, 3..5 green, 6..8 blue), memory is [K, 3].
TEST(CompressedPly, ShBytesDecodeAndTranspose) {
  HandFile f;
  f.sh_props = 9;
  f.chunk_data = std::vector<float>(18, 0.0f);
  f.vertex_data = {0, 0, 0, 0};
  f.sh_data = {0, 255, 128, 1, 254, 64, 10, 20, 30};
  auto c = decode(f.bytes());
  ASSERT_TRUE(c) << c.status().to_string();
  ASSERT_EQ(c->sh_degree, 1);
  ASSERT_EQ(c->sh_rest.size(), 9u);
  auto expect = [](int b) {
    if (b == 0) return -4.0;
    if (b == 255) return 4.0;
    return ((b + 0.5) / 256 - 0.5) * 8;
  };
  for (int ch = 0; ch < 3; ++ch)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(c->sh_rest[j * 3 + ch], expect(f.sh_data[ch * 3 + j]), 1e-6) << ch << " " << j;
  EXPECT_FLOAT_EQ(c->sh_rest[2 * 3 + 0], 0.015625f);  // f_rest_2 = byte 128: red, j = 2
}

TEST(CompressedPly, PropertyOrderIsFreeAndExtrasWarn) {
  HandFile f;
  f.vertex_props =
      "property uint packed_color\nproperty uint extra\nproperty uint packed_scale\n"
      "property uint packed_rotation\nproperty uint packed_position\n";
  f.chunk_data = {0, 0, 0, 2, 2, 2, 0, 0, 0, 1, 1, 1, 0, 0, 0, 1, 1, 1};
  f.vertex_data = {255u << 24, 7, 2047u << 21, pack_rot_bits(3, 511, 511, 511), 2047u};
  std::vector<std::string> warnings;
  auto c = decode(f.bytes(), &warnings);
  ASSERT_TRUE(c) << c.status().to_string();
  EXPECT_NEAR(c->pos[2], 2.0, 1e-6);
  EXPECT_NEAR(c->pos[0], 0.0, 1e-6);
  EXPECT_NEAR(c->log_scale[0], 1.0, 1e-6);
  EXPECT_NEAR(c->quat_wxyz[3], 1.0, 1e-5);
  EXPECT_NEAR(c->sh_dc[0], 0.5 / kC0, 1e-5);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("extra"), std::string::npos);
}

// ----- encoder --------------------------------------------------------------------------------

// Deterministic on every platform (no std distributions).
GaussianCloud random_cloud(std::size_t n, int degree, std::uint64_t seed) {
  return splatrig::testing::random_cloud(n, degree, seed, 4.0f);
}

struct Range {
  double lo, hi;
};
Range chunk_range(std::size_t begin, std::size_t end, const std::function<double(std::size_t)>& f) {
  Range r{f(begin), f(begin)};
  for (std::size_t i = begin; i < end; ++i) r = {std::min(r.lo, f(i)), std::max(r.hi, f(i))};
  return r;
}

// Every decoded value is within half a quantization step of the original, the step being the
// chunk's range over 2047 (11 bits), 1023 (10 bits) or 255 (8 bits).
TEST(CompressedPly, RoundTripWithinQuantizationSteps) {
  const std::size_t n = 1000;  // 3 full chunks and a partial one
  for (int degree = 0; degree <= 3; ++degree) {
    const GaussianCloud in = random_cloud(n, degree, 42u + static_cast<unsigned>(degree));
    const auto bytes = capture([&](std::FILE* f) { return write_compressed_ply(in, f); });
    auto out = decode(bytes);
    ASSERT_TRUE(out) << out.status().to_string();
    ASSERT_EQ(out->size(), n);
    ASSERT_EQ(out->sh_degree, degree);
    const double steps[3] = {2047, 1023, 2047};
    const double q_step = kSqrt2 / 1023;  // one 10-bit rotation step
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t begin = i / 256 * 256, end = std::min(n, begin + 256);
      for (std::size_t a = 0; a < 3; ++a) {
        const auto p = chunk_range(begin, end, [&](std::size_t k) { return in.pos[k * 3 + a]; });
        EXPECT_NEAR(out->pos[i * 3 + a], in.pos[i * 3 + a], (p.hi - p.lo) / steps[a] / 2 + 1e-6);
        const auto s =
            chunk_range(begin, end, [&](std::size_t k) { return in.log_scale[k * 3 + a]; });
        EXPECT_NEAR(out->log_scale[i * 3 + a], in.log_scale[i * 3 + a],
                    (s.hi - s.lo) / steps[a] / 2 + 1e-6);
        const auto col =
            chunk_range(begin, end, [&](std::size_t k) { return in.sh_dc[k * 3 + a]; });
        EXPECT_NEAR(out->sh_dc[i * 3 + a], in.sh_dc[i * 3 + a], (col.hi - col.lo) / 255 / 2 + 1e-5);
      }
      EXPECT_NEAR(sigmoid(out->opacity_logit[i]), sigmoid(in.opacity_logit[i]), 0.5 / 255 + 1e-6);
      // Rotation: same up to sign; the three stored components within half a step, the
      // rebuilt largest within what their errors allow (≤ 3 half-steps since it is ≥ 1/2).
      const auto q = unit_quat_of(in, i);
      const float* d = &out->quat_wxyz[i * 4];
      double dot = 0;
      int largest = 0;
      for (int j = 0; j < 4; ++j) {
        dot += q[j] * d[j];
        if (std::abs(q[j]) > std::abs(q[largest])) largest = j;
      }
      const double sign = dot < 0 ? -1 : 1;
      for (int j = 0; j < 4; ++j)
        EXPECT_NEAR(sign * d[j], q[j], (j == largest ? 3 : 1) * q_step / 2 + 1e-6) << i << " " << j;
      const std::size_t k3 = in.sh_rest.size() / n;
      for (std::size_t k = 0; k < k3; ++k) {
        const float o = out->sh_rest[i * k3 + k];
        const double bound = std::abs(o) == 4.0f ? 1.0 / 32 : 1.0 / 64;
        EXPECT_NEAR(o, in.sh_rest[i * k3 + k], bound + 1e-6);
      }
    }
  }
}

// The layout SuperSplat / splat-transform write: a comment, 18-float chunks holding the exact
// per-chunk min/max, then vertex, then sh; chunk scale bounds clamped to ±20.
TEST(CompressedPly, WriterHeaderAndChunkBounds) {
  GaussianCloud in = random_cloud(300, 1, 7);
  in.log_scale[5] = -100.0f;                                       // Gaussian 1 (chunk 0)
  in.log_scale[270 * 3] = std::numeric_limits<float>::infinity();  // chunk 1
  const auto bytes = capture([&](std::FILE* f) { return write_compressed_ply(in, f); });
  auto header = parse_ply_header(bytes);
  ASSERT_TRUE(header) << header.status().to_string();
  ASSERT_EQ(header->elements.size(), 3u);
  EXPECT_EQ(header->elements[0].name, "chunk");
  EXPECT_EQ(header->elements[0].count, 2u);
  EXPECT_EQ(header->elements[0].properties.size(), 18u);
  EXPECT_EQ(header->elements[1].name, "vertex");
  EXPECT_EQ(header->elements[2].name, "sh");
  EXPECT_EQ(header->elements[2].properties.size(), 9u);
  const std::string text(reinterpret_cast<const char*>(bytes.data()), header->data_offset);
  EXPECT_NE(text.find("comment Generated by splatrig\n"), std::string::npos);
  EXPECT_TRUE(is_compressed_ply(*header));

  const std::byte* chunk = bytes.data() + header->data_offset;
  for (std::size_t c = 0; c < 2; ++c) {
    const std::size_t begin = c * 256, end = std::min<std::size_t>(300, begin + 256);
    for (std::size_t a = 0; a < 3; ++a) {
      const auto p = chunk_range(begin, end, [&](std::size_t k) { return in.pos[k * 3 + a]; });
      EXPECT_EQ(load_f32_le(chunk + (c * 18 + a) * 4), static_cast<float>(p.lo));
      EXPECT_EQ(load_f32_le(chunk + (c * 18 + 3 + a) * 4), static_cast<float>(p.hi));
    }
  }
  EXPECT_EQ(load_f32_le(chunk + 8 * 4), -20.0f);        // chunk 0 min_scale_z
  EXPECT_EQ(load_f32_le(chunk + (18 + 9) * 4), 20.0f);  // chunk 1 max_scale_x
  auto out = decode(bytes);
  ASSERT_TRUE(out) << out.status().to_string();
  EXPECT_FLOAT_EQ(out->log_scale[5], -20.0f);
  EXPECT_FLOAT_EQ(out->log_scale[270 * 3], 20.0f);
}

// The encoder's smallest-three: largest |component| index in the top bits, the quaternion
// flipped so that component is positive.
TEST(CompressedPly, WriterRotationBits) {
  GaussianCloud in = random_cloud(2, 0, 3);
  const float q0[4] = {0.1f, 0.9f, -0.3f, 0.2f};
  const float q1[4] = {0.1f, -0.2f, 0.3f, -0.9f};
  for (int j = 0; j < 4; ++j) {
    in.quat_wxyz[j] = q0[j];
    in.quat_wxyz[4 + j] = q1[j];
  }
  const auto bytes = capture([&](std::FILE* f) { return write_compressed_ply(in, f); });
  auto header = parse_ply_header(bytes);
  ASSERT_TRUE(header);
  const std::byte* vertex = bytes.data() + header->data_offset + 18 * 4;
  EXPECT_EQ(load_u32_le(vertex + 4) >> 30, 1u);
  EXPECT_EQ(load_u32_le(vertex + 16 + 4) >> 30, 3u);
  auto out = decode(bytes);
  ASSERT_TRUE(out);
  const auto u1 = unit_quat_of(in, 1);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(out->quat_wxyz[4 + j], -u1[j], 1e-3);  // flipped
}

// One Gaussian per chunk: min == max, so position, scale and colour come back exactly.
TEST(CompressedPly, SingleGaussianChunkIsExact) {
  const GaussianCloud in = random_cloud(1, 0, 9);
  auto out = decode(capture([&](std::FILE* f) { return write_compressed_ply(in, f); }));
  ASSERT_TRUE(out);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(out->pos[a], in.pos[a]);
    EXPECT_EQ(out->log_scale[a], in.log_scale[a]);
    EXPECT_NEAR(out->sh_dc[a], in.sh_dc[a], 1e-5);
  }
}

TEST(CompressedPly, EmptyCloudRoundTrips) {
  GaussianCloud in;
  auto out = decode(capture([&](std::FILE* f) { return write_compressed_ply(in, f); }));
  ASSERT_TRUE(out) << out.status().to_string();
  EXPECT_EQ(out->size(), 0u);
}

TEST(CompressedPly, WriterRejectsBadClouds) {
  std::FILE* f = std::tmpfile();
  GaussianCloud c = random_cloud(3, 0, 1);
  c.pos[4] = std::numeric_limits<float>::quiet_NaN();
  Status s = write_compressed_ply(c, f);
  EXPECT_EQ(s.code(), ErrorCode::kUsage);
  EXPECT_NE(s.message().find("Gaussian 1"), std::string::npos) << s.message();
  c = random_cloud(3, 0, 1);
  for (int j = 0; j < 4; ++j) c.quat_wxyz[8 + j] = 0;
  s = write_compressed_ply(c, f);
  EXPECT_EQ(s.code(), ErrorCode::kUsage);
  EXPECT_NE(s.message().find("zero-length quaternion"), std::string::npos) << s.message();
  std::fclose(f);
  std::FILE* ro = std::fopen("/dev/null", "rb");
  ASSERT_NE(ro, nullptr);
  EXPECT_EQ(write_compressed_ply(random_cloud(3, 0, 1), ro).code(), ErrorCode::kWriteFailed);
  std::fclose(ro);
}

// ----- hostile input --------------------------------------------------------------------------

// Every proper prefix of a valid file fails cleanly (ASan/UBSan builds check "cleanly").
TEST(CompressedPly, TruncationSweep) {
  for (int degree : {0, 1}) {
    const auto full =
        capture([&](std::FILE* f) { return write_compressed_ply(random_cloud(3, degree, 5), f); });
    ASSERT_TRUE(decode(full));
    for (std::size_t len = 0; len < full.size(); ++len) {
      const std::vector<std::byte> prefix(full.begin(), full.begin() + static_cast<long>(len));
      auto r = decode(prefix);
      ASSERT_FALSE(r) << "prefix of " << len << " bytes decoded";
      EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    }
  }
}

// Random byte corruption of a valid file: any outcome but a crash or a non-finite position.
TEST(CompressedPly, RandomCorruptionNeverCrashes) {
  const auto full =
      capture([&](std::FILE* f) { return write_compressed_ply(random_cloud(300, 2, 8), f); });
  splatrig::testing::TestRng rng{123};
  for (int trial = 0; trial < 2000; ++trial) {
    auto bytes = full;
    const int flips = 1 + static_cast<int>(rng.uniform(0, 4));
    for (int k = 0; k < flips; ++k) {
      const auto at = static_cast<std::size_t>(rng.uniform(0, static_cast<double>(bytes.size())));
      bytes[at] = static_cast<std::byte>(static_cast<int>(rng.uniform(0, 256)));
    }
    auto r = decode(bytes);
    if (!r) continue;
    for (float v : r->pos) ASSERT_TRUE(std::isfinite(v));
  }
}

TEST(CompressedPly, ChunkCountMustBeCeilOfVerticesOver256) {
  HandFile f;
  f.chunks = 2;
  f.chunk_data = std::vector<float>(36, 0.0f);
  f.vertex_data = {0, 0, 0, 0};
  auto r = decode(f.bytes());
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("2 chunks for 1 Gaussians, expected 1"), std::string::npos)
      << r.status().message();
  EXPECT_EQ(r.status().header_line(), 3);
  f.chunks = 0;
  f.chunk_data.clear();
  EXPECT_FALSE(decode(f.bytes()));
}

TEST(CompressedPly, NonFiniteChunkBoundsRejectedWithOffset) {
  HandFile f;
  f.chunk_data = std::vector<float>(18, 0.0f);
  f.chunk_data[1] = std::numeric_limits<float>::quiet_NaN();  // min_y
  f.vertex_data = {0, 0, 0, 0};
  const std::size_t data_offset = f.header().size();
  auto r = decode(f.bytes());
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("chunk 0 min_y is NaN"), std::string::npos)
      << r.status().message();
  EXPECT_EQ(r.status().byte_offset(), data_offset + 4);
  f.chunk_data[1] = 0;
  f.chunk_data[16] = -std::numeric_limits<float>::infinity();  // max_g
  r = decode(f.bytes());
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("max_g is infinite"), std::string::npos);
  EXPECT_EQ(r.status().byte_offset(), data_offset + 16 * 4);
}

// Finite but extreme bounds must not overflow into inf while lerping or converting colour.
TEST(CompressedPly, ExtremeBoundsDecodeFinite) {
  const float big = std::numeric_limits<float>::max();
  HandFile f;
  f.vertices = 3;
  f.chunk_data = {-big, big, big,  big, big,  -big, big, big, -big,
                  -big, big, -big, big, -big, big,  big, big, big};
  f.vertex_data = {(1000u << 21) | (500u << 11) | 2047u,
                   0,
                   123456u,
                   0x80808080u,
                   0xffffffffu,
                   0xffffffffu,
                   0xffffffffu,
                   0xffffffffu,
                   0x12345678u,
                   0x9abcdef0u,
                   0x0fedcba9u,
                   0x87654321u};
  auto c = decode(f.bytes());
  ASSERT_TRUE(c) << c.status().to_string();
  for (const auto* a : {&c->pos, &c->log_scale, &c->sh_dc, &c->quat_wxyz, &c->opacity_logit})
    for (float v : *a) EXPECT_TRUE(std::isfinite(v));
}

TEST(CompressedPly, HugeCountsFailBeforeAllocating) {
  HandFile f;
  f.vertices = std::numeric_limits<std::uint64_t>::max();
  f.chunks = f.vertices / 256 + 1;  // consistent, so the size check is what rejects it
  auto r = decode(f.bytes());
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("truncated"), std::string::npos) << r.status().message();
  f.vertices = 1'000'000'000'000ull;
  f.chunks = f.vertices / 256;
  f.chunk_data = std::vector<float>(18, 0.0f);
  EXPECT_FALSE(decode(f.bytes()));
}

TEST(CompressedPly, SchemaErrorsNameTheHeaderLine) {
  HandFile base;
  base.chunk_data = std::vector<float>(18, 0.0f);
  base.vertex_data = {0, 0, 0, 0};
  {
    HandFile f = base;
    f.format = "ascii";
    auto r = decode(f.bytes());
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().message().find("binary_little_endian"), std::string::npos);
    f.format = "binary_big_endian";
    EXPECT_FALSE(decode(f.bytes()));
  }
  {
    HandFile f = base;  // packed_scale missing
    f.vertex_props =
        "property uint packed_position\nproperty uint packed_rotation\nproperty uint "
        "packed_color\nproperty uint pad\n";
    auto r = decode(f.bytes());
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().message().find("no property 'packed_scale'"), std::string::npos);
    EXPECT_EQ(r.status().header_line(), 22);  // "element vertex"
  }
  {
    HandFile f = base;  // packed_position as float
    f.vertex_props =
        "property float packed_position\nproperty uint packed_rotation\n"
        "property uint packed_scale\nproperty uint packed_color\n";
    auto r = decode(f.bytes());
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().message().find("is float, expected uint"), std::string::npos)
        << r.status().message();
    EXPECT_EQ(r.status().header_line(), 23);  // its property line
  }
  {
    HandFile f = base;  // only some colour bounds
    f.color_bounds = false;
    f.extra_chunk_props = "property float min_r\n";
    f.chunk_data = std::vector<float>(13, 0.0f);
    auto r = decode(f.bytes());
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().message().find("1 of the 6 colour bounds"), std::string::npos)
        << r.status().message();
  }
  {
    HandFile f = base;  // 10 SH bytes is no degree
    f.sh_props = 10;
    f.sh_data = std::vector<std::uint8_t>(10, 0);
    auto r = decode(f.bytes());
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().message().find("expected 9, 24 or 45"), std::string::npos);
  }
}

TEST(CompressedPly, DetectsLayout) {
  HandFile f;
  auto header = parse_ply_header(bytes_of(f.header()));
  ASSERT_TRUE(header);
  EXPECT_TRUE(is_compressed_ply(*header));
  auto inria = parse_ply_header(bytes_of(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nend_header\n"));
  ASSERT_TRUE(inria);
  EXPECT_FALSE(is_compressed_ply(*inria));
}

}  // namespace
}  // namespace splatrig::io
