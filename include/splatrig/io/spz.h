// splatrig/io/spz.h — Niantic's .spz (nianticlabs/spz; what Scaniverse, Spark, three.js,
// Babylon.js and splat-transform read): quantised splats, little-endian.
//
// Containers:
//   v2, v3  one gzip stream holding a 16-byte header (magic "NGSP" = 0x5053474e, version,
//           point count, SH degree, fractional bits, flags, reserved) and then the attribute
//           blocks back to back;
//   v4      a plain 32-byte header (the same first 15 bytes, then the stream count, the table of
//           contents' offset and 12 zero bytes), optional extension records, a table of contents
//           (per stream: compressed and uncompressed size, u64 each) and one ZSTD stream per
//           attribute block (an empty SH block has no stream).
// Blocks, in order, point-major:
//   positions   3 x 24-bit two's complement fixed point, value = f / 2^fractional_bits
//   alphas      byte = round(sigmoid(opacity) 255)
//   colours     byte = round(f_dc 0.15 255 + 127.5)              (0.15, not the SH constant)
//   scales      byte = round((log_scale + 10) 16)
//   rotations   v2: x y z bytes of the unit quaternion with w >= 0, round(q 127.5 + 127.5);
//               v3, v4: "smallest three" in a u32: bits 31-30 the largest component's index
//               (x y z w order), then the other three in index order in 10-bit fields (a sign
//               relative to the largest, 9 bits of round(511 |q| / sqrt(1/2)))
//   SH          per coefficient k (band 1 first), per channel R G B: byte = (b - 128) / 128 on
//               reading; written as round(x 128) + 128 snapped to buckets of 8 (band 1) and 16
//               (bands 2, 3), the reference's default 5 and 4 bits
// (rounding half away from zero and clamping to 0..255 throughout, as the reference does).
// Coordinates: stored as the ply holds them, no axis change (the reference library's default
// and splat-transform's behaviour: a ply -> spz -> ply round trip through either keeps the avatar
// upright; the spec's nominal RUB axes are not applied).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"

namespace splatrig::io {

// The header's fields, for `info`.
struct SpzHeader {
  int version = 0;
  std::uint32_t points = 0;
  int sh_degree = 0;  // as stored (degree 4 is read as 3: band 4 dropped)
  int fractional_bits = 0;
  std::uint8_t flags = 0;  // 0x1 antialiased, 0x2 extension records present
};

// Decodes .spz versions 2, 3 (gzip) and 4 (ZSTD streams). Safe for untrusted input: sizes are
// checked against the header before anything is allocated beyond the file's own bound.
// Errors (kBadFormat, naming what is wrong): not gzip and not "NGSP", a bad magic or version,
// a truncated or corrupt stream, block sizes that disagree with the header, trailing bytes
// after a v4 file's last stream. Alphas of 0 and 255 are read half a step inside (0.5/255,
// 254.5/255) so the logits stay finite. header and warnings (optional): what the file said
// (e.g. "antialiased", SH degree 4 dropped, extension records skipped).
Result<GaussianCloud> read_spz(std::span<const std::byte> bytes, SpzHeader* header = nullptr,
                               std::vector<std::string>* warnings = nullptr);

struct SpzWriteOptions {
  int version = 4;           // 3 (gzip) or 4 (ZSTD)
  int fractional_bits = 12;  // the most used; lowered when a position would not fit 24 bits
};

// Encodes the cloud (must validate(); NaN anywhere and non-finite positions refused with kUsage
// naming the Gaussian; positions beyond what 24 bits hold with no fractional bits, +-2^23, refused;
// files read with fewer fractional bits, as some writers make them, write back). Written from the
// stream's current position. Deterministic, whatever the thread count (zlib level 1, zstd level 3;
// blocks encoded and streams compressed across threads). kUsage for a bad cloud or options,
// kWriteFailed when a write fails.
Status write_spz(const GaussianCloud& cloud, std::FILE* out, const SpzWriteOptions& options = {});

}  // namespace splatrig::io
