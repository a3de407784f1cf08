// LBS for blocks of Gaussians. Polar rotation by Newton's method on SO(3). With M = R(q)^T A,
//   tr((R(q) exp[w]x)^T A) = tr M + g.w - w^T H w / 2 + O(|w|^3),
//   g = (M32 - M23, M13 - M31, M21 - M12),  H = tr(M) I - sym(M),
// so the step is w = H^-1 g and q <- q (x) (1, w/2), normalised (a rotation by about |w|).
// Quadratic from a close start (LBS's blend of the bones' quaternions settles in two or three
// steps). At the maximum M = R^T A is symmetric with eigenvalues s1 >= s2 >= s3 (the last
// negative where det A < 0) and H's are s2 + s3, s1 + s3, s1 + s2: H is positive definite
// exactly where the maximum is strict, so a step with H not positive definite is refused.
#include "lbs_block.h"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "splatrig/core/simd_dispatch.h"
#include "splatrig/core/transform.h"

namespace splatrig::rig::detail {

namespace {

// Newton steps in double: a step this small (|w| < 1e-5) leaves about |w|^2, far under float.
constexpr int kMaxSteps = 8;
constexpr double kSettled = 1e-10;  // |w|^2

// Float steps: refused below kMinDetF; settled where |w|^2 < kSettledF and det H > kWellPosedF,
// so the smallest eigenvalue of H (the others are at most 2) is above 0.05 and float's rounding
// of g (about 1e-7) moves the answer by at most about 2e-6.
constexpr float kMinDetF = 1e-6f;
constexpr float kSettledF = 1e-10f;
constexpr float kWellPosedF = 0.2f;

// exp and log (lbs_block.h): Cody-Waite range reduction and the minimax polynomials of Cephes'
// expf / logf (S. Moshier), evaluated in a fixed order.
constexpr float kLn2Hi = 0.693359375f, kLn2Lo = -2.12194440e-4f;

[[gnu::always_inline]] inline float exp_impl(float x_in) {
  // NaN is kept aside (and returned) so that k below is always a small integer (casting a NaN
  // to int is undefined).
  const bool nan = !(x_in == x_in);
  const float x = std::min(std::max(nan ? 0.0f : x_in, -87.0f), 88.0f);
  // k = round(x / ln 2) by the 1.5 * 2^23 trick (|x / ln 2| < 2^22), r = x - k ln 2.
  constexpr float kRound = 12582912.0f;
  const float k = (x * 1.44269504f + kRound) - kRound;
  float r = x - k * kLn2Hi;
  r = r - k * kLn2Lo;
  const float z = r * r;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float y = p * z + r + 1.0f;
  // 2^k, k in [-126, 127]: the exponent bits.
  const auto bits = static_cast<std::uint32_t>(static_cast<std::int32_t>(k) + 127) << 23;
  return nan ? x_in : y * std::bit_cast<float>(bits);
}

[[gnu::always_inline]] inline float log_impl(float y) {
  const auto bits = std::bit_cast<std::uint32_t>(y);
  // y = m 2^e with m in [sqrt(1/2), sqrt(2)).
  float e = static_cast<float>(static_cast<std::int32_t>(bits >> 23) - 127);
  float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u);
  const bool high = m > 1.41421356f;
  m = high ? 0.5f * m : m;
  e = high ? e + 1.0f : e;
  const float f = m - 1.0f;
  const float z = f * f;
  float p = 7.0376836292e-2f;
  p = p * f - 1.1514610310e-1f;
  p = p * f + 1.1676998740e-1f;
  p = p * f - 1.2420140846e-1f;
  p = p * f + 1.4249322787e-1f;
  p = p * f - 1.6668057665e-1f;
  p = p * f + 2.0000714765e-1f;
  p = p * f - 2.4999993993e-1f;
  p = p * f + 3.3333331174e-1f;
  float r = p * f * z;
  r = r + e * kLn2Lo;
  r = r - 0.5f * z;
  r = f + r;
  r = r + e * kLn2Hi;
  return (y <= std::numeric_limits<float>::max()) ? r : y;  // +inf, NaN as they are
}

// One Newton step's arithmetic, written once for the double and the float path: from A
// (row-major) and q (unit wxyz), H's determinant, whether H is positive definite (its leading
// minors above 0, det above min_det), q's update (q itself, renormalised, where it is not) and
// |w|^2. Branch-free, so that the float loop over a block vectorises.
template <class T>
struct NewtonStep {
  std::array<T, 4> q;
  T step2, det;
  bool ok;
};

template <class T>
[[gnu::always_inline]] inline NewtonStep<T> newton_arith(const std::array<T, 9>& a,
                                                         const std::array<T, 4>& q, T min_det) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  const T r0 = 1 - 2 * (y * y + z * z), r1 = 2 * (x * y - w * z), r2 = 2 * (x * z + w * y),
          r3 = 2 * (x * y + w * z), r4 = 1 - 2 * (x * x + z * z), r5 = 2 * (y * z - w * x),
          r6 = 2 * (x * z - w * y), r7 = 2 * (y * z + w * x), r8 = 1 - 2 * (x * x + y * y);
  const T m0 = r0 * a[0] + r3 * a[3] + r6 * a[6], m1 = r0 * a[1] + r3 * a[4] + r6 * a[7],
          m2 = r0 * a[2] + r3 * a[5] + r6 * a[8], m3 = r1 * a[0] + r4 * a[3] + r7 * a[6],
          m4 = r1 * a[1] + r4 * a[4] + r7 * a[7], m5 = r1 * a[2] + r4 * a[5] + r7 * a[8],
          m6 = r2 * a[0] + r5 * a[3] + r8 * a[6], m7 = r2 * a[1] + r5 * a[4] + r8 * a[7],
          m8 = r2 * a[2] + r5 * a[5] + r8 * a[8];
  const T g0 = m7 - m5, g1 = m2 - m6, g2 = m3 - m1;
  const T tr = m0 + m4 + m8;
  const T h00 = tr - m0, h11 = tr - m4, h22 = tr - m8;
  const T h01 = T(-0.5) * (m1 + m3), h02 = T(-0.5) * (m2 + m6), h12 = T(-0.5) * (m5 + m7);
  const T c00 = h11 * h22 - h12 * h12, c01 = h02 * h12 - h01 * h22, c02 = h01 * h12 - h02 * h11,
          c11 = h00 * h22 - h02 * h02, c12 = h01 * h02 - h00 * h12, c22 = h00 * h11 - h01 * h01;
  NewtonStep<T> out;
  out.det = h00 * c00 + h01 * c01 + h02 * c02;
  out.ok = (h00 > 0) & (c22 > 0) & (out.det > min_det);
  const T half_inv = out.ok ? T(0.5) / out.det : T(0);
  const T hx = (c00 * g0 + c01 * g1 + c02 * g2) * half_inv;
  const T hy = (c01 * g0 + c11 * g1 + c12 * g2) * half_inv;
  const T hz = (c02 * g0 + c12 * g1 + c22 * g2) * half_inv;
  const T nw = w - x * hx - y * hy - z * hz, nx = x + w * hx + y * hz - z * hy,
          ny = y + w * hy + z * hx - x * hz, nz = z + w * hz + x * hy - y * hx;
  const T inv = T(1) / std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
  out.q = {nw * inv, nx * inv, ny * inv, nz * inv};
  out.step2 = 4 * (hx * hx + hy * hy + hz * hz);
  return out;
}

// One step in double; |w|^2, or -1 (q unchanged) where H is not positive definite.
double newton_step(const std::array<double, 9>& a, std::array<double, 4>& q) {
  const NewtonStep<double> s = newton_arith(a, q, 1e-12);
  if (!s.ok) return -1;
  q = s.q;
  return s.step2;
}

}  // namespace

Eigen::Matrix3d polar_rotation(const Eigen::Matrix3d& a) {
  if (a.determinant() > 1e-9) {
    constexpr int kMaxIterations = 40;
    Eigen::Matrix3d x = a;
    for (int it = 0; it < kMaxIterations; ++it) {
      const Eigen::Matrix3d inv = x.inverse();
      const double g = std::sqrt(inv.norm() / x.norm());
      const Eigen::Matrix3d next = 0.5 * (g * x + inv.transpose() / g);
      const double change = (next - x).norm();
      x = next;
      // Quadratic convergence: a step this small leaves an error near its square.
      if (!(change > 1e-7)) break;
    }
    return x;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  Eigen::Matrix3d r = u * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    u.col(2) = -u.col(2);
    r = u * svd.matrixV().transpose();
  }
  return r;
}

std::array<double, 4> polar_quat(const std::array<double, 9>& a, std::array<double, 4> q) {
  for (int step = 0; step < kMaxSteps; ++step) {
    const double step2 = newton_step(a, q);
    if (step2 < 0) break;
    if (step2 < kSettled) {
      if (q[0] < 0)
        for (double& v : q) v = -v;
      return q;
    }
  }
  return rotation_quat_wxyz(
      polar_rotation(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data())));
}

namespace {

// The two block kernels, compiled into a baseline and an AVX2 copy (simd_dispatch.h: the same
// bytes either way).
[[gnu::always_inline]] inline void newton_steps_impl(LbsBlock& block, int n, int steps) {
  std::array<float, kLbsBlock> step2{};
  std::array<float, kLbsBlock> det_h{};
  std::array<int, kLbsBlock> refused{};
  for (int j = 0; j < n; ++j) {
    const float inv =
        1.0f / std::sqrt(block.q[0][j] * block.q[0][j] + block.q[1][j] * block.q[1][j] +
                         block.q[2][j] * block.q[2][j] + block.q[3][j] * block.q[3][j]);
    for (std::size_t k = 0; k < 4; ++k) block.q[k][static_cast<std::size_t>(j)] *= inv;
  }
  for (int step = 0; step < steps; ++step) {
    // Branch-free, one matrix per iteration: the compiler vectorises across matrices.
    for (int j = 0; j < n; ++j) {
      std::array<float, 9> a;
      for (std::size_t k = 0; k < 9; ++k) a[k] = block.a[k][static_cast<std::size_t>(j)];
      const std::array<float, 4> q = {block.q[0][j], block.q[1][j], block.q[2][j], block.q[3][j]};
      const NewtonStep<float> s = newton_arith(a, q, kMinDetF);  // refused: q as it was
      for (std::size_t k = 0; k < 4; ++k) block.q[k][static_cast<std::size_t>(j)] = s.q[k];
      step2[j] = s.step2;
      det_h[j] = s.det;
      refused[j] |= static_cast<int>(!s.ok);
    }
  }
  for (int j = 0; j < n; ++j)
    block.settled[j] =
        static_cast<int>(refused[j] == 0 && step2[j] < kSettledF && det_h[j] > kWellPosedF);
}

[[gnu::always_inline]] inline void pose_block_impl(LbsBlock& block, int n, bool with_normal) {
  for (int j = 0; j < n; ++j) {
    const float a0 = block.a[0][j], a1 = block.a[1][j], a2 = block.a[2][j], a3 = block.a[3][j],
                a4 = block.a[4][j], a5 = block.a[5][j], a6 = block.a[6][j], a7 = block.a[7][j],
                a8 = block.a[8][j];
    // Position.
    const float px = block.pos[0][j], py = block.pos[1][j], pz = block.pos[2][j];
    block.pos[0][j] = a0 * px + a1 * py + a2 * pz + block.t[0][j];
    block.pos[1][j] = a3 * px + a4 * py + a5 * pz + block.t[1][j];
    block.pos[2][j] = a6 * px + a7 * py + a8 * pz + block.t[2][j];
    // The Gaussian's own rotation Rg (its quaternion normalised; the identity for a zero one)
    // and the polar rotation Rb.
    const float gw = block.quat[0][j], gx = block.quat[1][j], gy = block.quat[2][j],
                gz = block.quat[3][j];
    const float gn = gw * gw + gx * gx + gy * gy + gz * gz;
    const bool unit_ok = gn > 0;
    const float inv = unit_ok ? 1.0f / std::sqrt(gn) : 0.0f;
    const float uw = unit_ok ? gw * inv : 1.0f, ux = gx * inv, uy = gy * inv, uz = gz * inv;
    const float g0 = 1 - 2 * (uy * uy + uz * uz), g1 = 2 * (ux * uy - uw * uz),
                g2 = 2 * (ux * uz + uw * uy), g3 = 2 * (ux * uy + uw * uz),
                g4 = 1 - 2 * (ux * ux + uz * uz), g5 = 2 * (uy * uz - uw * ux),
                g6 = 2 * (ux * uz - uw * uy), g7 = 2 * (uy * uz + uw * ux),
                g8 = 1 - 2 * (ux * ux + uy * uy);
    const float qw = block.q[0][j], qx = block.q[1][j], qy = block.q[2][j], qz = block.q[3][j];
    const float b0 = 1 - 2 * (qy * qy + qz * qz), b1 = 2 * (qx * qy - qw * qz),
                b2 = 2 * (qx * qz + qw * qy), b3 = 2 * (qx * qy + qw * qz),
                b4 = 1 - 2 * (qx * qx + qz * qz), b5 = 2 * (qy * qz - qw * qx),
                b6 = 2 * (qx * qz - qw * qy), b7 = 2 * (qy * qz + qw * qx),
                b8 = 1 - 2 * (qx * qx + qy * qy);
    // Sigma' = A Rg S^2 Rg^T A^T read along the new axes N = Rb Rg: D = N^T A Rg and
    // s'_k^2 = sum_j D_kj^2 s_j^2.
    const float ar0 = a0 * g0 + a1 * g3 + a2 * g6, ar1 = a0 * g1 + a1 * g4 + a2 * g7,
                ar2 = a0 * g2 + a1 * g5 + a2 * g8, ar3 = a3 * g0 + a4 * g3 + a5 * g6,
                ar4 = a3 * g1 + a4 * g4 + a5 * g7, ar5 = a3 * g2 + a4 * g5 + a5 * g8,
                ar6 = a6 * g0 + a7 * g3 + a8 * g6, ar7 = a6 * g1 + a7 * g4 + a8 * g7,
                ar8 = a6 * g2 + a7 * g5 + a8 * g8;
    const float n0 = b0 * g0 + b1 * g3 + b2 * g6, n1 = b0 * g1 + b1 * g4 + b2 * g7,
                n2 = b0 * g2 + b1 * g5 + b2 * g8, n3 = b3 * g0 + b4 * g3 + b5 * g6,
                n4 = b3 * g1 + b4 * g4 + b5 * g7, n5 = b3 * g2 + b4 * g5 + b5 * g8,
                n6 = b6 * g0 + b7 * g3 + b8 * g6, n7 = b6 * g1 + b7 * g4 + b8 * g7,
                n8 = b6 * g2 + b7 * g5 + b8 * g8;
    const float s0 = exp_impl(2.0f * block.log_scale[0][j]),
                s1 = exp_impl(2.0f * block.log_scale[1][j]),
                s2 = exp_impl(2.0f * block.log_scale[2][j]);
    const float d00 = n0 * ar0 + n3 * ar3 + n6 * ar6, d01 = n0 * ar1 + n3 * ar4 + n6 * ar7,
                d02 = n0 * ar2 + n3 * ar5 + n6 * ar8, d10 = n1 * ar0 + n4 * ar3 + n7 * ar6,
                d11 = n1 * ar1 + n4 * ar4 + n7 * ar7, d12 = n1 * ar2 + n4 * ar5 + n7 * ar8,
                d20 = n2 * ar0 + n5 * ar3 + n8 * ar6, d21 = n2 * ar1 + n5 * ar4 + n8 * ar7,
                d22 = n2 * ar2 + n5 * ar5 + n8 * ar8;
    constexpr float kMinScale2 = std::numeric_limits<float>::min();
    const float t0 = d00 * d00 * s0 + d01 * d01 * s1 + d02 * d02 * s2;
    const float t1 = d10 * d10 * s0 + d11 * d11 * s1 + d12 * d12 * s2;
    const float t2 = d20 * d20 * s0 + d21 * d21 * s1 + d22 * d22 * s2;
    block.log_scale[0][j] = 0.5f * log_impl(std::max(t0, kMinScale2));
    block.log_scale[1][j] = 0.5f * log_impl(std::max(t1, kMinScale2));
    block.log_scale[2][j] = 0.5f * log_impl(std::max(t2, kMinScale2));
    if (with_normal) {  // R(q), the polar rotation
      const float nx = block.normal[0][j], ny = block.normal[1][j], nz = block.normal[2][j];
      block.normal[0][j] = b0 * nx + b1 * ny + b2 * nz;
      block.normal[1][j] = b3 * nx + b4 * ny + b5 * nz;
      block.normal[2][j] = b6 * nx + b7 * ny + b8 * nz;
    }
    // quat <- q (x) quat (the Gaussian's own, as stored).
    block.quat[0][j] = qw * gw - qx * gx - qy * gy - qz * gz;
    block.quat[1][j] = qw * gx + qx * gw + qy * gz - qz * gy;
    block.quat[2][j] = qw * gy - qx * gz + qy * gw + qz * gx;
    block.quat[3][j] = qw * gz + qx * gy - qy * gx + qz * gw;
  }
}

SPLATRIG_AVX2 void newton_steps_avx2(LbsBlock& block, int n, int steps) {
  newton_steps_impl(block, n, steps);
}

SPLATRIG_AVX2 void pose_block_avx2(LbsBlock& block, int n, bool with_normal) {
  pose_block_impl(block, n, with_normal);
}

}  // namespace

void polar_newton_steps(LbsBlock& block, int n, int steps) {
  if (splatrig::detail::simd_avx2())
    newton_steps_avx2(block, n, steps);
  else
    newton_steps_impl(block, n, steps);
}

void lbs_pose_block(LbsBlock& block, int n, bool with_normal) {
  if (splatrig::detail::simd_avx2())
    pose_block_avx2(block, n, with_normal);
  else
    pose_block_impl(block, n, with_normal);
}

float exp_lanes(float x) {
  return exp_impl(x);
}

float log_lanes(float y) {
  return log_impl(y);
}

}  // namespace splatrig::rig::detail
