// SH Wigner matrices: the defining invariant (rotated coefficients seen from R d equal the
// originals seen from d), orthogonality, identity, composition, and a pinned quarter turn.
#include "splatrig/core/sh_rotation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <span>
#include <vector>

#include "splatrig/core/sh.h"
#include "splatrig/core/simd_dispatch.h"

namespace splatrig {
namespace {

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

std::array<float, 3> to_float(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

Eigen::VectorXd band_basis(int band, const Eigen::Vector3d& d) {
  const auto y = sh_basis(band, {d.x(), d.y(), d.z()});
  Eigen::VectorXd out(2 * band + 1);
  for (int m = 0; m < 2 * band + 1; ++m) out[m] = y[band * band + m];
  return out;
}

// The invariant a rotated splat must satisfy, through the float path the cloud uses.
void check_invariance(int degree, const Eigen::Matrix3d& rotation, std::mt19937& rng, int trials) {
  std::uniform_real_distribution<float> coeff(-1.0f, 1.0f);
  const ShRotation rot = make_sh_rotation(rotation);
  const int k = sh_rest_count(degree);
  for (int trial = 0; trial < trials; ++trial) {
    std::array<float, 3> dc{};
    for (float& v : dc) v = coeff(rng);
    std::vector<float> rest(static_cast<std::size_t>(k) * 3);
    for (float& v : rest) v = coeff(rng);
    std::vector<float> rotated = rest;
    rotate_sh_rest(rot, degree, rotated.data());
    for (int s = 0; s < 8; ++s) {
      const Eigen::Vector3d d = random_unit(rng);
      const auto before = eval_sh(degree, dc.data(), rest.data(), to_float(d));
      const auto after = eval_sh(degree, dc.data(), rotated.data(), to_float(rotation * d));
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(after[c], before[c], 1e-5) << "degree " << degree << " trial " << trial;
    }
  }
}

TEST(ShRotation, RandomRotationsKeepTheColourInTheRotatedDirection) {
  std::mt19937 rng(12345);
  for (int degree = 1; degree <= kMaxShDegree; ++degree) {
    for (int r = 0; r < 100; ++r) check_invariance(degree, random_rotation(rng), rng, 5);
  }
}

TEST(ShRotation, ReflectionsAlsoSatisfyTheInvariant) {
  // Documented: the matrices are right for det -1 too (the cloud transform rejects those only
  // because quaternions cannot carry them).
  std::mt19937 rng(99);
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  for (int degree = 1; degree <= kMaxShDegree; ++degree)
    check_invariance(degree, random_rotation(rng) * mirror, rng, 50);
}

TEST(ShRotation, DefiningPropertyHoldsInDoubleAtRandomDirections) {
  std::mt19937 rng(3);
  for (int band = 1; band <= 3; ++band) {
    for (int r = 0; r < 50; ++r) {
      const Eigen::Matrix3d rotation = random_rotation(rng);
      const Eigen::MatrixXd d_band = sh_band_rotation(rotation, band);
      ASSERT_EQ(d_band.rows(), 2 * band + 1);
      ASSERT_EQ(d_band.cols(), 2 * band + 1);
      for (int s = 0; s < 10; ++s) {
        const Eigen::Vector3d d = random_unit(rng);
        const Eigen::VectorXd err = band_basis(band, rotation * d) - d_band * band_basis(band, d);
        EXPECT_LT(err.cwiseAbs().maxCoeff(), 1e-12) << "band " << band;
      }
    }
  }
}

TEST(ShRotation, WignerMatricesAreOrthogonal) {
  std::mt19937 rng(5);
  for (int r = 0; r < 50; ++r) {
    const Eigen::Matrix3d rotation = random_rotation(rng);
    for (int band = 1; band <= 3; ++band) {
      const Eigen::MatrixXd d = sh_band_rotation(rotation, band);
      const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(d.rows(), d.cols());
      EXPECT_LT((d * d.transpose() - eye).cwiseAbs().maxCoeff(), 1e-12) << "band " << band;
      EXPECT_NEAR(d.determinant(), 1.0, 1e-12) << "band " << band;
    }
    // The float copies used per Gaussian.
    const ShRotation rot = make_sh_rotation(rotation);
    const Eigen::Map<const Eigen::Matrix<float, 7, 7, Eigen::RowMajor>> d3(rot.band3.data());
    EXPECT_LT((d3 * d3.transpose() - Eigen::Matrix<float, 7, 7>::Identity()).cwiseAbs().maxCoeff(),
              1e-6f);
  }
}

TEST(ShRotation, IdentityRotationIsExactlyTheIdentity) {
  const ShRotation rot = make_sh_rotation(Eigen::Matrix3d::Identity());
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) {
      if (i < 3 && j < 3) {
        EXPECT_EQ(rot.band1[i * 3 + j], i == j ? 1.0f : 0.0f);
      }
      if (i < 5 && j < 5) {
        EXPECT_EQ(rot.band2[i * 5 + j], i == j ? 1.0f : 0.0f);
      }
      EXPECT_EQ(rot.band3[i * 7 + j], i == j ? 1.0f : 0.0f);
    }
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> coeff(-3.0f, 3.0f);
  std::vector<float> rest(45);
  for (float& v : rest) v = coeff(rng);
  std::vector<float> rotated = rest;
  rotate_sh_rest(rot, 3, rotated.data());
  for (std::size_t i = 0; i < rest.size(); ++i) EXPECT_EQ(rotated[i], rest[i]) << i;
}

TEST(ShRotation, CompositionIsTheProductOfTheMatrices) {
  std::mt19937 rng(11);
  for (int r = 0; r < 50; ++r) {
    const Eigen::Matrix3d a = random_rotation(rng), b = random_rotation(rng);
    for (int band = 1; band <= 3; ++band) {
      const Eigen::MatrixXd ab = sh_band_rotation(a * b, band);
      const Eigen::MatrixXd product = sh_band_rotation(a, band) * sh_band_rotation(b, band);
      EXPECT_LT((ab - product).cwiseAbs().maxCoeff(), 1e-12) << "band " << band;
    }
    // And through the float path: rotating by b then a equals rotating by a b.
    std::uniform_real_distribution<float> coeff(-1.0f, 1.0f);
    std::vector<float> rest(45);
    for (float& v : rest) v = coeff(rng);
    std::vector<float> twice = rest, once = rest;
    rotate_sh_rest(make_sh_rotation(b), 3, twice.data());
    rotate_sh_rest(make_sh_rotation(a), 3, twice.data());
    rotate_sh_rest(make_sh_rotation(a * b), 3, once.data());
    for (std::size_t i = 0; i < rest.size(); ++i) EXPECT_NEAR(twice[i], once[i], 1e-5f) << i;
  }
}

TEST(ShRotation, QuarterTurnAboutZMovesBand1AsPredicted) {
  // R_z(90): (x, y, z) -> (-y, x, z). A pure "-C1 y" lobe (rest[0] = 1) pointing at -y must
  // end up pointing at +x, i.e. "-C1 x" with weight -1 (rest[2] = -1). Exact after snapping.
  Eigen::Matrix3d rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  std::vector<float> rest = {1, 0, 0, 0, 0, 0, 0, 0, 0};
  rotate_sh_rest(make_sh_rotation(rz), 1, rest.data());
  EXPECT_EQ(rest[0], 0.0f);
  EXPECT_EQ(rest[3], 0.0f);
  EXPECT_EQ(rest[6], -1.0f);
}

TEST(ShRotation, BatchMatchesThePlainPerGaussianPath) {
  std::mt19937 rng(21);
  const ShRotation rot = make_sh_rotation(random_rotation(rng));
  std::uniform_real_distribution<float> coeff(-1.0f, 1.0f);
  for (int degree = 0; degree <= kMaxShDegree; ++degree) {
    const std::size_t stride = static_cast<std::size_t>(sh_rest_count(degree)) * 3;
    constexpr std::size_t kCount = 257;
    std::vector<float> batch(kCount * stride);
    for (float& v : batch) v = coeff(rng);
    std::vector<float> single = batch;
    const std::vector<float> original = batch;
    rotate_sh_rest_batch(rot, degree, batch.data(), kCount);
    for (std::size_t g = 0; g < kCount; ++g)
      rotate_sh_rest(rot, degree, single.data() + g * stride);
    // Bit-identical in the default build; a tolerance so that -march builds with FMA pass too.
    for (std::size_t i = 0; i < batch.size(); ++i) ASSERT_NEAR(batch[i], single[i], 1e-6f) << i;
    if (degree > 0) {
      EXPECT_NE(batch, original);
    }
  }
}

// ---------------------------------------------------------------- rotate_sh_rest_quat

// Largest |got - D_l(R) c| over all coefficients, with D_l from sh_band_rotation in double and R
// the rotation of q (normalised in double).
// The batch path has a baseline and an AVX2 copy (two Gaussians per 8-lane vector, the odd one
// alone): the same bytes, nothing written past the batch.
TEST(ShRotation, BatchGivesTheSameBytesInBothCopies) {
  std::mt19937 rng(22);
  const ShRotation rot = make_sh_rotation(random_rotation(rng));
  std::uniform_real_distribution<float> coeff(-1.0f, 1.0f);
  const bool cpu_avx2 = detail::simd_avx2();
  for (int degree = 1; degree <= kMaxShDegree; ++degree) {
    const std::size_t stride = static_cast<std::size_t>(sh_rest_count(degree)) * 3;
    for (const std::size_t count : {std::size_t{1}, std::size_t{2}, std::size_t{131}}) {
      std::vector<float> rest(count * stride);
      for (float& v : rest) v = coeff(rng);
      rest.resize(rest.size() + 4, 7.0f);  // guard floats after the batch
      std::vector<std::vector<float>> out;
      for (const bool avx2 : {false, true}) {
        detail::set_simd_avx2(avx2);
        out.push_back(rest);
        rotate_sh_rest_batch(rot, degree, out.back().data(), count);
      }
      detail::set_simd_avx2(cpu_avx2);
      EXPECT_EQ(0, std::memcmp(out[0].data(), out[1].data(), rest.size() * sizeof(float)))
          << "degree " << degree << " count " << count;
      EXPECT_NE(out[0], rest);
      for (std::size_t k = count * stride; k < rest.size(); ++k) EXPECT_EQ(out[1][k], 7.0f);
    }
  }
  if (!cpu_avx2) std::printf("[ note ] this CPU has no AVX2: only the baseline copy was checked\n");
}

double quat_path_error(const std::array<float, 4>& q, int degree, const std::vector<float>& rest) {
  std::vector<float> got = rest;
  rotate_sh_rest_quat(q, degree, got.data());
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  double err = 0.0;
  int first = 0;
  for (int band = 1; band <= degree; ++band) {
    const int n = 2 * band + 1;
    const Eigen::MatrixXd d = sh_band_rotation(r, band);
    for (int c = 0; c < 3; ++c) {
      Eigen::VectorXd v(n);
      for (int m = 0; m < n; ++m) v[m] = rest[static_cast<std::size_t>((first + m) * 3 + c)];
      const Eigen::VectorXd want = d * v;
      for (int m = 0; m < n; ++m)
        err = std::max(err, std::abs(want[m] - got[static_cast<std::size_t>((first + m) * 3 + c)]));
    }
    first += n;
  }
  return err;
}

std::array<float, 4> to_quat(const Eigen::Quaterniond& q) {
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
          static_cast<float>(q.z())};
}

std::vector<float> random_rest(int degree, std::mt19937& rng) {
  std::uniform_real_distribution<float> coeff(-1.0f, 1.0f);
  std::vector<float> rest(static_cast<std::size_t>(sh_rest_count(degree)) * 3);
  for (float& v : rest) v = coeff(rng);
  return rest;
}

// Random axes and angles, plus the factorisation's edge cases: beta near 0 (near-identity and
// rotations about z), beta near pi (half turns about axes in the xy plane), exact half turns.
std::vector<Eigen::Quaterniond> quat_test_rotations(std::mt19937& rng) {
  std::vector<Eigen::Quaterniond> out;
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i)
    out.push_back(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized());
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 1, 0).normalized(),
                                  Eigen::Vector3d(1, -2, 3).normalized()};
  for (const double angle : {0.0, 1e-7, 1e-5, 1e-3, 0.1, std::numbers::pi - 1e-3,
                             std::numbers::pi - 1e-5, std::numbers::pi - 1e-7, std::numbers::pi}) {
    for (const Eigen::Vector3d& axis : axes) out.emplace_back(Eigen::AngleAxisd(angle, axis));
    for (int i = 0; i < 50; ++i) out.emplace_back(Eigen::AngleAxisd(angle, random_unit(rng)));
    // Axis close to z (beta tiny but the angle large) and close to the xy plane (beta near pi).
    for (const double tilt : {1e-6, 1e-3}) {
      out.emplace_back(
          Eigen::AngleAxisd(angle, Eigen::Vector3d(tilt * u(rng), tilt * u(rng), 1).normalized()));
      out.emplace_back(
          Eigen::AngleAxisd(angle, Eigen::Vector3d(u(rng), u(rng), tilt * u(rng)).normalized()));
    }
  }
  return out;
}

TEST(ShRotationQuat, MatchesTheReferenceMatricesOverManyRotations) {
  std::mt19937 rng(2024);
  const std::vector<Eigen::Quaterniond> rotations = quat_test_rotations(rng);
  for (int degree = 1; degree <= kMaxShDegree; ++degree) {
    double worst = 0.0;
    for (const Eigen::Quaterniond& q : rotations) {
      const std::array<float, 4> qf = to_quat(q);
      const double err = quat_path_error(qf, degree, random_rest(degree, rng));
      ASSERT_LT(err, 1e-5) << "degree " << degree << " q " << qf[0] << " " << qf[1] << " " << qf[2]
                           << " " << qf[3];
      worst = std::max(worst, err);
    }
    // Float rounding only: far inside the tolerance above.
    EXPECT_LT(worst, 3e-6) << "degree " << degree;
  }
}

TEST(ShRotationQuat, SignAndScaleOfTheQuaternionDoNotMatter) {
  std::mt19937 rng(8);
  for (int r = 0; r < 200; ++r) {
    const std::array<float, 4> q = to_quat(Eigen::Quaterniond(random_rotation(rng)));
    const std::vector<float> rest = random_rest(3, rng);
    for (const float scale : {-1.0f, 0.25f, -3.0f, 1e-8f, -1e8f}) {
      const std::array<float, 4> qs = {q[0] * scale, q[1] * scale, q[2] * scale, q[3] * scale};
      ASSERT_LT(quat_path_error(qs, 3, rest), 1e-5) << r << " scale " << scale;
    }
  }
}

TEST(ShRotationQuat, KeepsTheColourInTheRotatedDirection) {
  // The defining invariant, independently of sh_band_rotation.
  std::mt19937 rng(77);
  std::uniform_real_distribution<float> coeff(-1.0f, 1.0f);
  for (int r = 0; r < 100; ++r) {
    const Eigen::Quaterniond q(random_rotation(rng));
    std::array<float, 3> dc{};
    for (float& v : dc) v = coeff(rng);
    const std::vector<float> rest = random_rest(3, rng);
    std::vector<float> rotated = rest;
    rotate_sh_rest_quat(to_quat(q), 3, rotated.data());
    for (int s = 0; s < 8; ++s) {
      const Eigen::Vector3d d = random_unit(rng);
      const auto before = eval_sh(3, dc.data(), rest.data(), to_float(d));
      const auto after = eval_sh(3, dc.data(), rotated.data(), to_float(q * d));
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(after[c], before[c], 1e-5) << r;
    }
  }
}

TEST(ShRotationQuat, TouchesOnlyItsDegreesCoefficients) {
  std::mt19937 rng(5);
  const std::array<float, 4> q = to_quat(Eigen::Quaterniond(random_rotation(rng)));
  for (int degree = 0; degree <= kMaxShDegree; ++degree) {
    const std::size_t k = static_cast<std::size_t>(sh_rest_count(degree)) * 3;
    std::vector<float> buf = random_rest(degree, rng);
    buf.resize(k + 4, 7.0f);  // guard floats after the block
    const std::vector<float> before = buf;
    rotate_sh_rest_quat(q, degree, buf.data());
    for (std::size_t i = k; i < buf.size(); ++i) EXPECT_EQ(buf[i], 7.0f) << degree << " " << i;
    if (degree == 0) {
      EXPECT_EQ(buf, before);
    } else {
      EXPECT_NE(buf, before);
    }
  }
  // A zero quaternion and the identity (any w) are documented to leave the bytes alone.
  for (const std::array<float, 4> q0 :
       {std::array<float, 4>{0.0f, 0.0f, 0.0f, 0.0f}, std::array<float, 4>{1.0f, 0.0f, 0.0f, 0.0f},
        std::array<float, 4>{-2.5f, 0.0f, 0.0f, 0.0f}}) {
    EXPECT_EQ(make_sh_quat_rotation(q0).kind, ShQuatRotation::Kind::kIdentity);
    std::vector<float> rest = random_rest(3, rng);
    rest[4] = -0.0f;
    const std::vector<float> copy = rest;
    rotate_sh_rest_quat(q0, 3, rest.data());
    EXPECT_EQ(0, std::memcmp(rest.data(), copy.data(), rest.size() * sizeof(float)));
  }
}

bool same_factors(const ShQuatRotation& a, const ShQuatRotation& b) {
  if (a.kind != b.kind) return false;
  if (a.kind == ShQuatRotation::Kind::kIdentity) return true;
  auto same = [](const std::array<float, 3>& x, const std::array<float, 3>& y) {
    return std::memcmp(x.data(), y.data(), sizeof(x)) == 0;
  };
  if (!same(a.cos_alpha, b.cos_alpha) || !same(a.sin_alpha, b.sin_alpha)) return false;
  if (a.kind == ShQuatRotation::Kind::kAboutZ) return true;
  return same(a.cos_beta, b.cos_beta) && same(a.sin_beta, b.sin_beta) &&
         same(a.cos_gamma, b.cos_gamma) && same(a.sin_gamma, b.sin_gamma);
}

TEST(ShRotationQuat, BatchFactorsDoNotDependOnThePositionInTheBatch) {
  // The batch runs four quaternions per packed step, with the special cases per lane: every
  // quaternion must get the same bytes alone, at any lane, next to any neighbours.
  std::mt19937 rng(13);
  std::vector<std::array<float, 4>> quats;
  for (int i = 0; i < 40; ++i) quats.push_back(to_quat(Eigen::Quaterniond(random_rotation(rng))));
  quats.push_back({1, 0, 0, 0});
  quats.push_back({0, 0, 0, 0});
  quats.push_back(to_quat(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))));
  quats.push_back(
      to_quat(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))));
  std::shuffle(quats.begin() + 20, quats.end(), rng);
  for (std::size_t offset = 0; offset < 4; ++offset) {
    const std::span<const std::array<float, 4>> in = std::span(quats).subspan(offset);
    std::vector<ShQuatRotation> out(in.size());
    make_sh_quat_rotations(in, out);
    for (std::size_t i = 0; i < in.size(); ++i)
      ASSERT_TRUE(same_factors(out[i], make_sh_quat_rotation(in[i]))) << offset << " " << i;
  }
}

// rotate_sh_rest_each runs two general rotations at a time in 8 lanes (AVX2 where the CPU has it):
// every Gaussian must get rotate_sh_rest's bytes alone, next to any kind of neighbour, in both
// copies of the kernel, and nothing between the blocks may be written.
TEST(ShRotationQuat, EachGivesTheOneByOneBytesInBothCopies) {
  std::mt19937 rng(17);
  std::vector<std::array<float, 4>> quats;
  for (int i = 0; i < 25; ++i) quats.push_back(to_quat(Eigen::Quaterniond(random_rotation(rng))));
  quats.push_back({1, 0, 0, 0});
  quats.push_back({0, 0, 0, 0});
  quats.push_back(to_quat(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))));
  quats.push_back(
      to_quat(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))));
  std::shuffle(quats.begin() + 10, quats.end(), rng);  // odd count, special kinds in between
  std::vector<ShQuatRotation> rot(quats.size());
  make_sh_quat_rotations(quats, rot);
  const bool cpu_avx2 = detail::simd_avx2();
  for (int degree = 0; degree <= kMaxShDegree; ++degree) {
    const std::size_t k = static_cast<std::size_t>(sh_rest_count(degree)) * 3;
    const std::size_t gap = 5;  // guard floats after each block
    std::vector<float> rest;
    for (std::size_t i = 0; i < quats.size(); ++i) {
      const std::vector<float> r = random_rest(degree, rng);
      rest.insert(rest.end(), r.begin(), r.end());
      rest.insert(rest.end(), gap, 7.0f);
    }
    std::vector<float> one_by_one = rest;
    for (std::size_t i = 0; i < quats.size(); ++i)
      rotate_sh_rest(rot[i], degree, one_by_one.data() + i * (k + gap));
    for (const bool avx2 : {false, true}) {
      detail::set_simd_avx2(avx2);
      std::vector<float> each = rest;
      std::vector<float*> blocks;
      for (std::size_t i = 0; i < quats.size(); ++i) blocks.push_back(each.data() + i * (k + gap));
      rotate_sh_rest_each(rot, degree, blocks);
      EXPECT_EQ(0, std::memcmp(each.data(), one_by_one.data(), each.size() * sizeof(float)))
          << "degree " << degree << (avx2 ? " avx2" : " baseline");
    }
    detail::set_simd_avx2(cpu_avx2);
    if (degree > 0) {
      EXPECT_NE(one_by_one, rest);
    }
  }
  if (!cpu_avx2) std::printf("[ note ] this CPU has no AVX2: only the baseline copy was checked\n");
}

TEST(ShRotationQuat, FactorKindsAtTheSingularities) {
  // beta = 0 (about z) takes the one-step path; beta = pi (half turns about axes in the xy
  // plane) and everything else the general one. Both agree with the reference (tested above).
  const auto kind = [](const Eigen::Quaterniond& q) {
    return make_sh_quat_rotation(to_quat(q)).kind;
  };
  EXPECT_EQ(kind(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()))),
            ShQuatRotation::Kind::kAboutZ);
  EXPECT_EQ(kind(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()))),
            ShQuatRotation::Kind::kAboutZ);
  EXPECT_EQ(kind(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))),
            ShQuatRotation::Kind::kGeneral);
  EXPECT_EQ(kind(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()))),
            ShQuatRotation::Kind::kGeneral);
  std::mt19937 rng(6);
  const Eigen::Vector3d half_turn_axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d(1, -1, 0).normalized()};
  for (const Eigen::Vector3d& axis : half_turn_axes) {
    const std::array<float, 4> q =
        to_quat(Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi, axis)));
    EXPECT_LT(quat_path_error(q, 3, random_rest(3, rng)), 1e-5);
  }
}

}  // namespace
}  // namespace splatrig
