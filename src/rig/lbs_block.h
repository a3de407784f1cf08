// Private to the rig module: the arithmetic of linear blend skinning for a block of Gaussians at
// once, one array per quantity (so that the compiler vectorises across Gaussians), and the
// rotation factor of a 3x3 matrix's polar decomposition (the rotation R maximising tr(R^T A),
// the GT avatars' definition of LBS's rotation): exact in double for one matrix, by Newton's
// method in float for a block. The block kernels run in an AVX2 copy where the CPU has it
// (simd_dispatch.h: the same bytes).
#pragma once

#include <Eigen/Core>
#include <array>

namespace splatrig::rig::detail {

// The rotation factor of A, made proper: Higham's scaled Newton iteration where det A > 0, else
// the SVD with U's last column negated when U V^T is a reflection, as repose.py does.
Eigen::Matrix3d polar_rotation(const Eigen::Matrix3d& a);

// The same from a first guess q (unit wxyz) by Newton steps on SO(3) in double, falling back to
// polar_rotation where they do not settle: wxyz with w >= 0. a is row-major.
std::array<double, 4> polar_quat(const std::array<double, 9>& a, std::array<double, 4> q);

constexpr int kLbsBlock = 128;
template <int N>
using Lanes = std::array<std::array<float, kLbsBlock>, N>;  // [quantity][Gaussian]

// Gaussian j of a block: its blend A = sum w R (row-major), t = sum w t, and its rest state.
struct LbsBlock {
  Lanes<9> a;
  Lanes<3> t;
  // In: the first guess at A's polar rotation (wxyz, any length above 0); polar_newton_steps
  // normalises it, then refines it.
  Lanes<4> q;
  // polar_newton_steps: 1 where q has settled to float precision on a well-posed problem. Where
  // 0 the caller replaces q with polar_quat's (w >= 0 either way after lbs_pose_block's caller).
  std::array<int, kLbsBlock> settled;
  Lanes<3> pos;        // in/out
  Lanes<4> quat;       // in/out, wxyz
  Lanes<3> log_scale;  // in/out: log scales, out along the new axes
  Lanes<3> normal;     // in/out where lbs_pose_block's with_normal, else unused
};

// q normalised, `steps` Newton steps on Gaussians [0, n) of the block, then the settled flags.
void polar_newton_steps(LbsBlock& block, int n, int steps);

// Gaussians [0, n) posed by their A, t and polar rotation q: pos <- A pos + t,
// quat <- q (x) quat, the covariance A Sigma A^T read along the new axes R(q) R(quat), and
// (with_normal) normal <- R(q) normal.
void lbs_pose_block(LbsBlock& block, int n, bool with_normal);

// exp and log in float for the log scales, to about 1 ulp over the range they are used on, in
// operations the compiler vectorises (no libm call), the same bytes in every copy of a kernel:
// exp_lanes(x) for x clamped to [-87, 88] (NaN stays NaN); log_lanes(y) for y >= FLT_MIN
// (+inf and NaN returned as they are).
float exp_lanes(float x);
float log_lanes(float y);

}  // namespace splatrig::rig::detail
