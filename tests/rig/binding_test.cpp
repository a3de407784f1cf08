// Binding: the segment distance, the fast binder against the nested-loop reference (exactly),
// floaters left unbound, and binding.bin round trips and truncation.
#include "splatrig/rig/binding.h"

#include <gtest/gtest.h>

#include "stick_figure.h"
#include "test_support.h"

namespace splatrig::rig {
namespace {

using splatrig::testing::TempDir;

std::vector<BoneSegment> t_pose_segments(BoneSet set) {
  return bone_segments(rig_joint_positions(testing::t_pose_skeleton()), set);
}

TEST(SegmentDistance, ProjectsAndClamps) {
  const BoneSegment s{{0, 0, 0}, {2, 0, 0}};
  EXPECT_FLOAT_EQ(segment_distance_squared({1, 3, 0}, s), 9.0f);   // onto the middle
  EXPECT_FLOAT_EQ(segment_distance_squared({-1, 0, 1}, s), 2.0f);  // past a: to a
  EXPECT_FLOAT_EQ(segment_distance_squared({4, 0, 0}, s), 4.0f);   // past b: to b
  const BoneSegment point{{1, 1, 1}, {1, 1, 1}};                   // zero length
  EXPECT_FLOAT_EQ(segment_distance_squared({1, 1, 3}, point), 4.0f);
}

TEST(Bind, StickFigureBindsToTheBoneItWasSampledOn) {
  const testing::StickCloud s = testing::stick_cloud(testing::t_pose_skeleton(), 40, 0.02, 0, 3);
  const std::vector<BoneSegment> seg = t_pose_segments(BoneSet::kTree);
  Result<Binding> b = bind_gaussians(s.cloud.pos, seg, BoneSet::kTree);
  ASSERT_TRUE(b.is_ok()) << b.status().to_string();
  EXPECT_EQ(b->bone_count, 34u);
  EXPECT_EQ(b->unbound_count(), 0u);
  // Face bones (a few cm, radiating from the nose) and hand/foot bones (sharing the wrist or
  // ankle) overlap within the 2 cm sampling radius; the long bones must be exact.
  const auto bones = bones_of(BoneSet::kTree);
  auto small = [](int j) {
    return (j >= 1 && j <= 10) || (j >= 17 && j <= 22) || (j >= 29 && j <= 32);
  };
  std::size_t same = 0, long_bones = 0;
  for (std::size_t i = 0; i < s.bone.size(); ++i) {
    const JointPair bone = bones[s.bone[i]];
    if (small(bone.a) || small(bone.b)) continue;
    ++long_bones;
    same += b->bone[i] == s.bone[i];
  }
  EXPECT_EQ(long_bones,
            40u * 14);  // spine, neck, 2 hip, 2 shoulder, 2x(upper, fore), 2x(thigh, shin)
  EXPECT_GT(static_cast<double>(same) / static_cast<double>(long_bones), 0.97);  // near shared ends
}

TEST(Bind, FastEqualsTheReferenceExactly) {
  for (BoneSet set : {BoneSet::kTree, BoneSet::kMediaPipe}) {
    const std::vector<BoneSegment> seg = t_pose_segments(set);
    // Random points in and around the body, plus the joints themselves (ties between bones
    // that share an end: the lower index must win in both).
    GaussianCloud c = splatrig::testing::random_cloud(70001, 0, 5, 0.0f);
    for (std::size_t i = 0; i < c.size(); ++i) c.pos[i * 3 + 1] = 0.9f + 0.5f * c.pos[i * 3 + 1];
    const auto rest = rig_joint_positions(testing::t_pose_skeleton());
    for (int j = 0; j < kRigJointCount; ++j)
      for (int a = 0; a < 3; ++a) c.pos[j * 3 + a] = static_cast<float>(rest[j][a]);
    // Non-finite positions (an untrusted file may hold them) take the same path in both.
    c.pos[100 * 3] = NAN;
    c.pos[101 * 3 + 1] = INFINITY;
    c.pos[102 * 3 + 2] = -INFINITY;
    for (const BindOptions opt : {BindOptions{0.25f, 1}, BindOptions{0.25f, 2},
                                  BindOptions{0.25f, 0}, BindOptions{0.05f, 3}}) {
      Result<Binding> fast = bind_gaussians(c.pos, seg, set, opt);
      Result<Binding> ref = bind_gaussians_reference(c.pos, seg, set, opt);
      ASSERT_TRUE(fast.is_ok() && ref.is_ok());
      ASSERT_EQ(fast->bone.size(), ref->bone.size());
      std::size_t diff = 0;
      for (std::size_t i = 0; i < c.size(); ++i) diff += fast->bone[i] != ref->bone[i];
      EXPECT_EQ(diff, 0u) << bone_set_name(set) << " threads " << opt.thread_count;
      for (std::size_t i = 100; i < 103; ++i) EXPECT_EQ(fast->bone[i], kUnbound) << i;
      EXPECT_GT(ref->unbound_count(), 0u);
      EXPECT_LT(ref->unbound_count(), c.size());
    }
  }
}

TEST(Bind, FloatersAreUnbound) {
  testing::StickCloud s = testing::stick_cloud(testing::t_pose_skeleton(), 10, 0.02, 0, 4);
  s.cloud.pos[0] = 5.0f;   // far to the left
  s.cloud.pos[4] = -0.6f;  // Gaussian 1 under the floor
  const std::vector<BoneSegment> seg = t_pose_segments(BoneSet::kTree);
  Result<Binding> b = bind_gaussians(s.cloud.pos, seg, BoneSet::kTree, {0.3f, 0});
  ASSERT_TRUE(b.is_ok());
  EXPECT_EQ(b->bone[0], kUnbound);
  EXPECT_EQ(b->bone[1], kUnbound);
  EXPECT_EQ(b->unbound_count(), 2u);
  EXPECT_EQ(b->counts_per_bone().size(), 34u);
}

TEST(Bind, WithinReachBindsOnlyTheUnboundThatABoneReaches) {
  testing::StickCloud s = testing::stick_cloud(testing::t_pose_skeleton(), 10, 0.02, 0, 4);
  const std::vector<BoneSegment> seg = t_pose_segments(BoneSet::kTree);
  // Gaussian 0 0.4 m in front of the first bone's middle, Gaussian 1 5 m to the left.
  const Eigen::Vector3f mid0 = 0.5f * (seg[0].a + seg[0].b);
  for (int a = 0; a < 3; ++a) s.cloud.pos[static_cast<std::size_t>(a)] = mid0[a];
  s.cloud.pos[2] += 0.4f;
  s.cloud.pos[3] = 5.0f;
  Result<Binding> b = bind_gaussians(s.cloud.pos, seg, BoneSet::kTree, {0.3f, 0});
  ASSERT_TRUE(b.is_ok());
  ASSERT_EQ(b->bone[0], kUnbound);
  ASSERT_EQ(b->bone[1], kUnbound);
  const Binding before = *b;
  std::vector<float> reach(seg.size(), 0.3f);
  Result<std::size_t> none = bind_within_reach(s.cloud.pos, seg, reach, *b);
  ASSERT_TRUE(none.is_ok()) << none.status().to_string();
  EXPECT_EQ(*none, 0u);
  EXPECT_EQ(b->bone, before.bone);
  reach[0] = 0.45f;  // the first bone now reaches Gaussian 0, nothing reaches the floater
  Result<std::size_t> one = bind_within_reach(s.cloud.pos, seg, reach, *b);
  ASSERT_TRUE(one.is_ok());
  EXPECT_EQ(*one, 1u);
  EXPECT_EQ(b->bone[0], 0u);
  EXPECT_EQ(b->bone[1], kUnbound);
  for (std::size_t i = 2; i < b->size(); ++i) EXPECT_EQ(b->bone[i], before.bone[i]) << i;
  reach.pop_back();
  EXPECT_EQ(bind_within_reach(s.cloud.pos, seg, reach, *b).status().code(), ErrorCode::kUsage);
}

TEST(Bind, RejectsBadArguments) {
  const std::vector<BoneSegment> seg = t_pose_segments(BoneSet::kTree);
  const std::vector<float> pos = {0, 1, 0, 1};
  EXPECT_EQ(bind_gaussians(pos, seg, BoneSet::kTree).status().code(), ErrorCode::kUsage);
  const std::vector<float> ok = {0, 1, 0};
  EXPECT_EQ(bind_gaussians(ok, seg, BoneSet::kMediaPipe).status().code(), ErrorCode::kUsage);
  EXPECT_EQ(bind_gaussians(ok, seg, BoneSet::kTree, {0.0f, 0}).status().code(), ErrorCode::kUsage);
  std::vector<BoneSegment> nan = seg;
  nan[3].b.x() = NAN;
  EXPECT_EQ(bind_gaussians(ok, nan, BoneSet::kTree).status().code(), ErrorCode::kUsage);
}

Binding sample_binding(std::size_t n) {
  Binding b;
  b.bone_set = BoneSet::kMediaPipe;
  b.bone_count = 35;
  for (std::size_t i = 0; i < n; ++i)
    b.bone.push_back(i % 7 == 3 ? kUnbound : static_cast<std::uint16_t>((i * 13) % 35));
  return b;
}

TEST(BindingBin, RoundTrip) {
  const TempDir dir;
  const Binding b = sample_binding(1001);
  ASSERT_TRUE(write_binding_bin(b, dir.file("binding.bin")).is_ok());
  const std::vector<std::byte> bytes = splatrig::testing::read_bytes(dir.file("binding.bin"));
  EXPECT_EQ(bytes.size(), kBindingHeaderBytes + 2 * 1001);
  Result<Binding> back = read_binding_bin(dir.file("binding.bin"));
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  EXPECT_EQ(back->bone_set, BoneSet::kMediaPipe);
  EXPECT_EQ(back->bone_count, 35u);
  EXPECT_EQ(back->bone, b.bone);
  ASSERT_TRUE(write_binding_json(b, dir.file("binding.json")).is_ok());
  EXPECT_EQ(dir.entries().size(), 2u);
}

TEST(BindingBin, EveryTruncationAndBadFieldIsRejected) {
  const std::vector<std::byte> good = binding_to_bytes(sample_binding(50));
  ASSERT_TRUE(parse_binding_bin(good, "b.bin").is_ok());
  for (std::size_t n = 0; n < good.size(); ++n) {
    Result<Binding> r = parse_binding_bin(std::span(good).first(n), "b.bin");
    ASSERT_FALSE(r.is_ok()) << n;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    EXPECT_EQ(r.status().file(), "b.bin");
  }
  auto with = [&](std::size_t at, std::uint8_t v) {
    std::vector<std::byte> b = good;
    b[at] = static_cast<std::byte>(v);
    Result<Binding> r = parse_binding_bin(b, "b.bin");
    EXPECT_FALSE(r.is_ok()) << at;
    return r.is_ok() ? std::string() : r.status().to_string();
  };
  auto has = [](const std::string& m, const char* what) {
    EXPECT_NE(m.find(what), std::string::npos) << m;
  };
  has(with(0, 'X'), "magic");
  has(with(8, 2), "version");
  has(with(12, 7), "bone set");
  has(with(24, 34), "bone count");
  has(with(16, 200), "truncated");
  has(with(23, 0x80), "truncated");  // a huge count: no allocation, just an error
  has(with(32, 40), "out of range");
  {
    std::vector<std::byte> b = good;
    b.push_back(std::byte{0});
    b.push_back(std::byte{0});
    Result<Binding> r = parse_binding_bin(b, "b.bin");
    ASSERT_FALSE(r.is_ok());
    has(r.status().to_string(), "trailing");
  }
  const TempDir dir;
  EXPECT_EQ(read_binding_bin(dir.file("none.bin")).status().code(), ErrorCode::kUnreadable);
}

}  // namespace
}  // namespace splatrig::rig
