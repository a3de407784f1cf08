// Niantic .spz reading (v2, v3, v4) and writing (v3, v4) (spz.h), with Debian's zlib and libzstd.
#include "splatrig/io/spz.h"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "float_scan.h"
#include "opacity_byte.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/io/stream_write.h"

namespace splatrig::io {

namespace {

constexpr std::uint32_t kMagic = 0x5053474e;  // "NGSP"
constexpr std::size_t kLegacyHeaderBytes = 16;
constexpr std::size_t kV4HeaderBytes = 32;
constexpr std::uint8_t kFlagAntialiased = 0x1;
constexpr std::uint8_t kFlagExtensions = 0x2;
constexpr int kMaxStoredShDegree = 4;
constexpr float kColourScale = 0.15f;
constexpr int kZstdLevel = 3;  // zstd's default: fast; the reference uses 12 (a few % smaller)
constexpr int kGzipLevel = 1;  // v3: zlib's fastest (level 6 takes 10x longer for ~3% smaller)
constexpr std::uint64_t kMaxPoints = std::uint64_t{1} << 27;  // 134M: far beyond any avatar
constexpr std::uint64_t kMaxRatio =
    1100;  // deflate's limit is 1032:1; zstd's own streams are checked by size

int sh_dim(int degree) {
  return (degree + 1) * (degree + 1) - 1;
}

Status bad(const std::string& message) {
  return format_error("spz: " + message);
}

// Bytes per Gaussian of each block, in file order: positions, alphas, colours, scales,
// rotations, SH.
std::array<std::size_t, 6> block_bytes(int version, int sh_degree) {
  return {9,
          1,
          3,
          3,
          version >= 3 ? std::size_t{4} : std::size_t{3},
          3 * static_cast<std::size_t>(sh_dim(sh_degree))};
}

SpzHeader parse_header(std::span<const std::byte> h) {
  SpzHeader s;
  s.version = static_cast<int>(load_u32_le(h.data() + 4));
  s.points = load_u32_le(h.data() + 8);
  s.sh_degree = static_cast<int>(h[12]);
  s.fractional_bits = static_cast<int>(h[13]);
  s.flags = static_cast<std::uint8_t>(h[14]);
  return s;
}

Status check_header(const SpzHeader& h, std::span<const std::byte> raw, std::uint64_t bound) {
  if (load_u32_le(raw.data()) != kMagic) return bad("not an spz file (magic is not NGSP)");
  if (h.version < 2 || h.version > 4)
    return bad("version " + std::to_string(h.version) + " is not supported (2, 3 and 4 are)");
  if (h.sh_degree > kMaxStoredShDegree)
    return bad("SH degree " + std::to_string(h.sh_degree) + " (0 to 4 allowed)");
  if (h.fractional_bits > 23)
    return bad("fractional bits " + std::to_string(h.fractional_bits) + " (0 to 23 allowed)");
  if (h.points == 0) return bad("no Gaussians");
  if (h.points > kMaxPoints || h.points > bound)
    return bad(std::to_string(h.points) + " Gaussians: more than the file can hold");
  return Status::ok();
}

// Decodes the six blocks (each of points * block_bytes) into a cloud.
GaussianCloud decode(const SpzHeader& h, const std::array<std::span<const std::byte>, 6>& block,
                     std::vector<std::string>* warnings) {
  const std::size_t n = h.points;
  const int degree = std::min(h.sh_degree, kMaxShDegree);
  if (h.sh_degree > kMaxShDegree && warnings)
    warnings->push_back("SH degree " + std::to_string(h.sh_degree) + ": band 4 dropped");
  GaussianCloud c;
  c.sh_degree = degree;
  c.resize(n);
  const auto u8 = [](std::span<const std::byte> b, std::size_t i) {
    return static_cast<unsigned>(b[i]);
  };
  const float to_metres = std::ldexp(1.0f, -h.fractional_bits);
  const std::array<float, 256>& logit_of_alpha = detail::opacity_logit_of_alpha_byte();
  const auto stored = static_cast<std::size_t>(sh_dim(h.sh_degree));
  const auto kept = static_cast<std::size_t>(c.rest_count());
  // Each Gaussian from its own bytes only: split across threads, the same result for any count.
  splatrig::detail::parallel_for(n, 0, 16384, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      for (std::size_t a = 0; a < 3; ++a) {
        const std::byte* p = block[0].data() + 9 * i + 3 * a;
        std::uint32_t f = load_u24_le(p);
        if (f & 0x800000u) f |= 0xFF000000u;  // sign-extend the 24 bits
        c.pos[3 * i + a] = static_cast<float>(static_cast<std::int32_t>(f)) * to_metres;
        c.sh_dc[3 * i + a] =
            (static_cast<float>(u8(block[2], 3 * i + a)) / 255.0f - 0.5f) / kColourScale;
        c.log_scale[3 * i + a] = static_cast<float>(u8(block[3], 3 * i + a)) / 16.0f - 10.0f;
      }
      c.opacity_logit[i] = logit_of_alpha[u8(block[1], i)];
      std::array<float, 4> q{};  // x y z w
      if (h.version >= 3) {
        std::uint32_t comp = load_u32_le(block[4].data() + 4 * i);
        const auto largest = static_cast<std::size_t>(comp >> 30);
        float sum = 0;
        for (int k = 3; k >= 0; --k) {
          const auto j = static_cast<std::size_t>(k);
          if (j == largest) continue;
          const float mag =
              static_cast<float>(comp & 511u) / 511.0f * static_cast<float>(M_SQRT1_2);
          q[j] = (comp >> 9) & 1u ? -mag : mag;
          sum += q[j] * q[j];
          comp >>= 10;
        }
        q[largest] = std::sqrt(std::max(0.0f, 1.0f - sum));
      } else {
        float sum = 0;
        for (std::size_t a = 0; a < 3; ++a) {
          q[a] = static_cast<float>(u8(block[4], 3 * i + a)) / 127.5f - 1.0f;
          sum += q[a] * q[a];
        }
        q[3] = std::sqrt(std::max(0.0f, 1.0f - sum));
      }
      c.quat_wxyz[4 * i] = q[3];
      for (std::size_t a = 0; a < 3; ++a) c.quat_wxyz[4 * i + 1 + a] = q[a];
      for (std::size_t k = 0; k < 3 * kept; ++k)
        c.sh_rest[3 * kept * i + k] =
            (static_cast<float>(u8(block[5], 3 * stored * i + k)) - 128.0f) / 128.0f;
    }
  });
  return c;
}

// The blocks of one buffer laid out back to back.
std::array<std::span<const std::byte>, 6> split_blocks(std::span<const std::byte> data,
                                                       const SpzHeader& h) {
  std::array<std::span<const std::byte>, 6> out;
  std::size_t at = 0;
  const auto sizes = block_bytes(h.version, h.sh_degree);
  for (std::size_t b = 0; b < 6; ++b) {
    out[b] = data.subspan(at, sizes[b] * h.points);
    at += sizes[b] * h.points;
  }
  return out;
}

// v2, v3: the gzip stream inflated; the header first, then exactly the blocks it implies (and
// extension records when the flags say so).
Result<GaussianCloud> read_legacy(std::span<const std::byte> bytes, SpzHeader* header_out,
                                  std::vector<std::string>* warnings) {
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) return bad("zlib could not start");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&z};
  z.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(bytes.data()));
  z.avail_in =
      static_cast<uInt>(std::min<std::size_t>(bytes.size(), std::numeric_limits<uInt>::max()));
  if (bytes.size() > std::numeric_limits<uInt>::max()) return bad("file too large");
  std::vector<std::byte> data(kLegacyHeaderBytes);
  // Inflates into data[from, data.size()); returns the inflate code.
  bool ended = false;
  const auto fill = [&](std::size_t from) -> Status {
    z.next_out = reinterpret_cast<Bytef*>(data.data() + from);
    z.avail_out = static_cast<uInt>(data.size() - from);
    while (z.avail_out > 0 && !ended) {
      const int r = inflate(&z, Z_NO_FLUSH);
      if (r == Z_STREAM_END)
        ended = true;
      else if (r != Z_OK)
        return bad(std::string("corrupt gzip stream (") + (z.msg ? z.msg : "zlib error") + ")");
      else if (z.avail_in == 0 && z.avail_out > 0)
        return bad("truncated (the gzip stream ends early)");
    }
    if (z.avail_out > 0)
      return bad("truncated: the data ends before the blocks the header describes");
    return Status::ok();
  };
  if (Status s = fill(0); !s) return s;
  const SpzHeader h = parse_header(data);
  const auto per_point = [&] {
    std::size_t sum = 0;
    for (const std::size_t b : block_bytes(h.version, h.sh_degree)) sum += b;
    return sum;
  };
  if (Status s =
          check_header(h, data, bytes.size() * kMaxRatio / std::max<std::size_t>(1, per_point()));
      !s)
    return s;
  if (h.version == 4 && warnings)
    warnings->push_back("a version 4 header in a gzip stream: read as version 3");
  const std::size_t body = per_point() * h.points;
  data.resize(kLegacyHeaderBytes + body);
  if (Status s = fill(kLegacyHeaderBytes); !s) return s;
  if (!ended) {  // anything after the blocks must be extension records, which we skip
    std::array<std::byte, 4096> scratch{};
    std::size_t extra = 0;
    while (!ended) {
      z.next_out = reinterpret_cast<Bytef*>(scratch.data());
      z.avail_out = scratch.size();
      const int r = inflate(&z, Z_NO_FLUSH);
      extra += scratch.size() - z.avail_out;
      if (r == Z_STREAM_END)
        ended = true;
      else if (r != Z_OK || (z.avail_in == 0 && z.avail_out > 0))
        return bad("corrupt or truncated gzip stream after the blocks");
      if (extra > (std::size_t{64} << 20)) return bad("more than 64 MiB after the blocks");
    }
    if (extra > 0 && !(h.flags & kFlagExtensions))
      return bad(std::to_string(extra) + " bytes after the blocks the header describes");
    if (extra > 0 && warnings)
      warnings->push_back("extension records skipped (" + std::to_string(extra) + " bytes)");
  }
  if (header_out) *header_out = h;
  return decode(h, split_blocks(std::span<const std::byte>(data).subspan(kLegacyHeaderBytes), h),
                warnings);
}

// v4: header, table of contents, one ZSTD stream per non-empty block, ending at the file's end.
Result<GaussianCloud> read_v4(std::span<const std::byte> bytes, SpzHeader* header_out,
                              std::vector<std::string>* warnings) {
  if (bytes.size() < kV4HeaderBytes)
    return bad("truncated header (" + std::to_string(bytes.size()) + " of 32 bytes)");
  const SpzHeader h = parse_header(bytes);
  if (h.version != 4)
    return bad("an NGSP container of version " + std::to_string(h.version) + " (only 4 is)");
  if (Status s = check_header(h, bytes, bytes.size() * 1024 / 9); !s) return s;
  const auto streams = static_cast<std::size_t>(bytes[15]);
  const std::size_t toc = load_u32_le(bytes.data() + 16);
  const std::size_t expected_streams = h.sh_degree > 0 ? 6 : 5;
  if (streams != expected_streams)
    return bad(std::to_string(streams) + " streams (" + std::to_string(expected_streams) +
               " expected for SH degree " + std::to_string(h.sh_degree) + ")");
  if (toc < kV4HeaderBytes || toc > bytes.size() || streams * 16 > bytes.size() - toc)
    return bad("the table of contents lies outside the file");
  if (toc > kV4HeaderBytes && warnings)
    warnings->push_back("extension records skipped (" + std::to_string(toc - kV4HeaderBytes) +
                        " bytes)");
  const auto sizes = block_bytes(h.version, h.sh_degree);
  std::vector<std::byte> data;
  std::array<std::size_t, 6> offset{};
  std::size_t total = 0;
  for (std::size_t b = 0; b < 6; ++b) {
    offset[b] = total;
    total += sizes[b] * h.points;
  }
  data.resize(total);
  // The streams' places first (all checked), then their decompression, streams across threads.
  struct Stream {
    std::size_t block, at, packed;
  };
  std::vector<Stream> jobs;
  std::size_t at = toc + 16 * streams;
  for (std::size_t b = 0, s = 0; b < 6; ++b) {
    const std::size_t want = sizes[b] * h.points;
    if (want == 0) continue;
    const std::uint64_t packed = load_u64_le(bytes.data() + toc + 16 * s);
    const std::uint64_t unpacked = load_u64_le(bytes.data() + toc + 16 * s + 8);
    if (unpacked != want)
      return bad("stream " + std::to_string(s) + " holds " + std::to_string(unpacked) + " bytes, " +
                 std::to_string(want) + " expected");
    if (packed > bytes.size() - at)
      return bad("stream " + std::to_string(s) + " reaches past the end of the file");
    jobs.push_back({b, at, static_cast<std::size_t>(packed)});
    at += packed;
    ++s;
  }
  if (at != bytes.size())
    return bad(std::to_string(bytes.size() - at) + " bytes after the last stream");
  std::vector<Status> errors(jobs.size());
  splatrig::detail::parallel_for(jobs.size(), 0, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t s = begin; s < end; ++s) {
      const Stream& j = jobs[s];
      const std::size_t want = sizes[j.block] * h.points;
      const std::size_t got =
          ZSTD_decompress(data.data() + offset[j.block], want, bytes.data() + j.at, j.packed);
      if (ZSTD_isError(got))
        errors[s] = bad("stream " + std::to_string(s) + ": " + ZSTD_getErrorName(got));
      else if (got != want)
        errors[s] = bad("stream " + std::to_string(s) + " decompresses to " + std::to_string(got) +
                        " bytes, " + std::to_string(want) + " expected");
    }
  });
  for (const Status& e : errors)
    if (!e) return e;
  if (header_out) *header_out = h;
  return decode(h, split_blocks(data, h), warnings);
}

// ---- writing --------------------------------------------------------------------------------

std::uint8_t to_u8(float x) {
  return static_cast<std::uint8_t>(std::clamp(std::round(x), 0.0f, 255.0f));
}

// The six blocks of the cloud, with its fractional bits.
std::array<std::vector<std::byte>, 6> encode(const GaussianCloud& c, int version,
                                             int fractional_bits) {
  const std::size_t n = c.size();
  const auto sizes = block_bytes(version, c.sh_degree);
  std::array<std::vector<std::byte>, 6> out;
  for (std::size_t b = 0; b < 6; ++b) out[b].resize(sizes[b] * n);
  const float scale = std::ldexp(1.0f, fractional_bits);
  const auto k = static_cast<std::size_t>(c.rest_count());
  // Each Gaussian's bytes from its own values only: split across threads, the same bytes.
  splatrig::detail::parallel_for(n, 0, 16384, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      for (std::size_t a = 0; a < 3; ++a) {
        const auto f = static_cast<std::uint32_t>(
            static_cast<std::int32_t>(std::round(c.pos[3 * i + a] * scale)));
        store_u24_le(out[0].data() + 9 * i + 3 * a, f);
        out[2][3 * i + a] = static_cast<std::byte>(
            to_u8(c.sh_dc[3 * i + a] * (kColourScale * 255.0f) + 0.5f * 255.0f));
        out[3][3 * i + a] = static_cast<std::byte>(to_u8((c.log_scale[3 * i + a] + 10.0f) * 16.0f));
      }
      out[1][i] = static_cast<std::byte>(to_u8(sigmoid(c.opacity_logit[i]) * 255.0f));
      const float* wxyz = &c.quat_wxyz[4 * i];
      std::array<float, 4> q{wxyz[1], wxyz[2], wxyz[3], wxyz[0]};  // x y z w
      const float len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (float& v : q) v /= len;
      std::size_t largest = 0;
      for (std::size_t j = 1; j < 4; ++j)
        if (std::abs(q[j]) > std::abs(q[largest])) largest = j;
      const bool negate = q[largest] < 0;
      std::uint32_t comp = static_cast<std::uint32_t>(largest);
      for (std::size_t j = 0; j < 4; ++j) {
        if (j == largest) continue;
        const std::uint32_t sign = (q[j] < 0) != negate ? 1u : 0u;
        const auto mag = static_cast<std::uint32_t>(
            511.0f * (std::abs(q[j]) / static_cast<float>(M_SQRT1_2)) + 0.5f);
        comp = (comp << 10) | (sign << 9) | std::min<std::uint32_t>(mag, 511);
      }
      store_u32_le(out[4].data() + 4 * i, comp);
      for (std::size_t j = 0; j < k; ++j)
        for (std::size_t ch = 0; ch < 3; ++ch) {
          const int bucket = j < 3 ? 8 : 16;  // band 1: 5 bits; bands 2 and 3: 4 bits
          const std::size_t at = (i * k + j) * 3 + ch;
          int v =
              static_cast<int>(std::round(std::clamp(c.sh_rest[at] * 128.0f, -1024.0f, 1024.0f))) +
              128;
          v = (v + bucket / 2) / bucket * bucket;
          out[5][at] = static_cast<std::byte>(std::clamp(v, 0, 255));
        }
    }
  });
  return out;
}

void put_header(std::byte* h, const GaussianCloud& c, int version, int fractional_bits) {
  store_u32_le(h, kMagic);
  store_u32_le(h + 4, static_cast<std::uint32_t>(version));
  store_u32_le(h + 8, static_cast<std::uint32_t>(c.size()));
  h[12] = static_cast<std::byte>(c.sh_degree);
  h[13] = static_cast<std::byte>(fractional_bits);
  h[14] = std::byte{0};
  h[15] = std::byte{0};
}

}  // namespace

Result<GaussianCloud> read_spz(std::span<const std::byte> bytes, SpzHeader* header,
                               std::vector<std::string>* warnings) {
  SpzHeader h;
  Result<GaussianCloud> c = [&]() -> Result<GaussianCloud> {
    if (bytes.size() >= 2 && bytes[0] == std::byte{0x1f} && bytes[1] == std::byte{0x8b})
      return read_legacy(bytes, &h, warnings);
    if (bytes.size() >= 4 && load_u32_le(bytes.data()) == kMagic)
      return read_v4(bytes, &h, warnings);
    return bad("neither a gzip stream (versions 2, 3) nor an NGSP header (version 4)");
  }();
  if (!c) return c;
  if ((h.flags & kFlagAntialiased) && warnings)
    warnings->push_back(
        "antialiased (mip-splatting) Gaussians: rendered here without their filter");
  if (header) *header = h;
  return c;
}

Status write_spz(const GaussianCloud& c, std::FILE* out, const SpzWriteOptions& options) {
  if (options.version != 3 && options.version != 4)
    return usage_error("spz: version " + std::to_string(options.version) +
                       " cannot be written (3 or 4)");
  if (options.fractional_bits < 4 || options.fractional_bits > 23)
    return usage_error("spz: fractional bits must be 4 to 23");
  if (Status s = c.validate(); !s) return s;
  if (c.empty()) return usage_error("spz: no Gaussians (an spz file holds at least one)");
  if (c.size() > std::numeric_limits<std::uint32_t>::max())
    return usage_error("spz: too many Gaussians");
  // NaN anywhere, and positions that 24 bits cannot hold even with no fractional bits.
  const auto check = [&](const FloatArray& values, std::size_t per, const char* what,
                         bool finite) -> Status {
    const std::size_t at = finite ? detail::first_non_finite(values) : detail::first_nan(values);
    if (at < values.size())
      return usage_error("spz: Gaussian " + std::to_string(at / per) + ": " + what +
                         " is not finite");
    return Status::ok();
  };
  for (Status s : {check(c.pos, 3, "position", true), check(c.log_scale, 3, "scale", false),
                   check(c.quat_wxyz, 4, "rotation", true),
                   check(c.opacity_logit, 1, "opacity", false), check(c.sh_dc, 3, "colour", false),
                   check(c.sh_rest, 3 * static_cast<std::size_t>(c.rest_count()), "SH", false)})
    if (!s) return s;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const float* q = &c.quat_wxyz[4 * i];
    if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0)
      return usage_error("spz: Gaussian " + std::to_string(i) + ": zero-length rotation");
  }
  // 24-bit two's complement holds -2^23 .. 2^23 - 1 steps.
  float lowest = 0, highest = 0;
  for (const float p : c.pos) {
    lowest = std::min(lowest, p);
    highest = std::max(highest, p);
  }
  const auto fits = [&](int bits) {
    const float step = std::ldexp(1.0f, bits);
    return std::round(highest * step) <= static_cast<float>((1 << 23) - 1) &&
           std::round(lowest * step) >= -static_cast<float>(1 << 23);
  };
  int fb = options.fractional_bits;
  while (fb > 0 && !fits(fb)) --fb;
  if (!fits(fb))
    return usage_error("spz: a position coordinate (" + std::to_string(std::max(-lowest, highest)) +
                       ") is beyond what 24 bits hold (2^23 at 0 fractional bits)");
  const std::array<std::vector<std::byte>, 6> blocks = encode(c, options.version, fb);
  if (options.version == 4) {
    std::vector<const std::vector<std::byte>*> inputs;
    for (const std::vector<std::byte>& b : blocks)
      if (!b.empty()) inputs.push_back(&b);
    std::vector<std::vector<std::byte>> streams(inputs.size());
    std::vector<Status> errors(inputs.size());
    splatrig::detail::parallel_for(inputs.size(), 0, 1, [&](std::size_t begin, std::size_t end) {
      for (std::size_t s = begin; s < end; ++s) {
        const std::vector<std::byte>& b = *inputs[s];
        std::vector<std::byte> z(ZSTD_compressBound(b.size()));
        const std::size_t got = ZSTD_compress(z.data(), z.size(), b.data(), b.size(), kZstdLevel);
        if (ZSTD_isError(got)) {
          errors[s] = write_error(std::string("spz: zstd: ") + ZSTD_getErrorName(got));
          continue;
        }
        z.resize(got);
        streams[s] = std::move(z);
      }
    });
    for (const Status& e : errors)
      if (!e) return e;
    std::array<std::byte, kV4HeaderBytes> h{};
    put_header(h.data(), c, 4, fb);
    h[15] = static_cast<std::byte>(streams.size());
    store_u32_le(h.data() + 16, static_cast<std::uint32_t>(kV4HeaderBytes));
    std::vector<std::byte> toc(16 * streams.size());
    for (std::size_t s = 0, b = 0; b < 6; ++b) {
      if (blocks[b].empty()) continue;
      store_u64_le(toc.data() + 16 * s, streams[s].size());
      store_u64_le(toc.data() + 16 * s + 8, blocks[b].size());
      ++s;
    }
    if (Status s = write_bytes(out, h.data(), h.size()); !s) return s;
    if (Status s = write_bytes(out, toc.data(), toc.size()); !s) return s;
    for (const std::vector<std::byte>& z : streams)
      if (Status s = write_bytes(out, z.data(), z.size()); !s) return s;
    return Status::ok();
  }
  // Version 3: one gzip stream of the header and the blocks.
  z_stream z{};
  if (deflateInit2(&z, kGzipLevel, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    return write_error("spz: zlib could not start");
  struct End {
    z_stream* z;
    ~End() { deflateEnd(z); }
  } end{&z};
  std::array<std::byte, kLegacyHeaderBytes> h{};
  put_header(h.data(), c, 3, fb);
  std::vector<std::byte> chunk(std::size_t{1} << 20);
  const auto feed = [&](std::span<const std::byte> in, int flush) -> Status {
    z.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data()));
    z.avail_in = static_cast<uInt>(in.size());
    do {
      z.next_out = reinterpret_cast<Bytef*>(chunk.data());
      z.avail_out = static_cast<uInt>(chunk.size());
      const int r = deflate(&z, flush);
      if (r == Z_STREAM_ERROR) return write_error("spz: zlib failed");
      if (Status s = write_bytes(out, chunk.data(), chunk.size() - z.avail_out); !s) return s;
    } while (z.avail_out == 0);
    return Status::ok();
  };
  if (Status s = feed(h, Z_NO_FLUSH); !s) return s;
  for (const std::vector<std::byte>& b : blocks) {
    for (std::size_t at = 0; at < b.size(); at += std::size_t{1} << 30)
      if (Status s = feed(
              std::span(b).subspan(at, std::min<std::size_t>(b.size() - at, std::size_t{1} << 30)),
              Z_NO_FLUSH);
          !s)
        return s;
  }
  return feed({}, Z_FINISH);
}

}  // namespace splatrig::io
