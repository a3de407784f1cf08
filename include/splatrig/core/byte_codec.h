// splatrig/core/byte_codec.h — little-endian scalars in byte buffers: the one codec behind every
// binary format we read or write (.spz, .splat, compressed .ply, GLB headers, binding.bin,
// weights.bin, TFLite buffers, ground-truth weights).
//
// load_*_le(p) reads sizeof(T) bytes at p, store_*_le(p, v) writes them; p needs no alignment
// and the caller checks that the bytes are there (these are the inner loops of the decoders).
// The byte order is explicit, so a file is the same bytes on any host. On a little-endian host
// each call is one unaligned move; in constant evaluation it is the byte-by-byte form.
#pragma once

#include <bit>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace splatrig {

namespace detail {

template <std::unsigned_integral U>
constexpr U load_le(const std::byte* p) noexcept {
  if constexpr (std::endian::native == std::endian::little) {
    if (!std::is_constant_evaluated()) {
      U v;
      std::memcpy(&v, p, sizeof v);
      return v;
    }
  }
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i)
    v = static_cast<U>(v | static_cast<U>(std::to_integer<U>(p[i]) << (8 * i)));
  return v;
}

template <std::unsigned_integral U>
constexpr void store_le(std::byte* p, U v) noexcept {
  if constexpr (std::endian::native == std::endian::little) {
    if (!std::is_constant_evaluated()) {
      std::memcpy(p, &v, sizeof v);
      return;
    }
  }
  for (std::size_t i = 0; i < sizeof(U); ++i) p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}

}  // namespace detail

constexpr std::uint16_t load_u16_le(const std::byte* p) noexcept {
  return detail::load_le<std::uint16_t>(p);
}
constexpr std::uint32_t load_u32_le(const std::byte* p) noexcept {
  return detail::load_le<std::uint32_t>(p);
}
constexpr std::uint64_t load_u64_le(const std::byte* p) noexcept {
  return detail::load_le<std::uint64_t>(p);
}
constexpr float load_f32_le(const std::byte* p) noexcept {
  return std::bit_cast<float>(load_u32_le(p));
}
// Three bytes, zero-extended (.spz positions are 24-bit fixed point).
constexpr std::uint32_t load_u24_le(const std::byte* p) noexcept {
  return static_cast<std::uint32_t>(load_u16_le(p)) |
         (static_cast<std::uint32_t>(std::to_integer<std::uint8_t>(p[2])) << 16);
}

constexpr void store_u16_le(std::byte* p, std::uint16_t v) noexcept {
  detail::store_le(p, v);
}
constexpr void store_u32_le(std::byte* p, std::uint32_t v) noexcept {
  detail::store_le(p, v);
}
constexpr void store_u64_le(std::byte* p, std::uint64_t v) noexcept {
  detail::store_le(p, v);
}
constexpr void store_f32_le(std::byte* p, float v) noexcept {
  store_u32_le(p, std::bit_cast<std::uint32_t>(v));
}
// The low three bytes of v (the top byte is dropped).
constexpr void store_u24_le(std::byte* p, std::uint32_t v) noexcept {
  store_u16_le(p, static_cast<std::uint16_t>(v & 0xFFFFu));
  p[2] = static_cast<std::byte>((v >> 16) & 0xFFu);
}

}  // namespace splatrig
