// Private to the rig module: the 32-byte header that binding.bin and weights.bin share.
//   magic[8], version u32, bone set u32, Gaussian count u64, bone count u32, reserved u32 (0);
//   little endian; then `bytes_per_gaussian` bytes per Gaussian, nothing after.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "splatrig/core/status.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig::detail {

inline constexpr std::size_t kRigFileHeaderBytes = 32;

struct RigFileFormat {
  const char* magic;  // 8 characters, not terminated
  std::uint32_t version;
  std::size_t bytes_per_gaussian;
  std::string_view kind;      // "binding", "skin weights": in messages
  std::string_view not_this;  // the message for a wrong magic
};

struct RigFileHeader {
  BoneSet bone_set = kDefaultBoneSet;
  std::uint64_t count = 0;  // Gaussians; the body's size matches it exactly (checked)
  std::uint32_t bone_count = 0;
};

// Writes the header into out[0, 32).
void put_rig_file_header(std::byte* out, const RigFileFormat& format, BoneSet set,
                         std::uint64_t count, std::uint32_t bone_count);

// Checks the header and the body's length against it: truncated header, magic, version, bone
// set, bone count against the set, body shorter than the count says, trailing bytes. kBadFormat
// naming source_name and the byte offset.
Result<RigFileHeader> parse_rig_file_header(std::span<const std::byte> bytes,
                                            const RigFileFormat& format,
                                            const std::string& source_name);

}  // namespace splatrig::rig::detail
