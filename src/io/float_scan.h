// Internal to io: the writers' scans for values a format cannot hold. Not installed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace splatrig::io::detail {

// A float's bits with every exponent bit set: infinite or NaN (the test the scans and the ply
// reader's block checks make on raw bits).
constexpr bool non_finite_bits(std::uint32_t bits) {
  return (bits & 0x7F800000u) == 0x7F800000u;
}

// Index of the first value that is NaN or infinite, or values.size(). Branch-free over blocks
// (it vectorises) and threaded over large arrays; the lowest such index whatever the thread count.
std::size_t first_non_finite(std::span<const float> values);
// Index of the first NaN (infinities allowed), or values.size(); the same scan.
std::size_t first_nan(std::span<const float> values);

}  // namespace splatrig::io::detail
