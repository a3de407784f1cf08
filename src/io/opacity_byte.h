// Internal to io: the 8-bit opacity quantization that several splat formats share (.splat, .spz
// and PlayCanvas compressed ply store opacity as one byte). Little-endian scalars are
// splatrig/core/byte_codec.h.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace splatrig::io::detail {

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
