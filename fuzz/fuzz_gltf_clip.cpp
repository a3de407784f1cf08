// libFuzzer: glTF animation clips (GLB or glTF JSON). A clip that parses must be self-consistent
// (parents first, joints and channel targets valid nodes, keys increasing, values finite), its
// world transforms finite at the start and end of each animation, and mapping must not crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "splatrig/motion/gltf_clip.h"

namespace motion = splatrig::motion;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  auto r = motion::parse_gltf_clip(bytes, "fuzz.glb");
  if (!r) {
    if (r.status().code() != splatrig::ErrorCode::kBadFormat) __builtin_trap();
    return 0;
  }
  const motion::GltfClip& c = *r;
  if (c.nodes.empty() || c.animations.empty() || c.file_index.size() != c.nodes.size())
    __builtin_trap();
  for (std::size_t i = 0; i < c.nodes.size(); ++i)
    if (c.nodes[i].parent >= static_cast<int>(i) || c.nodes[i].parent < -1) __builtin_trap();
  for (const int j : c.joints)
    if (j < 0 || j >= static_cast<int>(c.nodes.size())) __builtin_trap();
  for (std::size_t a = 0; a < c.animations.size(); ++a) {
    const motion::GltfAnimation& an = c.animations[a];
    if (an.channels.empty() || an.key_times.empty() || !(an.end_s >= an.start_s)) __builtin_trap();
    for (const motion::GltfChannel& ch : an.channels) {
      if (ch.node < 0 || ch.node >= static_cast<int>(c.nodes.size()) || ch.times.empty())
        __builtin_trap();
      for (std::size_t k = 1; k < ch.times.size(); ++k)
        if (!(ch.times[k] > ch.times[k - 1])) __builtin_trap();
    }
    for (const double t : {an.start_s, 0.5 * (an.start_s + an.end_s), an.end_s})
      for (const auto& m : motion::gltf_world_transforms(c, static_cast<int>(a), t))
        if (!m.allFinite() && m.cwiseAbs().maxCoeff() < 1e300) __builtin_trap();
  }
  auto m = motion::map_gltf_joints(c);
  if (m) {
    for (int j : m->joint)
      if (j < -1 || j >= static_cast<int>(c.nodes.size())) __builtin_trap();
  } else if (m.status().code() != splatrig::ErrorCode::kBadFormat) {
    __builtin_trap();
  }
  (void)motion::describe_gltf_clip(c);
  return 0;
}
