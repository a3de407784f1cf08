// Real Wigner matrices for the 3DGS SH basis, and applying them to sh_rest.
//
// Band 1 is analytic: Y_1(d) = C1 * P d with P the signed permutation (x, y, z) -> (-y, z, -x),
// so D_1 = P R P^T. Bands 2 and 3 are fitted: with A = [Y_l(d_1) .. Y_l(d_n)] at fixed sample
// directions and B = [Y_l(R d_1) .. Y_l(R d_n)], the exact D_l solves D_l A = B, and since A has
// full row rank D_l = B A^+ with A^+ = A^T (A A^T)^-1 computed once. The samples are a
// Fibonacci sphere, for which A A^T is close to a multiple of the identity (well conditioned).
// The quaternion path (rotate_sh_rest_quat) builds no matrix at all: z-y-z angles read off the
// quaternion and fixed sparse band matrices, see the header; tested against the fitted matrices.
#include "splatrig/core/sh_rotation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <numbers>
#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/sh.h"
#include "splatrig/core/simd_dispatch.h"

namespace splatrig {
namespace {

constexpr int kSampleCount = 32;
constexpr double kSnapTolerance = 1e-13;

int band_size(int band) {
  return 2 * band + 1;
}

// Index of the band's first function in sh_basis().
int band_first_basis_index(int band) {
  return band * band;
}

std::array<double, 3> fibonacci_direction(int i) {
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - (2.0 * i + 1.0) / kSampleCount;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = golden_angle * i;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// [2l+1, n]: the band-l basis at each direction (columns).
Eigen::MatrixXd band_basis_matrix(int band,
                                  const std::array<std::array<double, 3>, kSampleCount>& dirs) {
  Eigen::MatrixXd a(band_size(band), kSampleCount);
  for (int i = 0; i < kSampleCount; ++i) {
    const std::array<double, kShMaxCoeffs> y = sh_basis(band, dirs[i]);
    for (int m = 0; m < band_size(band); ++m) a(m, i) = y[band_first_basis_index(band) + m];
  }
  return a;
}

struct FitTables {
  std::array<std::array<double, 3>, kSampleCount> dirs;
  std::array<Eigen::MatrixXd, kMaxShDegree + 1> pinv;  // [n, 2l+1] per band 2..3
};

const FitTables& fit_tables() {
  static const FitTables tables = [] {
    FitTables t;
    for (int i = 0; i < kSampleCount; ++i) t.dirs[i] = fibonacci_direction(i);
    for (int band = 2; band <= kMaxShDegree; ++band) {
      const Eigen::MatrixXd a = band_basis_matrix(band, t.dirs);
      const Eigen::MatrixXd gram = a * a.transpose();
      t.pinv[band] =
          a.transpose() * gram.ldlt().solve(Eigen::MatrixXd::Identity(gram.rows(), gram.cols()));
    }
    return t;
  }();
  return tables;
}

Eigen::MatrixXd band1_rotation(const Eigen::Matrix3d& rotation) {
  Eigen::Matrix3d p;
  p << 0, -1, 0,  //
      0, 0, 1,    //
      -1, 0, 0;
  return p * rotation * p.transpose();
}

template <std::size_t kCount>
void pack_snapped(const Eigen::MatrixXd& d, std::array<float, kCount>& out) {
  const auto n = static_cast<int>(d.rows());
  assert(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) == kCount);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double v = d(i, j);
      if (std::abs(v) < kSnapTolerance) v = 0.0;
      if (std::abs(v - 1.0) < kSnapTolerance) v = 1.0;
      if (std::abs(v + 1.0) < kSnapTolerance) v = -1.0;
      out[static_cast<std::size_t>(i * n + j)] = static_cast<float>(v);
    }
  }
}

// c [M, 3] <- D [M, M] * c, in place, one Gaussian: the plain path, and the reference the
// batch path is tested against.
template <int M>
void rotate_band_reference(const float* d, float* c) {
  float in[M * 3];
  for (int k = 0; k < M * 3; ++k) in[k] = c[k];
  for (int i = 0; i < M; ++i) {
    float r = 0.0f, g = 0.0f, b = 0.0f;
    for (int j = 0; j < M; ++j) {
      const float w = d[i * M + j];
      r += w * in[j * 3 + 0];
      g += w * in[j * 3 + 1];
      b += w * in[j * 3 + 2];
    }
    c[i * 3 + 0] = r;
    c[i * 3 + 1] = g;
    c[i * 3 + 2] = b;
  }
}

// Float offsets of each band inside one Gaussian's sh_rest block.
constexpr int kBand1Offset = 0;
constexpr int kBand2Offset = 3 * 3;
constexpr int kBand3Offset = kBand2Offset + 5 * 3;

// Coefficients in lanes: G Gaussians at once, W = 4 G float lanes per coefficient (a GCC /
// Clang vector). Lanes 4 g .. 4 g + 3 hold Gaussian g's (r, g, b) and a 4th lane that is
// computed and thrown away (loaded as 4 floats at stride 3, the next coefficient's red). G = 1 is
// the one-Gaussian form; G = 2 fills AVX2's 8 lanes (two SSE operations each in the baseline
// build). Each lane's arithmetic is the same whatever G, so the bytes are too. 8-lane vectors are
// only passed by reference (no ABI concerns).
template <int W>
struct VecOf;
template <>
struct VecOf<4> {
  typedef float type __attribute__((vector_size(16)));
};
template <>
struct VecOf<8> {
  typedef float type __attribute__((vector_size(32)));
};
template <int W>
using VecW = typename VecOf<W>::type;

// Loads and stores of n coefficients of Gaussians c[0, W / 4): all loads happen before any
// store, so a rotation works in place, and nothing outside a Gaussian's own floats is written
// (the last coefficient is loaded and stored as 3 floats; ascending overlapping stores, so
// coefficient j's 4th lane is overwritten by coefficient j + 1).
//
// One Gaussian's coefficient j as 4 lanes: 4 floats (kLast: 3 and a zero, for the last one).
template <bool kLast>
[[gnu::always_inline]] inline VecW<4> load4(const float* c, int j) {
  VecW<4> v = {0.0f, 0.0f, 0.0f, 0.0f};
  std::memcpy(&v, c + 3 * j, (kLast ? 3 : 4) * sizeof(float));
  return v;
}

template <bool kLast>
[[gnu::always_inline]] inline void store4(const VecW<4>& v, int j, float* c) {
  std::memcpy(c + 3 * j, &v, (kLast ? 3 : 4) * sizeof(float));
}

// The 8-lane vectors are put together from (and split into) two 4-lane halves in registers:
// two 16-byte stores and one 32-byte load of the same stack slot stall the load.
template <int W, bool kLast>
[[gnu::always_inline]] inline void load_lane(float* const* c, int j, VecW<W>& x) {
  if constexpr (W == 4) {
    x = load4<kLast>(c[0], j);
  } else {
    const VecW<4> lo = load4<kLast>(c[0], j), hi = load4<kLast>(c[1], j);
    x = __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7);
  }
}

template <int W, bool kLast>
[[gnu::always_inline]] inline void store_lane(const VecW<W>& x, int j, float* const* c) {
  if constexpr (W == 4) {
    store4<kLast>(x, j, c[0]);
  } else {
    store4<kLast>(__builtin_shufflevector(x, x, 0, 1, 2, 3), j, c[0]);
    store4<kLast>(__builtin_shufflevector(x, x, 4, 5, 6, 7), j, c[1]);
  }
}

template <int W>
[[gnu::always_inline]] inline void load_lanes(float* const* c, int n, VecW<W>* x) {
  for (int j = 0; j < n - 1; ++j) load_lane<W, false>(c, j, x[j]);
  load_lane<W, true>(c, n - 1, x[n - 1]);
}

template <int W>
[[gnu::always_inline]] inline void store_lanes(const VecW<W>* x, int n, float* const* c) {
  for (int j = 0; j < n - 1; ++j) store_lane<W, false>(x[j], j, c);
  store_lane<W, true>(x[n - 1], n - 1, c);
}

// The batch path: each band's matrix entries broadcast to W lanes once per batch, one packed
// multiply-add per entry instead of three scalar ones.
template <int M, int W>
[[gnu::always_inline]] inline void rotate_band_lanes(const VecW<W>* d, float* const* c) {
  VecW<W> x[M];
  load_lanes<W>(c, M, x);
  VecW<W> acc[M] = {};
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j) acc[i] += d[i * M + j] * x[j];
  store_lanes<W>(acc, M, c);
}

template <std::size_t kCount, int W>
[[gnu::always_inline]] inline void broadcast(const std::array<float, kCount>& d, VecW<W>* out) {
  for (std::size_t k = 0; k < kCount; ++k)
    for (int l = 0; l < W; ++l) out[k][l] = d[k];
}

// Gaussians [0, count), two at a time (and the last one alone when count is odd).
template <int kDegree, int W>
[[gnu::always_inline]] inline void rotate_batch_impl(const ShRotation& rot, float* sh_rest,
                                                     std::size_t count) {
  constexpr std::size_t stride = static_cast<std::size_t>(sh_rest_count(kDegree)) * 3;
  VecW<W> d1[9], d2[25], d3[49];
  broadcast<9, W>(rot.band1, d1);
  if constexpr (kDegree >= 2) broadcast<25, W>(rot.band2, d2);
  if constexpr (kDegree >= 3) broadcast<49, W>(rot.band3, d3);
  constexpr std::size_t kGaussians = W / 4;
  std::size_t g = 0;
  for (; g + kGaussians <= count; g += kGaussians) {
    // Band b of Gaussians g .. g + kGaussians - 1.
    const auto band = [&](int offset, float** c) {
      for (std::size_t k = 0; k < kGaussians; ++k) c[k] = sh_rest + (g + k) * stride + offset;
    };
    float* c[kGaussians];
    band(kBand1Offset, c);
    rotate_band_lanes<3, W>(d1, c);
    if constexpr (kDegree >= 2) {
      band(kBand2Offset, c);
      rotate_band_lanes<5, W>(d2, c);
    }
    if constexpr (kDegree >= 3) {
      band(kBand3Offset, c);
      rotate_band_lanes<7, W>(d3, c);
    }
  }
  if constexpr (W > 4) {
    if (g < count) rotate_batch_impl<kDegree, 4>(rot, sh_rest + g * stride, count - g);
  }
}

template <int kDegree>
SPLATRIG_AVX2 void rotate_batch_avx2(const ShRotation& rot, float* sh_rest, std::size_t count) {
  rotate_batch_impl<kDegree, 8>(rot, sh_rest, count);
}

template <int kDegree>
void rotate_batch(const ShRotation& rot, float* sh_rest, std::size_t count) {
  if (detail::simd_avx2())
    rotate_batch_avx2<kDegree>(rot, sh_rest, count);
  else
    rotate_batch_impl<kDegree, 4>(rot, sh_rest, count);
}

// ---------------------------------------------------------------- quaternion path
//
// rotate_sh_rest_quat: D_l(R) = Z_l(alpha) J_l Z_l(beta) J_l^T Z_l(gamma) applied as five cheap
// steps (see the header). Coefficients are 4-lane vectors as in the batch path.

// cos and sin of m * theta for m = 1..3 from cos and sin of theta.
void angle_multiples(float c, float s, std::array<float, 3>& cm, std::array<float, 3>& sm) {
  cm[0] = c;
  sm[0] = s;
  cm[1] = c * c - s * s;
  sm[1] = 2.0f * c * s;
  cm[2] = cm[1] * c - sm[1] * s;
  sm[2] = sm[1] * c + cm[1] * s;
}

// A rotation's cos and sin of m * angle per lane: [m - 1].
template <int W>
struct ZyzLanes {
  VecW<W> cos_alpha[3], sin_alpha[3], cos_beta[3], sin_beta[3], cos_gamma[3], sin_gamma[3];
};

template <int W>
[[gnu::always_inline]] inline void spread(const std::array<float, 3>& v, int g, VecW<W>* out) {
  for (int m = 0; m < 3; ++m)
    for (int l = 0; l < 4; ++l) out[m][4 * g + l] = v[static_cast<std::size_t>(m)];
}

template <int W>
[[gnu::always_inline]] inline void spread(const ShQuatRotation& r, int g, ZyzLanes<W>& z) {
  spread<W>(r.cos_alpha, g, z.cos_alpha);
  spread<W>(r.sin_alpha, g, z.sin_alpha);
  spread<W>(r.cos_beta, g, z.cos_beta);
  spread<W>(r.sin_beta, g, z.sin_beta);
  spread<W>(r.cos_gamma, g, z.cos_gamma);
  spread<W>(r.sin_gamma, g, z.sin_gamma);
}

// Z_l: the basis function of order -m (a sin(m phi) one, index l - m) and of order m (cos, index
// l + m) in the 3DGS basis share their magnitude and sign, so rotating about z by theta maps
// coefficients (s, c) to (cos s + sin c, cos c - sin s).
template <int L, int W>
[[gnu::always_inline]] inline void rotate_z(const VecW<W>* cm, const VecW<W>* sm, VecW<W>* x) {
  for (int m = 1; m <= L; ++m) {
    const VecW<W> vs = x[L - m], vc = x[L + m];
    x[L - m] = cm[m - 1] * vs + sm[m - 1] * vc;
    x[L + m] = cm[m - 1] * vc - sm[m - 1] * vs;
  }
}

// J_l = D_l(Rx(-90 deg)), read off sh_band_rotation: J_1 is the signed permutation
// (c0, c1, c2) -> (-c1, c0, c2); J_2 and J_3 have entries +-1, 1/2, sqrt(3)/2 and sqrt(10)/4,
// sqrt(6)/4, sqrt(15)/4, 1/4 (the tests compare the whole product with sh_band_rotation).
constexpr float kHalf = 0.5f;
constexpr float kSqrt3Over2 = 0.86602540378443865f;
constexpr float kSqrt10Over4 = 0.79056941504209483f;
constexpr float kSqrt6Over4 = 0.61237243569579452f;
constexpr float kSqrt15Over4 = 0.96824583655185422f;
constexpr float kQuarter = 0.25f;

// x <- J_1 x (transpose = false) or J_1^T x.
template <bool kTranspose, int W>
[[gnu::always_inline]] inline void apply_j1(VecW<W>* x) {
  const VecW<W> c0 = x[0], c1 = x[1];
  x[0] = kTranspose ? c1 : -c1;
  x[1] = kTranspose ? -c0 : c0;
}

template <bool kTranspose, int W>
[[gnu::always_inline]] inline void apply_j2(VecW<W>* x) {
  const VecW<W> c0 = x[0], c1 = x[1], c2 = x[2], c3 = x[3], c4 = x[4];
  x[0] = kTranspose ? c3 : -c3;
  x[1] = -c1;
  x[2] = -kHalf * c2 - kSqrt3Over2 * c4;
  x[3] = kTranspose ? -c0 : c0;
  x[4] = -kSqrt3Over2 * c2 + kHalf * c4;
}

template <bool kTranspose, int W>
[[gnu::always_inline]] inline void apply_j3(VecW<W>* x) {
  constexpr float a = kSqrt10Over4, b = kSqrt6Over4, p = kSqrt15Over4, q = kQuarter;
  const VecW<W> c0 = x[0], c1 = x[1], c2 = x[2], c3 = x[3], c4 = x[4], c5 = x[5], c6 = x[6];
  if constexpr (!kTranspose) {
    x[0] = a * c3 - b * c5;
    x[2] = b * c3 + a * c5;
    x[3] = -a * c0 - b * c2;
    x[5] = b * c0 - a * c2;
  } else {
    x[0] = -a * c3 + b * c5;
    x[2] = -b * c3 - a * c5;
    x[3] = a * c0 + b * c2;
    x[5] = -b * c0 + a * c2;
  }
  x[1] = -c1;
  x[4] = -q * c4 - p * c6;
  x[6] = -p * c4 + q * c6;
}

// Band L by all five steps (kGeneral), or by Z(alpha) alone (about_z: kAboutZ).
template <int L, int W>
[[gnu::always_inline]] inline void rotate_band_zyz(const ZyzLanes<W>& r, bool about_z, VecW<W>* x) {
  if (about_z) {
    rotate_z<L, W>(r.cos_alpha, r.sin_alpha, x);
    return;
  }
  rotate_z<L, W>(r.cos_gamma, r.sin_gamma, x);
  if constexpr (L == 1) apply_j1<true, W>(x);
  if constexpr (L == 2) apply_j2<true, W>(x);
  if constexpr (L == 3) apply_j3<true, W>(x);
  rotate_z<L, W>(r.cos_beta, r.sin_beta, x);
  if constexpr (L == 1) apply_j1<false, W>(x);
  if constexpr (L == 2) apply_j2<false, W>(x);
  if constexpr (L == 3) apply_j3<false, W>(x);
  rotate_z<L, W>(r.cos_alpha, r.sin_alpha, x);
}

// Gaussians sh_rest[0, W / 4) (distinct blocks), each by its lanes of r, in place.
template <int kDegree, int W>
[[gnu::always_inline]] inline void rotate_quat(const ZyzLanes<W>& r, bool about_z,
                                               float* const* sh_rest) {
  constexpr int n = sh_rest_count(kDegree);
  VecW<W> x[n];
  load_lanes<W>(sh_rest, n, x);
  rotate_band_zyz<1, W>(r, about_z, x);
  if constexpr (kDegree >= 2) rotate_band_zyz<2, W>(r, about_z, x + 3);
  if constexpr (kDegree >= 3) rotate_band_zyz<3, W>(r, about_z, x + 8);
  store_lanes<W>(x, n, sh_rest);
}

template <int W>
[[gnu::always_inline]] inline void rotate_quat_degree(const ZyzLanes<W>& r, bool about_z,
                                                      int degree, float* const* sh_rest) {
  switch (degree) {
    case 1:
      rotate_quat<1, W>(r, about_z, sh_rest);
      break;
    case 2:
      rotate_quat<2, W>(r, about_z, sh_rest);
      break;
    default:
      rotate_quat<3, W>(r, about_z, sh_rest);
      break;
  }
}

// One Gaussian (any kind but kIdentity).
void rotate_quat_one(const ShQuatRotation& rot, int degree, float* sh_rest) {
  ZyzLanes<4> r;
  spread<4>(rot, 0, r);
  rotate_quat_degree<4>(r, rot.kind == ShQuatRotation::Kind::kAboutZ, degree, &sh_rest);
}

// Two Gaussians, both kGeneral, in 8 lanes.
[[gnu::always_inline]] inline void rotate_quat_two_impl(const ShQuatRotation& a,
                                                        const ShQuatRotation& b, int degree,
                                                        float* const* sh_rest) {
  ZyzLanes<8> r;
  spread<8>(a, 0, r);
  spread<8>(b, 1, r);
  rotate_quat_degree<8>(r, false, degree, sh_rest);
}

SPLATRIG_AVX2 void rotate_quat_two_avx2(const ShQuatRotation& a, const ShQuatRotation& b,
                                        int degree, float* const* sh_rest) {
  rotate_quat_two_impl(a, b, degree, sh_rest);
}

}  // namespace

Eigen::MatrixXd sh_band_rotation(const Eigen::Matrix3d& rotation, int band) {
  assert(band >= 1 && band <= kMaxShDegree);
  if (band == 1) return band1_rotation(rotation);
  if (band < 1 || band > kMaxShDegree) return Eigen::MatrixXd::Zero(1, 1);
  const FitTables& tables = fit_tables();
  std::array<std::array<double, 3>, kSampleCount> rotated;
  for (int i = 0; i < kSampleCount; ++i) {
    const Eigen::Vector3d d(tables.dirs[i][0], tables.dirs[i][1], tables.dirs[i][2]);
    const Eigen::Vector3d rd = rotation * d;
    rotated[i] = {rd.x(), rd.y(), rd.z()};
  }
  return band_basis_matrix(band, rotated) * tables.pinv[band];
}

ShRotation make_sh_rotation(const Eigen::Matrix3d& rotation) {
  ShRotation rot;
  pack_snapped(sh_band_rotation(rotation, 1), rot.band1);
  pack_snapped(sh_band_rotation(rotation, 2), rot.band2);
  pack_snapped(sh_band_rotation(rotation, 3), rot.band3);
  return rot;
}

void rotate_sh_rest(const ShRotation& rot, int degree, float* sh_rest) {
  assert(degree >= 0 && degree <= kMaxShDegree);
  if (degree >= 1) rotate_band_reference<3>(rot.band1.data(), sh_rest + kBand1Offset);
  if (degree >= 2) rotate_band_reference<5>(rot.band2.data(), sh_rest + kBand2Offset);
  if (degree >= 3) rotate_band_reference<7>(rot.band3.data(), sh_rest + kBand3Offset);
}

void rotate_sh_rest_batch(const ShRotation& rot, int degree, float* sh_rest, std::size_t count) {
  assert(degree >= 0 && degree <= kMaxShDegree);
  switch (degree) {
    case 1:
      rotate_batch<1>(rot, sh_rest, count);
      break;
    case 2:
      rotate_batch<2>(rot, sh_rest, count);
      break;
    case 3:
      rotate_batch<3>(rot, sh_rest, count);
      break;
    default:
      break;  // degree 0: nothing to rotate
  }
}

namespace {

// Below this cb^2 sb^2 / |q|^4 (cb sb under 1e-15 |q|^2), beta counts as 0 or pi.
constexpr float kQuatTiny = 1e-30f;

inline void build_quat_rotation(const std::array<float, 4>& quat_wxyz, ShQuatRotation& r) {
  // q = qz(alpha) qy(beta) qz(gamma) = (cb cos s, -sb sin d, sb cos d, cb sin s) (unit q) with
  // cb = cos(beta / 2), sb = sin(beta / 2), both >= 0, s = (alpha + gamma) / 2 and
  // d = (alpha - gamma) / 2. So e^(i s) = (w + i z) / cb, e^(i d) = (y - i x) / sb, and
  // e^(i alpha) = e^(i s) e^(i d), e^(i gamma) = e^(i s) e^(-i d) share the divisor cb sb:
  // one square root. When cb sb vanishes, s or d is undefined but has no effect on R (it
  // enters D scaled by cb or sb), so any value does.
  r.kind = ShQuatRotation::Kind::kIdentity;
  const float w = quat_wxyz[0], x = quat_wxyz[1], y = quat_wxyz[2], z = quat_wxyz[3];
  const float cb2 = w * w + z * z, sb2 = x * x + y * y;
  const float n2 = cb2 + sb2;
  if (!(n2 > 0.0f)) return;  // kIdentity
  const float p = cb2 * sb2;
  if (p > kQuatTiny * n2 * n2) {
    const float root = std::sqrt(p);
    const float inv = 1.0f / (root * n2);
    const float inv_root = n2 * inv, inv_n2 = root * inv;
    r.kind = ShQuatRotation::Kind::kGeneral;
    angle_multiples((w * y + z * x) * inv_root, (z * y - w * x) * inv_root, r.cos_alpha,
                    r.sin_alpha);
    angle_multiples((w * y - z * x) * inv_root, (z * y + w * x) * inv_root, r.cos_gamma,
                    r.sin_gamma);
    angle_multiples((cb2 - sb2) * inv_n2, 2.0f * root * inv_n2, r.cos_beta, r.sin_beta);
    return;
  }
  if (sb2 <= cb2) {
    // beta = 0: R = Rz(alpha + gamma) = Rz(2 s), e^(2 i s) = (w + i z)^2 / cb^2.
    if (x == 0.0f && y == 0.0f && z == 0.0f) return;  // exactly the identity
    r.kind = ShQuatRotation::Kind::kAboutZ;
    angle_multiples((w * w - z * z) / cb2, 2.0f * w * z / cb2, r.cos_alpha, r.sin_alpha);
    return;
  }
  // beta = pi: take s = 0, so alpha = d and gamma = -d.
  const float inv_sb = 1.0f / std::sqrt(sb2);
  r.kind = ShQuatRotation::Kind::kGeneral;
  angle_multiples(y * inv_sb, -x * inv_sb, r.cos_alpha, r.sin_alpha);
  angle_multiples(y * inv_sb, x * inv_sb, r.cos_gamma, r.sin_gamma);
  angle_multiples(-1.0f, 0.0f, r.cos_beta, r.sin_beta);
}

#if defined(__SSE2__)
// The general case of build_quat_rotation for four quaternions at once, one per lane, with the
// same operations in the same order (IEEE add, sub, mul, div and sqrt round alike in scalar and
// packed form, so each lane's bytes are build_quat_rotation's). Lanes that are not general
// (zero, beta = 0 or pi, NaN) go through build_quat_rotation itself. Every quaternion takes this
// path, whatever its position in a batch (the group is padded), so results never depend on
// how a caller batches them.
void build_quat_rotations4(const std::array<float, 4>* quat_wxyz, std::size_t n,
                           ShQuatRotation* out) {
  assert(n >= 1 && n <= 4);
  std::array<float, 4> q[4] = {{1, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}};
  for (std::size_t j = 0; j < n; ++j) q[j] = quat_wxyz[j];
  __m128 w = _mm_loadu_ps(q[0].data()), x = _mm_loadu_ps(q[1].data());
  __m128 y = _mm_loadu_ps(q[2].data()), z = _mm_loadu_ps(q[3].data());
  _MM_TRANSPOSE4_PS(w, x, y, z);
  const __m128 cb2 = _mm_add_ps(_mm_mul_ps(w, w), _mm_mul_ps(z, z));
  const __m128 sb2 = _mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y));
  const __m128 n2 = _mm_add_ps(cb2, sb2);
  const __m128 p = _mm_mul_ps(cb2, sb2);
  const int general =
      _mm_movemask_ps(_mm_cmpgt_ps(p, _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(kQuatTiny), n2), n2)));
  const __m128 root = _mm_sqrt_ps(p);
  const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), _mm_mul_ps(root, n2));
  const __m128 inv_root = _mm_mul_ps(n2, inv), inv_n2 = _mm_mul_ps(root, inv);
  const __m128 wy = _mm_mul_ps(w, y), zx = _mm_mul_ps(z, x), zy = _mm_mul_ps(z, y),
               wx = _mm_mul_ps(w, x);
  // [angle][cos/sin][m - 1], angles alpha, beta, gamma.
  __m128 v[3][2][3];
  v[0][0][0] = _mm_mul_ps(_mm_add_ps(wy, zx), inv_root);
  v[0][1][0] = _mm_mul_ps(_mm_sub_ps(zy, wx), inv_root);
  v[1][0][0] = _mm_mul_ps(_mm_sub_ps(cb2, sb2), inv_n2);
  v[1][1][0] = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(2.0f), root), inv_n2);
  v[2][0][0] = _mm_mul_ps(_mm_sub_ps(wy, zx), inv_root);
  v[2][1][0] = _mm_mul_ps(_mm_add_ps(zy, wx), inv_root);
  for (auto& a : v) {  // angle_multiples
    const __m128 c = a[0][0], s = a[1][0];
    a[0][1] = _mm_sub_ps(_mm_mul_ps(c, c), _mm_mul_ps(s, s));
    a[1][1] = _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(2.0f), c), s);
    a[0][2] = _mm_sub_ps(_mm_mul_ps(a[0][1], c), _mm_mul_ps(a[1][1], s));
    a[1][2] = _mm_add_ps(_mm_mul_ps(a[1][1], c), _mm_mul_ps(a[0][1], s));
  }
  alignas(16) float lanes[3][2][3][4];
  for (int a = 0; a < 3; ++a)
    for (int cs = 0; cs < 2; ++cs)
      for (int m = 0; m < 3; ++m) _mm_store_ps(lanes[a][cs][m], v[a][cs][m]);
  for (std::size_t j = 0; j < n; ++j) {
    ShQuatRotation& r = out[j];
    if (!(general & (1 << j))) {
      build_quat_rotation(q[j], r);
      continue;
    }
    r.kind = ShQuatRotation::Kind::kGeneral;
    std::array<float, 3>* dst[3][2] = {
        {&r.cos_alpha, &r.sin_alpha}, {&r.cos_beta, &r.sin_beta}, {&r.cos_gamma, &r.sin_gamma}};
    for (int a = 0; a < 3; ++a)
      for (int cs = 0; cs < 2; ++cs)
        for (int m = 0; m < 3; ++m) (*dst[a][cs])[static_cast<std::size_t>(m)] = lanes[a][cs][m][j];
  }
}
#endif

void build_quat_rotations(const std::array<float, 4>* quat_wxyz, std::size_t n,
                          ShQuatRotation* out) {
#if defined(__SSE2__)
  for (std::size_t i = 0; i < n; i += 4)
    build_quat_rotations4(quat_wxyz + i, std::min<std::size_t>(4, n - i), out + i);
#else
  for (std::size_t i = 0; i < n; ++i) build_quat_rotation(quat_wxyz[i], out[i]);
#endif
}

}  // namespace

ShQuatRotation make_sh_quat_rotation(const std::array<float, 4>& quat_wxyz) {
  ShQuatRotation r;
  build_quat_rotations(&quat_wxyz, 1, &r);
  return r;
}

void make_sh_quat_rotations(std::span<const std::array<float, 4>> quat_wxyz,
                            std::span<ShQuatRotation> out) {
  assert(quat_wxyz.size() == out.size());
  build_quat_rotations(quat_wxyz.data(), std::min(quat_wxyz.size(), out.size()), out.data());
}

void rotate_sh_rest(const ShQuatRotation& rot, int degree, float* sh_rest) {
  assert(degree >= 0 && degree <= kMaxShDegree);
  if (degree < 1 || rot.kind == ShQuatRotation::Kind::kIdentity) return;
  rotate_quat_one(rot, degree, sh_rest);
}

void rotate_sh_rest_each(std::span<const ShQuatRotation> rot, int degree,
                         std::span<float* const> sh_rest) {
  assert(degree >= 0 && degree <= kMaxShDegree);
  assert(rot.size() == sh_rest.size());
  if (degree < 1) return;
  const std::size_t n = std::min(rot.size(), sh_rest.size());
  const bool avx2 = detail::simd_avx2();
  constexpr auto kGeneral = ShQuatRotation::Kind::kGeneral;
  std::size_t j = 0;
  while (j < n) {
    if (j + 1 < n && rot[j].kind == kGeneral && rot[j + 1].kind == kGeneral) {
      if (avx2)
        rotate_quat_two_avx2(rot[j], rot[j + 1], degree, sh_rest.data() + j);
      else
        rotate_quat_two_impl(rot[j], rot[j + 1], degree, sh_rest.data() + j);
      j += 2;
      continue;
    }
    rotate_sh_rest(rot[j], degree, sh_rest[j]);
    ++j;
  }
}

void rotate_sh_rest_quat(const std::array<float, 4>& quat_wxyz, int degree, float* sh_rest) {
  rotate_sh_rest(make_sh_quat_rotation(quat_wxyz), degree, sh_rest);
}

}  // namespace splatrig
