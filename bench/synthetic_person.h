// The 1M-Gaussian synthetic humanoid (A pose, SH degree 0) and its own joints as the skeleton,
// built once for the benchmarks that share it (skin weights, contact-aware binding).
#pragma once

#include "splatrig/core/synthetic_human.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::bench {

struct SyntheticPerson {
  SyntheticHuman human;
  rig::Skeleton skeleton;
};

inline const SyntheticPerson& synthetic_person_1m() {
  static const SyntheticPerson p = [] {
    SyntheticPerson v;
    v.human = make_synthetic_human({.count = 1'000'000, .sh_degree = 0});
    v.skeleton = rig::Skeleton::with_mediapipe_connections();
    for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
      v.skeleton.position[static_cast<std::size_t>(j)] =
          v.human.joints[static_cast<std::size_t>(j)].cast<double>();
    return v;
  }();
  return p;
}

}  // namespace splatrig::bench
