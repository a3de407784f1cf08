#include "rig_file_header.h"

#include <cstring>

#include "splatrig/core/byte_codec.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::rig::detail {

static_assert(kRigFileHeaderBytes == kBindingHeaderBytes &&
              kRigFileHeaderBytes == kWeightsHeaderBytes);

void put_rig_file_header(std::byte* out, const RigFileFormat& format, BoneSet set,
                         std::uint64_t count, std::uint32_t bone_count) {
  std::memcpy(out, format.magic, 8);
  store_u32_le(out + 8, format.version);
  store_u32_le(out + 12, static_cast<std::uint32_t>(set));
  store_u64_le(out + 16, count);
  store_u32_le(out + 24, bone_count);
  store_u32_le(out + 28, 0);
}

Result<RigFileHeader> parse_rig_file_header(std::span<const std::byte> bytes,
                                            const RigFileFormat& format,
                                            const std::string& source_name) {
  auto fail = [&](std::uint64_t at, const std::string& what) -> Status {
    return format_error(what).with_file(source_name).at_byte(at);
  };
  const std::string kind(format.kind);
  if (bytes.size() < kRigFileHeaderBytes)
    return fail(bytes.size(), "truncated " + kind + " header (need " +
                                  std::to_string(kRigFileHeaderBytes) + " bytes, file has " +
                                  std::to_string(bytes.size()) + ")");
  if (std::memcmp(bytes.data(), format.magic, 8) != 0) return fail(0, std::string(format.not_this));
  const std::uint32_t version = load_u32_le(bytes.data() + 8);
  if (version != format.version)
    return fail(8, "unsupported " + kind + " version " + std::to_string(version) + " (expected " +
                       std::to_string(format.version) + ")");
  const std::uint32_t set_value = load_u32_le(bytes.data() + 12);
  if (!is_bone_set(set_value)) return fail(12, "unknown bone set " + std::to_string(set_value));
  RigFileHeader h;
  h.bone_set = static_cast<BoneSet>(set_value);
  h.count = load_u64_le(bytes.data() + 16);
  h.bone_count = load_u32_le(bytes.data() + 24);
  if (h.bone_count != bones_of(h.bone_set).size())
    return fail(24, "bone count " + std::to_string(h.bone_count) + " but bone set \"" +
                        bone_set_name(h.bone_set) + "\" has " +
                        std::to_string(bones_of(h.bone_set).size()));
  const std::uint64_t per = format.bytes_per_gaussian;
  const std::uint64_t available = (bytes.size() - kRigFileHeaderBytes) / per;
  if (h.count > available)
    return fail(bytes.size(), "truncated: header says " + std::to_string(h.count) +
                                  " Gaussians, the file holds " + std::to_string(available));
  if (kRigFileHeaderBytes + per * h.count != bytes.size())
    return fail(kRigFileHeaderBytes + per * h.count,
                "trailing bytes after " + std::to_string(h.count) + " Gaussians");
  return h;
}

}  // namespace splatrig::rig::detail
