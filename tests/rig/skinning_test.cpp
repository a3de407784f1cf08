// Skinning: the rigid path against apply_bone_transforms, LBS and DQS against independent
// double-precision references (Eigen SVD polar, dual quaternions written out here), the
// textbook candy-wrapper property, the DQS hemisphere flip, covariance and SH invariants,
// determinism and bit-exact no-ops.
#include "splatrig/rig/skinning.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "splatrig/core/sh.h"
#include "splatrig/core/simd_dispatch.h"
#include "test_support.h"

namespace splatrig::rig {
namespace {

using splatrig::testing::random_cloud;
using splatrig::testing::TestRng;

const std::uint32_t kTreeBones = static_cast<std::uint32_t>(bones_of(BoneSet::kTree).size());

RigidTransform make_xf(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  RigidTransform xf;
  xf.rotation = r;
  xf.quat = Eigen::Quaterniond(r).normalized();
  xf.translation = t;
  xf.identity = false;
  return xf;
}

// Rotation by `deg` about `axis` through the point `joint`.
RigidTransform rotation_about_point(const Eigen::Vector3d& axis, double deg,
                                    const Eigen::Vector3d& joint) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis.normalized()).toRotationMatrix();
  return make_xf(r, joint - r * joint);
}

RigidTransform random_xf(TestRng& rng) {
  const Eigen::Vector3d axis(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(rng.uniform(-3.1, 3.1), axis.normalized()).toRotationMatrix();
  return make_xf(r, Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
}

std::vector<RigidTransform> random_bones(TestRng& rng) {
  std::vector<RigidTransform> xf(kTreeBones);
  for (RigidTransform& t : xf) t = random_xf(rng);
  return xf;
}

SkinWeights empty_weights(std::size_t n) {
  SkinWeights w;
  w.bone_set = BoneSet::kTree;
  w.bone_count = kTreeBones;
  w.bone.assign(n, {kUnbound, kUnbound, kUnbound, kUnbound});
  w.weight.assign(n, {0, 0, 0, 0});
  return w;
}

void set_weights(SkinWeights& w, std::size_t i, std::array<std::uint16_t, 4> bone,
                 std::array<float, 4> weight) {
  w.bone[i] = bone;
  w.weight[i] = weight;
}

// Up to 4 distinct random bones, weights sorted falling and summing to 1.
SkinWeights random_weights(std::size_t n, TestRng& rng, int max_bones = 4) {
  SkinWeights w = empty_weights(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int count = 1 + static_cast<int>(rng.uniform(0, max_bones - 1e-9));
    std::array<std::uint16_t, 4> b{};
    std::array<float, 4> v{0, 0, 0, 0};
    for (int s = 0; s < 4; ++s) {
      for (;;) {
        b[s] = static_cast<std::uint16_t>(rng.uniform(0, kTreeBones - 1e-9));
        bool dup = false;
        for (int k = 0; k < s; ++k) dup = dup || b[k] == b[s];
        if (!dup) break;
      }
    }
    float sum = 0;
    for (int s = 0; s < count; ++s) sum += (v[s] = rng.f(0.1, 1.0));
    for (int s = 0; s < count; ++s) v[s] /= sum;
    for (int a = 1; a < count; ++a)  // falling order (a hand sort: GCC 12 warns on std::sort)
      for (int k = a; k > 0 && v[k] > v[k - 1]; --k) std::swap(v[k], v[k - 1]);
    for (int s = count; s < 4; ++s) b[s] = b[0];
    set_weights(w, i, b, v);
  }
  return w;
}

// Gaussians 0, step, 2 step, ... unbound (they must stay put).
void unbind_every(SkinWeights& w, std::size_t step) {
  for (std::size_t i = 0; i < w.size(); i += step)
    set_weights(w, i, {kUnbound, kUnbound, kUnbound, kUnbound}, {0, 0, 0, 0});
}

bool same_bytes(const FloatArray& a, const FloatArray& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

bool same_cloud(const GaussianCloud& a, const GaussianCloud& b) {
  return same_bytes(a.pos, b.pos) && same_bytes(a.log_scale, b.log_scale) &&
         same_bytes(a.quat_wxyz, b.quat_wxyz) && same_bytes(a.opacity_logit, b.opacity_logit) &&
         same_bytes(a.sh_dc, b.sh_dc) && same_bytes(a.sh_rest, b.sh_rest) &&
         same_bytes(a.normal, b.normal);
}

Eigen::Vector3d pos_of(const GaussianCloud& c, std::size_t i) {
  return {c.pos[i * 3], c.pos[i * 3 + 1], c.pos[i * 3 + 2]};
}

Eigen::Matrix3d rot_of(const GaussianCloud& c, std::size_t i) {
  const std::array<float, 4> q = unit_quat_of(c, i);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

Eigen::Matrix3d cov_of(const GaussianCloud& c, std::size_t i) {
  const Eigen::Vector3d s(std::exp(double{c.log_scale[i * 3]}),
                          std::exp(double{c.log_scale[i * 3 + 1]}),
                          std::exp(double{c.log_scale[i * 3 + 2]}));
  const Eigen::Matrix3d r = rot_of(c, i);
  return r * s.cwiseAbs2().asDiagonal() * r.transpose();
}

// Reference LBS for one Gaussian (the GT avatars' definition, as repose.py computes it).
struct LbsRef {
  Eigen::Matrix3d a, rb, rn;
  Eigen::Vector3d pos, scale;
};

LbsRef lbs_reference(const GaussianCloud& rest, std::size_t i, const SkinWeights& w,
                     const std::vector<RigidTransform>& xf) {
  LbsRef r;
  r.a.setZero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int s = 0; s < 4; ++s) {
    const double wi = w.weight[i][s];
    if (wi == 0) continue;
    r.a += wi * xf[w.bone[i][s]].rotation;
    t += wi * xf[w.bone[i][s]].translation;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r.a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  r.rb = u * svd.matrixV().transpose();
  if (r.rb.determinant() < 0) {
    u.col(2) *= -1;
    r.rb = u * svd.matrixV().transpose();
  }
  r.rn = r.rb * rot_of(rest, i);
  r.pos = r.a * pos_of(rest, i) + t;
  const Eigen::Matrix3d cov = r.a * cov_of(rest, i) * r.a.transpose();
  for (int k = 0; k < 3; ++k) r.scale[k] = std::sqrt(r.rn.col(k).dot(cov * r.rn.col(k)));
  return r;
}

// Reference DQS for one Gaussian, in double with Eigen quaternions.
struct DqsRef {
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
};

DqsRef dqs_reference(std::size_t i, const SkinWeights& w, const std::vector<RigidTransform>& xf) {
  Eigen::Vector4d real = Eigen::Vector4d::Zero(), dual = Eigen::Vector4d::Zero();
  Eigen::Quaterniond q0;
  for (int s = 0; s < 4; ++s) {
    const double wi = w.weight[i][s];
    if (wi == 0) continue;
    const RigidTransform& b = xf[w.bone[i][s]];
    const Eigen::Quaterniond q(b.rotation);
    if (s == 0) q0 = q;
    const Eigen::Quaterniond tq(0, b.translation.x(), b.translation.y(), b.translation.z());
    const Eigen::Quaterniond d = tq * q;  // times 0.5 below
    const double sign = q.coeffs().dot(q0.coeffs()) < 0 ? -1 : 1;
    real += sign * wi * Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    dual += sign * wi * 0.5 * Eigen::Vector4d(d.w(), d.x(), d.y(), d.z());
  }
  const double n = real.norm();
  real /= n;
  dual /= n;
  const Eigen::Quaterniond qr(real[0], real[1], real[2], real[3]);
  const Eigen::Quaterniond qd(dual[0], dual[1], dual[2], dual[3]);
  const Eigen::Quaterniond tt = qd * qr.conjugate();
  return {qr.toRotationMatrix(), 2.0 * tt.vec()};
}

// ------------------------------------------------------------------------------------------

TEST(Skinning, NamesParseBack) {
  for (Skinning m : {Skinning::kHard, Skinning::kLinear, Skinning::kDualQuaternion}) {
    Result<Skinning> p = parse_skinning(skinning_name(m));
    ASSERT_TRUE(p) << p.status().to_string();
    EXPECT_EQ(*p, m);
  }
  Result<Skinning> bad = parse_skinning("LBS");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), ErrorCode::kUsage);
  EXPECT_NE(bad.status().message().find("'LBS'"), std::string::npos);
}

// Weight 1 on one bone: every mode is exactly the hard path.
TEST(Skinning, SingleBoneIsExactlyApplyBoneTransforms) {
  TestRng rng{11};
  const GaussianCloud rest = random_cloud(3000, 3, 5, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  Binding binding;
  binding.bone_set = BoneSet::kTree;
  binding.bone_count = kTreeBones;
  SkinWeights w = empty_weights(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i) {
    // Runs of equal bones and a few unbound Gaussians, as a sorted rig has.
    const auto b = i % 97 == 0 ? kUnbound : static_cast<std::uint16_t>((i / 40) % kTreeBones);
    binding.bone.push_back(b);
    if (b != kUnbound) set_weights(w, i, {b, b, b, b}, {1, 0, 0, 0});
  }
  GaussianCloud hard = rest;
  ASSERT_TRUE(apply_bone_transforms(hard, binding, xf, 1));
  for (Skinning m : {Skinning::kHard, Skinning::kLinear, Skinning::kDualQuaternion}) {
    GaussianCloud c = rest;
    ASSERT_TRUE(apply_skinning(c, w, xf, m, 1));
    EXPECT_TRUE(same_cloud(c, hard)) << skinning_name(m);
  }
}

// The same bone twice (0.5 / 0.5) goes through the blended kernels: LBS and DQS must still give
// the rigid result, to float rounding, SH (the per-Gaussian quaternion rotation) included.
TEST(Skinning, DuplicatedBoneBlendMatchesRigid) {
  TestRng rng{12};
  const GaussianCloud rest = random_cloud(2000, 3, 6, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  Binding binding;
  binding.bone_set = BoneSet::kTree;
  binding.bone_count = kTreeBones;
  SkinWeights w = empty_weights(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const auto b = static_cast<std::uint16_t>(i % kTreeBones);
    binding.bone.push_back(b);
    set_weights(w, i, {b, b, b, b}, {0.5f, 0.5f, 0, 0});
  }
  GaussianCloud hard = rest;
  ASSERT_TRUE(apply_bone_transforms(hard, binding, xf, 1));
  for (Skinning m : {Skinning::kLinear, Skinning::kDualQuaternion}) {
    GaussianCloud c = rest;
    ASSERT_TRUE(apply_skinning(c, w, xf, m, 1));
    double max_pos = 0, max_rot = 0, max_ls = 0, max_sh = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      max_pos = std::max(max_pos, (pos_of(c, i) - pos_of(hard, i)).norm());
      max_rot = std::max(max_rot, (rot_of(c, i) - rot_of(hard, i)).cwiseAbs().maxCoeff());
    }
    for (std::size_t k = 0; k < c.log_scale.size(); ++k)
      max_ls = std::max(max_ls, double{std::abs(c.log_scale[k] - hard.log_scale[k])});
    for (std::size_t k = 0; k < c.sh_rest.size(); ++k)
      max_sh = std::max(max_sh, double{std::abs(c.sh_rest[k] - hard.sh_rest[k])});
    EXPECT_LT(max_pos, 1e-5) << skinning_name(m);
    EXPECT_LT(max_rot, 1e-5) << skinning_name(m);
    EXPECT_LT(max_ls, 1e-5) << skinning_name(m);
    EXPECT_LT(max_sh, 1e-5) << skinning_name(m);  // SH rest in +-0.3
  }
}

// Half-way between a bone at rest and one twisted 90 degrees about its axis: DQS keeps the
// distance to the joint axis, LBS shrinks it to cos(45 deg) (the candy-wrapper collapse).
TEST(Skinning, TwistKeepsRadiusWithDqsNotLbs) {
  const Eigen::Vector3d joint(0.3, 1.0, 0.1);
  std::vector<RigidTransform> xf(kTreeBones);
  xf[0] = make_xf(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());  // not flagged identity
  xf[1] = rotation_about_point(Eigen::Vector3d::UnitX(), 90, joint);
  GaussianCloud rest = random_cloud(8, 0, 3, 0);
  const double radius = 0.05;
  SkinWeights w = empty_weights(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const double a = 2 * std::numbers::pi * static_cast<double>(i) / 8.0;
    const Eigen::Vector3d p = joint + Eigen::Vector3d(0.02 * static_cast<double>(i),
                                                      radius * std::cos(a), radius * std::sin(a));
    for (int k = 0; k < 3; ++k) rest.pos[i * 3 + k] = static_cast<float>(p[k]);
    set_weights(w, i, {0, 1, 0, 0}, {0.5f, 0.5f, 0, 0});
  }
  GaussianCloud dqs = rest, lbs = rest;
  ASSERT_TRUE(apply_skinning(dqs, w, xf, Skinning::kDualQuaternion, 1));
  ASSERT_TRUE(apply_skinning(lbs, w, xf, Skinning::kLinear, 1));
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const Eigen::Vector3d before = pos_of(rest, i) - joint;
    auto radial = [](const Eigen::Vector3d& v) { return std::hypot(v.y(), v.z()); };
    const Eigen::Vector3d d = pos_of(dqs, i) - joint, l = pos_of(lbs, i) - joint;
    EXPECT_NEAR(radial(d), radial(before), 1e-6);
    EXPECT_NEAR(d.x(), before.x(), 1e-6);
    EXPECT_NEAR(radial(l), radial(before) * std::sqrt(0.5), 1e-6);
    // DQS turned the point by 45 degrees about x.
    const Eigen::Vector3d want =
        Eigen::AngleAxisd(std::numbers::pi / 4, Eigen::Vector3d::UnitX()) * before;
    EXPECT_LT((d - want).norm(), 1e-6);
  }
}

// A 90-degree bend about an axis across the bone: same property for the distance to the joint.
TEST(Skinning, BendKeepsJointDistanceWithDqsNotLbs) {
  const Eigen::Vector3d joint(0.0, 0.5, 0.0);
  std::vector<RigidTransform> xf(kTreeBones);
  xf[3] = rotation_about_point(Eigen::Vector3d::UnitZ(), 10, joint);
  // Bone 7 bent 90 degrees further about z (world), relative to bone 3.
  {
    const Eigen::Matrix3d bend =
        Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    xf[7] = make_xf(bend * xf[3].rotation, bend * (xf[3].translation - joint) + joint);
  }
  GaussianCloud rest = random_cloud(1, 0, 3, 0);
  const Eigen::Vector3d p = joint + Eigen::Vector3d(0.1, 0, 0);
  for (int k = 0; k < 3; ++k) rest.pos[k] = static_cast<float>(p[k]);
  SkinWeights w = empty_weights(1);
  set_weights(w, 0, {3, 7, 3, 3}, {0.5f, 0.5f, 0, 0});
  GaussianCloud dqs = rest, lbs = rest;
  ASSERT_TRUE(apply_skinning(dqs, w, xf, Skinning::kDualQuaternion, 1));
  ASSERT_TRUE(apply_skinning(lbs, w, xf, Skinning::kLinear, 1));
  EXPECT_NEAR((pos_of(dqs, 0) - joint).norm(), 0.1, 1e-6);
  EXPECT_NEAR((pos_of(lbs, 0) - joint).norm(), 0.1 * std::sqrt(0.5), 1e-6);
}

// Bones at 170 and 190 degrees about x: their w >= 0 quaternions lie in opposite hemispheres.
// Without the sign flip the blend would cancel to the identity; with it, 180 degrees.
TEST(Skinning, DqsFlipsOppositeHemisphere) {
  const Eigen::Vector3d joint(0.1, 0.9, -0.2);
  std::vector<RigidTransform> xf(kTreeBones);
  xf[2] = rotation_about_point(Eigen::Vector3d::UnitX(), 170, joint);
  xf[5] = rotation_about_point(Eigen::Vector3d::UnitX(), 190, joint);
  {
    Eigen::Quaterniond a(xf[2].rotation), b(xf[5].rotation);
    if (a.w() < 0) a.coeffs() = -a.coeffs();
    if (b.w() < 0) b.coeffs() = -b.coeffs();
    ASSERT_LT(a.coeffs().dot(b.coeffs()), 0.0)
        << "test set-up: the canonical (w >= 0) quaternions must point apart";
  }
  GaussianCloud rest = random_cloud(16, 3, 8, 0.3f);
  SkinWeights w = empty_weights(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i)
    set_weights(
        w, i,
        i % 2 ? std::array<std::uint16_t, 4>{2, 5, 2, 2} : std::array<std::uint16_t, 4>{5, 2, 5, 5},
        {0.5f, 0.5f, 0, 0});
  const Eigen::Matrix3d r180 =
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (Skinning m : {Skinning::kDualQuaternion, Skinning::kLinear}) {
    GaussianCloud c = rest;
    ASSERT_TRUE(apply_skinning(c, w, xf, m, 1));
    for (std::size_t i = 0; i < rest.size(); ++i) {
      const Eigen::Vector3d want = r180 * (pos_of(rest, i) - joint) + joint;
      const Eigen::Vector3d got = pos_of(c, i);
      if (m == Skinning::kDualQuaternion) {
        EXPECT_LT((got - want).norm(), 1e-5) << i;
      } else {  // LBS: A = diag(1, -cos 10, -cos 10) about the joint, polar(A) = R180
        const double c10 = std::cos(10 * std::numbers::pi / 180);
        const Eigen::Vector3d lbs =
            Eigen::Vector3d(1, -c10, -c10).asDiagonal() * (pos_of(rest, i) - joint) + joint;
        EXPECT_LT((got - lbs).norm(), 1e-5) << i;
      }
      EXPECT_LT((rot_of(c, i) - r180 * rot_of(rest, i)).cwiseAbs().maxCoeff(), 1e-5)
          << skinning_name(m) << " " << i;
    }
  }
}

// LBS against the reference over random clouds, bones and 1..4-bone weights: position, polar
// rotation, scales along the new axes; the written covariance is symmetric positive definite
// and equals A Sigma A^T read along the new axes.
TEST(Skinning, LbsMatchesGtDefinition) {
  TestRng rng{21};
  const GaussianCloud rest = random_cloud(3000, 3, 9, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  const SkinWeights w = random_weights(rest.size(), rng);
  GaussianCloud c = rest;
  ASSERT_TRUE(apply_skinning(c, w, xf, Skinning::kLinear, 1));
  double max_pos = 0, max_rot = 0, max_scale_rel = 0, max_diag_rel = 0, max_sh = 0;
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const LbsRef r = lbs_reference(rest, i, w, xf);
    if (r.a.determinant() < 1e-3) {  // polar factor ill-conditioned: no unique answer
      ++skipped;
      continue;
    }
    max_pos = std::max(max_pos, (pos_of(c, i) - r.pos).norm());
    max_rot = std::max(max_rot, (rot_of(c, i) - r.rn).cwiseAbs().maxCoeff());
    for (int k = 0; k < 3; ++k) {
      const double s = std::exp(double{c.log_scale[i * 3 + k]});
      max_scale_rel = std::max(max_scale_rel, std::abs(s - r.scale[k]) / r.scale[k]);
    }
    const Eigen::Matrix3d cov = cov_of(c, i);
    ASSERT_LT((cov - cov.transpose()).cwiseAbs().maxCoeff(), 1e-12 * cov.norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << i;
    const Eigen::Matrix3d want = r.a * cov_of(rest, i) * r.a.transpose();
    const Eigen::Matrix3d got_n = r.rn.transpose() * cov * r.rn;
    const Eigen::Matrix3d want_n = r.rn.transpose() * want * r.rn;
    for (int k = 0; k < 3; ++k)
      max_diag_rel = std::max(max_diag_rel, std::abs(got_n(k, k) - want_n(k, k)) / want_n(k, k));
    // SH turned by the polar rotation: f'(Rb d) = f(d).
    const Eigen::Vector3d d =
        Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const Eigen::Vector3d dr = r.rb * d;
    const std::size_t off = i * static_cast<std::size_t>(rest.rest_count()) * 3;
    const auto fa = eval_sh(3, rest.sh_dc.data() + i * 3, rest.sh_rest.data() + off,
                            {float(d.x()), float(d.y()), float(d.z())});
    const auto fb = eval_sh(3, c.sh_dc.data() + i * 3, c.sh_rest.data() + off,
                            {float(dr.x()), float(dr.y()), float(dr.z())});
    for (int ch = 0; ch < 3; ++ch) max_sh = std::max(max_sh, double{std::abs(fa[ch] - fb[ch])});
  }
  EXPECT_LT(skipped, c.size() / 10);
  EXPECT_LT(max_sh, 1e-5);
  EXPECT_LT(max_pos, 2e-5);
  EXPECT_LT(max_rot, 2e-5);
  EXPECT_LT(max_scale_rel, 1e-5);
  EXPECT_LT(max_diag_rel, 2e-5);
}

// Half-turns about x, y and z blended 0.4 / 0.3 / 0.3: A = diag(-0.2, -0.4, -0.4), det A < 0.
// The proper rotation closest to A is the half-turn about x (tr(R^T A) = 0.6 against 0.2 for
// the others), which the SVD branch must find, as the GT's polar_rotation does.
TEST(Skinning, LbsNegativeDeterminantTakesProperPolar) {
  const Eigen::Vector3d joint(0.2, 1.1, 0.0);
  std::vector<RigidTransform> xf(kTreeBones);
  xf[4] = rotation_about_point(Eigen::Vector3d::UnitX(), 180, joint);
  xf[6] = rotation_about_point(Eigen::Vector3d::UnitY(), 180, joint);
  xf[9] = rotation_about_point(Eigen::Vector3d::UnitZ(), 180, joint);
  const GaussianCloud rest = random_cloud(10, 3, 16, 0.3f);
  SkinWeights w = empty_weights(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i)
    set_weights(w, i, {4, 6, 9, 4}, {0.4f, 0.3f, 0.3f, 0});
  GaussianCloud c = rest;
  ASSERT_TRUE(apply_skinning(c, w, xf, Skinning::kLinear, 1));
  const Eigen::Matrix3d rx =
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d a = Eigen::Vector3d(-0.2, -0.4, -0.4).asDiagonal();
  for (std::size_t i = 0; i < rest.size(); ++i) {
    EXPECT_LT((rot_of(c, i) - rx * rot_of(rest, i)).cwiseAbs().maxCoeff(), 1e-5) << i;
    EXPECT_LT((pos_of(c, i) - (a * (pos_of(rest, i) - joint) + joint)).norm(), 1e-5) << i;
    const LbsRef r = lbs_reference(rest, i, w, xf);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(std::exp(double{c.log_scale[i * 3 + k]}) / r.scale[k], 1.0, 1e-5);
  }
}

// Two bones 176 deg apart about z, blended evenly: A = (I + Rz176) / 2 is near singular in the
// xy plane (singular values cos 88 deg = 0.035), past what the float Newton steps accept, so the
// double path must give the exact polar rotation Rz88 (and, better posed, for 0.3 / 0.7).
TEST(Skinning, LbsIllPosedBlendTakesExactPolar) {
  const Eigen::Vector3d joint(0.1, 0.9, 0.0);
  std::vector<RigidTransform> xf(kTreeBones);
  xf[6] = rotation_about_point(Eigen::Vector3d::UnitZ(), 176, joint);
  const GaussianCloud rest = random_cloud(40, 3, 17, 0.3f);
  for (const float w0 : {0.5f, 0.3f}) {
    SkinWeights w = empty_weights(rest.size());
    for (std::size_t i = 0; i < rest.size(); ++i)
      set_weights(w, i, {4, 6, 0, 0}, {w0, 1 - w0, 0, 0});
    GaussianCloud c = rest;
    ASSERT_TRUE(apply_skinning(c, w, xf, Skinning::kLinear, 1));
    const double turn = std::atan2((1 - w0) * std::sin(176 * std::numbers::pi / 180),
                                   w0 + (1 - w0) * std::cos(176 * std::numbers::pi / 180));
    const Eigen::Matrix3d rz = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (std::size_t i = 0; i < rest.size(); ++i) {
      EXPECT_LT((rot_of(c, i) - rz * rot_of(rest, i)).cwiseAbs().maxCoeff(), 1e-5)
          << w0 << " " << i;
      const LbsRef r = lbs_reference(rest, i, w, xf);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(std::exp(double{c.log_scale[i * 3 + k]}) / r.scale[k], 1.0, 1e-5);
    }
  }
}

// A rigid blend (every bone of a Gaussian turns the same way, translations differ): the
// covariance is exactly A Sigma A^T and the SH evaluates in the rotated direction as before.
TEST(Skinning, LbsRigidBlendKeepsCovarianceAndSh) {
  TestRng rng{22};
  const GaussianCloud rest = random_cloud(500, 3, 10, 0.3f);
  const Eigen::Matrix3d rot = random_xf(rng).rotation;
  std::vector<RigidTransform> xf(kTreeBones);
  for (RigidTransform& t : xf)
    t = make_xf(rot, Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
  const SkinWeights w = random_weights(rest.size(), rng);
  GaussianCloud c = rest;
  ASSERT_TRUE(apply_skinning(c, w, xf, Skinning::kLinear, 1));
  double max_cov_rel = 0, max_sh = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Matrix3d want = rot * cov_of(rest, i) * rot.transpose();
    max_cov_rel = std::max(max_cov_rel, (cov_of(c, i) - want).norm() / want.norm());
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d d =
          Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
      const Eigen::Vector3d dr = rot * d;
      const std::size_t off = i * static_cast<std::size_t>(rest.rest_count()) * 3;
      const auto a = eval_sh(3, rest.sh_dc.data() + i * 3, rest.sh_rest.data() + off,
                             {float(d.x()), float(d.y()), float(d.z())});
      const auto b = eval_sh(3, c.sh_dc.data() + i * 3, c.sh_rest.data() + off,
                             {float(dr.x()), float(dr.y()), float(dr.z())});
      for (int ch = 0; ch < 3; ++ch) max_sh = std::max(max_sh, double{std::abs(a[ch] - b[ch])});
    }
  }
  EXPECT_LT(max_cov_rel, 1e-5);
  EXPECT_LT(max_sh, 1e-5);
}

// DQS against the double reference: position, rotation (covariance R Sigma R^T, SPD), scales
// unchanged, and the SH evaluates in the rotated direction as before.
TEST(Skinning, DqsMatchesReference) {
  TestRng rng{23};
  const GaussianCloud rest = random_cloud(3000, 3, 11, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  const SkinWeights w = random_weights(rest.size(), rng);
  GaussianCloud c = rest;
  ASSERT_TRUE(apply_skinning(c, w, xf, Skinning::kDualQuaternion, 1));
  EXPECT_TRUE(same_bytes(c.log_scale, rest.log_scale));
  double max_pos = 0, max_cov_rel = 0, max_sh = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const DqsRef r = dqs_reference(i, w, xf);
    max_pos = std::max(max_pos, (pos_of(c, i) - (r.r * pos_of(rest, i) + r.t)).norm());
    const Eigen::Matrix3d cov = cov_of(c, i);
    const Eigen::Matrix3d want = r.r * cov_of(rest, i) * r.r.transpose();
    max_cov_rel = std::max(max_cov_rel, (cov - want).norm() / want.norm());
    ASSERT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues().minCoeff(), 0.0);
    const Eigen::Vector3d d =
        Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const Eigen::Vector3d dr = r.r * d;
    const std::size_t off = i * static_cast<std::size_t>(rest.rest_count()) * 3;
    const auto a = eval_sh(3, rest.sh_dc.data() + i * 3, rest.sh_rest.data() + off,
                           {float(d.x()), float(d.y()), float(d.z())});
    const auto b = eval_sh(3, c.sh_dc.data() + i * 3, c.sh_rest.data() + off,
                           {float(dr.x()), float(dr.y()), float(dr.z())});
    for (int ch = 0; ch < 3; ++ch) max_sh = std::max(max_sh, double{std::abs(a[ch] - b[ch])});
  }
  EXPECT_LT(max_pos, 1e-5);  // positions and translations within +-2 m, float
  EXPECT_LT(max_cov_rel, 1e-5);
  EXPECT_LT(max_sh, 1e-5);
}

// Every SH degree: the per-Gaussian band rotation agrees with the Wigner matrices of sh_rotation.h
// (via the duplicated-bone blend against the rigid path).
TEST(Skinning, EveryShDegree) {
  TestRng rng{24};
  const std::vector<RigidTransform> xf = random_bones(rng);
  for (int degree = 0; degree <= 3; ++degree) {
    const GaussianCloud rest = random_cloud(300, degree, 12, 0.5f);
    SkinWeights blend = empty_weights(rest.size()), single = empty_weights(rest.size());
    for (std::size_t i = 0; i < rest.size(); ++i) {
      const auto b = static_cast<std::uint16_t>(i % kTreeBones);
      set_weights(blend, i, {b, b, b, b}, {0.75f, 0.25f, 0, 0});
      set_weights(single, i, {b, b, b, b}, {1, 0, 0, 0});
    }
    GaussianCloud a = rest, b = rest;
    ASSERT_TRUE(apply_skinning(a, blend, xf, Skinning::kDualQuaternion, 1));
    ASSERT_TRUE(apply_skinning(b, single, xf, Skinning::kDualQuaternion, 1));
    ASSERT_EQ(a.sh_rest.size(), b.sh_rest.size());
    for (std::size_t k = 0; k < a.sh_rest.size(); ++k)
      ASSERT_NEAR(a.sh_rest[k], b.sh_rest[k], 2e-6) << "degree " << degree << " at " << k;
    EXPECT_TRUE(same_bytes(a.sh_dc, rest.sh_dc));
    EXPECT_TRUE(same_bytes(a.opacity_logit, rest.opacity_logit));
  }
}

TEST(Skinning, ByteIdenticalForEveryThreadCount) {
  TestRng rng{31};
  const GaussianCloud rest = random_cloud(20000, 3, 13, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  SkinWeights w = random_weights(rest.size(), rng);
  unbind_every(w, 53);
  for (Skinning m : {Skinning::kHard, Skinning::kLinear, Skinning::kDualQuaternion}) {
    GaussianCloud one = rest, two = rest, three = rest;
    ASSERT_TRUE(apply_skinning(one, w, xf, m, 1));
    ASSERT_TRUE(apply_skinning(two, w, xf, m, 2));
    ASSERT_TRUE(apply_skinning(three, w, xf, m, 3));
    EXPECT_FALSE(same_cloud(one, rest)) << skinning_name(m);
    EXPECT_TRUE(same_cloud(one, two)) << skinning_name(m);
    EXPECT_TRUE(same_cloud(one, three)) << skinning_name(m);
  }
}

// The LBS block kernels and the SH rotations (per Gaussian, and the rigid path's batch) have a
// baseline and an AVX2 copy (simd_dispatch.h): the same bytes whichever runs.
TEST(Skinning, ByteIdenticalInTheBaselineAndTheAvx2Copies) {
  const bool cpu_avx2 = splatrig::detail::simd_avx2();
  if (!cpu_avx2) GTEST_SKIP() << "this CPU has no AVX2 (or SPLATRIG_SIMD=baseline): one copy only";
  TestRng rng{37};
  const GaussianCloud rest = random_cloud(3001, 3, 19, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  SkinWeights w = random_weights(rest.size(), rng);
  unbind_every(w, 29);
  for (Skinning m : {Skinning::kHard, Skinning::kLinear, Skinning::kDualQuaternion}) {
    GaussianCloud base = rest, wide = rest;
    splatrig::detail::set_simd_avx2(false);
    ASSERT_TRUE(apply_skinning(base, w, xf, m, 2));
    splatrig::detail::set_simd_avx2(true);
    ASSERT_TRUE(apply_skinning(wide, w, xf, m, 2));
    EXPECT_FALSE(same_cloud(base, rest)) << skinning_name(m);
    EXPECT_TRUE(same_cloud(base, wide)) << skinning_name(m);
  }
}

// Gaussian i of `c` alone, as a one-Gaussian cloud.
GaussianCloud one_gaussian(const GaussianCloud& c, std::size_t i) {
  GaussianCloud out;
  out.sh_degree = c.sh_degree;
  auto take = [i](const FloatArray& from, FloatArray& to, std::size_t width) {
    if (from.empty()) return;
    to.assign(from.begin() + static_cast<std::ptrdiff_t>(i * width),
              from.begin() + static_cast<std::ptrdiff_t>((i + 1) * width));
  };
  take(c.pos, out.pos, 3);
  take(c.log_scale, out.log_scale, 3);
  take(c.quat_wxyz, out.quat_wxyz, 4);
  take(c.opacity_logit, out.opacity_logit, 1);
  take(c.sh_dc, out.sh_dc, 3);
  take(c.sh_rest, out.sh_rest, static_cast<std::size_t>(c.rest_count()) * 3);
  take(c.normal, out.normal, 3);
  return out;
}

// Blended Gaussians are processed in blocks (DQS) next to runs of one-bone Gaussians: a
// Gaussian's bytes must not depend on its neighbours or on where a block starts.
TEST(Skinning, BlendedGaussianDoesNotDependOnItsNeighbours) {
  TestRng rng{47};
  const GaussianCloud rest = random_cloud(300, 3, 17, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  SkinWeights w = random_weights(rest.size(), rng);
  unbind_every(w, 11);
  for (Skinning m : {Skinning::kLinear, Skinning::kDualQuaternion}) {
    GaussianCloud all = rest;
    ASSERT_TRUE(apply_skinning(all, w, xf, m, 1));
    int checked = 0;
    for (std::size_t i = 0; i < rest.size(); i += 7) {
      if (w.bone[i][0] == kUnbound || w.weight[i][1] == 0.0f) continue;
      GaussianCloud alone = one_gaussian(rest, i);
      SkinWeights wi = empty_weights(1);
      set_weights(wi, 0, w.bone[i], w.weight[i]);
      ASSERT_TRUE(apply_skinning(alone, wi, xf, m, 1));
      EXPECT_TRUE(same_cloud(alone, one_gaussian(all, i))) << skinning_name(m) << " " << i;
      ++checked;
    }
    EXPECT_GT(checked, 20) << skinning_name(m);
  }
}

// Identity transforms leave everything bit-exact, whether flagged (identity = true) or only on
// the bones a Gaussian uses; unbound Gaussians never move.
TEST(Skinning, IdentityAndUnboundAreBitExact) {
  TestRng rng{41};
  const GaussianCloud rest = random_cloud(4000, 3, 14, 0.3f);
  SkinWeights w = random_weights(rest.size(), rng);
  unbind_every(w, 7);
  const std::vector<RigidTransform> none(kTreeBones);
  for (Skinning m : {Skinning::kHard, Skinning::kLinear, Skinning::kDualQuaternion}) {
    GaussianCloud c = rest;
    ASSERT_TRUE(apply_skinning(c, w, none, m, 2));
    EXPECT_TRUE(same_cloud(c, rest)) << skinning_name(m);
  }
  // Half the bones move: Gaussians on the still half only, and unbound ones, stay bit-exact.
  std::vector<RigidTransform> half = random_bones(rng);
  for (std::uint32_t b = 0; b < kTreeBones; b += 2) half[b] = RigidTransform{};
  for (Skinning m : {Skinning::kLinear, Skinning::kDualQuaternion}) {
    GaussianCloud c = rest;
    ASSERT_TRUE(apply_skinning(c, w, half, m, 2));
    std::size_t still = 0, moved = 0;
    for (std::size_t i = 0; i < rest.size(); ++i) {
      bool all_still = true;
      for (int s = 0; s < 4; ++s)
        if (w.bone[i][0] != kUnbound && w.weight[i][s] != 0 && w.bone[i][s] % 2 != 0)
          all_still = false;
      const bool same = std::memcmp(&c.pos[i * 3], &rest.pos[i * 3], 12) == 0 &&
                        std::memcmp(&c.quat_wxyz[i * 4], &rest.quat_wxyz[i * 4], 16) == 0 &&
                        std::memcmp(&c.log_scale[i * 3], &rest.log_scale[i * 3], 12) == 0 &&
                        std::memcmp(&c.sh_rest[i * 45], &rest.sh_rest[i * 45], 180) == 0;
      if (all_still) {
        EXPECT_TRUE(same) << skinning_name(m) << " " << i;
        ++still;
      } else {
        EXPECT_FALSE(same) << skinning_name(m) << " " << i;
        ++moved;
      }
    }
    EXPECT_GT(still, 100u);
    EXPECT_GT(moved, 100u);
  }
}

TEST(Skinning, BadArgumentsLeaveCloudUntouched) {
  TestRng rng{51};
  const GaussianCloud rest = random_cloud(100, 1, 15, 0.3f);
  const std::vector<RigidTransform> xf = random_bones(rng);
  const SkinWeights good = random_weights(rest.size(), rng);
  auto expect_usage = [&](const SkinWeights& w, std::span<const RigidTransform> bones,
                          const std::string& needle) {
    for (Skinning m : {Skinning::kHard, Skinning::kLinear, Skinning::kDualQuaternion}) {
      GaussianCloud c = rest;
      const Status s = apply_skinning(c, w, bones, m, 1);
      ASSERT_FALSE(s) << needle;
      EXPECT_EQ(s.code(), ErrorCode::kUsage);
      EXPECT_NE(s.message().find(needle), std::string::npos) << s.message();
      EXPECT_TRUE(same_cloud(c, rest));
    }
  };
  SkinWeights short_w = good;
  short_w.bone.pop_back();
  short_w.weight.pop_back();
  expect_usage(short_w, xf, "the cloud 100 Gaussians");
  expect_usage(good, std::span<const RigidTransform>(xf).first(5), "5 bone transforms");
  SkinWeights out = good;
  out.bone[17][2] = static_cast<std::uint16_t>(kTreeBones);
  expect_usage(out, xf, "Gaussian 17 slot 2");
  SkinWeights nan = good;
  nan.weight[3][1] = std::nanf("");
  expect_usage(nan, xf, "Gaussian 3 slot 1 has a non-finite weight");
}

}  // namespace
}  // namespace splatrig::rig
