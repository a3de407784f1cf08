// libFuzzer: skeleton JSON (splatrig.skeleton/1, the paper's plain form, the shared avatars'
// gt.json form). A skeleton that parses must validate, and write -> parse must give it back
// unchanged (the writer's text a fixed point).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "splatrig/rig/skeleton.h"

namespace {

bool same(const splatrig::rig::Skeleton& a, const splatrig::rig::Skeleton& b) {
  return a.position == b.position && a.connections == b.connections && a.up == b.up &&
         a.units == b.units;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace rig = splatrig::rig;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = rig::parse_skeleton_json(text, "fuzz.json");
  if (!r) return 0;
  if (!r->validate()) __builtin_trap();
  // A valid skeleton's virtual joints (midpoints) must be finite too.
  for (const Eigen::Vector3d& p : rig::rig_joint_positions(*r))
    if (!p.allFinite()) __builtin_trap();
  const std::string written = rig::skeleton_to_json(*r);
  auto again = rig::parse_skeleton_json(written, "fuzz.json");
  if (!again || !same(*r, *again)) __builtin_trap();
  if (rig::skeleton_to_json(*again) != written) __builtin_trap();
  return 0;
}
