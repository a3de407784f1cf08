// Similarity transforms of Gaussian clouds. The per-Gaussian work is a handful of small float
// mat-vec products per array, run as one streaming pass per array over each thread's chunk.
#include "splatrig/core/transform.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <sstream>

#include "splatrig/core/parallel_for.h"
#include "splatrig/core/sh_rotation.h"

namespace splatrig {
namespace {

constexpr double kRotationTolerance = 1e-6;
// Below this many Gaussians per thread, starting threads costs more than it saves.
constexpr std::size_t kMinGaussiansPerThread = 16384;

std::string format_double(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// cos and sin of an angle in degrees, exact at multiples of 90.
std::array<double, 2> cos_sin_degrees(double degrees) {
  const double r = std::fmod(degrees, 360.0);  // exact
  if (r == 0.0) return {1.0, 0.0};
  if (r == 90.0 || r == -270.0) return {0.0, 1.0};
  if (r == 180.0 || r == -180.0) return {-1.0, 0.0};
  if (r == 270.0 || r == -90.0) return {0.0, -1.0};
  const double rad = r * (std::numbers::pi / 180.0);
  return {std::cos(rad), std::sin(rad)};
}

// Everything the per-Gaussian loops need, rounded to float once.
struct Kernel {
  std::array<float, 9> scaled_rotation{};  // [3, 3] row-major, s R
  std::array<float, 3> translation{};
  std::array<float, 9> rotation{};    // [3, 3] row-major, R (normals)
  std::array<float, 16> quat_left{};  // [4, 4] row-major, q -> q_R (x) q
  float delta_log_scale = 0.0f;
  bool rotate = false;  // R != I: quaternions, SH and normals change
  bool rescale = false;
  ShRotation sh;
};

Kernel make_kernel(const Similarity& xf) {
  Kernel k;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      k.scaled_rotation[i * 3 + j] = static_cast<float>(xf.scale * xf.rotation(i, j));
      k.rotation[i * 3 + j] = static_cast<float>(xf.rotation(i, j));
    }
    k.translation[i] = static_cast<float>(xf.translation[i]);
  }
  k.rotate = xf.rotation != Eigen::Matrix3d::Identity();
  k.rescale = xf.scale != 1.0;
  k.delta_log_scale = static_cast<float>(std::log(xf.scale));
  if (k.rotate) {
    k.quat_left = rotation_quat_left_matrix(xf.rotation);
    k.sh = make_sh_rotation(xf.rotation);
  }
  return k;
}

// v [n, 3] <- m v (+ t when given), rows [begin, end).
void mat3_rows(const std::array<float, 9>& m, const float* t, float* v, std::size_t begin,
               std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    float* p = v + i * 3;
    const float x = p[0], y = p[1], z = p[2];
    float ox = m[0] * x + m[1] * y + m[2] * z;
    float oy = m[3] * x + m[4] * y + m[5] * z;
    float oz = m[6] * x + m[7] * y + m[8] * z;
    if (t != nullptr) {
      ox += t[0];
      oy += t[1];
      oz += t[2];
    }
    p[0] = ox;
    p[1] = oy;
    p[2] = oz;
  }
}

void transform_range(const Kernel& k, GaussianCloud& cloud, std::size_t begin, std::size_t end) {
  mat3_rows(k.scaled_rotation, k.translation.data(), cloud.pos.data(), begin, end);
  if (k.rescale) {
    float* ls = cloud.log_scale.data();
    for (std::size_t i = begin * 3; i < end * 3; ++i) ls[i] += k.delta_log_scale;
  }
  if (!k.rotate) return;
  const std::array<float, 16>& m = k.quat_left;
  float* quat = cloud.quat_wxyz.data();
  for (std::size_t i = begin; i < end; ++i) {
    float* q = quat + i * 4;
    const float w = q[0], x = q[1], y = q[2], z = q[3];
    q[0] = m[0] * w + m[1] * x + m[2] * y + m[3] * z;
    q[1] = m[4] * w + m[5] * x + m[6] * y + m[7] * z;
    q[2] = m[8] * w + m[9] * x + m[10] * y + m[11] * z;
    q[3] = m[12] * w + m[13] * x + m[14] * y + m[15] * z;
  }
  if (!cloud.normal.empty()) mat3_rows(k.rotation, nullptr, cloud.normal.data(), begin, end);
  if (cloud.sh_degree > 0) {
    const std::size_t stride = static_cast<std::size_t>(cloud.rest_count()) * 3;
    rotate_sh_rest_batch(k.sh, cloud.sh_degree, cloud.sh_rest.data() + begin * stride, end - begin);
  }
}

}  // namespace

Status Similarity::validate() const {
  if (!std::isfinite(scale) || !(scale > 0.0)) {
    return usage_error("similarity scale must be finite and > 0, got " + format_double(scale));
  }
  if (!rotation.allFinite()) return usage_error("rotation matrix has a non-finite entry");
  if (!translation.allFinite()) return usage_error("translation has a non-finite component");
  const double orthonormal_error =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormal_error > kRotationTolerance) {
    return usage_error("rotation matrix is not orthonormal (max |R^T R - I| = " +
                       format_double(orthonormal_error) + ", tolerance " +
                       format_double(kRotationTolerance) + ")");
  }
  const double det = rotation.determinant();
  if (std::abs(det - 1.0) > kRotationTolerance) {
    return usage_error("rotation matrix has determinant " + format_double(det) +
                       "; only proper rotations (det +1) can be applied, a reflection cannot "
                       "be represented by Gaussian quaternions");
  }
  return Status::ok();
}

bool Similarity::is_identity() const {
  return scale == 1.0 && rotation == Eigen::Matrix3d::Identity() &&
         translation == Eigen::Vector3d::Zero();
}

Similarity compose(const Similarity& a, const Similarity& b) {
  Similarity out;
  out.scale = a.scale * b.scale;
  out.rotation = a.rotation * b.rotation;
  out.translation = a.scale * (a.rotation * b.translation) + a.translation;
  return out;
}

Similarity inverse(const Similarity& xf) {
  Similarity out;
  out.scale = 1.0 / xf.scale;
  out.rotation = xf.rotation.transpose();
  out.translation = -(out.rotation * xf.translation) / xf.scale;
  return out;
}

Eigen::Vector3d transform_point(const Similarity& xf, const Eigen::Vector3d& x) {
  return xf.scale * (xf.rotation * x) + xf.translation;
}

Result<Similarity> rotation_about(char axis, double degrees) {
  int index = -1;
  if (axis == 'x' || axis == 'X') index = 0;
  if (axis == 'y' || axis == 'Y') index = 1;
  if (axis == 'z' || axis == 'Z') index = 2;
  if (index < 0) {
    return usage_error(std::string("rotation axis must be x, y or z, got '") + axis + "'");
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v[index] = 1.0;
  return rotation_about(v, degrees);
}

Result<Similarity> rotation_about(const Eigen::Vector3d& axis, double degrees) {
  if (!std::isfinite(degrees)) {
    return usage_error("rotation angle must be finite, got " + format_double(degrees));
  }
  const double norm = axis.norm();
  if (!axis.allFinite() || !std::isfinite(norm) || norm == 0.0) {
    return usage_error("rotation axis must be a finite non-zero vector");
  }
  const Eigen::Vector3d u = axis / norm;
  const auto [c, s] = cos_sin_degrees(degrees);
  Eigen::Matrix3d cross;
  cross << 0, -u.z(), u.y(),  //
      u.z(), 0, -u.x(),       //
      -u.y(), u.x(), 0;
  // Rodrigues: R = c I + s [u]x + (1 - c) u u^T.
  Similarity xf;
  xf.rotation = c * Eigen::Matrix3d::Identity() + s * cross + (1.0 - c) * (u * u.transpose());
  return xf;
}

Similarity scale_by(double scale) {
  Similarity xf;
  xf.scale = scale;
  return xf;
}

Similarity translate_by(const Eigen::Vector3d& t) {
  Similarity xf;
  xf.translation = t;
  return xf;
}

std::array<double, 4> rotation_quat_wxyz(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;
  return {sign * q.w(), sign * q.x(), sign * q.y(), sign * q.z()};
}

std::array<float, 16> rotation_quat_left_matrix(const Eigen::Matrix3d& rotation) {
  const std::array<double, 4> q = rotation_quat_wxyz(rotation);
  const double a = q[0], b = q[1], c = q[2], d = q[3];
  const std::array<double, 16> left = {a, -b, -c, -d,  //
                                       b, a,  -d, c,   //
                                       c, d,  a,  -b,  //
                                       d, -c, b,  a};
  std::array<float, 16> m{};
  for (int i = 0; i < 16; ++i) m[i] = static_cast<float>(left[i]);
  return m;
}

Status apply_similarity(GaussianCloud& cloud, const Similarity& xf, int thread_count) {
  if (Status s = xf.validate(); !s) return s;
  if (Status s = cloud.validate(); !s) return s;
  if (xf.is_identity()) return Status::ok();
  const Kernel kernel = make_kernel(xf);
  detail::parallel_for(
      cloud.size(), thread_count, kMinGaussiansPerThread,
      [&](std::size_t begin, std::size_t end) { transform_range(kernel, cloud, begin, end); });
  return Status::ok();
}

}  // namespace splatrig
