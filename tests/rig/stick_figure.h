// A hand-made T-pose stick figure for the rig tests: a skeleton with plausible joint positions and
// a cloud of Gaussians sampled along its tree bones (each Gaussian near one known bone).
#pragma once

#include <cstring>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/rig/skeleton.h"
#include "test_support.h"

namespace splatrig::rig::testing {

// 1.7 m T-pose, rig frame (+x left, +y up, +z facing). Right side mirrors the left.
inline Skeleton t_pose_skeleton() {
  Skeleton s = Skeleton::with_mediapipe_connections();
  auto both = [&](int left, double x, double y, double z) {
    s.position[left] = Eigen::Vector3d(x, y, z);
    s.position[left + 1] = Eigen::Vector3d(-x, y, z);
  };
  s.position[0] = {0, 1.62, 0.10};
  s.position[1] = {0.015, 1.65, 0.09};
  s.position[2] = {0.03, 1.65, 0.085};
  s.position[3] = {0.045, 1.65, 0.08};
  s.position[4] = {-0.015, 1.65, 0.09};
  s.position[5] = {-0.03, 1.65, 0.085};
  s.position[6] = {-0.045, 1.65, 0.08};
  both(7, 0.075, 1.63, 0.0);
  both(9, 0.025, 1.58, 0.085);
  both(11, 0.20, 1.45, 0.0);
  both(13, 0.48, 1.45, 0.0);
  both(15, 0.74, 1.45, 0.0);
  both(17, 0.82, 1.45, -0.03);
  both(19, 0.84, 1.45, 0.02);
  both(21, 0.79, 1.45, 0.05);
  both(23, 0.10, 0.95, 0.0);
  both(25, 0.10, 0.50, 0.01);
  both(27, 0.10, 0.08, 0.0);
  both(29, 0.10, 0.02, -0.05);
  both(31, 0.10, 0.02, 0.15);
  return s;
}

struct StickCloud {
  GaussianCloud cloud;
  std::vector<int> bone;  // [N] the tree bone each Gaussian was sampled on
};

// per_bone Gaussians on every tree bone, within `radius` of the segment (uniform along it),
// random shapes and SH of the given degree.
inline StickCloud stick_cloud(const Skeleton& skeleton, int per_bone, double radius, int degree,
                              std::uint64_t seed) {
  const auto rest = rig_joint_positions(skeleton);
  const auto bones = bones_of(BoneSet::kTree);
  const std::size_t n = bones.size() * static_cast<std::size_t>(per_bone);
  StickCloud out;
  out.cloud = splatrig::testing::random_cloud(n, degree, seed, 0.3f);
  splatrig::testing::TestRng rng{seed * 7 + 1};
  std::size_t i = 0;
  for (std::size_t b = 0; b < bones.size(); ++b) {
    for (int k = 0; k < per_bone; ++k, ++i) {
      const double t = rng.uniform(0.1, 0.9);
      const Eigen::Vector3d p = rest[bones[b].a] + t * (rest[bones[b].b] - rest[bones[b].a]);
      const Eigen::Vector3d off(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      const Eigen::Vector3d q = p + radius * off / std::max(1.0, off.norm());
      for (int a = 0; a < 3; ++a) out.cloud.pos[i * 3 + a] = static_cast<float>(q[a]);
      out.cloud.opacity_logit[i] = 3.0f;
      out.bone.push_back(static_cast<int>(b));
    }
  }
  return out;
}

inline bool same_floats(const FloatArray& a, const FloatArray& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

inline bool same_bytes(const GaussianCloud& a, const GaussianCloud& b) {
  return a.sh_degree == b.sh_degree && same_floats(a.pos, b.pos) &&
         same_floats(a.log_scale, b.log_scale) && same_floats(a.quat_wxyz, b.quat_wxyz) &&
         same_floats(a.opacity_logit, b.opacity_logit) && same_floats(a.sh_dc, b.sh_dc) &&
         same_floats(a.sh_rest, b.sh_rest) && same_floats(a.normal, b.normal);
}

}  // namespace splatrig::rig::testing
