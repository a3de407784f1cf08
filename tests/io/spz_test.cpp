// Niantic .spz: round trips within one quantisation step per property (versions 3 and 4, SH
// degrees 0-3); files splat-transform 3.13.1 and the reference library (@adobe/spz) wrote decode
// as splat-transform decodes them, and our encoder stores the same quantised values as theirs;
// every prefix of a file is refused cleanly; bad headers and streams name what is wrong.
#include "splatrig/io/spz.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "splatrig/io/splat_file.h"
#include "test_support.h"

namespace splatrig::io {
namespace {

const std::filesystem::path kSamples = std::filesystem::path(SPLATRIG_TESTS_DIR) / "io/spz_oracle";

std::vector<std::byte> encode(const GaussianCloud& c, SpzWriteOptions o = {}) {
  return testing::capture([&](std::FILE* f) { return write_spz(c, f, o); });
}

// The largest error per property of b against a (rotations sign-aligned, opacities linear).
struct Errors {
  double pos = 0, log_scale = 0, opacity = 0, dc = 0, rot = 0 /* degrees */, rot_component = 0,
         sh1 = 0, sh23 = 0;
};
Errors errors(const GaussianCloud& a, const GaussianCloud& b) {
  Errors e;
  const auto k = static_cast<std::size_t>(a.rest_count());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      e.pos = std::max<double>(e.pos, std::abs(a.pos[3 * i + c] - b.pos[3 * i + c]));
      e.log_scale =
          std::max<double>(e.log_scale, std::abs(a.log_scale[3 * i + c] - b.log_scale[3 * i + c]));
      e.dc = std::max<double>(e.dc, std::abs(a.sh_dc[3 * i + c] - b.sh_dc[3 * i + c]));
    }
    e.opacity = std::max<double>(
        e.opacity, std::abs(sigmoid(a.opacity_logit[i]) - sigmoid(b.opacity_logit[i])));
    const auto qa = unit_quat_of(a, i), qb = unit_quat_of(b, i);
    double dot = 0;
    for (std::size_t c = 0; c < 4; ++c) dot += qa[c] * qb[c];
    e.rot = std::max(e.rot, 2 * std::acos(std::min(1.0, std::abs(dot))) * 180 / M_PI);
    for (std::size_t c = 0; c < 4; ++c)
      e.rot_component =
          std::max<double>(e.rot_component, std::abs(qa[c] - (dot < 0 ? -qb[c] : qb[c])));
    for (std::size_t j = 0; j < k; ++j)
      for (std::size_t c = 0; c < 3; ++c) {
        const double d = std::abs(a.sh_rest[(i * k + j) * 3 + c] - b.sh_rest[(i * k + j) * 3 + c]);
        (j < 3 ? e.sh1 : e.sh23) = std::max(j < 3 ? e.sh1 : e.sh23, d);
      }
  }
  return e;
}

TEST(Spz, RoundTripWithinOneQuantisationStep) {
  for (const int version : {3, 4})
    for (int degree = 0; degree <= 3; ++degree) {
      SCOPED_TRACE("version " + std::to_string(version) + " degree " + std::to_string(degree));
      const GaussianCloud in = testing::random_cloud(500, degree, 7 + degree, 0.9f);
      const std::vector<std::byte> bytes = encode(in, {.version = version});
      SpzHeader h;
      Result<GaussianCloud> out = read_spz(bytes, &h);
      ASSERT_TRUE(out) << out.status().to_string();
      EXPECT_EQ(h.version, version);
      EXPECT_EQ(h.fractional_bits, 12);
      ASSERT_EQ(out->size(), in.size());
      ASSERT_EQ(out->sh_degree, degree);
      const Errors e = errors(in, *out);
      std::printf(
          "  v%d SH%d: pos %.3g, log-scale %.3g, opacity %.3g, dc %.3g, rot %.3g deg, SH1 %.3g, "
          "SH2+ %.3g\n",
          version, degree, e.pos, e.log_scale, e.opacity, e.dc, e.rot, e.sh1, e.sh23);
      // Half a step of each (SH: the reference's two roundings, to 1/128 then to the bucket).
      EXPECT_LE(e.pos, std::ldexp(1.0, -13) + 1e-6);
      EXPECT_LE(e.log_scale, 1.0 / 32 + 1e-6);
      EXPECT_LE(e.opacity, 1.0 / 510 + 1e-6);
      EXPECT_LE(e.dc, 0.5 / (0.15 * 255) + 1e-6);
      EXPECT_LE(e.rot, 0.25);  // each stored component within half of sqrt(1/2)/511
      EXPECT_LE(e.sh1, 4.5 / 128 + 1e-6);
      EXPECT_LE(e.sh23, 8.5 / 128 + 1e-6);
      EXPECT_EQ(encode(in, {.version = version}), bytes);  // deterministic
    }
}

TEST(Spz, SplatTransformFilesDecodeAsItDecodesThem) {
  Result<LoadedSplats> source = read_splat_file((kSamples / "in.ply").string());
  ASSERT_TRUE(source) << source.status().to_string();
  for (const int version : {2, 3, 4}) {
    SCOPED_TRACE(version);
    const std::string v = std::to_string(version);
    Result<LoadedSplats> theirs = read_splat_file((kSamples / ("out_v" + v + ".spz")).string());
    ASSERT_TRUE(theirs) << theirs.status().to_string();
    Result<LoadedSplats> decoded = read_splat_file((kSamples / ("rt_v" + v + ".ply")).string());
    ASSERT_TRUE(decoded) << decoded.status().to_string();
    // Ours equals splat-transform's own decoding (float rounding apart).
    const Errors e = errors(decoded->cloud, theirs->cloud);
    EXPECT_EQ(theirs->cloud.pos, decoded->cloud.pos);
    EXPECT_EQ(theirs->cloud.sh_rest, decoded->cloud.sh_rest);
    EXPECT_LE(std::max({e.log_scale, e.dc, e.opacity}), 3e-7);
    EXPECT_LE(e.rot_component, 3e-7);
    if (version == 4) {
      // Our encoding of the same ply stores the very values theirs does.
      Result<GaussianCloud> ours = read_spz(encode(source->cloud));
      ASSERT_TRUE(ours);
      EXPECT_EQ(ours->pos, theirs->cloud.pos);
      EXPECT_EQ(ours->log_scale, theirs->cloud.log_scale);
      EXPECT_EQ(ours->opacity_logit, theirs->cloud.opacity_logit);
      EXPECT_EQ(ours->sh_dc, theirs->cloud.sh_dc);
      EXPECT_EQ(ours->quat_wxyz, theirs->cloud.quat_wxyz);
      EXPECT_EQ(ours->sh_rest, theirs->cloud.sh_rest);
    }
  }
}

TEST(Spz, CliConvertsAndInfoShowsTheHeader) {
  testing::TempDir dir;
  const auto out = testing::run_cli({"convert", (kSamples / "in.ply").string(), dir.file("a.spz")});
  ASSERT_EQ(out.exit_code, 0) << out.err;
  const auto info = testing::run_cli({"info", dir.file("a.spz")});
  EXPECT_NE(info.out.find("header:        version=4 sh_degree=3 fractional_bits=12 flags=0x00"),
            std::string::npos)
      << info.out;
  const auto back = testing::run_cli({"convert", dir.file("a.spz"), dir.file("b.ply")});
  EXPECT_EQ(back.exit_code, 0) << back.err;
  const auto bad = testing::run_cli({"info", (kSamples / "in.ply").string() + ".missing.spz"});
  EXPECT_NE(bad.exit_code, 0);
}

TEST(Spz, EveryPrefixIsRefused) {
  const GaussianCloud in = testing::random_cloud(40, 2, 3, 0.5f);
  for (const int version : {3, 4}) {
    const std::vector<std::byte> bytes = encode(in, {.version = version});
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      Result<GaussianCloud> r = read_spz(std::span(bytes).first(n));
      ASSERT_FALSE(r) << "version " << version << ", " << n << " of " << bytes.size() << " bytes";
      EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    }
  }
}

TEST(Spz, BadFilesNameWhatIsWrong) {
  const GaussianCloud in = testing::random_cloud(10, 1, 5, 0.5f);
  const std::vector<std::byte> v4 = encode(in);
  const auto refused = [](std::vector<std::byte> bytes, const std::string& want) {
    Result<GaussianCloud> r = read_spz(bytes);
    ASSERT_FALSE(r) << want;
    EXPECT_NE(r.status().message().find(want), std::string::npos) << r.status().message();
  };
  refused(testing::bytes_of("ply\nformat ascii 1.0\n"), "neither a gzip stream");
  {
    auto b = v4;
    b[4] = std::byte{5};
    refused(b, "version 5");
  }
  {
    auto b = v4;
    b[12] = std::byte{7};
    refused(b, "SH degree 7");
  }
  {
    auto b = v4;
    b[15] = std::byte{5};
    refused(b, "5 streams (6 expected");
  }
  {
    auto b = v4;
    b.push_back(std::byte{0});
    refused(b, "1 bytes after the last stream");
  }
  {
    auto b = v4;
    b[8] = std::byte{0xff};
    b[9] = std::byte{0xff};
    b[10] = std::byte{0xff};
    refused(b, "more than the file can hold");
  }
  {
    auto b = v4;
    b.back() ^= std::byte{0xff};  // the SH stream's last byte
    Result<GaussianCloud> r = read_spz(b);
    EXPECT_FALSE(r);
  }
}

TEST(Spz, PositionsFarOutLowerTheFractionalBits) {
  GaussianCloud in = testing::random_cloud(10, 0, 9, 0.5f);
  in.pos[0] = 3000.25f;  // beyond 2^11, what 12 fractional bits hold
  SpzHeader h;
  Result<GaussianCloud> out = read_spz(encode(in), &h);
  ASSERT_TRUE(out);
  EXPECT_LT(h.fractional_bits, 12);
  EXPECT_NEAR(out->pos[0], 3000.25f, std::ldexp(1.0, -h.fractional_bits));
  in.pos[0] = -8388608.0f;  // -2^23: the lowest 24 bits hold, with no fractional bits
  ASSERT_TRUE(read_spz(encode(in), &h));
  EXPECT_EQ(h.fractional_bits, 0);
  in.pos[0] = 1e7f;  // beyond 2^23: 24 bits cannot hold it even with no fractional bits
  const Status s = write_spz(in, std::tmpfile());
  EXPECT_EQ(s.code(), ErrorCode::kUsage);
  in.pos[0] = std::nanf("");
  EXPECT_EQ(write_spz(in, std::tmpfile()).code(), ErrorCode::kUsage);
  // Values beyond the bytes' range are clamped (no overflow on the way): infinite SH and scales.
  GaussianCloud far = testing::random_cloud(4, 1, 2, 0.5f);
  far.sh_rest[0] = std::numeric_limits<float>::infinity();
  far.sh_rest[1] = -1e30f;
  far.log_scale[0] = std::numeric_limits<float>::infinity();
  Result<GaussianCloud> clamped = read_spz(encode(far));
  ASSERT_TRUE(clamped) << clamped.status().to_string();
  EXPECT_FLOAT_EQ(clamped->sh_rest[0], 127.0f / 128.0f);
  EXPECT_FLOAT_EQ(clamped->sh_rest[1], -1.0f);
  EXPECT_FLOAT_EQ(clamped->log_scale[0], 255.0f / 16.0f - 10.0f);
}

}  // namespace
}  // namespace splatrig::io
