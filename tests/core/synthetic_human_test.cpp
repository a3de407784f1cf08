// The procedural humanoid: exact counts, determinism, proportions and orientation of the rig
// frame (+y up, +z facing, +x its left), and a skeleton that agrees with the sampled geometry.
#include "splatrig/core/synthetic_human.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace splatrig {
namespace {

using Eigen::Vector3f;

Vector3f pos_of(const GaussianCloud& c, std::size_t i) {
  return {c.pos[i * 3], c.pos[i * 3 + 1], c.pos[i * 3 + 2]};
}

SyntheticHuman make(std::size_t count, SyntheticPose pose = SyntheticPose::kA, int degree = 1,
                    std::uint32_t seed = 1) {
  SyntheticHumanOptions o;
  o.count = count;
  o.pose = pose;
  o.sh_degree = degree;
  o.seed = seed;
  EXPECT_TRUE(o.validate().is_ok());
  return make_synthetic_human(o);
}

// Positions of the Gaussians sampled on `part`.
std::vector<Vector3f> part_points(const SyntheticHuman& h, BodyPart part) {
  std::vector<Vector3f> out;
  for (std::size_t i = 0; i < h.cloud.size(); ++i)
    if (h.part[i] == part) out.push_back(pos_of(h.cloud, i));
  return out;
}

float nearest_distance(const GaussianCloud& c, const Vector3f& p) {
  float best = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < c.size(); ++i) best = std::min(best, (pos_of(c, i) - p).norm());
  return best;
}

// True when, seen from p, Gaussians lie within 35° of each of the six axis directions (within
// 0.4 m): p is enclosed by the surface, not outside it.
bool enclosed(const GaussianCloud& c, const Vector3f& p) {
  const float cos_cone = std::cos(35.0f * 3.14159265f / 180);
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {1.0f, -1.0f}) {
      Vector3f dir = Vector3f::Zero();
      dir[axis] = sign;
      bool hit = false;
      for (std::size_t i = 0; i < c.size() && !hit; ++i) {
        const Vector3f d = pos_of(c, i) - p;
        const float len = d.norm();
        hit = len > 1e-4f && len < 0.4f && d.dot(dir) > cos_cone * len;
      }
      if (!hit) return false;
    }
  return true;
}

TEST(SyntheticHuman, ExactCountsAndValidClouds) {
  for (std::size_t n : {std::size_t{1}, std::size_t{10}, std::size_t{37}, std::size_t{3000}}) {
    const SyntheticHuman h = make(n);
    EXPECT_EQ(h.cloud.size(), n);
    EXPECT_EQ(h.part.size(), n);
    EXPECT_TRUE(h.cloud.validate().is_ok()) << n;
    for (float v : h.cloud.pos) ASSERT_TRUE(std::isfinite(v));
  }
  for (int degree = 0; degree <= 3; ++degree) {
    const SyntheticHuman h = make(500, SyntheticPose::kA, degree);
    EXPECT_EQ(h.cloud.sh_degree, degree);
    EXPECT_TRUE(h.cloud.validate().is_ok());
    // View dependence stays small: no SH rest coefficient near the DC scale.
    for (float v : h.cloud.sh_rest) ASSERT_LT(std::abs(v), 0.1f);
  }
}

TEST(SyntheticHuman, OptionsAreValidated) {
  SyntheticHumanOptions o;
  EXPECT_TRUE(o.validate().is_ok());
  o.count = 0;
  EXPECT_EQ(o.validate().code(), ErrorCode::kUsage);
  o.count = 10;
  o.sh_degree = 4;
  EXPECT_EQ(o.validate().code(), ErrorCode::kUsage);
}

TEST(SyntheticHuman, Deterministic) {
  const SyntheticHuman a = make(4000, SyntheticPose::kA, 3, 5);
  const SyntheticHuman b = make(4000, SyntheticPose::kA, 3, 5);
  const SyntheticHuman c = make(4000, SyntheticPose::kA, 3, 6);
  EXPECT_EQ(a.cloud.pos, b.cloud.pos);
  EXPECT_EQ(a.cloud.log_scale, b.cloud.log_scale);
  EXPECT_EQ(a.cloud.quat_wxyz, b.cloud.quat_wxyz);
  EXPECT_EQ(a.cloud.opacity_logit, b.cloud.opacity_logit);
  EXPECT_EQ(a.cloud.sh_dc, b.cloud.sh_dc);
  EXPECT_EQ(a.cloud.sh_rest, b.cloud.sh_rest);
  EXPECT_EQ(a.part, b.part);
  EXPECT_NE(a.cloud.pos, c.cloud.pos);
  EXPECT_EQ(a.part, c.part);  // the seed moves samples, not the split between parts
}

TEST(SyntheticHuman, StandsOnTheGround170Tall) {
  const SyntheticHuman h = make(20000);
  const Aabb box = bounding_box(h.cloud);
  EXPECT_NEAR(box.min[1], 0.0f, 0.003f);
  EXPECT_NEAR(box.max[1], 1.70f, 0.01f);
  // A pose: the hands reach out to roughly ±0.6 m, the body is ~0.3 m deep.
  EXPECT_GT(box.max[0], 0.5f);
  EXPECT_LT(box.max[0], 0.75f);
  EXPECT_LT(box.max[2] - box.min[2], 0.4f);
  // Discs: thin along the normal, a few millimetres across at 20k (thinner at 100k).
  std::vector<float> across;
  for (std::size_t i = 0; i < h.cloud.size(); ++i) {
    EXPECT_LT(h.cloud.log_scale[i * 3 + 2], h.cloud.log_scale[i * 3]);
    across.push_back(std::exp(h.cloud.log_scale[i * 3]));
  }
  std::nth_element(across.begin(), across.begin() + across.size() / 2, across.end());
  EXPECT_GT(across[across.size() / 2], 0.004f);
  EXPECT_LT(across[across.size() / 2], 0.02f);
  for (std::size_t i = 0; i < h.cloud.size(); ++i) ASSERT_GT(opacity_of(h.cloud, i), 0.9f);
}

TEST(SyntheticHuman, LeftIsPlusXAndTheBodyIsSymmetric) {
  const SyntheticHuman h = make(20000);
  const auto& j = h.joints;
  // Odd ids (from 1) are the left side, at +x, mirroring the even ones.
  for (int id : {1, 2, 3, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31}) {
    const int mirror = id <= 3 ? id + 3 : id + 1;  // eyes: 1-3 pair with 4-6
    EXPECT_GT(j[id].x(), 0.0f) << id;
    EXPECT_NEAR(j[id].x(), -j[mirror].x(), 1e-6f) << id;
    EXPECT_NEAR(j[id].y(), j[mirror].y(), 1e-6f) << id;
    EXPECT_NEAR(j[id].z(), j[mirror].z(), 1e-6f) << id;
  }
  // Face points are at the front (+z); the nose is the frontmost.
  for (int id = 1; id <= 6; ++id) EXPECT_LT(j[id].z(), j[0].z()) << id;
  EXPECT_GT(j[0].z(), 0.09f);
  // Sampled parts mirror each other: same counts, mirrored centroids.
  const std::pair<BodyPart, BodyPart> pairs[] = {
      {BodyPart::kLeftUpperArm, BodyPart::kRightUpperArm},
      {BodyPart::kLeftHand, BodyPart::kRightHand},
      {BodyPart::kLeftThigh, BodyPart::kRightThigh},
      {BodyPart::kLeftFoot, BodyPart::kRightFoot}};
  for (const auto& [left, right] : pairs) {
    const auto l = part_points(h, left), r = part_points(h, right);
    ASSERT_GT(l.size(), 20u) << body_part_name(left);
    EXPECT_NEAR(static_cast<double>(l.size()), static_cast<double>(r.size()), 1.0);
    Vector3f cl = Vector3f::Zero(), cr = Vector3f::Zero();
    for (const auto& p : l) cl += p / static_cast<float>(l.size());
    for (const auto& p : r) cr += p / static_cast<float>(r.size());
    EXPECT_GT(cl.x(), 0.05f) << body_part_name(left);
    EXPECT_NEAR(cl.x(), -cr.x(), 0.01f) << body_part_name(left);
    EXPECT_NEAR(cl.y(), cr.y(), 0.01f) << body_part_name(left);
    EXPECT_NEAR(cl.z(), cr.z(), 0.01f) << body_part_name(left);
  }
}

TEST(SyntheticHuman, LimbJointsAreInsideTheBodyAndFaceLandmarksOnIt) {
  const SyntheticHuman h = make(12000);
  for (int id : {11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28})
    EXPECT_TRUE(enclosed(h.cloud, h.joints[id])) << "joint " << id;
  for (int id = 0; id <= 10; ++id)
    EXPECT_LT(nearest_distance(h.cloud, h.joints[id]), 0.02f) << "joint " << id;
  // A point beside the body is not enclosed (the test can fail).
  EXPECT_FALSE(enclosed(h.cloud, Vector3f(0.4f, 1.0f, 0.0f)));
}

TEST(SyntheticHuman, JointsMatchTheGeometry) {
  for (SyntheticPose pose : {SyntheticPose::kA, SyntheticPose::kT}) {
    const SyntheticHuman h = make(8000, pose);
    const auto& j = h.joints;
    for (int k = 0; k < 2; ++k) {
      const BodyPart fore = k == 0 ? BodyPart::kLeftForearm : BodyPart::kRightForearm;
      const BodyPart hand = k == 0 ? BodyPart::kLeftHand : BodyPart::kRightHand;
      const BodyPart thigh = k == 0 ? BodyPart::kLeftThigh : BodyPart::kRightThigh;
      const BodyPart shin = k == 0 ? BodyPart::kLeftShin : BodyPart::kRightShin;
      // Along the arm, the forearm lies between elbow and wrist and the hand beyond the wrist.
      const Vector3f elbow = j[13 + k], wrist = j[15 + k];
      const Vector3f dir = (wrist - elbow).normalized();
      const float wrist_at = (wrist - elbow).dot(dir);
      for (const auto& p : part_points(h, hand)) ASSERT_GT((p - elbow).dot(dir), wrist_at - 0.01f);
      for (const auto& p : part_points(h, fore)) {
        ASSERT_GT((p - elbow).dot(dir), -0.045f);
        ASSERT_LT((p - elbow).dot(dir), wrist_at + 0.035f);
      }
      // The hand landmarks are in the hand: beyond the wrist, near hand Gaussians.
      for (int id : {17 + k, 19 + k, 21 + k}) EXPECT_GT((j[id] - elbow).dot(dir), wrist_at);
      // Thigh above the knee, shin below it (up to the joint's rounding).
      for (const auto& p : part_points(h, thigh)) ASSERT_GT(p.y(), j[25 + k].y() - 0.06f);
      for (const auto& p : part_points(h, shin)) ASSERT_LT(p.y(), j[25 + k].y() + 0.06f);
      // Heel behind the ankle, toes in front, both near the ground.
      EXPECT_LT(j[29 + k].z(), j[27 + k].z());
      EXPECT_GT(j[31 + k].z(), j[27 + k].z() + 0.1f);
      EXPECT_LT(j[29 + k].y(), 0.05f);
      EXPECT_LT(j[31 + k].y(), 0.05f);
    }
    // Shoulders above the hips, hips above the knees, knees above the ankles.
    EXPECT_GT(j[11].y(), j[23].y() + 0.4f);
    EXPECT_GT(j[23].y(), j[25].y() + 0.3f);
    EXPECT_GT(j[25].y(), j[27].y() + 0.3f);
    if (pose == SyntheticPose::kT) {
      EXPECT_NEAR(j[15].y(), j[11].y(), 1e-5f);  // arms horizontal
    } else {
      EXPECT_NEAR(j[11].y() - j[15].y(), j[15].x() - j[11].x(), 1e-4f);  // 45° down
    }
  }
  EXPECT_EQ(synthetic_human_joints(SyntheticPose::kA), make(10).joints);
}

}  // namespace
}  // namespace splatrig
