// Skin weights: from_hard, smooth weights on the synthetic humanoid (partition of unity, locality
// to adjacent bones, far Gaussians rigid, a smooth monotonic blend at the elbow, thread-count
// independence), weights.bin round trips, truncation and corrupted fields, the weight picture,
// and (with ../shared) the distance to the GT avatars' skin weights.
#include "splatrig/rig/skin_weights.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gt_avatars.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/core/sh.h"
#include "splatrig/core/synthetic_human.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/rig/body_regions.h"
#include "test_support.h"

namespace splatrig::rig {
namespace {

using splatrig::testing::TempDir;

int bone_index(BoneSet set, int a, int b) {
  return rig::bone_index(bones_of(set), a, b);
}

bool adjacent(BoneSet set, std::uint16_t p, std::uint16_t q) {
  const auto bones = bones_of(set);
  const JointPair a = bones[p], b = bones[q];
  return a.a == b.a || a.a == b.b || a.b == b.a || a.b == b.b;
}

struct Avatar {
  SyntheticHuman human;
  Skeleton skeleton;
  std::array<Eigen::Vector3d, kRigJointCount> rest;
};

Avatar make_avatar(SyntheticPose pose, int sh_degree) {
  Avatar v;
  SyntheticHumanOptions o;
  o.count = 60'000;
  o.sh_degree = sh_degree;
  o.pose = pose;
  v.human = make_synthetic_human(o);
  v.skeleton = Skeleton::with_mediapipe_connections();
  for (int j = 0; j < kMediaPipeJointCount; ++j)
    v.skeleton.position[j] = v.human.joints[j].cast<double>();
  v.rest = rig_joint_positions(v.skeleton);
  return v;
}

const Avatar& synthetic() {
  static const Avatar a = make_avatar(SyntheticPose::kA, 1);
  return a;
}

Binding bind(const Avatar& a, BoneSet set) {
  Result<Binding> b = bind_gaussians(a.human.cloud.pos, bone_segments(a.rest, set), set);
  EXPECT_TRUE(b.is_ok()) << b.status().to_string();
  return b ? *b : Binding{};
}

SkinWeights smooth(const Avatar& a, const Binding& hard, SmoothWeightOptions o = {}) {
  Result<SkinWeights> w = smooth_weights(a.human.cloud.pos, hard, a.skeleton, o);
  EXPECT_TRUE(w.is_ok()) << w.status().to_string();
  return w ? *w : SkinWeights{};
}

Eigen::Vector3f pos_of(const Avatar& a, std::size_t i) {
  return {a.human.cloud.pos[i * 3], a.human.cloud.pos[i * 3 + 1], a.human.cloud.pos[i * 3 + 2]};
}

float weight_of(const SkinWeights& w, std::size_t i, int bone) {
  float s = 0;
  for (int k = 0; k < kMaxBonesPerGaussian; ++k)
    if (w.bone[i][k] == bone) s += w.weight[i][k];
  return s;
}

// A small valid SkinWeights: blends, a hard one, an unbound one.
SkinWeights small_weights() {
  SkinWeights w;
  w.bone_set = BoneSet::kTree;
  w.bone_count = 34;
  w.bone = {{3, 4, 3, 3},
            {5, 5, 5, 5},
            {kUnbound, kUnbound, kUnbound, kUnbound},
            {7, 2, 9, 1},
            {0, 33, 0, 0}};
  w.weight = {{0.75f, 0.25f, 0, 0},
              {1, 0, 0, 0},
              {0, 0, 0, 0},
              {0.4f, 0.3f, 0.2f, 0.1f},
              {0.5f, 0.5f, 0, 0}};
  return w;
}

TEST(SkinWeights, FromHardRoundTrip) {
  Binding b;
  b.bone_set = BoneSet::kMediaPipe;
  b.bone_count = 35;
  b.bone = {0, 34, kUnbound, 7, 7, kUnbound};
  const SkinWeights w = SkinWeights::from_hard(b);
  ASSERT_TRUE(w.validate()) << w.validate().to_string();
  EXPECT_EQ(w.unbound_count(), 2u);
  EXPECT_TRUE(w.is_unbound(2));
  EXPECT_EQ(w.weight[1][0], 1.0f);
  EXPECT_EQ(w.bone[1][3], 34);
  EXPECT_EQ(w.dominant().bone, b.bone);
  Result<SkinWeights> back = parse_weights_bin(weights_to_bytes(w), "w.bin");
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  EXPECT_EQ(back->bone, w.bone);
  EXPECT_EQ(back->weight, w.weight);
  EXPECT_EQ(back->bone_set, BoneSet::kMediaPipe);
}

TEST(SkinWeights, ValidateNamesTheProblem) {
  EXPECT_TRUE(small_weights().validate()) << small_weights().validate().to_string();
  auto expect_bad = [](SkinWeights w, const char* part) {
    const Status s = w.validate();
    EXPECT_FALSE(s);
    EXPECT_NE(s.message().find(part), std::string::npos) << s.message();
  };
  SkinWeights w = small_weights();
  w.weight[0] = {0.25f, 0.75f, 0, 0};
  expect_bad(w, "sorted");
  w = small_weights();
  w.weight[3][3] = 0.3f;
  expect_bad(w, "Gaussian 3");
  w = small_weights();
  w.bone[1][1] = 6;
  expect_bad(w, "unused slot");
  w = small_weights();
  w.bone[4][1] = 34;
  expect_bad(w, "out of range");
  w = small_weights();
  w.weight[2][1] = 0.5f;
  expect_bad(w, "unbound");
  w = small_weights();
  w.weight[1][0] = NAN;
  expect_bad(w, "not in [0, 1]");
  w = small_weights();
  w.bone_count = 35;
  expect_bad(w, "bone count");
  w = small_weights();
  w.weight.pop_back();
  expect_bad(w, "rows");
}

TEST(SmoothWeights, PartitionOfUnityOnTheSyntheticHuman) {
  for (BoneSet set : {BoneSet::kTree, BoneSet::kMediaPipe}) {
    const Avatar& a = synthetic();
    const Binding hard = bind(a, set);
    const SkinWeights w = smooth(a, hard);
    ASSERT_TRUE(w.validate()) << w.validate().to_string();  // sums 1, >= 0, sorted, <= 4
    ASSERT_EQ(w.size(), hard.size());
    std::size_t blended = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      ASSERT_EQ(w.is_unbound(i), hard.bone[i] == kUnbound) << i;
      if (w.is_unbound(i)) continue;
      double sum = 0;
      for (float x : w.weight[i]) {
        EXPECT_GE(x, 0.0f);
        sum += x;
      }
      EXPECT_NEAR(sum, 1.0, 1e-5);
      blended += w.weight[i][1] > 0.0f;
    }
    const double frac = static_cast<double>(blended) / static_cast<double>(w.size());
    std::printf("%s: %.1f %% of %zu Gaussians blend more than one bone\n", bone_set_name(set),
                100 * frac, w.size());
    EXPECT_GT(frac, 0.05);  // joints are everywhere on a body
    EXPECT_LT(frac, 0.8);   // but mid-limb stays rigid
  }
}

TEST(SmoothWeights, OnlyTheOwnBoneOrBonesSharingAJoint) {
  for (BoneSet set : {BoneSet::kTree, BoneSet::kMediaPipe}) {
    const Avatar& a = synthetic();
    const Binding hard = bind(a, set);
    const SkinWeights w = smooth(a, hard, {.blend_factor = 2.0f});  // wide zones: a hard check
    std::size_t bad = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w.is_unbound(i)) continue;
      for (int k = 0; k < kMaxBonesPerGaussian; ++k) {
        if (w.weight[i][k] == 0.0f) continue;
        const std::uint16_t b = w.bone[i][k];
        if (b != hard.bone[i] && !adjacent(set, b, hard.bone[i])) ++bad;
      }
    }
    EXPECT_EQ(bad, 0u) << bone_set_name(set);
  }
}

TEST(SmoothWeights, MidThighIsRigid) {
  const Avatar& a = synthetic();
  const Binding hard = bind(a, BoneSet::kTree);
  const SkinWeights w = smooth(a, hard);
  for (int side = 0; side < 2; ++side) {
    const int thigh = bone_index(BoneSet::kTree, 23 + side, 25 + side);
    const Eigen::Vector3f hip = a.rest[23 + side].cast<float>();
    const Eigen::Vector3f knee = a.rest[25 + side].cast<float>();
    const Eigen::Vector3f axis = (knee - hip).normalized();
    const float len = (knee - hip).norm();
    std::size_t checked = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (hard.bone[i] != thigh) continue;
      const float t = (pos_of(a, i) - hip).dot(axis) / len;
      if (t < 0.4f || t > 0.6f) continue;
      ++checked;
      EXPECT_EQ(w.bone[i][0], thigh);
      EXPECT_EQ(w.weight[i][0], 1.0f) << "Gaussian " << i << " at t " << t;
    }
    EXPECT_GT(checked, 100u);
  }
}

TEST(SmoothWeights, ElbowBlendsHalfAndHalfAndMonotonically) {
  const Avatar& a = synthetic();
  const Binding hard = bind(a, BoneSet::kTree);
  const SkinWeights w = smooth(a, hard);
  for (int side = 0; side < 2; ++side) {
    const int upper = bone_index(BoneSet::kTree, 11 + side, 13 + side);
    const int fore = bone_index(BoneSet::kTree, 13 + side, 15 + side);
    const Eigen::Vector3f sh = a.rest[11 + side].cast<float>();
    const Eigen::Vector3f el = a.rest[13 + side].cast<float>();
    const Eigen::Vector3f wr = a.rest[15 + side].cast<float>();
    // Signed distance past the elbow along the bisector of the two bone directions.
    const Eigen::Vector3f axis = ((wr - el).normalized() + (el - sh).normalized()).normalized();
    constexpr int kBins = 16;  // 1 cm bins over ±8 cm
    std::array<double, kBins> sum{};
    std::array<int, kBins> count{};
    std::size_t near_plane = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (hard.bone[i] != upper && hard.bone[i] != fore) continue;
      const Eigen::Vector3f p = pos_of(a, i);
      const float s = (p - el).dot(axis);
      const float wu = weight_of(w, i, upper), wf = weight_of(w, i, fore);
      if (std::fabs(s) < 0.08f) {
        EXPECT_NEAR(wu + wf, 1.0f, 1e-5f);  // nothing else at the elbow
      }
      if (std::fabs(s) < 0.003f && ((p - el) - s * axis).norm() < 0.08f) {
        ++near_plane;
        EXPECT_GT(wu, 0.35f) << "Gaussian " << i << " s " << s;
        EXPECT_GT(wf, 0.35f) << "Gaussian " << i << " s " << s;
      }
      const int bin = static_cast<int>(std::floor((s + 0.08f) / 0.01f));
      if (bin < 0 || bin >= kBins) continue;
      sum[bin] += wf;
      ++count[bin];
    }
    EXPECT_GT(near_plane, 20u);
    double prev = -1;
    std::printf("side %d forearm weight by cm from the elbow:", side);
    for (int k = 0; k < kBins; ++k) {
      if (count[k] == 0) continue;
      const double m = sum[k] / count[k];
      std::printf(" %.2f", m);
      EXPECT_GE(m, prev - 1e-3) << "bin " << k;
      prev = m;
    }
    std::printf("\n");
    EXPECT_LT(sum[0] / std::max(1, count[0]), 0.05);
    EXPECT_GT(sum[kBins - 1] / std::max(1, count[kBins - 1]), 0.95);
  }
}

// Across the binding's cut at the elbow the forearm weight is one function of the distance to
// the bisector plane, whichever bone a Gaussian was bound to: neighbours a distance r apart differ
// by at most r times the steepest slope of 0.5 (1 - S(d / h)), 0.75 / h.
TEST(SmoothWeights, ContinuousAcrossTheBindingCut) {
  const Avatar& a = synthetic();
  const Binding hard = bind(a, BoneSet::kTree);
  const SmoothWeightOptions options;
  const SkinWeights w = smooth(a, hard, options);
  const std::vector<float> r =
      *bone_thickness(a.human.cloud.pos, hard, a.skeleton, options.min_thickness_m);
  const int upper = bone_index(BoneSet::kTree, 11, 13), fore = bone_index(BoneSet::kTree, 13, 15);
  const Eigen::Vector3f el = a.rest[13].cast<float>();
  const float h = 0.5f * options.blend_factor * (r[upper] + r[fore]);  // below the length cap
  ASSERT_LT(h, 0.5f * (a.rest[15] - a.rest[13]).cast<float>().norm());
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < w.size(); ++i)
    if ((hard.bone[i] == upper || hard.bone[i] == fore) && (pos_of(a, i) - el).norm() < 0.08f)
      near.push_back(i);
  ASSERT_GT(near.size(), 200u);
  std::size_t cross_pairs = 0;
  for (std::size_t p = 0; p < near.size(); ++p)
    for (std::size_t q = p + 1; q < near.size(); ++q) {
      const std::size_t i = near[p], j = near[q];
      if (hard.bone[i] == hard.bone[j]) continue;
      const float dist = (pos_of(a, i) - pos_of(a, j)).norm();
      if (dist > 0.01f) continue;
      ++cross_pairs;
      EXPECT_LE(std::fabs(weight_of(w, i, fore) - weight_of(w, j, fore)),
                0.75f * dist / h * 1.01f + 1e-4f)
          << "Gaussians " << i << ", " << j;
    }
  EXPECT_GT(cross_pairs, 50u);
}

TEST(SmoothWeights, ZeroBlendIsTheHardBinding) {
  const Avatar& a = synthetic();
  const Binding hard = bind(a, BoneSet::kTree);
  const SkinWeights w = smooth(a, hard, {.blend_factor = 0.0f});
  EXPECT_EQ(weights_to_bytes(w), weights_to_bytes(SkinWeights::from_hard(hard)));
}

TEST(SmoothWeights, SameBytesForOneAndTwoThreads) {
  const Avatar& a = synthetic();
  for (BoneSet set : {BoneSet::kTree, BoneSet::kMediaPipe}) {
    const Binding hard = bind(a, set);
    const SkinWeights one = smooth(a, hard, {.thread_count = 1});
    const SkinWeights two = smooth(a, hard, {.thread_count = 2});
    const SkinWeights three = smooth(a, hard, {.thread_count = 3});
    EXPECT_EQ(weights_to_bytes(one), weights_to_bytes(two));
    EXPECT_EQ(weights_to_bytes(one), weights_to_bytes(three));
  }
}

TEST(SmoothWeights, RejectsBadArguments) {
  const Avatar& a = synthetic();
  const Binding hard = bind(a, BoneSet::kTree);
  std::vector<float> pos(a.human.cloud.pos.begin(), a.human.cloud.pos.end());
  EXPECT_EQ(smooth_weights(std::span(pos).first(pos.size() - 1), hard, a.skeleton).status().code(),
            ErrorCode::kUsage);
  EXPECT_EQ(smooth_weights(std::span(pos).first(pos.size() - 3), hard, a.skeleton).status().code(),
            ErrorCode::kUsage);
  EXPECT_EQ(smooth_weights(pos, hard, a.skeleton, {.blend_factor = -1}).status().code(),
            ErrorCode::kUsage);
  EXPECT_EQ(smooth_weights(pos, hard, a.skeleton, {.min_thickness_m = 0}).status().code(),
            ErrorCode::kUsage);
  pos[7] = NAN;
  const Status s = smooth_weights(pos, hard, a.skeleton).status();
  EXPECT_EQ(s.code(), ErrorCode::kUsage);
  EXPECT_NE(s.message().find("Gaussian 2"), std::string::npos) << s.message();
}

TEST(SmoothWeights, ThicknessIsTheLimbRadius) {
  const Avatar& a = synthetic();
  const Binding hard = bind(a, BoneSet::kTree);
  Result<std::vector<float>> r = bone_thickness(a.human.cloud.pos, hard, a.skeleton, 0.001f);
  ASSERT_TRUE(r.is_ok());
  const float thigh = (*r)[bone_index(BoneSet::kTree, 23, 25)];
  const float fore = (*r)[bone_index(BoneSet::kTree, 13, 15)];
  std::printf("thickness: thigh %.3f m, forearm %.3f m\n", thigh, fore);
  EXPECT_GT(thigh, fore);  // a human's thigh is thicker than its forearm
  EXPECT_GT(fore, 0.015f);
  EXPECT_LT(thigh, 0.15f);
}

// The armpits (humanoid set): under a raised arm the skin at the arm's root is shared with the
// torso more than the top of the shoulder at the same distance past the joint (the blend plane
// bisects the arm and the torso's side, pivoting at the top of the arm). With the two bones'
// bisector instead, the T pose's nearly collinear clavicle and upper arm give the two sides
// about the same weight.
TEST(SmoothWeights, UnderARaisedArmTheSkinIsSharedWithTheTorso) {
  static const Avatar t = make_avatar(SyntheticPose::kT, 0);
  const BoneSet set = BoneSet::kHumanoid;
  const Binding hard = bind(t, set);
  const SkinWeights w = smooth(t, hard);
  const auto bones = bones_of(set);
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3f j = t.rest[11 + side].cast<float>();
    const Eigen::Vector3f u_arm = (t.rest[13 + side].cast<float>() - j).normalized();
    const Eigen::Vector3f u_hip = (t.rest[23 + side].cast<float>() - j).normalized();
    const Eigen::Vector3f down = (u_hip - u_hip.dot(u_arm) * u_arm).normalized();
    const int upper = bone_index(set, 11 + side, 13 + side);
    constexpr int kBins = 5;  // 1 cm bins, 0-5 cm past the shoulder
    std::array<double, kBins> under{}, over{};
    std::array<int, kBins> n_under{}, n_over{};
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (hard.bone[i] != upper) continue;
      const Eigen::Vector3f v = pos_of(t, i) - j;
      const float s = v.dot(u_arm);
      const int bin = static_cast<int>(std::floor(s / 0.01f));
      if (bin < 0 || bin >= kBins) continue;
      float torso = 0;  // the weight that stays with the torso's bones
      for (int k = 0; k < kMaxBonesPerGaussian; ++k)
        if (body_region_of_bone(bones[w.bone[i][k]]) == BodyRegion::kTorso) torso += w.weight[i][k];
      const float across = v.dot(down);
      if (across > 0.01f) {
        under[bin] += torso;
        ++n_under[bin];
      } else if (across < -0.01f) {
        over[bin] += torso;
        ++n_over[bin];
      }
    }
    std::printf("side %d torso weight by cm past the shoulder, under / over the arm:", side);
    for (int k = 0; k < kBins; ++k) {
      ASSERT_GT(n_under[k], 10) << "bin " << k;
      ASSERT_GT(n_over[k], 10) << "bin " << k;
      under[k] /= n_under[k];
      over[k] /= n_over[k];
      std::printf(" %.2f/%.2f", under[k], over[k]);
    }
    std::printf("\n");
    for (int k = 0; k < kBins; ++k)
      EXPECT_GT(under[k], over[k] + 0.1) << "side " << side << " bin " << k;
  }
}

TEST(WeightsBin, FileRoundTripIsBitExact) {
  const Avatar& a = synthetic();
  const SkinWeights w = smooth(a, bind(a, BoneSet::kTree));
  TempDir dir;
  const std::string path = dir.file("weights.bin");
  ASSERT_TRUE(write_weights_bin(w, path));
  const std::vector<std::byte> bytes = splatrig::testing::read_bytes(path);
  EXPECT_EQ(bytes.size(), kWeightsHeaderBytes + 24 * w.size());
  EXPECT_EQ(std::memcmp(bytes.data(), "SPRGWGTS", 8), 0);
  Result<SkinWeights> back = read_weights_bin(path);
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  EXPECT_EQ(back->bone, w.bone);
  for (std::size_t i = 0; i < w.size(); ++i)
    for (int k = 0; k < 4; ++k)
      ASSERT_EQ(std::bit_cast<std::uint32_t>(back->weight[i][k]),
                std::bit_cast<std::uint32_t>(w.weight[i][k]));
  EXPECT_EQ(weights_to_bytes(*back), bytes);
  // An invalid set is refused and leaves nothing behind.
  SkinWeights bad = w;
  bad.weight[0][0] = 2.0f;
  const std::string other = dir.file("bad.bin");
  EXPECT_EQ(write_weights_bin(bad, other).code(), ErrorCode::kUsage);
  EXPECT_EQ(dir.entries().size(), 1u);
  EXPECT_EQ(read_weights_bin(dir.file("missing.bin")).status().code(), ErrorCode::kUnreadable);
}

TEST(WeightsBin, TruncationAtEveryByteIsRejected) {
  const std::vector<std::byte> bytes = weights_to_bytes(small_weights());
  ASSERT_TRUE(parse_weights_bin(bytes, "w.bin").is_ok());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    Result<SkinWeights> r = parse_weights_bin(std::span(bytes).first(n), "w.bin");
    ASSERT_FALSE(r.is_ok()) << n;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    EXPECT_EQ(r.status().file(), "w.bin");
  }
  std::vector<std::byte> longer = bytes;
  longer.push_back(std::byte{0});
  EXPECT_NE(parse_weights_bin(longer, "w.bin").status().message().find("trailing"),
            std::string::npos);
}

TEST(WeightsBin, CorruptedFieldsAreRejectedWithTheirOffset) {
  const std::vector<std::byte> good = weights_to_bytes(small_weights());
  const std::size_t n = small_weights().size();
  const std::size_t wbase = kWeightsHeaderBytes + 8 * n;
  auto put_f32 = [](std::vector<std::byte>& b, std::size_t at, float v) {
    store_f32_le(b.data() + at, v);
  };
  struct Case {
    const char* what;
    std::size_t at;       // expected byte offset
    const char* message;  // part of it
    std::vector<std::byte> bytes;
  };
  std::vector<Case> cases;
  auto with = [&](std::size_t at, std::uint8_t v) {
    std::vector<std::byte> b = good;
    b[at] = std::byte{v};
    return b;
  };
  cases.push_back({"magic", 0, "magic", with(3, 'X')});
  cases.push_back({"version", 8, "version", with(8, 2)});
  cases.push_back({"bone set", 12, "bone set", with(12, 7)});
  cases.push_back({"bone count", 24, "bone count", with(24, 35)});
  cases.push_back({"count", good.size(), "truncated", with(16, 9)});
  cases.push_back({"bone index", kWeightsHeaderBytes + 8 * 3 + 2, "Gaussian 3",
                   with(kWeightsHeaderBytes + 8 * 3 + 2, 40)});
  {
    std::vector<std::byte> b = good;
    put_f32(b, wbase + 16 * 1, NAN);
    cases.push_back({"NaN", wbase + 16, "Gaussian 1", b});
  }
  {
    std::vector<std::byte> b = good;
    put_f32(b, wbase + 16 * 0 + 4, 0.26f);  // sum 1.01
    cases.push_back({"sum", wbase, "sum", b});
  }
  {
    std::vector<std::byte> b = good;
    put_f32(b, wbase + 16 * 3 + 8, 0.35f);  // unsorted (0.4, 0.3, 0.35, ...)
    cases.push_back({"order", wbase + 16 * 3 + 8, "sorted", b});
  }
  {
    std::vector<std::byte> b = good;
    put_f32(b, wbase + 16 * 2 + 12, 0.5f);  // unbound with a weight
    cases.push_back({"unbound", wbase + 16 * 2 + 12, "unbound", b});
  }
  {
    std::vector<std::byte> b = good;
    put_f32(b, wbase + 16 * 1, -0.0f);  // negative zero sorts badly and sums to 0
    cases.push_back({"negzero", wbase + 16, "Gaussian 1", b});
  }
  for (const Case& c : cases) {
    Result<SkinWeights> r = parse_weights_bin(c.bytes, "w.bin");
    ASSERT_FALSE(r.is_ok()) << c.what;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat) << c.what;
    EXPECT_EQ(r.status().byte_offset(), c.at) << c.what << ": " << r.status().to_string();
    EXPECT_NE(r.status().to_string().find(c.message), std::string::npos)
        << c.what << ": " << r.status().to_string();
    EXPECT_NE(r.status().to_string().find("w.bin"), std::string::npos);
  }
}

TEST(PaintWeight, HeatColoursByTheCarriedWeight) {
  EXPECT_EQ(heat_colour(0.0f), (std::array<float, 3>{0, 0, 0}));
  EXPECT_EQ(heat_colour(1.0f), (std::array<float, 3>{1, 1, 1}));
  const auto mid = heat_colour(0.5f);
  EXPECT_FLOAT_EQ(mid[0], 1.0f);
  EXPECT_FLOAT_EQ(mid[1], 0.5f);
  EXPECT_FLOAT_EQ(mid[2], 0.0f);
  const Avatar& a = synthetic();
  const Binding hard = bind(a, BoneSet::kTree);
  const SkinWeights w = smooth(a, hard);
  GaussianCloud cloud = a.human.cloud;
  ASSERT_TRUE(paint_weight(cloud, w, 13));  // left elbow carries the forearm
  const int fore = bone_index(BoneSet::kTree, 13, 15);
  std::size_t lit = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float t = weight_of(w, i, fore);  // the only bone 13 carries in the tree
    const auto rgb = heat_colour(t);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(cloud.sh_dc[i * 3 + c], (rgb[c] - 0.5) / kShC0, 1e-5);
    lit += t > 0;
  }
  EXPECT_GT(lit, 100u);
  for (float x : cloud.sh_rest) ASSERT_EQ(x, 0.0f);
  EXPECT_EQ(paint_weight(cloud, w, 41).code(), ErrorCode::kUsage);
  SkinWeights fewer = w;
  fewer.bone.pop_back();
  fewer.weight.pop_back();
  EXPECT_EQ(paint_weight(cloud, fewer, 13).code(), ErrorCode::kUsage);
}

// ---- the shared GT avatars ----
using namespace gt_avatars;  // regions, gt.json, the GT skeleton (gt_avatars.h)

// Mean over bound Gaussians of the total variation between our and the GT region weights,
// 0.5 sum_r |w_ours(r) - w_gt(r)| in [0, 1]; `zone` the same over Gaussians the GT blends
// (GT region weight below 0.95 everywhere).
struct Distance {
  double all = 0, zone = 0;
};

Distance region_distance(const SkinWeights& w, const std::vector<std::byte>& gt_bytes,
                         const std::vector<int>& joint_region) {
  const std::size_t n = w.size();
  const auto bones = bones_of(w.bone_set);
  double sum = 0, zone_sum = 0;
  std::size_t count = 0, zone_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (w.is_unbound(i)) continue;
    std::array<double, kRegionCount> ours{}, gt{};
    for (int k = 0; k < 4; ++k) ours[region_of_bone(bones[w.bone[i][k]])] += w.weight[i][k];
    for (std::size_t k = 0; k < 4; ++k)
      gt[joint_region.at(load_u16_le(gt_bytes.data() + i * 8 + 2 * k))] +=
          load_f32_le(gt_bytes.data() + n * 8 + i * 16 + 4 * k);
    double tv = 0, gt_max = 0;
    for (int r = 0; r < kRegionCount; ++r) {
      tv += std::fabs(ours[r] - gt[r]);
      gt_max = std::max(gt_max, gt[r]);
    }
    tv *= 0.5;
    sum += tv;
    ++count;
    if (gt_max < 0.95) {
      zone_sum += tv;
      ++zone_count;
    }
  }
  return {count ? sum / static_cast<double>(count) : 0.0,
          zone_count ? zone_sum / static_cast<double>(zone_count) : 0.0};
}

TEST(SmoothWeightsGt, CloserToTheGroundTruthSkinThanHardBinding) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const std::filesystem::path avatars = shared / "data" / "avatars";
  constexpr std::array<float, 5> kFactors = {0.5f, 1.0f, 1.5f, 2.0f, 3.0f};
  std::array<double, kFactors.size()> smooth_sum{};
  double hard_sum = 0, default_sum = 0;
  int measured = 0;
  for (const char* name :
       {"quaternius_men_casual", "quaternius_men_suit", "quaternius_women_casual",
        "quaternius_women_suit", "cesiumman", "animeboy_vroid"}) {
    const std::filesystem::path dir = avatars / name;
    if (!std::filesystem::exists(dir / "weights.bin")) continue;
    const nlohmann::json gt = read_json(dir / "gt.json");
    const nlohmann::json wj = read_json(dir / "weights.json");
    Result<io::LoadedSplats> avatar = io::read_splat_file((dir / "avatar.ply").string());
    ASSERT_TRUE(avatar.is_ok()) << avatar.status().to_string();
    const GaussianCloud& cloud = avatar->cloud;
    const std::vector<std::byte> gw = splatrig::testing::read_bytes((dir / "weights.bin").string());
    ASSERT_EQ(gw.size(), cloud.size() * 24) << name;
    std::vector<int> joint_region;
    for (const auto& jn : wj["joint_names"]) joint_region.push_back(region_of_joint(jn));
    const Skeleton skeleton = gt_skeleton(gt);
    const auto rest = rig_joint_positions(skeleton);
    Result<Binding> hard =
        bind_gaussians(cloud.pos, bone_segments(rest, BoneSet::kTree), BoneSet::kTree);
    ASSERT_TRUE(hard.is_ok());
    const Distance h = region_distance(SkinWeights::from_hard(*hard), gw, joint_region);
    std::printf("%-24s hard %.4f (zone %.3f)", name, h.all, h.zone);
    hard_sum += h.all;
    {
      Result<SkinWeights> w = smooth_weights(cloud.pos, *hard, skeleton);  // default options
      ASSERT_TRUE(w.is_ok()) << w.status().to_string();
      const Distance d = region_distance(*w, gw, joint_region);
      EXPECT_LT(d.all, h.all) << name;
      default_sum += d.all;
    }
    for (std::size_t f = 0; f < kFactors.size(); ++f) {
      Result<SkinWeights> w =
          smooth_weights(cloud.pos, *hard, skeleton, {.blend_factor = kFactors[f]});
      ASSERT_TRUE(w.is_ok()) << w.status().to_string();
      const Distance d = region_distance(*w, gw, joint_region);
      std::printf("  x%.1f %.4f (zone %.3f)", kFactors[f], d.all, d.zone);
      smooth_sum[f] += d.all;
    }
    std::printf("\n");
    ++measured;
  }
  EXPECT_EQ(measured, 6);
  if (measured == 0) return;
  std::printf("mean region distance to GT over %d avatars: hard %.4f", measured,
              hard_sum / measured);
  for (std::size_t f = 0; f < kFactors.size(); ++f)
    std::printf(", factor %.1f %.4f", kFactors[f], smooth_sum[f] / measured);
  std::printf("\n");
  std::printf("default options: %.4f\n", default_sum / measured);
  EXPECT_LT(default_sum, 0.9 * hard_sum);  // clearly closer to the GT skin than hard binding
  for (double s : smooth_sum) EXPECT_GE(s, 0.98 * default_sum);  // the default is (near) the best
}

}  // namespace
}  // namespace splatrig::rig
