// libFuzzer: binding.bin. A binding that parses must validate, and write -> parse must give it
// back unchanged; the bytes written are the input's (the reserved word aside, written as 0).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "splatrig/rig/binding.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace rig = splatrig::rig;
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  auto r = rig::parse_binding_bin(bytes, "fuzz.bin");
  if (!r) return 0;
  if (!r->validate()) __builtin_trap();
  std::size_t bound = 0;
  for (std::size_t c : r->counts_per_bone()) bound += c;
  if (bound + r->unbound_count() != r->size()) __builtin_trap();
  const std::vector<std::byte> written = rig::binding_to_bytes(*r);
  if (written.size() != size || std::memcmp(written.data(), data, 28) != 0 ||
      std::memcmp(written.data() + 32, data + 32, size - 32) != 0)
    __builtin_trap();
  auto again = rig::parse_binding_bin(written, "fuzz.bin");
  if (!again || again->bone_set != r->bone_set || again->bone_count != r->bone_count ||
      again->bone != r->bone)
    __builtin_trap();
  return 0;
}
