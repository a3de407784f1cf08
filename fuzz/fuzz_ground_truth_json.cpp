// libFuzzer: ground-truth joints for `eval` (the shared avatars' gt.json form and our skeleton
// JSON). What parses must have finite positions only for present joints, and evaluating an
// identity rig against it must give finite, zero errors for the joints it holds.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "splatrig/eval/rig_eval.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ev = splatrig::eval;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto truth = ev::parse_ground_truth_joints(text, "fuzz.json");
  if (!truth) return 0;
  splatrig::rig::Skeleton sk = splatrig::rig::Skeleton::with_mediapipe_connections();
  int present = 0;
  for (std::size_t j = 0; j < 33; ++j)
    if (truth->position[j]) {
      if (!truth->position[j]->allFinite()) __builtin_trap();
      sk.position[j] = *truth->position[j];
      ++present;
    }
  if (present == 0) return 0;
  auto e = ev::evaluate_rig(sk, splatrig::Similarity{}, *truth);
  if (!e) return 0;  // e.g. positions too large for the skeleton's checks
  if (static_cast<int>(e->joints.size()) != present) __builtin_trap();
  for (const auto& je : e->joints)
    if (!std::isfinite(je.error) || je.error != 0) __builtin_trap();
  return 0;
}
