// splatrig/core/sh_rotation.h — rotating SH coefficients with the body they belong to.
//
// Each SH band l is closed under rotation: for the 3DGS basis Y_l of sh.h there is a
// (2l+1) x (2l+1) orthogonal matrix D_l(R) (a real Wigner matrix, in the 3DGS sign convention)
// with Y_l(R d) = D_l(R) Y_l(d) for every direction d. Replacing each band's coefficients c_l
// (per channel) by D_l(R) c_l makes the rotated Gaussian show in direction R d the colour the
// original showed in direction d, which is what rotating a splat must do.
//
// Build the matrices once per transform (make_sh_rotation, microseconds), then apply them per
// Gaussian (rotate_sh_rest: at most 3x3 + 5x5 + 7x7 mat-vec products per channel).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <span>

namespace splatrig {

// D_1, D_2, D_3 as float, row-major, ready for the per-Gaussian loop. Entries within 1e-13 of
// 0 or +-1 are snapped, so the identity (and axis permutations in band 1) apply exactly.
struct ShRotation {
  std::array<float, 9> band1{};   // [3, 3]
  std::array<float, 25> band2{};  // [5, 5]
  std::array<float, 49> band3{};  // [7, 7]
};

// D_l(R) in double precision, with Y_l(R d) = D_l(R) Y_l(d).
//   rotation  a 3x3 orthogonal matrix. Proper rotations are the intended use; reflections
//             (det -1) also give the correct matrices, since the SH bands are closed under
//             them too. Not checked here: callers validate (see Similarity::validate()).
//   band      1..3 (programmer error otherwise; asserted in debug builds, zero matrix in
//             release).
// Band 1 is the analytic signed permutation of R; bands 2 and 3 are solved from the basis at 32
// fixed, well-spread sample directions (least squares with a precomputed pseudo-inverse),
// which is exact to about 1e-15 because the true D_l satisfies every sample equation.
Eigen::MatrixXd sh_band_rotation(const Eigen::Matrix3d& rotation, int band);

// All three band matrices for `rotation`, as float (see sh_band_rotation for the contract).
ShRotation make_sh_rotation(const Eigen::Matrix3d& rotation);

// Rotates the SH rest coefficients of one Gaussian in place (all three channels). A plain
// per-Gaussian loop; also the reference the batch path is tested against.
//   rot      from make_sh_rotation.
//   degree   0..3; bands above it are absent from sh_rest (degree 0 is a no-op).
//   sh_rest  [K, 3], K = sh_rest_count(degree), RGB innermost. Required unless degree == 0.
void rotate_sh_rest(const ShRotation& rot, int degree, float* sh_rest);

// The same for `count` consecutive Gaussians: sh_rest is [count, K, 3]. The form the cloud
// transform uses: each coefficient's RGB is processed as one 4-lane vector (about 2x faster
// than rotate_sh_rest per Gaussian), after a setup of a few hundred floats per call, so call
// it for many Gaussians at once. Agrees with rotate_sh_rest to float rounding (bit for bit
// unless the compiler contracts multiply-adds to FMA); every Gaussian takes the same path, so
// results never depend on how a cloud is split into batches. Where the CPU has AVX2, two
// Gaussians share an 8-lane vector (simd_dispatch.h: the same bytes).
void rotate_sh_rest_batch(const ShRotation& rot, int degree, float* sh_rest, std::size_t count);

// The per-Gaussian path for Gaussians that each have their own rotation (smooth skinning), where
// make_sh_rotation per Gaussian would cost microseconds: the rotation R of a quaternion, factored
// as R = Rz(alpha) Ry(beta) Rz(gamma) and read off the quaternion without trigonometry, and with
// Ry(beta) = Q Rz(beta) Q^T, Q = Rx(-90 deg), each band applied as
// D_l(R) = Z_l(alpha) J_l Z_l(beta) J_l^T Z_l(gamma): Z_l mixes the (m, -m) coefficient pairs
// by cos and sin of m times the angle, J_l = D_l(Q) is a fixed sparse matrix (7 of 25 entries
// for band 2, 13 of 49 for band 3). No matrix is built: the cost is about that of one dense
// D_l c product per band. Robust at beta = 0 and pi, where alpha and gamma are not defined one
// by one but their undefined part has no effect on R.
//
// cos and sin of m * alpha, m * beta, m * gamma (index m - 1) and which steps apply.
struct ShQuatRotation {
  enum class Kind : unsigned char {
    kIdentity,  // nothing to do (zero quaternion, or exactly the identity): sh_rest untouched
    kAboutZ,    // beta = 0 (to float precision): only Z(alpha), alpha the whole turn about z
    kGeneral,   // all five steps
  };
  Kind kind = Kind::kIdentity;
  std::array<float, 3> cos_alpha{}, sin_alpha{};
  std::array<float, 3> cos_beta{}, sin_beta{};
  std::array<float, 3> cos_gamma{}, sin_gamma{};
};

// The factors of the rotation of `quat_wxyz` (Hamilton w, x, y, z, the 3DGS convention; q and -q
// give the same result). Intended for unit quaternions up to float rounding; any length from
// 1e-8 to 1e8 is normalised, a zero quaternion gives kIdentity (so does one with x = y = z = 0).
// A few dozen flops, one square root and one division.
ShQuatRotation make_sh_quat_rotation(const std::array<float, 4>& quat_wxyz);

// make_sh_quat_rotation for each quaternion, written in place (out[i] for quat_wxyz[i]): the
// form for many Gaussians at once, without a returned temporary per Gaussian.
//   quat_wxyz  [n] quaternions; out [n] (same size; asserted in debug builds).
void make_sh_quat_rotations(std::span<const std::array<float, 4>> quat_wxyz,
                            std::span<ShQuatRotation> out);

// Rotates the SH rest coefficients of one Gaussian in place by `rot`.
//   degree   0..3, as for the ShRotation overload; sh_rest [K, 3], required unless degree == 0.
// Agrees with rotate_sh_rest(make_sh_rotation(R), ...) to float rounding (~1e-6 for coefficients
// in [-1, 1]). A pure function of its arguments: byte-identical wherever it runs in a batch or
// thread. Each coefficient's RGB is one 4-lane vector, as in rotate_sh_rest_batch.
void rotate_sh_rest(const ShQuatRotation& rot, int degree, float* sh_rest);

// rotate_sh_rest(rot[j], degree, sh_rest[j]) for every j, with the same bytes: two Gaussians per
// 8-lane vector where the CPU has AVX2 (simd_dispatch.h). The blocks sh_rest[j] must not overlap.
//   rot [n]; sh_rest [n] pointers to each Gaussian's [K, 3] block (same size; asserted in debug).
void rotate_sh_rest_each(std::span<const ShQuatRotation> rot, int degree,
                         std::span<float* const> sh_rest);

// rotate_sh_rest(make_sh_quat_rotation(quat_wxyz), degree, sh_rest).
void rotate_sh_rest_quat(const std::array<float, 4>& quat_wxyz, int degree, float* sh_rest);

}  // namespace splatrig
