// BVH reader, forward kinematics and MediaPipe mapping.
#include "splatrig/motion/bvh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "splatrig/rig/skeleton.h"
#include "test_support.h"

namespace splatrig::motion {
namespace {

using Eigen::Vector3d;

// Root A (position + rotation channels in `root_channels`), child B at (1, 0, 0) rotating in
// "Zrotation Xrotation Yrotation", End Site at (0, 2, 0) from B. One frame: `row`.
std::string two_joint_bvh(const std::string& root_channels, const std::string& row,
                          const std::string& root_offset = "0 0 0") {
  const int n = static_cast<int>(std::count(root_channels.begin(), root_channels.end(), ' ')) + 1;
  return "HIERARCHY\n"
         "ROOT A\n"
         "{\n"
         "\tOFFSET " + root_offset + "\n"
         "\tCHANNELS " + std::to_string(n) + " " + root_channels + "\n"
         "\tJOINT B\n"
         "\t{\n"
         "\t\tOFFSET 1 0 0\n"
         "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
         "\t\tEnd Site\n"
         "\t\t{\n"
         "\t\t\tOFFSET 0 2 0\n"
         "\t\t}\n"
         "\t}\n"
         "}\n"
         "MOTION\n"
         "Frames: 1\n"
         "Frame Time: 0.04\n" + row + "\n";
}

BvhClip parse_ok(const std::string& text) {
  Result<BvhClip> r = parse_bvh(text, "t.bvh");
  EXPECT_TRUE(r.is_ok()) << r.status().to_string();
  return r.is_ok() ? std::move(r).value() : BvhClip{};
}

std::string parse_error(const std::string& text, const std::string& name = "t.bvh") {
  Result<BvhClip> r = parse_bvh(text, name);
  EXPECT_FALSE(r.is_ok());
  if (r.is_ok()) return "";
  EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
  return r.status().to_string();
}

void expect_near(const Vector3d& got, const Vector3d& want, const char* what) {
  EXPECT_LT((got - want).norm(), 1e-12) << what << ": got " << got.transpose() << ", want "
                                        << want.transpose();
}

TEST(BvhParse, ReadsHierarchyChannelsAndFrames) {
  const BvhClip c = parse_ok(two_joint_bvh("Xposition Yposition Zposition Zrotation Xrotation Yrotation",
                                           "1 2 3 4 5 6 7 8 9"));
  ASSERT_EQ(c.joints.size(), 3u);
  EXPECT_EQ(c.joints[0].name, "A");
  EXPECT_EQ(c.joints[0].parent, -1);
  EXPECT_EQ(c.joints[1].name, "B");
  EXPECT_EQ(c.joints[1].parent, 0);
  EXPECT_TRUE(c.joints[2].end_site);
  EXPECT_EQ(c.joints[2].parent, 1);
  EXPECT_EQ(c.joints[2].offset, Vector3d(0, 2, 0));
  ASSERT_EQ(c.joints[0].channels.size(), 6u);
  EXPECT_EQ(c.joints[0].channels[3], BvhChannel::kZrotation);
  EXPECT_EQ(c.joints[1].first_channel, 6);
  EXPECT_EQ(c.channel_count, 9);
  EXPECT_EQ(c.frame_count, 1);
  EXPECT_DOUBLE_EQ(c.frame_time_s, 0.04);
  ASSERT_EQ(c.values.size(), 9u);
  EXPECT_EQ(c.values[8], 9.0);
  EXPECT_STREQ(bvh_channel_name(c.joints[1].channels[1]), "Xrotation");
}

TEST(BvhParse, AcceptsCrlfAndSeveralFrames) {
  std::string text = two_joint_bvh("Zrotation Xrotation Yrotation", "1 2 3 4 5 6");
  text.replace(text.find("Frames: 1"), 9, "Frames: 2");
  text += "\n7 8 9 10 11 12\n\n";
  std::string crlf;
  for (char ch : text) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
  const BvhClip c = parse_ok(crlf);
  ASSERT_EQ(c.frame_count, 2);
  EXPECT_EQ(c.frame(1)[0], 7.0);
  EXPECT_EQ(c.frame(1)[5], 12.0);
}

TEST(BvhFk, ZeroAnglesGiveSummedOffsets) {
  const BvhClip c = parse_ok(two_joint_bvh("Zrotation Xrotation Yrotation", "0 0 0 0 0 0", "1 2 3"));
  const std::vector<Vector3d> p = bvh_world_positions(c, 0);
  expect_near(p[0], {1, 2, 3}, "root");
  expect_near(p[1], {2, 2, 3}, "B");
  expect_near(p[2], {2, 4, 3}, "end");
}

TEST(BvhFk, NinetyDegreesAboutZTurnsXIntoY) {
  const BvhClip c = parse_ok(two_joint_bvh(
      "Xposition Yposition Zposition Zrotation Xrotation Yrotation", "10 20 30 90 0 0 0 0 0"));
  const std::vector<Vector3d> p = bvh_world_positions(c, 0);
  expect_near(p[0], {10, 20, 30}, "root");
  expect_near(p[1], {10, 21, 30}, "B: (1,0,0) turned to (0,1,0)");
  expect_near(p[2], {8, 21, 30}, "end: (0,2,0) turned to (-2,0,0)");
}

TEST(BvhFk, ChannelOrderMatters) {
  // Rz(90) Rx(90) (1,0,0) = (0,1,0), while Rx(90) Rz(90) (1,0,0) = (0,0,1).
  const BvhClip zxy = parse_ok(two_joint_bvh("Zrotation Xrotation Yrotation", "90 90 0 0 0 0"));
  const BvhClip xyz = parse_ok(two_joint_bvh("Xrotation Yrotation Zrotation", "90 0 90 0 0 0"));
  expect_near(bvh_world_positions(zxy, 0)[1], {0, 1, 0}, "ZXY");
  expect_near(bvh_world_positions(xyz, 0)[1], {0, 0, 1}, "XYZ");
  // Y last in ZXY: Rz(90) Rx(0) Ry(90) (1,0,0) = Rz(90) (0,0,-1) = (0,0,-1).
  const BvhClip zy = parse_ok(two_joint_bvh("Zrotation Xrotation Yrotation", "90 0 90 0 0 0"));
  expect_near(bvh_world_positions(zy, 0)[1], {0, 0, -1}, "ZXY with Y");
}

TEST(BvhFk, ChildRotationMovesOnlyDescendants) {
  // B: Xrotation 90 turns its End Site (0,2,0) into (0,0,2); B itself stays at (1,0,0).
  const BvhClip c = parse_ok(two_joint_bvh("Zrotation Xrotation Yrotation", "0 0 0 0 90 0"));
  const std::vector<Vector3d> p = bvh_world_positions(c, 0);
  expect_near(p[1], {1, 0, 0}, "B");
  expect_near(p[2], {1, 0, 2}, "end");
}

TEST(BvhFk, RootPositionReplacesOffsetChildPositionAdds) {
  std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 5 5 5\n CHANNELS 3 Zposition Xposition Yposition\n"
      " JOINT B\n {\n  OFFSET 1 0 0\n  CHANNELS 4 Xrotation Yposition Xposition Zrotation\n"
      "  End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 1\n"
      "3 1 2  0 0.5 0.25 90\n";
  const BvhClip c = parse_ok(text);
  const std::vector<Vector3d> p = bvh_world_positions(c, 0);
  expect_near(p[0], {1, 2, 3}, "root: channels in any order, replacing the OFFSET");
  expect_near(p[1], {2.25, 2.5, 3}, "B: OFFSET + (0.25, 0.5, 0)");
  expect_near(p[2], {2.25, 3.5, 3}, "end: B's Zrotation 90 turns (1,0,0) to (0,1,0)");
}

TEST(BvhParse, TruncatedAtEveryByteIsRejected) {
  // The last value is one character, so no prefix that cuts into the data can parse as a whole
  // file; only dropping trailing whitespace leaves the same content.
  std::string text = two_joint_bvh("Xposition Yposition Zposition Zrotation Xrotation Yrotation",
                                   "1 2 3 4 5 6 7 8 9");
  text.replace(text.find("Frames: 1"), 9, "Frames: 2");
  text += "0.5 -2 3e1 4 5 6 7 8 0\n";
  ASSERT_TRUE(parse_bvh(text, "t.bvh").is_ok());
  std::string trimmed = text;
  while (!trimmed.empty() && std::isspace(static_cast<unsigned char>(trimmed.back()))) trimmed.pop_back();
  int rejected = 0;
  for (std::size_t n = 0; n < text.size(); ++n) {
    const std::string prefix = text.substr(0, n);
    Result<BvhClip> r = parse_bvh(prefix, "t.bvh");
    if (n >= trimmed.size()) {
      EXPECT_TRUE(r.is_ok()) << n;
    } else {
      ASSERT_FALSE(r.is_ok()) << "prefix of " << n << " bytes parsed";
      EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
      EXPECT_NE(r.status().to_string().find("t.bvh: "), std::string::npos) << r.status().to_string();
      ++rejected;
    }
  }
  EXPECT_EQ(rejected, static_cast<int>(trimmed.size()));
}

TEST(BvhParse, RejectsNonFiniteNumbers) {
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "1e999", "1e8", "0x10", "1.2.3", "--1"}) {
    const std::string e = parse_error(
        two_joint_bvh("Zrotation Xrotation Yrotation", std::string("0 0 0 0 ") + bad + " 0"));
    EXPECT_NE(e.find("t.bvh: line 19: "), std::string::npos) << bad << ": " << e;
  }
  std::string text = two_joint_bvh("Zrotation Xrotation Yrotation", "0 0 0 0 0 0");
  text.replace(text.find("OFFSET 1 0 0"), 12, "OFFSET 1 nan 0");
  EXPECT_NE(parse_error(text).find("line 8: 'nan' is not a finite number"), std::string::npos);
}

TEST(BvhParse, WrongNumberCountNamesTheLine) {
  std::string text = two_joint_bvh("Zrotation Xrotation Yrotation", "1 2 3 4 5 6");
  text.replace(text.find("Frames: 1"), 9, "Frames: 3");
  text += "1 2 3 4 5\n1 2 3 4 5 6\n";
  EXPECT_NE(parse_error(text, "walk.bvh").find("walk.bvh: line 20: expected 6 numbers, found 5"),
            std::string::npos)
      << parse_error(text, "walk.bvh");
  text = two_joint_bvh("Zrotation Xrotation Yrotation", "1 2 3 4 5 6 7");
  EXPECT_NE(parse_error(text).find("line 19: expected 6 numbers, found 7"), std::string::npos);
}

TEST(BvhParse, FrameCountMustMatchTheLines) {
  std::string text = two_joint_bvh("Zrotation Xrotation Yrotation", "1 2 3 4 5 6");
  std::string more = text;
  more.replace(more.find("Frames: 1"), 9, "Frames: 2");
  EXPECT_NE(parse_error(more).find("line 18: truncated: "), std::string::npos);
  more += "                                                            \n";  // room for a frame
  EXPECT_NE(parse_error(more).find("truncated: expected 2 frames, found 1"), std::string::npos);
  EXPECT_NE(parse_error(text + "1 2 3 4 5 6\n").find("line 20: more frame lines"), std::string::npos);
  // A huge count is refused from the text length, before anything is allocated.
  std::string huge = text;
  huge.replace(huge.find("Frames: 1"), 9, "Frames: 2000000000");
  EXPECT_NE(parse_error(huge).find("cannot fit"), std::string::npos);
  huge.replace(huge.find("Frames: 2000000000"), 18, "Frames: 99999999999999999999");
  EXPECT_NE(parse_error(huge).find("out of range"), std::string::npos);
}

TEST(BvhParse, RejectsBrokenHierarchies) {
  const std::string good = two_joint_bvh("Zrotation Xrotation Yrotation", "0 0 0 0 0 0");
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return parse_error(t);
  };
  EXPECT_NE(edit("HIERARCHY", "HIERARCH").find("line 1: expected HIERARCHY"), std::string::npos);
  EXPECT_NE(edit("CHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd", "CHANNELS 7 Zrotation Xrotation Yrotation\n\t\tEnd")
                .find("channel count '7' is out of range"),
            std::string::npos);
  EXPECT_NE(edit("CHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd", "CHANNELS 3 Zrotation Xrotation Zrotation\n\t\tEnd")
                .find("listed twice"),
            std::string::npos);
  EXPECT_NE(edit("Yrotation\n\tJOINT", "Wrotation\n\tJOINT").find("unknown channel 'Wrotation'"),
            std::string::npos);
  EXPECT_NE(edit("\t\t\tOFFSET 0 2 0\n", "\t\t\tOFFSET 0 2 0\n\t\t\tCHANNELS 1 Xrotation\n").find("CHANNELS in an End Site"),
            std::string::npos);
  EXPECT_NE(edit("\t\tOFFSET 1 0 0\n", "").find("has no OFFSET"), std::string::npos);
  EXPECT_NE(edit("\t}\n}\n", "\t}\n").find("line 15: unexpected 'MOTION' in joint 'A'"),
            std::string::npos);
  EXPECT_NE(edit("MOTION", "}\nMOTION").find("expected ROOT or MOTION, found '}'"), std::string::npos);
  EXPECT_NE(edit("Frame Time: 0.04", "Frame Time: 0").find("Frame Time must be > 0"), std::string::npos);
  EXPECT_NE(edit("End Site", "End Sight").find("expected 'End Site'"), std::string::npos);
  EXPECT_NE(parse_error("").find("unexpected end of file"), std::string::npos);
}

TEST(BvhParse, DeepNestingNeedsNoRecursion) {
  std::string text = "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  const int depth = kBvhMaxJoints - 1;
  for (int i = 0; i < depth; ++i) text += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
  for (int i = 0; i <= depth; ++i) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 1\n0\n";
  const BvhClip c = parse_ok(text);
  ASSERT_EQ(static_cast<int>(c.joints.size()), kBvhMaxJoints);
  EXPECT_NEAR(bvh_world_positions(c, 0).back().y(), depth, 1e-9);
  text.replace(text.find("JOINT J0\n{\nOFFSET 0 1 0\n"), 0, "JOINT X\n{\nOFFSET 0 1 0\n}\n");
  EXPECT_NE(parse_error(text).find("more than 4096 joints"), std::string::npos);
}

// A flat hierarchy: ROOT `root` with every other name as a child (no channels of its own).
std::string named_bvh(const std::string& root, const std::vector<std::string>& names) {
  std::string t = "HIERARCHY\nROOT " + root + "\n{\nOFFSET 0 0 0\nCHANNELS 1 Yrotation\n";
  double x = 1;
  for (const std::string& n : names) {
    t += "JOINT " + n + "\n{\nOFFSET " + std::to_string(x) + " 0 0\n}\n";
    x += 1;
  }
  return t + "}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0\n";
}

int index_of(const BvhClip& c, const std::string& name) {
  for (std::size_t i = 0; i < c.joints.size(); ++i)
    if (c.joints[i].name == name) return static_cast<int>(i);
  return -2;
}

const std::vector<std::string> kCmu = {
    "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RHipJoint", "RightUpLeg",
    "RightLeg", "RightFoot", "RightToeBase", "Spine", "Head", "LeftShoulder", "LeftArm",
    "LeftForeArm", "LeftHand", "LeftFingerBase", "LFingers", "RightShoulder", "RightArm",
    "RightForeArm", "RightHand", "RightFingerBase", "RFingers"};

TEST(BvhMapping, CmuNames) {
  const BvhClip c = parse_ok(named_bvh("Hips", kCmu));
  Result<BvhMapping> m = map_bvh_joints(c);
  ASSERT_TRUE(m.is_ok()) << m.status().to_string();
  const std::pair<int, const char*> want[] = {
      {23, "LeftUpLeg"}, {25, "LeftLeg"},  {27, "LeftFoot"},     {31, "LeftToeBase"},
      {11, "LeftArm"},   {13, "LeftForeArm"}, {15, "LeftHand"},  {19, "LFingers"},
      {0, "Head"},       {24, "RightUpLeg"}, {26, "RightLeg"},   {28, "RightFoot"},
      {32, "RightToeBase"}, {12, "RightArm"}, {14, "RightForeArm"}, {16, "RightHand"},
      {20, "RFingers"}};
  for (const auto& [id, name] : want) EXPECT_EQ(m->joint[id], index_of(c, name)) << id;
  EXPECT_EQ(m->joint[29], -1);  // heels have no BVH joint
  EXPECT_EQ(m->joint[30], -1);
  EXPECT_EQ(m->joint[rig::kSpine], index_of(c, "Spine"));  // the generic chain: spine, head
  EXPECT_EQ(m->joint[rig::kHeadJoint], index_of(c, "Head"));
  EXPECT_EQ(m->joint[rig::kChest], -1);
  EXPECT_EQ(m->joint[rig::kPelvis], -1);  // never mapped: the hips' midpoint
  const auto lm = bvh_landmarks(c, *m, 0);
  ASSERT_TRUE(lm[11].has_value());
  EXPECT_EQ(*lm[11], bvh_world_positions(c, 0)[static_cast<std::size_t>(index_of(c, "LeftArm"))]);
  EXPECT_FALSE(lm[29].has_value());
}

TEST(BvhMapping, MixamoPrefixAndCase) {
  std::vector<std::string> names;
  for (const char* n : {"LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg",
                        "RightLeg", "RightFoot", "RightToeBase", "Spine", "Neck", "Head",
                        "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftHandIndex1",
                        "RightShoulder", "RightArm", "RightForeArm", "RightHand", "RightHandIndex1"})
    names.push_back(std::string("mixamorig:") + n);
  names[0] = "MIXAMORIG:leftupleg";
  const BvhClip c = parse_ok(named_bvh("mixamorig:Hips", names));
  Result<BvhMapping> m = map_bvh_joints(c);
  ASSERT_TRUE(m.is_ok()) << m.status().to_string();
  EXPECT_EQ(m->joint[23], index_of(c, "MIXAMORIG:leftupleg"));
  EXPECT_EQ(m->joint[11], index_of(c, "mixamorig:LeftArm"));
  EXPECT_EQ(m->joint[16], index_of(c, "mixamorig:RightHand"));
  EXPECT_EQ(m->joint[19], index_of(c, "mixamorig:LeftHandIndex1"));
  EXPECT_EQ(m->joint[0], index_of(c, "mixamorig:Head"));
}

// Each skeleton convention's spine chain, told by a name only it has.
TEST(BvhMapping, SpineChainByConvention) {
  const std::vector<std::string> limbs = {"LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg",
                                          "RightLeg", "RightFoot", "LeftArm", "LeftForeArm",
                                          "LeftHand", "RightArm", "RightForeArm", "RightHand"};
  struct Case {
    const char* what;
    std::vector<std::string> chain;                // names added to the limbs
    std::array<const char*, 5> want;               // spine, chest, upper chest, neck, head ("" none)
  };
  const Case cases[] = {
      {"CMU ASF", {"lowerback", "upperback", "thorax", "lowerneck", "upperneck", "head"},
       {"", "upperback", "thorax", "lowerneck", "head"}},
      {"CMU BVH", {"lowerback", "Chest", "Chest2", "lowerneck", "Neck", "Head"},
       {"", "Chest", "Chest2", "Neck", "Head"}},
      {"CMU BVH 2", {"LowerBack", "Spine", "Spine1", "Neck", "Neck1", "Head"},
       {"", "Spine", "Spine1", "Neck1", "Head"}},
      {"SMPL", {"Spine1", "Spine2", "Spine3", "Neck", "Head"},
       {"Spine1", "Spine2", "Spine3", "Neck", "Head"}},
      {"Mixamo", {"mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2", "mixamorig:Neck", "mixamorig:Head"},
       {"mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2", "mixamorig:Neck", "mixamorig:Head"}},
      {"VRM", {"spine", "chest", "upperChest", "neck", "head"},
       {"spine", "chest", "upperChest", "neck", "head"}},
      {"MakeHuman", {"spine05", "spine04", "spine03", "spine02", "spine01", "neck01", "neck02", "head"},
       {"", "spine02", "spine01", "neck01", "head"}},
  };
  constexpr int kIds[] = {rig::kSpine, rig::kChest, rig::kUpperChest, rig::kNeck, rig::kHeadJoint};
  for (const Case& k : cases) {
    std::vector<std::string> names = limbs;
    names.insert(names.end(), k.chain.begin(), k.chain.end());
    const BvhClip c = parse_ok(named_bvh("Hips", names));
    Result<BvhMapping> m = map_bvh_joints(c);
    ASSERT_TRUE(m.is_ok()) << k.what << ": " << m.status().to_string();
    for (std::size_t i = 0; i < 5; ++i)
      EXPECT_EQ(m->joint[static_cast<std::size_t>(kIds[i])],
                *k.want[i] ? index_of(c, k.want[i]) : -1)
          << k.what << ": " << rig::joint_name(kIds[i]);
  }
}

TEST(BvhMapping, VariantNamesShoulderIsTheShoulderWithoutLeftArm) {
  const BvhClip c = parse_ok(named_bvh(
      "Hips", {"LeftHip", "LeftKnee", "LeftAnkle", "LeftToe", "RightHip", "RightKnee", "RightAnkle",
               "RightToe", "Head", "LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist",
               "RightCollar", "RightShoulder", "RightElbow", "RightWrist"}));
  Result<BvhMapping> m = map_bvh_joints(c);
  ASSERT_TRUE(m.is_ok()) << m.status().to_string();
  EXPECT_EQ(m->joint[11], index_of(c, "LeftShoulder"));
  EXPECT_EQ(m->joint[13], index_of(c, "LeftElbow"));
  EXPECT_EQ(m->joint[15], index_of(c, "LeftWrist"));
  EXPECT_EQ(m->joint[23], index_of(c, "LeftHip"));
  EXPECT_EQ(m->joint[25], index_of(c, "LeftKnee"));
  EXPECT_EQ(m->joint[27], index_of(c, "LeftAnkle"));
  EXPECT_EQ(m->joint[31], index_of(c, "LeftToe"));
  EXPECT_EQ(m->joint[28], index_of(c, "RightAnkle"));
}

TEST(BvhMapping, MissingJointsAreNamed) {
  const BvhClip c = parse_ok(named_bvh(
      "Hips", {"LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot",
               "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "Bizarro_Elbow", "RightHand"}));
  Result<BvhMapping> m = map_bvh_joints(c);
  ASSERT_FALSE(m.is_ok());
  EXPECT_EQ(m.status().code(), ErrorCode::kBadFormat);
  const std::string e = m.status().to_string();
  EXPECT_NE(e.find("t.bvh: "), std::string::npos) << e;
  EXPECT_NE(e.find("no joint found for right_elbow;"), std::string::npos) << e;
  EXPECT_NE(e.find("not recognised: Hips, Bizarro_Elbow;"), std::string::npos) << e;
  EXPECT_NE(e.find("--map map.json"), std::string::npos) << e;
  EXPECT_NE(e.find("splatrig.bvh_map/1"), std::string::npos) << e;
}

TEST(BvhMapping, UserMapOverridesAndCompletes) {
  const BvhClip c = parse_ok(named_bvh(
      "Hips", {"LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot",
               "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "Bizarro_Elbow", "RightHand",
               "MyLeftThigh"}));
  testing::TempDir dir;
  auto write = [&](const std::string& name, const std::string& json) {
    std::ofstream(dir.file(name)) << json;
    return dir.file(name);
  };
  const std::string map = write(
      "map.json",
      R"({"format": "splatrig.bvh_map/1", "joints": {"right_elbow": "bizarro elbow",)"
      R"( "left_hip": "MyLeftThigh", "nose": null, "mixamorig:Spine1": "LeftArm"}})");
  Result<BvhMapping> m = map_bvh_joints(c, map);
  ASSERT_TRUE(m.is_ok()) << m.status().to_string();
  EXPECT_EQ(m->joint[14], index_of(c, "Bizarro_Elbow"));
  EXPECT_EQ(m->joint[23], index_of(c, "MyLeftThigh"));
  EXPECT_EQ(m->joint[25], index_of(c, "LeftLeg"));  // built-in guesses stay where not overridden
  EXPECT_EQ(m->joint[0], -1);
  EXPECT_EQ(m->joint[rig::kChest], index_of(c, "LeftArm"));  // spine chain keys by any name

  auto fails = [&](const std::string& json, const std::string& want) {
    Result<BvhMapping> r = map_bvh_joints(c, write("bad.json", json));
    ASSERT_FALSE(r.is_ok()) << json;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    EXPECT_NE(r.status().to_string().find(want), std::string::npos) << r.status().to_string();
  };
  fails("{", "bad.json: not valid JSON");
  fails(R"({"format": "splatrig.bvh_map/2", "joints": {}})", "format: expected");
  fails(R"({"format": "splatrig.bvh_map/1", "joints": {"left_hipp": "LeftUpLeg"}})",
        "joints.left_hipp: not a MediaPipe joint name");
  fails(R"({"format": "splatrig.bvh_map/1", "joints": {"pelvis": "Hips"}})",
        "joints.pelvis: not a MediaPipe joint name");
  fails(R"({"format": "splatrig.bvh_map/1", "joints": {"left_hip": "Nobody"}})",
        "no joint named \"Nobody\"");
  fails(R"({"format": "splatrig.bvh_map/1", "joints": {"left_hip": 3}})", "expected a BVH joint name");
  Result<BvhMapping> gone = map_bvh_joints(c, dir.file("absent.json"));
  ASSERT_FALSE(gone.is_ok());
  EXPECT_EQ(gone.status().code(), ErrorCode::kUnreadable);
}

TEST(BvhRead, MissingFileIsUnreadable) {
  testing::TempDir dir;
  Result<BvhClip> r = read_bvh(dir.file("nope.bvh"));
  ASSERT_FALSE(r.is_ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kUnreadable);
  EXPECT_NE(r.status().to_string().find("nope.bvh"), std::string::npos);
}

// "Frames: N" and "Frame Time: T" as the file states them, read independently of the parser.
void header_numbers(const std::filesystem::path& file, int& frames, double& frame_time) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("Frames:", 0) == 0) frames = std::stoi(line.substr(7));
    if (line.rfind("Frame Time:", 0) == 0) {
      frame_time = std::stod(line.substr(11));
      return;
    }
  }
}

double ratio_gap(double a, double b) { return std::fabs(a - b) / std::max(a, b); }

TEST(BvhShared, EveryMocapFileParsesMapsAndLooksHuman) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const std::filesystem::path root = shared / "data" / "mocap";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << root << " is absent";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  for (const std::filesystem::path& f : files) {
    SCOPED_TRACE(f.string());
    Result<BvhClip> clip = read_bvh(f.string());
    ASSERT_TRUE(clip.is_ok()) << clip.status().to_string();
    int frames = -1;
    double frame_time = -1;
    header_numbers(f, frames, frame_time);
    EXPECT_EQ(clip->frame_count, frames);
    EXPECT_DOUBLE_EQ(clip->frame_time_s, frame_time);
    Result<BvhMapping> m = map_bvh_joints(*clip);
    ASSERT_TRUE(m.is_ok()) << m.status().to_string();
    // Which joint stands for the shoulder and the wrist in each family (CMU 01: LeftShoulder is
    // the clavicle; CMU 131: LeftShoulder is the shoulder, LeftCollar the clavicle).
    const std::string path = f.string();
    const bool mh = path.find("makehuman") != std::string::npos;
    const bool variant = path.find("131_") != std::string::npos;
    auto name_of = [&](int id) { return clip->joints[static_cast<std::size_t>(m->joint[id])].name; };
    EXPECT_EQ(name_of(11), mh ? "upperarm01.L" : variant ? "LeftShoulder" : "LeftArm");
    EXPECT_EQ(name_of(16), mh ? "wrist.R" : variant ? "RightWrist" : "RightHand");
    EXPECT_EQ(name_of(25), mh ? "lowerleg01.L" : variant ? "LeftKnee" : "LeftLeg");
    const auto lm = bvh_landmarks(*clip, *m, 0);
    for (int id : {0, 11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28}) ASSERT_TRUE(lm[id]) << id;
    auto len = [&](int a, int b) { return (*lm[a] - *lm[b]).norm(); };
    EXPECT_LT(ratio_gap(len(23, 25), len(24, 26)), 0.10) << "thighs";
    EXPECT_LT(ratio_gap(len(25, 27), len(26, 28)), 0.10) << "shins";
    EXPECT_LT(ratio_gap(len(11, 13), len(12, 14)), 0.10) << "upper arms";
    EXPECT_GT(len(23, 25), 0);
    // Up is +y in CMU files and +z in MakeHuman's exports (Blender's frame). In the rest pose
    // (every channel 0) the head must be well above the hips along it, by more than a thigh; at
    // frame 0 it must be that far from them (gym01 starts inverted: root Xrotation -160 deg).
    const Vector3d up = f.string().find("makehuman") != std::string::npos ? Vector3d::UnitZ()
                                                                           : Vector3d::UnitY();
    BvhClip rest = *clip;
    std::fill(rest.values.begin(), rest.values.end(), 0.0);
    const auto rl = bvh_landmarks(rest, *m, 0);
    EXPECT_GT((*rl[0] - (*rl[23] + *rl[24]) / 2).dot(up), (*rl[23] - *rl[25]).norm())
        << "rest pose: head above hips";
    EXPECT_GT((*rl[25] - *rl[27]).dot(up), 0) << "rest pose: knee above ankle";
    const Vector3d hips = (*lm[23] + *lm[24]) / 2;
    EXPECT_GT((*lm[0] - hips).norm(), len(23, 25)) << "frame 0: head far from hips";
    // Anatomical sides: the left hip lies on the +x side of the right one in both conventions
    // (CMU faces +z with +x to its left; MakeHuman faces -y with +x to its left).
    EXPECT_GT(lm[23]->x(), lm[24]->x()) << "left hip on +x";
    // FK stays finite on every frame.
    for (int fr = 0; fr < clip->frame_count; fr += std::max(1, clip->frame_count / 50))
      for (const Vector3d& p : bvh_world_positions(*clip, fr)) ASSERT_TRUE(p.allFinite()) << fr;
  }
}

}  // namespace
}  // namespace splatrig::motion
