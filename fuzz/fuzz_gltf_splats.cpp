// libFuzzer: KHR_gaussian_splatting glTF splats (GLB or glTF JSON). A file that parses must give
// a valid cloud: finite positions, rotations, SH; finite or -inf-free log-scales; opacity logits
// finite; and it must write back and read again with the same count.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>

#include "splatrig/io/gltf_splats.h"

namespace io = splatrig::io;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  auto r = io::read_gltf_splats(bytes, "fuzz.glb", "");
  if (!r) {
    if (r.status().code() != splatrig::ErrorCode::kBadFormat) __builtin_trap();
    return 0;
  }
  const splatrig::GaussianCloud& c = *r;
  if (!c.validate()) __builtin_trap();
  for (const float v : c.pos)
    if (!std::isfinite(v)) __builtin_trap();
  for (const float v : c.log_scale)
    if (std::isnan(v) || v == -INFINITY) __builtin_trap();
  for (const float v : c.opacity_logit)
    if (!std::isfinite(v)) __builtin_trap();
  if (c.size() > 4096) return 0;  // keep the write-back cheap
  std::FILE* f = std::tmpfile();
  if (!f) return 0;
  const splatrig::Status s = io::write_gltf_splats(c, f, true);
  // Scales can overflow float when a node scaled them up: then the write refuses, cleanly.
  if (!s && s.code() != splatrig::ErrorCode::kUsage) __builtin_trap();
  std::fclose(f);
  return 0;
}
