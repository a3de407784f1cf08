// splatrig/core/radix_sort.h — a stable LSD radix sort of unsigned keys with a 32-bit payload,
// 11 bits a pass, only over the digits below the highest bit in which the keys differ. Used by
// the renderer's depth sort and the rig's surface graph (cells in key order).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

namespace splatrig::detail {

// Sorts (keys[i], order[i]) by keys, stably (equal keys keep their order). keys_tmp and
// order_tmp are scratch (resized; their contents are lost), kept by callers that sort often.
template <class Key>
void radix_sort(std::vector<Key>& keys, std::vector<std::uint32_t>& order,
                std::vector<Key>& keys_tmp, std::vector<std::uint32_t>& order_tmp) {
  static_assert(std::is_unsigned_v<Key>);
  constexpr int kDigitBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  const std::size_t n = keys.size();
  if (n < 2) return;
  // Keys all lie between the least and the greatest, so they agree above the highest bit in
  // which those two differ.
  const auto [lo, hi] = std::minmax_element(keys.begin(), keys.end());
  const int passes = (static_cast<int>(std::bit_width(*lo ^ *hi)) + kDigitBits - 1) / kDigitBits;
  if (passes == 0) return;
  keys_tmp.resize(n);
  order_tmp.resize(n);
  std::vector<Key>* src_k = &keys;
  std::vector<std::uint32_t>* src_v = &order;
  std::vector<Key>* dst_k = &keys_tmp;
  std::vector<std::uint32_t>* dst_v = &order_tmp;
  for (int pass = 0; pass < passes; ++pass) {
    const int shift = pass * kDigitBits;
    std::array<std::size_t, kBuckets> offset{};
    for (const Key k : *src_k) ++offset[static_cast<std::size_t>(k >> shift) & (kBuckets - 1)];
    std::size_t sum = 0;
    for (std::size_t& o : offset) sum += std::exchange(o, sum);
    const Key* sk = src_k->data();
    const std::uint32_t* sv = src_v->data();
    Key* dk = dst_k->data();
    std::uint32_t* dv = dst_v->data();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t pos = offset[static_cast<std::size_t>(sk[i] >> shift) & (kBuckets - 1)]++;
      dk[pos] = sk[i];
      dv[pos] = sv[i];
    }
    std::swap(src_k, dst_k);
    std::swap(src_v, dst_v);
  }
  if (src_k != &keys) {
    keys.swap(keys_tmp);
    order.swap(order_tmp);
  }
}

}  // namespace splatrig::detail
