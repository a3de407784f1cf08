// Private to the rig module: the rigid per-bone kernel used by the hard posing path
// (pose_apply.cpp) and by skinning's one-bone Gaussians (skinning.cpp), so both do the same float
// arithmetic.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/sh_rotation.h"
#include "splatrig/core/transform.h"
#include "splatrig/rig/pose.h"

namespace splatrig::rig::detail {

// One bone's rigid transform in the form the per-Gaussian loops use: float matrices rounded
// once from double, and the bone's SH rotation.
struct RigidKernel {
  bool identity = true;             // exactly the identity: Gaussians on it are not touched
  std::array<float, 9> rotation{};  // [3, 3] row-major
  std::array<float, 3> translation{};
  std::array<float, 16> quat_left{};  // [4, 4] row-major, q -> q_R (x) q
  ShRotation sh;
};

inline RigidKernel make_rigid_kernel(const RigidTransform& xf) {
  RigidKernel k;
  k.identity = xf.identity;
  if (k.identity) return k;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k.rotation[i * 3 + j] = static_cast<float>(xf.rotation(i, j));
    k.translation[i] = static_cast<float>(xf.translation[i]);
  }
  k.quat_left = rotation_quat_left_matrix(xf.rotation);
  k.sh = make_sh_rotation(xf.rotation);
  return k;
}

// Gaussian i: position <- R p + t, quat_wxyz <- q_R (x) q, normal (if any) <- R n. SH is the
// caller's (batched per run, transform_run).
inline void rigid_transform_gaussian(const RigidKernel& k, GaussianCloud& cloud, std::size_t i) {
  const std::array<float, 9>& m = k.rotation;
  const std::array<float, 3>& t = k.translation;
  const std::array<float, 16>& l = k.quat_left;
  float* p = cloud.pos.data() + i * 3;
  {
    const float x = p[0], y = p[1], z = p[2];
    p[0] = m[0] * x + m[1] * y + m[2] * z + t[0];
    p[1] = m[3] * x + m[4] * y + m[5] * z + t[1];
    p[2] = m[6] * x + m[7] * y + m[8] * z + t[2];
  }
  float* q = cloud.quat_wxyz.data() + i * 4;
  {
    const float w = q[0], x = q[1], y = q[2], z = q[3];
    q[0] = l[0] * w + l[1] * x + l[2] * y + l[3] * z;
    q[1] = l[4] * w + l[5] * x + l[6] * y + l[7] * z;
    q[2] = l[8] * w + l[9] * x + l[10] * y + l[11] * z;
    q[3] = l[12] * w + l[13] * x + l[14] * y + l[15] * z;
  }
  if (!cloud.normal.empty()) {
    float* n = cloud.normal.data() + i * 3;
    const float x = n[0], y = n[1], z = n[2];
    n[0] = m[0] * x + m[1] * y + m[2] * z;
    n[1] = m[3] * x + m[4] * y + m[5] * z;
    n[2] = m[6] * x + m[7] * y + m[8] * z;
  }
}

// Gaussians [begin, end), all on one bone: each transformed, then their SH as one batch (the
// batch kernel treats every Gaussian alike, so a run cut anywhere gives the same bytes).
// Nothing happens for an identity kernel.
inline void transform_run(const RigidKernel& k, GaussianCloud& cloud, std::size_t begin,
                          std::size_t end) {
  if (k.identity) return;
  for (std::size_t g = begin; g < end; ++g) rigid_transform_gaussian(k, cloud, g);
  const std::size_t stride = static_cast<std::size_t>(cloud.rest_count()) * 3;
  if (stride != 0)
    rotate_sh_rest_batch(k.sh, cloud.sh_degree, cloud.sh_rest.data() + begin * stride, end - begin);
}

}  // namespace splatrig::rig::detail
