// Little-endian codec: fixed byte patterns both ways (the file formats' byte order, whatever the
// host), round trips at unaligned offsets, and the constexpr form agreeing with the run-time one.
#include "splatrig/core/byte_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace splatrig {
namespace {

constexpr std::array<std::byte, 8> kBytes = {std::byte{0x01}, std::byte{0x23}, std::byte{0x45},
                                             std::byte{0x67}, std::byte{0x89}, std::byte{0xAB},
                                             std::byte{0xCD}, std::byte{0xEF}};

// Evaluated by the compiler: the byte-by-byte path.
static_assert(load_u16_le(kBytes.data()) == 0x2301u);
static_assert(load_u24_le(kBytes.data()) == 0x452301u);
static_assert(load_u32_le(kBytes.data()) == 0x67452301u);
static_assert(load_u64_le(kBytes.data()) == 0xEFCDAB8967452301ull);
static_assert(load_f32_le(std::array<std::byte, 4>{std::byte{0}, std::byte{0}, std::byte{0x80},
                                                   std::byte{0x3F}}
                              .data()) == 1.0f);
static_assert([] {
  std::array<std::byte, 8> b{};
  store_u64_le(b.data(), 0xEFCDAB8967452301ull);
  return b == kBytes;
}());
static_assert([] {
  std::array<std::byte, 4> b{};
  store_u24_le(b.data(), 0xFF452301u);  // the top byte is dropped, b[3] untouched
  return b[0] == std::byte{0x01} && b[1] == std::byte{0x23} && b[2] == std::byte{0x45} &&
         b[3] == std::byte{0};
}());

TEST(ByteCodec, LoadsReadLittleEndianAtAnyOffset) {
  std::vector<std::byte> buf(3);  // misaligns what follows
  buf.insert(buf.end(), kBytes.begin(), kBytes.end());
  const std::byte* p = buf.data() + 3;
  EXPECT_EQ(load_u16_le(p), 0x2301u);
  EXPECT_EQ(load_u24_le(p), 0x452301u);
  EXPECT_EQ(load_u32_le(p), 0x67452301u);
  EXPECT_EQ(load_u64_le(p), 0xEFCDAB8967452301ull);
  EXPECT_EQ(load_u32_le(p + 1), 0x89674523u);
  EXPECT_EQ(std::bit_cast<std::uint32_t>(load_f32_le(p)), 0x67452301u);
}

TEST(ByteCodec, StoresWriteLittleEndianAndRoundTrip) {
  std::array<std::byte, 11> buf{};
  std::byte* p = buf.data() + 1;
  store_u64_le(p, 0xEFCDAB8967452301ull);
  EXPECT_TRUE(std::equal(kBytes.begin(), kBytes.end(), p));
  EXPECT_EQ(buf[0], std::byte{0});
  EXPECT_EQ(buf[9], std::byte{0});

  store_u16_le(p, 0xBEEFu);
  EXPECT_EQ(p[0], std::byte{0xEF});
  EXPECT_EQ(p[1], std::byte{0xBE});
  EXPECT_EQ(p[2], std::byte{0x45});  // only two bytes written

  for (std::uint32_t v : {0u, 1u, 0x80000000u, 0xDEADBEEFu, 0xFFFFFFFFu}) {
    store_u32_le(p + 2, v);
    EXPECT_EQ(load_u32_le(p + 2), v);
    store_u24_le(p + 2, v);
    EXPECT_EQ(load_u24_le(p + 2), v & 0xFFFFFFu);
  }
  for (float f : {0.0f, -0.0f, 1.5f, -3.25e-7f, std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::denorm_min()}) {
    store_f32_le(p + 3, f);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(load_f32_le(p + 3)), std::bit_cast<std::uint32_t>(f));
  }
  const float nan = std::bit_cast<float>(0x7FC01234u);  // a payload survives
  store_f32_le(p, nan);
  EXPECT_EQ(load_u32_le(p), 0x7FC01234u);
  EXPECT_EQ(p[0], std::byte{0x34});
}

}  // namespace
}  // namespace splatrig
