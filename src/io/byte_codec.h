// Internal to io: little-endian scalar access and the 8-bit quantizations that several splat
// formats share (.splat and PlayCanvas compressed ply store opacity as one byte).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace splatrig::io::detail {

inline std::uint32_t load_u32_le(const std::byte* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline float load_f32_le(const std::byte* p) {
  return std::bit_cast<float>(load_u32_le(p));
}

inline void store_u32_le(std::uint32_t v, std::byte* p) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::byte>((v >> (8 * k)) & 0xffu);
}
inline void store_f32_le(float v, std::byte* p) {
  store_u32_le(std::bit_cast<std::uint32_t>(v), p);
}

inline std::uint64_t load_u64_le(const std::byte* p) {
  return static_cast<std::uint64_t>(load_u32_le(p)) |
         (static_cast<std::uint64_t>(load_u32_le(p + 4)) << 32);
}
inline void store_u64_le(std::uint64_t v, std::byte* p) {
  store_u32_le(static_cast<std::uint32_t>(v), p);
  store_u32_le(static_cast<std::uint32_t>(v >> 32), p + 4);
}

// Opacity logit per alpha byte, the ends pulled half a quantization step inside (0, 1) so that
// bytes 0 and 255 give finite, moderate logits (±6.24) instead of ±inf.
inline const std::array<float, 256>& opacity_logit_of_alpha_byte() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int b = 0; b < 256; ++b) {
      const double a = std::clamp(b / 255.0, 0.5 / 255.0, 1.0 - 0.5 / 255.0);
      t[static_cast<std::size_t>(b)] = static_cast<float>(std::log(a / (1.0 - a)));
    }
    return t;
  }();
  return table;
}

}  // namespace splatrig::io::detail
