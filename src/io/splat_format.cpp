// antimatter15 .splat reader and writer. Conventions from antimatter15/splat: convert.py and
// main.js's processPlyBuffer (writers) and main.js's texture builder (reader: rot = (b−128)/128,
// w first; colour bytes /255).
#include "splatrig/io/splat_format.h"

#include "opacity_byte.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/core/sh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace splatrig::io {

namespace {

constexpr auto kShC0 = static_cast<float>(splatrig::kShC0);
constexpr std::size_t kScaleOffset = 12;
constexpr std::size_t kColorOffset = 24;
constexpr std::size_t kRotationOffset = 28;
constexpr std::size_t kWriteBatch = 4096;  // records per fwrite
constexpr const char* kAxis[3] = {"x", "y", "z"};

std::string describe(float v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  return std::to_string(v);
}

// Rounds to nearest, ties to even, and clamps into a byte.
std::byte to_byte(double v) {
  return static_cast<std::byte>(static_cast<int>(std::clamp(std::nearbyint(v), 0.0, 255.0)));
}

}  // namespace

Result<GaussianCloud> read_splat(std::span<const std::byte> bytes) {
  const std::size_t size = bytes.size();
  if (size == 0) return format_error(".splat file is empty (0 bytes)").at_byte(0);
  const std::size_t n = size / kSplatRecordBytes;
  if (size % kSplatRecordBytes != 0)
    return format_error(".splat size " + std::to_string(size) +
                        " bytes is not a multiple of 32: " + std::to_string(n) + " records and " +
                        std::to_string(size % kSplatRecordBytes) + " trailing bytes")
        .at_byte(n * kSplatRecordBytes);

  GaussianCloud cloud;
  cloud.sh_degree = 0;
  cloud.resize(n);
  const auto& opacity = detail::opacity_logit_of_alpha_byte();
  for (std::size_t i = 0; i < n; ++i) {
    const std::byte* rec = bytes.data() + i * kSplatRecordBytes;
    const std::uint64_t at = i * kSplatRecordBytes;
    for (std::size_t a = 0; a < 3; ++a) {
      const float p = load_f32_le(rec + 4 * a);
      if (!std::isfinite(p))
        return format_error("Gaussian " + std::to_string(i) + ": position " + kAxis[a] + " is " +
                            describe(p))
            .at_byte(at + 4 * a);
      cloud.pos[i * 3 + a] = p;
      const float s = load_f32_le(rec + kScaleOffset + 4 * a);
      if (!(std::isfinite(s) && s > 0))
        return format_error("Gaussian " + std::to_string(i) + ": scale " + kAxis[a] + " is " +
                            describe(s) + " (must be finite and > 0)")
            .at_byte(at + kScaleOffset + 4 * a);
      cloud.log_scale[i * 3 + a] = std::log(s);
    }
    const std::byte* rgba = rec + kColorOffset;
    for (std::size_t c = 0; c < 3; ++c)
      cloud.sh_dc[i * 3 + c] =
          (static_cast<float>(static_cast<std::uint8_t>(rgba[c])) / 255.0f - 0.5f) / kShC0;
    cloud.opacity_logit[i] = opacity[static_cast<std::uint8_t>(rgba[3])];
    const std::byte* rot = rec + kRotationOffset;
    bool zero = true;
    for (std::size_t j = 0; j < 4; ++j) {
      const int b = static_cast<int>(static_cast<std::uint8_t>(rot[j]));
      zero = zero && b == 128;
      cloud.quat_wxyz[i * 4 + j] = static_cast<float>(b - 128) / 128.0f;
    }
    if (zero)
      return format_error("Gaussian " + std::to_string(i) +
                          ": zero-length rotation (all four bytes are 128)")
          .at_byte(at + kRotationOffset);
  }
  return cloud;
}

namespace {

Status check_writable(const GaussianCloud& cloud) {
  if (Status s = cloud.validate(); !s) return s;
  auto bad = [](std::size_t i, const char* what) {
    return usage_error("Gaussian " + std::to_string(i) + " cannot be written as .splat: " + what);
  };
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (std::size_t a = 0; a < 3; ++a) {
      if (!std::isfinite(cloud.pos[i * 3 + a])) return bad(i, "non-finite position");
      if (std::isnan(cloud.log_scale[i * 3 + a])) return bad(i, "NaN log scale");
      if (!std::isfinite(cloud.sh_dc[i * 3 + a])) return bad(i, "non-finite colour");
    }
    if (std::isnan(cloud.opacity_logit[i])) return bad(i, "NaN opacity");
    double norm2 = 0;
    for (std::size_t j = 0; j < 4; ++j) {
      const double q = cloud.quat_wxyz[i * 4 + j];
      if (!std::isfinite(q)) return bad(i, "non-finite quaternion");
      norm2 += q * q;
    }
    if (!(norm2 > 0)) return bad(i, "zero-length quaternion");
  }
  return {};
}

}  // namespace

Status write_splat(const GaussianCloud& cloud, std::FILE* out) {
  if (!out) return usage_error("write_splat: no output stream");
  if (Status s = check_writable(cloud); !s) return s;
  const std::size_t n = cloud.size();
  std::vector<std::byte> buf(std::min(n, kWriteBatch) * kSplatRecordBytes);
  for (std::size_t begin = 0; begin < n; begin += kWriteBatch) {
    const std::size_t end = std::min(n, begin + kWriteBatch);
    for (std::size_t i = begin; i < end; ++i) {
      std::byte* rec = &buf[(i - begin) * kSplatRecordBytes];
      for (std::size_t a = 0; a < 3; ++a) {
        store_f32_le(rec + 4 * a, cloud.pos[i * 3 + a]);
        // exp under- or overflows far from any real Gaussian; keep the record readable.
        const float scale = std::clamp(std::exp(cloud.log_scale[i * 3 + a]), FLT_MIN, FLT_MAX);
        store_f32_le(rec + kScaleOffset + 4 * a, scale);
        const double f = cloud.sh_dc[i * 3 + a];
        rec[kColorOffset + a] = to_byte((0.5 + static_cast<double>(kShC0) * f) * 255.0);
      }
      const double o = cloud.opacity_logit[i];
      rec[kColorOffset + 3] = to_byte(255.0 / (1.0 + std::exp(-o)));
      const float* q = &cloud.quat_wxyz[i * 4];
      double norm2 = 0;
      for (std::size_t j = 0; j < 4; ++j) norm2 += static_cast<double>(q[j]) * q[j];
      const double inv = 1.0 / std::sqrt(norm2);
      for (std::size_t j = 0; j < 4; ++j)
        rec[kRotationOffset + j] = to_byte(static_cast<double>(q[j]) * inv * 128.0 + 128.0);
    }
    const std::size_t bytes = (end - begin) * kSplatRecordBytes;
    if (std::fwrite(buf.data(), 1, bytes, out) != bytes) return write_error(".splat: write failed");
  }
  return {};
}

}  // namespace splatrig::io
