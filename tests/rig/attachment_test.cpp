// Attachments: specification parsing, the bone a joint's Gaussians follow, applying them, and
// the errors for selections that select nothing, unknown joints and overlaps.
#include "splatrig/rig/attachment.h"

#include <gtest/gtest.h>

#include <fstream>

#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/skeleton.h"
#include "test_support.h"

namespace splatrig::rig {
namespace {

GaussianCloud line_cloud(std::size_t n) {  // Gaussians at x = 0, 0.01, 0.02, ...
  GaussianCloud c;
  c.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    c.pos[3 * i] = 0.01f * static_cast<float>(i);
    c.quat_wxyz[4 * i] = 1.0f;
  }
  return c;
}

Binding bound_to(std::size_t n, std::uint16_t bone) {
  Binding b;
  b.bone_set = kDefaultBoneSet;
  b.bone_count = static_cast<std::uint32_t>(bones_of(kDefaultBoneSet).size());
  b.bone.assign(n, bone);
  return b;
}

TEST(Attachment, ParsesSpheresBoxesAndJointNames) {
  Result<Attachment> s = parse_attachment("0.1,1.2,-0.3,0.15:right_wrist");
  ASSERT_TRUE(s.is_ok()) << s.status().to_string();
  EXPECT_EQ(s->kind, Attachment::Kind::kSphere);
  EXPECT_EQ(s->joint, 16);
  EXPECT_DOUBLE_EQ(s->sphere[2], -0.3);
  EXPECT_EQ(attachment_spec(*s), "0.1,1.2,-0.3,0.15:right_wrist");
  // The printed numbers read back exactly (fuzz_attachment found a box whose corners 9 digits
  // could not tell apart: printed, it had no volume).
  const std::string thin = "5.5e30,55555.5555555555,1,5.5e37,55555.555555555555555,2:3";
  Result<Attachment> t = parse_attachment(thin);
  ASSERT_TRUE(t.is_ok()) << t.status().to_string();
  Result<Attachment> back = parse_attachment(attachment_spec(*t));
  ASSERT_TRUE(back.is_ok()) << back.status().to_string() << ": " << attachment_spec(*t);
  EXPECT_EQ(back->box, t->box);
  Result<Attachment> b = parse_attachment("1,1,1,0,0,0:15");
  ASSERT_TRUE(b.is_ok());
  EXPECT_EQ(b->kind, Attachment::Kind::kBox);
  EXPECT_EQ(b->joint, 15);
  EXPECT_DOUBLE_EQ(b->box[0], 0.0);  // corners sorted
  EXPECT_DOUBLE_EQ(b->box[3], 1.0);
}

TEST(Attachment, BadSpecificationsSayWhy) {
  const auto message = [](const char* spec) {
    Result<Attachment> a = parse_attachment(spec);
    EXPECT_FALSE(a.is_ok()) << spec;
    return a ? std::string() : a.status().to_string();
  };
  EXPECT_NE(message("0,0,0,1").find("SELECTION:JOINT"), std::string::npos);
  EXPECT_NE(message("0,0,0,1:elbow_tip").find("unknown joint 'elbow_tip'"), std::string::npos);
  EXPECT_NE(message("0,0,0,1:41").find("outside 0..40"), std::string::npos);
  EXPECT_NE(message("0,0,0,-1:16").find("radius"), std::string::npos);
  EXPECT_NE(message("0,0,0,1,1:16").find("5 numbers"), std::string::npos);
  EXPECT_NE(message("0,0,0,1,0,1:16").find("no volume"), std::string::npos);
  EXPECT_NE(message("/no/such/file.txt:16").find("/no/such/file.txt"), std::string::npos);
}

TEST(Attachment, IndexFilesAndTheirErrors) {
  testing::TempDir dir;
  const std::string good = dir.file("idx.txt");
  std::ofstream(good) << "# the ball\n3 1, 2\n2\n";
  Result<Attachment> a = parse_attachment(good + ":right_index");
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  EXPECT_EQ(a->kind, Attachment::Kind::kIndices);
  EXPECT_EQ(a->indices, (std::vector<std::uint32_t>{1, 2, 3}));
  const std::string bad = dir.file("bad.txt");
  std::ofstream(bad) << "1 2\nthree\n";
  Result<Attachment> b = parse_attachment(bad + ":16");
  ASSERT_FALSE(b.is_ok());
  EXPECT_NE(b.status().message().find("line 2"), std::string::npos) << b.status().to_string();
  EXPECT_NE(b.status().to_string().find("bad.txt"), std::string::npos);
}

TEST(Attachment, JointsFollowTheirOwnBoneOrTheirParents) {
  const auto bones = bones_of(kDefaultBoneSet);
  const int wrist = attachment_bone(16, kDefaultBoneSet);
  ASSERT_GE(wrist, 0);
  EXPECT_EQ(bone_carrier(bones[static_cast<std::size_t>(wrist)]), 16);
  const int tip = attachment_bone(20, kDefaultBoneSet);  // an index knuckle carries no bone
  ASSERT_GE(tip, 0);
  EXPECT_EQ(bone_carrier(bones[static_cast<std::size_t>(tip)]), 16);
}

TEST(Attachment, AppliedGaussiansAreRigidOnTheJointsBone) {
  const GaussianCloud c = line_cloud(100);
  Binding b = bound_to(100, 0);
  std::vector<std::uint8_t> ruled;
  std::vector<Attachment> list = {*parse_attachment("0.1,0,0,0.025:16"),
                                  *parse_attachment("0.5,-1,-1,0.6,1,1:11")};
  ASSERT_TRUE(apply_attachments(list, c, b, ruled).is_ok());
  EXPECT_EQ(list[0].gaussians, 5u);  // x = 0.08 .. 0.12
  EXPECT_EQ(list[1].gaussians, 11u);
  const int wrist = attachment_bone(16, kDefaultBoneSet);
  EXPECT_EQ(b.bone[10], wrist);
  EXPECT_EQ(ruled[10], kRigidBit);
  EXPECT_EQ(b.bone[50], attachment_bone(11, kDefaultBoneSet));
  EXPECT_EQ(b.bone[30], 0);
  EXPECT_EQ(ruled[30], 0);
}

TEST(Attachment, NothingSelectedAndOverlapsAreRefused) {
  const GaussianCloud c = line_cloud(100);
  Binding b = bound_to(100, 0);
  std::vector<std::uint8_t> ruled;
  std::vector<Attachment> none = {*parse_attachment("5,5,5,0.1:16")};
  const Status s = apply_attachments(none, c, b, ruled);
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("selects no Gaussian"), std::string::npos) << s.message();
  std::vector<Attachment> both = {*parse_attachment("0.1,0,0,0.05:16"),
                                  *parse_attachment("0.15,0,0,0.05:15")};
  const Status o = apply_attachments(both, c, b, ruled);
  ASSERT_FALSE(o.is_ok());
  EXPECT_NE(o.message().find("overlaps attachment 1"), std::string::npos) << o.message();
  Attachment far;
  far.kind = Attachment::Kind::kIndices;
  far.indices = {99, 100};
  far.joint = 16;
  std::vector<Attachment> out_of_range = {far};
  const Status r = apply_attachments(out_of_range, c, b, ruled);
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.message().find("index 100"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace splatrig::rig
