// libFuzzer: attachment specifications and index lists (rig/attachment.h). The whole input as an
// index list's text; its first line as a --attach specification (its FILE form aside: no file is
// read). Parsed indices must be sorted and unique; a parsed sphere or box must print back to a
// specification that parses to the same joint.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "splatrig/rig/attachment.h"

namespace rig = splatrig::rig;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  splatrig::Result<std::vector<std::uint32_t>> idx = rig::parse_attachment_indices(text, "fuzz");
  if (idx)
    for (std::size_t i = 1; i < idx->size(); ++i)
      if (!((*idx)[i - 1] < (*idx)[i])) __builtin_trap();
  const std::string_view line = text.substr(0, text.find('\n'));
  // Only the number forms: a selection with a letter before the ':' would be read as a file.
  const std::size_t colon = line.rfind(':');
  if (colon == std::string_view::npos) return 0;
  for (const char c : line.substr(0, colon))
    if (!((c >= '0' && c <= '9') || c == ',' || c == '.' || c == '-' || c == '+' || c == 'e' ||
          c == 'E' || c == ' '))
      return 0;
  splatrig::Result<rig::Attachment> a = rig::parse_attachment(line);
  if (!a) return 0;
  splatrig::Result<rig::Attachment> back = rig::parse_attachment(rig::attachment_spec(*a));
  if (!back || back->joint != a->joint || back->kind != a->kind) __builtin_trap();
  return 0;
}
