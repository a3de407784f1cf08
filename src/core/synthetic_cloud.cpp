#include "splatrig/core/synthetic_cloud.h"

#include <cmath>

#include "split_mix_rng.h"

namespace splatrig {

namespace {
using Rng = detail::SplitMix64;
}  // namespace

GaussianCloud make_synthetic_cloud(const SyntheticCloudOptions& o) {
  GaussianCloud c;
  c.sh_degree = o.sh_degree;
  c.resize(o.count, o.with_normals);
  Rng rng{o.seed * 0x2545F4914F6CDD1Dull + 1};
  const std::size_t k = static_cast<std::size_t>(c.rest_count());
  for (std::size_t i = 0; i < o.count; ++i) {
    // Rejection-sample the unit ball, then stretch to a standing ellipsoid.
    float x, y, z;
    do {
      x = rng.uniform(-1, 1);
      y = rng.uniform(-1, 1);
      z = rng.uniform(-1, 1);
    } while (x * x + y * y + z * z > 1.0f);
    c.pos[i * 3 + 0] = 0.25f * x;
    c.pos[i * 3 + 1] = 0.85f + 0.85f * y;
    c.pos[i * 3 + 2] = 0.15f * z;
    for (int a = 0; a < 3; ++a) c.log_scale[i * 3 + a] = rng.uniform(-5.5f, -3.5f);
    float q[4], n2 = 0;
    do {
      n2 = 0;
      for (float& v : q) {
        v = rng.uniform(-1, 1);
        n2 += v * v;
      }
    } while (n2 < 1e-4f || n2 > 1.0f);
    const float inv = 1.0f / std::sqrt(n2);
    for (int a = 0; a < 4; ++a) c.quat_wxyz[i * 4 + a] = q[a] * inv;
    c.opacity_logit[i] = rng.uniform(-2.0f, 4.0f);
    for (int a = 0; a < 3; ++a) c.sh_dc[i * 3 + a] = rng.uniform(-1.5f, 1.5f);
    for (std::size_t m = 0; m < k * 3; ++m) c.sh_rest[i * k * 3 + m] = rng.uniform(-0.2f, 0.2f);
  }
  return c;
}

}  // namespace splatrig
