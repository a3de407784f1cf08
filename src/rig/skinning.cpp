// Smooth skinning of Gaussians: LBS with the polar rotation (the GT avatars' definition) and
// dual-quaternion skinning, per Gaussian; one-bone Gaussians take the rigid path, the same
// arithmetic as pose_apply.cpp (whose kernel is file-local there, so it is repeated here).
//
// Blended Gaussians go in blocks: LBS gathers each block into arrays (lbs_block.h) where the
// polar rotations (Newton steps from the blend of the bones' quaternions) and the poses are
// computed across the block in float, four Gaussians per instruction (eight where the CPU has
// AVX2, the same bytes: simd_dispatch.h), the scales' exp and log and the normals included; DQS
// blends and poses one Gaussian at a time. Blended SH rotation per Gaussian: building the Wigner
// matrices (make_sh_rotation) costs microseconds, far too much per Gaussian, so each blended
// Gaussian's SH is rotated straight from its own rotation quaternion (make_sh_quat_rotations +
// rotate_sh_rest_each, a z-y-z factorisation with fixed sparse band matrices, no matrix per
// Gaussian, two Gaussians per 8-lane vector; see sh_rotation.h).
#include "splatrig/rig/skinning.h"

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "lbs_block.h"
#include "rig_kernels.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/core/sh_rotation.h"
#include "splatrig/core/transform.h"

namespace splatrig::rig {

namespace {

constexpr std::size_t kMinGaussiansPerThread = 4096;
constexpr float kMaxFloat = std::numeric_limits<float>::max();  // |w| <= it: w is finite

// ---------------------------------------------------------------- per-bone constants

struct BoneData {
  // Rigid path, exactly pose_apply.cpp's: float matrices rounded once from double.
  detail::RigidKernel rigid;
  // LBS: rotation rows, translation and quaternion (wxyz, w >= 0: the first guess at the
  // polar rotation) in float, packed so a blend is four 4-lane sums (also for the identity), and
  // the rotation in double for the polar rotation's double fallback.
  std::array<float, 16> lbs{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  std::array<double, 9> rotation_d{1, 0, 0, 0, 1, 0, 0, 0, 1};
  // DQS: real wxyz (w >= 0, also LBS's first guess) then dual wxyz, rounded from double.
  std::array<float, 8> dq{1, 0, 0, 0, 0, 0, 0, 0};
};

BoneData make_bone(const RigidTransform& xf) {
  BoneData b;
  b.rigid = detail::make_rigid_kernel(xf);
  if (b.rigid.identity) return b;
  std::copy(b.rigid.rotation.begin(), b.rigid.rotation.end(), b.lbs.begin());
  std::copy(b.rigid.translation.begin(), b.rigid.translation.end(), b.lbs.begin() + 9);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) b.rotation_d[i * 3 + j] = xf.rotation(i, j);
  const std::array<double, 4> quat = rotation_quat_wxyz(xf.rotation);  // wxyz, w >= 0
  // Dual part q_d = 0.5 (0, t) (x) q_r.
  const double w = quat[0], x = quat[1], y = quat[2], z = quat[3];
  const double tx = xf.translation[0], ty = xf.translation[1], tz = xf.translation[2];
  const std::array<double, 4> dual = {
      -0.5 * (tx * x + ty * y + tz * z), 0.5 * (w * tx + ty * z - tz * y),
      0.5 * (w * ty + tz * x - tx * z), 0.5 * (w * tz + tx * y - ty * x)};
  for (int k = 0; k < 4; ++k) {
    b.dq[k] = static_cast<float>(quat[k]);
    b.dq[4 + k] = static_cast<float>(dual[k]);
    b.lbs[12 + k] = b.dq[k];
  }
  return b;
}

// ---------------------------------------------------------------- small quaternion helpers

// Row-major rotation matrix of a unit Hamilton quaternion wxyz (the 3DGS convention).
template <class T>
inline std::array<T, 9> quat_matrix(const T* q) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  return {
      T(1) - T(2) * (y * y + z * z), T(2) * (x * y - w * z),        T(2) * (x * z + w * y),
      T(2) * (x * y + w * z),        T(1) - T(2) * (x * x + z * z), T(2) * (y * z - w * x),
      T(2) * (x * z - w * y),        T(2) * (y * z + w * x),        T(1) - T(2) * (x * x + y * y)};
}

// a (x) b, Hamilton, wxyz.
template <class T>
std::array<T, 4> quat_mul(const T* a, const T* b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

// ---------------------------------------------------------------- per-Gaussian kernels

template <class T>
void rotate_normal(const std::array<T, 9>& m, float* n) {
  const T x = n[0], y = n[1], z = n[2];
  n[0] = static_cast<float>(m[0] * x + m[1] * y + m[2] * z);
  n[1] = static_cast<float>(m[3] * x + m[4] * y + m[5] * z);
  n[2] = static_cast<float>(m[6] * x + m[7] * y + m[8] * z);
}

// A's rows (double) for the double fallback of the polar rotation (polar_quat). All four slots
// are summed, as in dqs_blend.
std::array<double, 9> blend_rotation_d(const std::vector<BoneData>& bones, const std::uint16_t* bi,
                                       const float* wi) {
  std::array<double, 9> a{};
  for (int s = 0; s < kMaxBonesPerGaussian; ++s) {
    const double w = wi[s];
    for (int k = 0; k < 9; ++k) a[k] += w * bones[bi[s]].rotation_d[k];
  }
  return a;
}

// The blended, normalised dual quaternion of one Gaussian (real wxyz, dual wxyz). All four
// slots are summed: an unused slot has weight 0 and names a valid bone (checked), and adding
// +-0 never changes the running sums (which start at +0), so this is the sum over the used
// slots, bit for bit, without a data-dependent loop.
std::array<float, 8> dqs_blend(const std::vector<BoneData>& bones, const std::uint16_t* bi,
                               const float* wi) {
  const std::array<float, 8>& q0 = bones[bi[0]].dq;
  std::array<float, 8> b{};
  for (int k = 0; k < 8; ++k) b[k] += wi[0] * q0[k];  // slot 0 is in its own hemisphere
  for (int s = 1; s < kMaxBonesPerGaussian; ++s) {
    const std::array<float, 8>& d = bones[bi[s]].dq;
    const float dot = q0[0] * d[0] + q0[1] * d[1] + q0[2] * d[2] + q0[3] * d[3];
    const float w = dot < 0 ? -wi[s] : wi[s];
    for (int k = 0; k < 8; ++k) b[k] += w * d[k];
  }
  // |real| >= w_0 > 0 (every real part is in q0's hemisphere).
  const float inv = 1.0f / std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
  for (float& v : b) v *= inv;
  return b;
}

// Poses Gaussian i by the unit dual quaternion b: position, rotation, normal (not the SH).
void dqs_pose(const std::array<float, 8>& b, GaussianCloud& cloud, std::size_t i) {
  const std::array<float, 9> r = quat_matrix(b.data());
  // t = 2 vec(q_d (x) conj(q_r)) = 2 (w_r v_d - w_d v_r + v_r x v_d)
  const float wr = b[0], xr = b[1], yr = b[2], zr = b[3];
  const float wd = b[4], xd = b[5], yd = b[6], zd = b[7];
  const float tx = 2.0f * (wr * xd - wd * xr + (yr * zd - zr * yd));
  const float ty = 2.0f * (wr * yd - wd * yr + (zr * xd - xr * zd));
  const float tz = 2.0f * (wr * zd - wd * zr + (xr * yd - yr * xd));

  float* p = cloud.pos.data() + i * 3;
  {
    const float x = p[0], y = p[1], z = p[2];
    p[0] = r[0] * x + r[1] * y + r[2] * z + tx;
    p[1] = r[3] * x + r[4] * y + r[5] * z + ty;
    p[2] = r[6] * x + r[7] * y + r[8] * z + tz;
  }
  float* qg = cloud.quat_wxyz.data() + i * 4;
  {
    const std::array<float, 4> in = {qg[0], qg[1], qg[2], qg[3]};
    const std::array<float, 4> out = quat_mul(b.data(), in.data());
    std::copy(out.begin(), out.end(), qg);
  }
  if (!cloud.normal.empty()) rotate_normal(r, cloud.normal.data() + i * 3);
}

// Blended Gaussians are posed in blocks, one step at a time over the block (blend, pose, SH
// factors, SH), so that the short latency-bound steps of neighbouring Gaussians overlap. Each
// Gaussian's arithmetic is the same whatever block it lands in.
constexpr int kBlock = detail::kLbsBlock;
// Newton steps every LBS Gaussian of a block takes (see lbs_block.h): the blends of real rigs and
// of the benchmark settle in two or three; the others finish alone in double.
constexpr int kPolarSteps = 3;

// Four float lanes (GCC/Clang vector extension): the same arithmetic as four scalars.
using Float4 = float __attribute__((vector_size(16)));
Float4 load4(const float* p) {
  Float4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

// LBS of the blended Gaussians index[0, n): A = sum w R, t = sum w t and the first guess at
// A's polar rotation (the blend of the bones' quaternions, each in slot 0's hemisphere as in
// DQS) gathered into an LbsBlock, Newton steps and the pose there, then written back; quat[j]
// gets each polar rotation for the SH step.
void lbs_block(const std::vector<BoneData>& bones, const SkinWeights& weights,
               const std::size_t* index, int n, GaussianCloud& cloud,
               std::array<std::array<float, 4>, kBlock>& quat) {
  detail::LbsBlock block;
  const bool with_normal = !cloud.normal.empty();
  for (int j = 0; j < n; ++j) {
    const std::size_t i = index[j];
    const std::uint16_t* bi = weights.bone[i].data();
    const float* wi = weights.weight[i].data();
    // All four slots summed, as in dqs_blend (an unused slot adds +-0), four lanes at a time.
    std::array<Float4, 4> acc{};  // A rows, t, q
    const std::array<float, 16>& b0 = bones[bi[0]].lbs;
    for (int s = 0; s < kMaxBonesPerGaussian; ++s) {
      const std::array<float, 16>& b = bones[bi[s]].lbs;
      const float w = wi[s];
      const float dot = b0[12] * b[12] + b0[13] * b[13] + b0[14] * b[14] + b0[15] * b[15];
      const float ws = std::copysign(w, dot);
      const Float4 wv = {w, w, w, w};
      const Float4 wq = {ws, ws, ws, ws};
      for (int k = 0; k < 3; ++k) acc[k] += wv * load4(b.data() + 4 * k);
      acc[3] += wq * load4(b.data() + 12);
    }
    std::array<float, 16> sum;
    std::memcpy(sum.data(), acc.data(), sizeof(sum));
    for (int k = 0; k < 9; ++k) block.a[k][j] = sum[k];
    for (int k = 0; k < 3; ++k) block.t[k][j] = sum[9 + k];
    for (int k = 0; k < 4; ++k) block.q[k][j] = sum[12 + k];  // normalised by the Newton steps
    const float* p = cloud.pos.data() + i * 3;
    const float* qg = cloud.quat_wxyz.data() + i * 4;
    const float* ls = cloud.log_scale.data() + i * 3;
    for (int k = 0; k < 3; ++k) block.pos[k][j] = p[k];
    for (int k = 0; k < 4; ++k) block.quat[k][j] = qg[k];
    for (int k = 0; k < 3; ++k) block.log_scale[k][j] = ls[k];
    if (with_normal) {
      const float* nr = cloud.normal.data() + i * 3;
      for (int k = 0; k < 3; ++k) block.normal[k][j] = nr[k];
    }
  }
  detail::polar_newton_steps(block, n, kPolarSteps);
  for (int j = 0; j < n; ++j) {
    std::array<float, 4> q = {block.q[0][j], block.q[1][j], block.q[2][j], block.q[3][j]};
    if (!block.settled[j]) {
      // Ill-posed or slow in float: double steps from here, or the exact polar rotation.
      const std::size_t i = index[j];
      const std::array<double, 4> qd = detail::polar_quat(
          blend_rotation_d(bones, weights.bone[i].data(), weights.weight[i].data()),
          {q[0], q[1], q[2], q[3]});
      for (int k = 0; k < 4; ++k) q[k] = static_cast<float>(qd[k]);
    } else if (q[0] < 0) {
      for (float& v : q) v = -v;
    }
    for (int k = 0; k < 4; ++k) block.q[k][j] = q[k];
    quat[j] = q;
  }
  detail::lbs_pose_block(block, n, with_normal);
  for (int j = 0; j < n; ++j) {
    const std::size_t i = index[j];
    float* p = cloud.pos.data() + i * 3;
    float* qg = cloud.quat_wxyz.data() + i * 4;
    float* ls = cloud.log_scale.data() + i * 3;
    for (int k = 0; k < 3; ++k) p[k] = block.pos[k][j];
    for (int k = 0; k < 4; ++k) qg[k] = block.quat[k][j];
    for (int k = 0; k < 3; ++k) ls[k] = block.log_scale[k][j];
    if (with_normal) {
      float* nr = cloud.normal.data() + i * 3;
      for (int k = 0; k < 3; ++k) nr[k] = block.normal[k][j];
    }
  }
}

// The SH factors of a block, kept by the worker from block to block (ShQuatRotation's default
// initialisers would otherwise clear 10 KB per block).
using ShFactors = std::array<ShQuatRotation, kBlock>;

void blended_block(const std::vector<BoneData>& bones, const SkinWeights& weights, Skinning mode,
                   const std::size_t* index, int n, GaussianCloud& cloud, ShFactors& rot) {
  std::array<std::array<float, 4>, kBlock> quat;
  if (mode == Skinning::kLinear) {
    lbs_block(bones, weights, index, n, cloud, quat);
  } else {
    std::array<std::array<float, 8>, kBlock> dq;
    for (int j = 0; j < n; ++j) {
      const std::size_t i = index[j];
      dq[j] = dqs_blend(bones, weights.bone[i].data(), weights.weight[i].data());
    }
    for (int j = 0; j < n; ++j) dqs_pose(dq[j], cloud, index[j]);
    for (int j = 0; j < n; ++j) quat[j] = {dq[j][0], dq[j][1], dq[j][2], dq[j][3]};
  }
  if (cloud.sh_degree == 0) return;
  const auto count = static_cast<std::size_t>(n);
  make_sh_quat_rotations(std::span(quat).first(count), std::span(rot).first(count));
  const std::size_t stride = static_cast<std::size_t>(cloud.rest_count()) * 3;
  std::array<float*, kBlock> sh;
  for (int j = 0; j < n; ++j) sh[j] = cloud.sh_rest.data() + index[j] * stride;
  rotate_sh_rest_each(std::span(rot).first(count), cloud.sh_degree, std::span(sh).first(count));
}

// Gaussians [begin, end) of one worker. Runs of consecutive one-bone Gaussians on the same bone
// go through the rigid kernel and the SH batch kernel at once (detail::transform_run, as in
// pose_apply.cpp; the bytes do not depend on where a run is cut); blended Gaussians in blocks
// Every Gaussian is computed from its own data alone, so the order
// does not matter.
void skin_range(const std::vector<BoneData>& bones, const SkinWeights& weights, Skinning mode,
                GaussianCloud& cloud, std::size_t begin, std::size_t end) {
  auto single = [&](std::size_t g) { return weights.weight[g][1] == 0.0f; };
  std::array<std::size_t, kBlock> block;
  ShFactors rot;
  int pending = 0;
  std::size_t i = begin;
  while (i < end) {
    const std::array<std::uint16_t, kMaxBonesPerGaussian>& bi = weights.bone[i];
    if (bi[0] == kUnbound) {
      ++i;
      continue;
    }
    if (single(i)) {
      const std::uint16_t b = bi[0];
      std::size_t run_end = i + 1;
      while (run_end < end && weights.bone[run_end][0] == b && single(run_end)) ++run_end;
      detail::transform_run(bones[b].rigid, cloud, i, run_end);
      i = run_end;
      continue;
    }
    const std::array<float, kMaxBonesPerGaussian>& wi = weights.weight[i];
    int count = 0;
    bool all_identity = true;
    while (count < kMaxBonesPerGaussian && wi[count] != 0.0f) {
      all_identity = all_identity && bones[bi[count]].rigid.identity;
      ++count;
    }
    if (!all_identity) {
      block[static_cast<std::size_t>(pending++)] = i;
      if (pending == kBlock) {
        blended_block(bones, weights, mode, block.data(), pending, cloud, rot);
        pending = 0;
      }
    }
    ++i;
  }
  if (pending > 0) blended_block(bones, weights, mode, block.data(), pending, cloud, rot);
}

}  // namespace

Result<Skinning> parse_skinning(std::string_view text) {
  if (text == "hard") return Skinning::kHard;
  if (text == "lbs") return Skinning::kLinear;
  if (text == "dqs") return Skinning::kDualQuaternion;
  return usage_error("unknown skinning '" + std::string(text) + "' (expected hard, lbs or dqs)");
}

const char* skinning_name(Skinning mode) {
  switch (mode) {
    case Skinning::kHard:
      return "hard";
    case Skinning::kLinear:
      return "lbs";
    case Skinning::kDualQuaternion:
      return "dqs";
  }
  return "?";
}

Status apply_skinning(GaussianCloud& cloud, const SkinWeights& weights,
                      std::span<const RigidTransform> bone_xf, Skinning mode, int thread_count) {
  if (Status s = cloud.validate(); !s) return usage_error(s.message());
  if (weights.bone.size() != cloud.size() || weights.weight.size() != cloud.size())
    return usage_error("skinning: the weights have " + std::to_string(weights.bone.size()) +
                       " bone rows and " + std::to_string(weights.weight.size()) +
                       " weight rows, the cloud " + std::to_string(cloud.size()) + " Gaussians");
  if (bone_xf.size() != weights.bone_count)
    return usage_error("skinning: " + std::to_string(bone_xf.size()) +
                       " bone transforms for weights over " + std::to_string(weights.bone_count) +
                       " bones");
  if (bone_xf.size() >= kUnbound) return usage_error("skinning: too many bones");
  if (mode != Skinning::kHard && mode != Skinning::kLinear && mode != Skinning::kDualQuaternion)
    return usage_error("skinning: unknown mode");
  // A branch-free pass over the rows (on the worker threads) finds whether any bound row is bad;
  // only then the loop that names the first one.
  const auto bone_count = static_cast<std::uint16_t>(bone_xf.size());
  std::atomic<int> bad_rows{0};
  splatrig::detail::parallel_for(
      weights.size(), thread_count, kMinGaussiansPerThread,
      [&](std::size_t begin, std::size_t end) {
        int any = 0;
        for (std::size_t i = begin; i < end; ++i) {
          const std::array<std::uint16_t, kMaxBonesPerGaussian>& b = weights.bone[i];
          const std::array<float, kMaxBonesPerGaussian>& w = weights.weight[i];
          int bad = 0;
          for (int s = 0; s < kMaxBonesPerGaussian; ++s)
            bad |= static_cast<int>(b[s] >= bone_count) |
                   static_cast<int>(!(std::fabs(w[s]) <= kMaxFloat));
          any |= bad & static_cast<int>(b[0] != kUnbound);
        }
        if (any != 0) bad_rows.store(1, std::memory_order_relaxed);
      });
  const int any_bad = bad_rows.load();
  for (std::size_t i = 0; any_bad != 0 && i < weights.size(); ++i) {
    if (weights.bone[i][0] == kUnbound) continue;
    for (int s = 0; s < kMaxBonesPerGaussian; ++s) {
      if (weights.bone[i][s] >= bone_xf.size())
        return usage_error("skinning: Gaussian " + std::to_string(i) + " slot " +
                           std::to_string(s) + " names bone " + std::to_string(weights.bone[i][s]) +
                           ", out of range");
      if (!std::isfinite(weights.weight[i][s]))
        return usage_error("skinning: Gaussian " + std::to_string(i) + " slot " +
                           std::to_string(s) + " has a non-finite weight");
    }
  }

  if (mode == Skinning::kHard) {
    Binding hard;
    hard.bone_set = weights.bone_set;
    hard.bone_count = weights.bone_count;
    hard.bone.resize(weights.size());
    for (std::size_t i = 0; i < weights.size(); ++i) hard.bone[i] = weights.bone[i][0];
    return apply_bone_transforms(cloud, hard, bone_xf, thread_count);
  }

  std::vector<BoneData> bones;
  bones.reserve(bone_xf.size());
  bool any = false;
  for (const RigidTransform& xf : bone_xf) {
    bones.push_back(make_bone(xf));
    any = any || !xf.identity;
  }
  if (!any) return {};
  splatrig::detail::parallel_for(cloud.size(), thread_count, kMinGaussiansPerThread,
                                 [&](std::size_t begin, std::size_t end) {
                                   skin_range(bones, weights, mode, cloud, begin, end);
                                 });
  return {};
}

}  // namespace splatrig::rig
