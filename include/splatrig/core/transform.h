// splatrig/core/transform.h — similarity transforms (uniform scale, rotation, translation) of
// whole Gaussian clouds.
//
// A similarity is the most general transform a 3DGS cloud can take exactly: every Gaussian
// stays a Gaussian with an axis-aligned scale in its own frame, and view-dependent colour
// follows the rotation through the SH Wigner matrices (sh_rotation.h). Non-uniform scale and
// shear cannot be represented per Gaussian and are not offered.
#pragma once

#include <Eigen/Core>
#include <array>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"

namespace splatrig {

// x' = scale * rotation * x + translation.
struct Similarity {
  double scale = 1.0;                                      // > 0, unitless factor
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // proper rotation, det +1
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // in the output's units

  // ok, or usage_error saying why: scale not finite or <= 0; a non-finite entry; rotation not
  // orthonormal (max |R^T R - I| > 1e-6); det(R) not +1 within 1e-6 (a reflection cannot be
  // carried by a quaternion).
  Status validate() const;

  // True when this is exactly (bit for bit) the identity.
  bool is_identity() const;
};

// The transform "apply b, then a": compose(a, b)(x) == a(b(x)).
Similarity compose(const Similarity& a, const Similarity& b);

// inverse(xf)(xf(x)) == x. xf.scale must be non-zero.
Similarity inverse(const Similarity& xf);

// xf applied to one point, in double precision.
Eigen::Vector3d transform_point(const Similarity& xf, const Eigen::Vector3d& x);

// Pure rotations of `degrees` (right-handed, counter-clockwise looking down the axis towards
// the origin). Exact multiples of 90 degrees give exact 0/+-1 matrices, so quarter turns of a
// cloud only permute and negate coordinates.
//   axis  'x', 'y' or 'z' (either case); anything else is a usage_error.
//   degrees must be finite (usage_error otherwise).
Result<Similarity> rotation_about(char axis, double degrees);
//   axis  any non-zero finite vector, normalised here; zero or non-finite is a usage_error.
Result<Similarity> rotation_about(const Eigen::Vector3d& axis, double degrees);

Similarity scale_by(double scale);                  // pure uniform scale (not validated)
Similarity translate_by(const Eigen::Vector3d& t);  // pure translation

// Unit quaternion (w, x, y, z), w >= 0, of a proper rotation matrix, with the Hamilton
// convention 3DGS uses to build a Gaussian's rotation from quat_wxyz.
std::array<double, 4> rotation_quat_wxyz(const Eigen::Matrix3d& rotation);

// The left-multiplication matrix of rotation_quat_wxyz(rotation), rounded to float once:
// [4, 4] row-major, so that q -> q_R (x) q is one mat-vec product per Gaussian.
std::array<float, 16> rotation_quat_left_matrix(const Eigen::Matrix3d& rotation);

// Transforms every Gaussian of `cloud` in place by xf:
//   pos        <- s R pos + t
//   quat_wxyz  <- q_R (x) quat_wxyz (Hamilton product; the input's norm is kept, not
//                 renormalised), so each covariance becomes s^2 R Sigma R^T
//   log_scale  <- log_scale + log(s)
//   sh_rest    bands 1..sh_degree rotated by the Wigner matrices of R; sh_dc and opacity
//              unchanged
//   normal     (if present) <- R normal
// Arithmetic in the per-Gaussian loop is float with matrices rounded once from double.
// An exact identity returns without touching the cloud; with R exactly I the rotation of
// quaternions, SH and normals is skipped, so they stay bit-exact.
//   cloud        must pass cloud.validate().
//   xf           must pass xf.validate().
//   thread_count worker threads, <= 0 for one per hardware thread. Results are byte-identical
//                for every thread count.
// Returns the failing validate()'s Status and leaves the cloud untouched when either is invalid.
Status apply_similarity(GaussianCloud& cloud, const Similarity& xf, int thread_count = 0);

}  // namespace splatrig
