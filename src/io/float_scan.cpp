// The writers' scans for non-finite values (float_scan.h): bit tests over blocks, then threads.
#include "float_scan.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <mutex>

#include "splatrig/core/parallel_for.h"

namespace splatrig::io::detail {

namespace {

constexpr std::size_t kBlock = 256;
constexpr std::size_t kMinPerThread = std::size_t{1} << 18;

inline std::uint32_t bits_of(float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}

// Infinite or NaN. NaN: every exponent bit set and a non-zero mantissa.
struct NonFinite {
  static bool hit(std::uint32_t bits) { return non_finite_bits(bits); }
};
struct NaN {
  static bool hit(std::uint32_t bits) { return (bits & 0x7FFFFFFFu) > 0x7F800000u; }
};

template <class Test>
std::size_t first_in(const float* v, std::size_t count) {
  for (std::size_t start = 0; start < count; start += kBlock) {
    const std::size_t end = std::min(count, start + kBlock);
    std::uint32_t any = 0;
    for (std::size_t i = start; i < end; ++i)
      any |= static_cast<std::uint32_t>(Test::hit(bits_of(v[i])));
    if (any != 0)
      for (std::size_t i = start; i < end; ++i)
        if (Test::hit(bits_of(v[i]))) return i;
  }
  return count;
}

template <class Test>
std::size_t first_parallel(std::span<const float> values) {
  std::mutex mutex;
  std::size_t first = values.size();
  splatrig::detail::parallel_for(
      values.size(), 0, kMinPerThread, [&](std::size_t begin, std::size_t end) {
        const std::size_t at = begin + first_in<Test>(values.data() + begin, end - begin);
        if (at == end) return;
        const std::lock_guard<std::mutex> lock(mutex);
        first = std::min(first, at);
      });
  return first;
}

}  // namespace

std::size_t first_non_finite(std::span<const float> values) {
  return first_parallel<NonFinite>(values);
}

std::size_t first_nan(std::span<const float> values) {
  return first_parallel<NaN>(values);
}

}  // namespace splatrig::io::detail
