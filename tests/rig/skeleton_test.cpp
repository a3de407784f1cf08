// The joint tree, bone sets, and skeleton JSON (round trips and every bad-input case).
#include "splatrig/rig/skeleton.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "splatrig/rig/pose.h"
#include "stick_figure.h"
#include "test_support.h"

namespace splatrig::rig {
namespace {

using splatrig::testing::TempDir;

// text with [at, at + n) replaced by with (concatenation: GCC 12 warns falsely on replace()).
std::string spliced(const std::string& text, std::size_t at, std::size_t n,
                    const std::string& with) {
  return text.substr(0, at) + with + text.substr(at + n);
}

TEST(Skeleton, NamesRoundTrip) {
  EXPECT_STREQ(joint_name(0), "nose");
  EXPECT_STREQ(joint_name(11), "left_shoulder");
  EXPECT_STREQ(joint_name(24), "right_hip");
  EXPECT_STREQ(joint_name(32), "right_foot_index");
  EXPECT_STREQ(joint_name(kPelvis), "pelvis");
  EXPECT_STREQ(joint_name(kNeck), "neck");
  EXPECT_STREQ(joint_name(kUpperChest), "upper_chest");
  EXPECT_STREQ(joint_name(kRightClavicle), "right_clavicle");
  EXPECT_EQ(joint_name(41), nullptr);
  EXPECT_EQ(joint_name(-1), nullptr);
  for (int j = 0; j < kRigJointCount; ++j) EXPECT_EQ(joint_from_name(joint_name(j)), j);
  EXPECT_FALSE(joint_from_name("left_hipp").has_value());
}

TEST(Skeleton, MediaPipeConnections) {
  const auto c = mediapipe_connections();
  ASSERT_EQ(c.size(), 35u);
  std::set<std::pair<int, int>> unique;
  for (const JointPair& p : c) {
    EXPECT_LT(p.a, p.b);
    EXPECT_LT(p.b, kMediaPipeJointCount);
    unique.insert({p.a, p.b});
  }
  EXPECT_EQ(unique.size(), 35u);
  // A few that pin the list: the mouth, the torso sides, the hand and foot triangles.
  for (auto want : {std::pair{9, 10}, {11, 23}, {12, 24}, {17, 19}, {18, 20}, {27, 31}, {29, 31}})
    EXPECT_TRUE(unique.count(want)) << want.first << "-" << want.second;
}

TEST(Skeleton, TreeIsDepthFirstAndMatchesTheIssue) {
  const JointTree& t = joint_tree();
  EXPECT_EQ(t.order[0], kPelvis);
  EXPECT_EQ(t.parent[kPelvis], -1);
  std::array<bool, kRigJointCount> seen{};
  for (int k = 0; k < kRigJointCount; ++k) {
    const int j = t.order[k];
    EXPECT_FALSE(seen[j]);
    seen[j] = true;
    if (j != kPelvis) {
      EXPECT_TRUE(seen[t.parent[j]]) << "parent after child at " << j;
    }
    EXPECT_EQ(t.position_in_order[j], k);
  }
  EXPECT_EQ(t.parent[23], kPelvis);
  EXPECT_EQ(t.parent[24], kPelvis);
  EXPECT_EQ(t.parent[kSpine], kPelvis);
  EXPECT_EQ(t.parent[kChest], kSpine);
  EXPECT_EQ(t.parent[kUpperChest], kChest);
  EXPECT_EQ(t.parent[kNeck], kUpperChest);
  EXPECT_EQ(t.parent[kHeadJoint], kNeck);
  EXPECT_EQ(t.parent[kLeftClavicle], kUpperChest);
  EXPECT_EQ(t.parent[kRightClavicle], kUpperChest);
  EXPECT_EQ(t.parent[11], kLeftClavicle);
  EXPECT_EQ(t.parent[12], kRightClavicle);
  EXPECT_EQ(t.parent[0], kHeadJoint);
  for (int f = 1; f <= 10; ++f) EXPECT_EQ(t.parent[f], 0);
  EXPECT_EQ(t.parent[13], 11);
  EXPECT_EQ(t.parent[15], 13);
  for (int h : {17, 19, 21}) EXPECT_EQ(t.parent[h], 15);
  for (int h : {18, 20, 22}) EXPECT_EQ(t.parent[h], 16);
  EXPECT_EQ(t.parent[25], 23);
  EXPECT_EQ(t.parent[27], 25);
  EXPECT_EQ(t.parent[29], 27);
  EXPECT_EQ(t.parent[31], 27);
  EXPECT_EQ(t.parent[32], 28);
  // Subtree ranges agree with walking up the parents.
  for (int a = 0; a < kRigJointCount; ++a)
    for (int r = 0; r < kRigJointCount; ++r) {
      bool below = false;
      for (int x = a; x >= 0; x = t.parent[x]) below = below || x == r;
      EXPECT_EQ(t.in_subtree(a, r), below) << a << " under " << r;
    }
  EXPECT_EQ(t.common_ancestor(17, 19), 15);
  EXPECT_EQ(t.common_ancestor(11, 23), kPelvis);
  EXPECT_EQ(t.common_ancestor(11, 12), kUpperChest);
  EXPECT_EQ(t.common_ancestor(0, 11), kUpperChest);
  EXPECT_EQ(t.common_ancestor(9, 10), 0);
}

TEST(Skeleton, BoneSets) {
  EXPECT_EQ(bones_of(BoneSet::kMediaPipe).size(), 35u);
  const JointTree& t = joint_tree();
  // The tree set keeps the bones (and the order) it had in the 35-joint rig: binding.bin indices.
  const auto tree = bones_of(BoneSet::kTree);
  ASSERT_EQ(tree.size(), 34u);
  EXPECT_EQ(tree[0], (JointPair{kPelvis, kNeck}));
  EXPECT_EQ(tree[1], (JointPair{0, kNeck}));
  EXPECT_EQ(tree[12], (JointPair{11, kNeck}));
  EXPECT_EQ(tree[33], (JointPair{28, 32}));
  for (const JointPair& b : tree) {
    EXPECT_LT(b.a, b.b);
    EXPECT_LE(b.b, kNeck);
  }
  // Its torso bones are carried where the humanoid tree branches: the torso by the pelvis, the
  // neck-shoulder bones by the upper chest, neck-nose by the neck.
  EXPECT_EQ(bone_carrier({kPelvis, kNeck}), kPelvis);
  EXPECT_EQ(bone_carrier({11, kNeck}), kUpperChest);
  EXPECT_EQ(bone_carrier({0, kNeck}), kNeck);
  // The humanoid set: the tree's edges without the face points, each carried by its parent end.
  const auto humanoid = bones_of(BoneSet::kHumanoid);
  ASSERT_EQ(humanoid.size(), 30u);
  for (const JointPair& b : humanoid) {
    EXPECT_LT(b.a, b.b);
    EXPECT_TRUE(t.parent[b.a] == b.b || t.parent[b.b] == b.a);
    EXPECT_FALSE(b.a >= 1 && b.a <= 10);
    const int parent = t.parent[b.a] == b.b ? b.b : b.a;
    EXPECT_EQ(bone_carrier(b), parent);
  }
  EXPECT_EQ(humanoid[0], (JointPair{kPelvis, kSpine}));
  EXPECT_TRUE(bone_set_has_spine(BoneSet::kHumanoid));
  EXPECT_FALSE(bone_set_has_spine(BoneSet::kTree));
  EXPECT_EQ(*parse_bone_set("humanoid"), BoneSet::kHumanoid);
  EXPECT_STREQ(bone_set_name(BoneSet::kHumanoid), "humanoid");
  EXPECT_EQ(bone_carrier({11, 23}), kPelvis);
  EXPECT_EQ(bone_carrier({11, 12}), kUpperChest);
  EXPECT_EQ(bone_carrier({27, 31}), 27);
  EXPECT_EQ(bone_carrier({23, 33}), kPelvis);  // pelvis-hip: not moved by a hip rotation
  EXPECT_STREQ(bone_set_name(BoneSet::kTree), "tree");
  EXPECT_EQ(*parse_bone_set("mediapipe"), BoneSet::kMediaPipe);
  EXPECT_FALSE(parse_bone_set("ozz").is_ok());
}

TEST(Skeleton, VirtualJoints) {
  const Skeleton s = testing::t_pose_skeleton();
  const auto p = rig_joint_positions(s);
  EXPECT_EQ(p[kPelvis], 0.5 * (s.position[23] + s.position[24]));
  EXPECT_EQ(p[kNeck], 0.5 * (s.position[11] + s.position[12]));
  EXPECT_EQ(p[15], s.position[15]);
}

TEST(SkeletonJson, RoundTripIsExact) {
  Skeleton s = testing::t_pose_skeleton();
  s.position[5] = {0.1 + 1e-17, -3.0000000000000004, 1.0 / 3.0};
  const TempDir dir;
  ASSERT_TRUE(write_skeleton_json(s, dir.file("s.json")).is_ok());
  Result<Skeleton> back = read_skeleton_json(dir.file("s.json"));
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  for (int j = 0; j < kMediaPipeJointCount; ++j) EXPECT_EQ(back->position[j], s.position[j]) << j;
  EXPECT_EQ(back->connections, s.connections);
  EXPECT_EQ(back->up, s.up);
  const std::string text = skeleton_to_json(s);
  EXPECT_NE(text.find("\"format\": \"splatrig.skeleton/1\""), std::string::npos);
  EXPECT_NE(text.find("\"name\": \"left_shoulder\""), std::string::npos);
}

// The paper's form (no format, joints + connections) and gt.json's keyed form.
TEST(SkeletonJson, ReadsPlainAndKeyedForms) {
  std::ostringstream plain_s, keyed_s;
  plain_s << "{\"joints\": [";
  keyed_s << "{\"joints\": {";
  for (int j = 0; j < kMediaPipeJointCount; ++j) {
    const char* sep = j ? "," : "";
    plain_s << sep << "{\"id\": " << j << ", \"position\": [" << j << ", 1.5, -0.25]}";
    keyed_s << sep << "\"" << j << "\": {\"name\": \"" << joint_name(j) << "\", \"position\": ["
            << j << ", 1.5, -0.25], \"exact\": true}";
  }
  std::string plain = plain_s.str();
  std::string keyed = keyed_s.str();
  plain += "], \"connections\": [[11, 12], [23, 24]]}";
  keyed += "}, \"units\": \"m\", \"up\": \"+y\"}";
  Result<Skeleton> a = parse_skeleton_json(plain, "plain.json");
  ASSERT_TRUE(a.is_ok()) << a.status().to_string();
  EXPECT_EQ(a->position[7], Eigen::Vector3d(7, 1.5, -0.25));
  ASSERT_EQ(a->connections.size(), 2u);
  EXPECT_EQ(a->connections[1], (JointPair{23, 24}));
  // gt.json writes "up": "+y"; "+q" is not an axis.
  Result<Skeleton> b = parse_skeleton_json(spliced(keyed, keyed.find("+y"), 2, "+q"), "gt.json");
  ASSERT_FALSE(b.is_ok());
  EXPECT_NE(b.status().message().find("'up'"), std::string::npos) << b.status().to_string();
  b = parse_skeleton_json(keyed, "gt.json");
  ASSERT_TRUE(b.is_ok()) << b.status().to_string();
  EXPECT_EQ(b->up, Eigen::Vector3d::UnitY());
  EXPECT_EQ(b->position[32], Eigen::Vector3d(32, 1.5, -0.25));
  EXPECT_EQ(b->connections.size(), 35u);  // defaults to MediaPipe's
}

// Starts from a valid document and breaks one thing; the error must name the JSON path.
TEST(SkeletonJson, BadInputsNameThePath) {
  const std::string good = skeleton_to_json(testing::t_pose_skeleton());
  ASSERT_TRUE(parse_skeleton_json(good, "s.json").is_ok());
  auto parsed = [](const std::string& text) {
    Result<Skeleton> r = parse_skeleton_json(text, "s.json");
    EXPECT_FALSE(r.is_ok());
    if (!r.is_ok()) {
      EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
      EXPECT_EQ(r.status().file(), "s.json");
    }
    return r.is_ok() ? std::string() : r.status().message();
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return spliced(t, at, from.size(), to);
  };
  EXPECT_NE(parsed("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(parsed("[]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(parsed(replaced("splatrig.skeleton/1", "splatrig.skeleton/9")).find("'format'"),
            std::string::npos);
  // A missing joint: drop joint 5's entry ("id": 5 ... up to the next entry).
  {
    std::string t = good;
    const auto a = t.find("{\n      \"id\": 5,");
    const auto b = t.find("{\n      \"id\": 6,");
    ASSERT_NE(a, std::string::npos);
    t.erase(a, b - a);
    EXPECT_NE(parsed(t).find("missing joint 5 (right_eye)"), std::string::npos) << parsed(t);
  }
  EXPECT_NE(parsed(replaced("\"id\": 6,", "\"id\": 5,")).find("'joints[6].name'"),
            std::string::npos);
  {
    std::string t = replaced("\"id\": 6,\n      \"name\": \"right_eye_outer\"",
                             "\"id\": 5,\n      \"name\": \"right_eye\"");
    EXPECT_NE(parsed(t).find("'joints[6]': duplicate joint id 5"), std::string::npos) << parsed(t);
  }
  EXPECT_NE(parsed(replaced("\"id\": 6,", "\"id\": 41,")).find("'joints[6].id'"),
            std::string::npos);
  EXPECT_NE(parsed(replaced("\"id\": 6,", "\"id\": 5.5,")).find("'joints[6].id'"),
            std::string::npos);
  // NaN is not JSON; null and 1e999 (inf) are the ways a NaN/inf position arrives.
  {
    std::string t = good;
    const auto at = t.find("\"position\": [", t.find("\"id\": 3,"));
    const auto num = at + std::string("\"position\": [\n        ").size();
    const auto end = t.find(',', num);
    std::string with_null = t;
    with_null = spliced(with_null, num, end - num, "null");
    EXPECT_NE(parsed(with_null).find("'joints[3].position[0]': must be a number"),
              std::string::npos)
        << parsed(with_null);
    std::string with_inf = t;
    with_inf = spliced(with_inf, num, end - num, "1e999");
    const std::string m = parsed(with_inf);
    EXPECT_TRUE(m.find("'joints[3].position[0]': must be finite") != std::string::npos ||
                m.find("not valid JSON") != std::string::npos)
        << m;
    std::string with_nan = t;
    with_nan = spliced(with_nan, num, end - num, "NaN");
    EXPECT_NE(parsed(with_nan).find("not valid JSON"), std::string::npos);
  }
  EXPECT_NE(parsed(replaced("\"connections\": [\n    [\n      0,",
                            "\"connections\": [\n    [\n      33,"))
                .find("'connections[0][0]'"),
            std::string::npos);
  EXPECT_NE(parsed(replaced("\"units\": \"m\"", "\"units\": \"mm\"")).find("'units'"),
            std::string::npos);
  EXPECT_NE(parsed(replaced("\"joints\":", "\"jointz\":")).find("'joints': missing"),
            std::string::npos);
}

// Every truncation of a valid document is refused cleanly (untrusted input).
TEST(SkeletonJson, EveryPrefixIsRefused) {
  const std::string good = skeleton_to_json(testing::t_pose_skeleton());
  for (std::size_t n = 0; n + 2 < good.size(); n += 7) {  // the last bytes are "}\n"
    Result<Skeleton> r = parse_skeleton_json(std::string_view(good).substr(0, n), "s.json");
    ASSERT_FALSE(r.is_ok()) << n;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
  }
}

TEST(SkeletonJson, MissingFileIsUnreadable) {
  const TempDir dir;
  Result<Skeleton> r = read_skeleton_json(dir.file("nope.json"));
  ASSERT_FALSE(r.is_ok());
  EXPECT_EQ(r.status().code(), ErrorCode::kUnreadable);
}

}  // namespace
}  // namespace splatrig::rig

namespace splatrig::rig {
namespace {

// Standard bone names: VRM humanoid and Mixamo (prefix or not, any case) name the same joints as
// ours, the spine chain, head and clavicles included; the skeleton JSON carries both names.
TEST(JointNames, StandardNamesParseAndAreWritten) {
  EXPECT_EQ(joint_from_name("left_shoulder"), 11);
  EXPECT_EQ(joint_from_name("leftUpperArm"), 11);
  EXPECT_EQ(joint_from_name("mixamorig:LeftArm"), 11);
  EXPECT_EQ(joint_from_name("LeftArm"), 11);
  EXPECT_EQ(joint_from_name("rightupperleg"), 24);
  EXPECT_EQ(joint_from_name("mixamorig:RightUpLeg"), 24);
  EXPECT_EQ(joint_from_name("hips"), kPelvis);
  EXPECT_EQ(joint_from_name("mixamorig:Neck"), kNeck);
  EXPECT_EQ(joint_from_name("leftToes"), 31);
  EXPECT_EQ(joint_from_name("LeftShoulder"), kLeftClavicle);    // Mixamo's clavicle
  EXPECT_EQ(joint_from_name("rightShoulder"), kRightClavicle);  // VRM's clavicle
  EXPECT_EQ(joint_from_name("Left_Shoulder"), std::nullopt);    // ours are exact
  EXPECT_EQ(joint_from_name("head"), kHeadJoint);
  EXPECT_EQ(joint_from_name("mixamorig:Spine"), kSpine);
  EXPECT_EQ(joint_from_name("mixamorig:Spine1"), kChest);
  EXPECT_EQ(joint_from_name("mixamorig:Spine2"), kUpperChest);
  EXPECT_EQ(joint_from_name("upperChest"), kUpperChest);
  for (int j = 0; j < kRigJointCount; ++j) {
    if (const char* v = vrm_bone_name(j)) {
      EXPECT_EQ(joint_from_name(v), j) << v;
      EXPECT_EQ(joint_from_name(std::string("mixamorig:") + mixamo_bone_name(j)), j);
    } else {
      EXPECT_EQ(mixamo_bone_name(j), nullptr) << j;
    }
  }
  const std::string text = skeleton_to_json(testing::t_pose_skeleton());
  EXPECT_NE(
      text.find("\"name\": \"left_hip\",\n      \"vrm\": \"leftUpperLeg\",\n      \"mixamo\": "
                "\"mixamorig:LeftUpLeg\""),
      std::string::npos)
      << text.substr(0, 400);
  Result<RotationCommand> c = parse_command_string("mixamorig:LeftForeArm:x:30");
  ASSERT_TRUE(c) << c.status().to_string();
  EXPECT_EQ(c->joint, 13);
}

}  // namespace
}  // namespace splatrig::rig

namespace splatrig::rig {
namespace {

// Humanoid joints: defaults from the landmarks, placed positions replace them and round-trip
// through the skeleton JSON; the pelvis cannot be placed.
TEST(Skeleton, PlacedHumanoidJoints) {
  Skeleton s = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(s);
  const Eigen::Vector3d pelvis = 0.5 * s.position[23] + 0.5 * s.position[24];
  const Eigen::Vector3d shoulders = 0.5 * s.position[11] + 0.5 * s.position[12];
  EXPECT_LT((rest[kNeck] - shoulders).norm(), 1e-15);
  EXPECT_LT((rest[kChest] - 0.5 * (pelvis + shoulders)).norm(), 1e-12);
  EXPECT_LT(rest[kSpine].y(), rest[kChest].y());
  EXPECT_LT(rest[kChest].y(), rest[kUpperChest].y());
  EXPECT_GT(rest[kLeftClavicle].x(), rest[kNeck].x());
  EXPECT_LT(rest[kLeftClavicle].x(), s.position[11].x());
  EXPECT_GT(rest[kHeadJoint].y(), shoulders.y());
  s.placed[kChest - kFirstPlacedJoint] = Eigen::Vector3d(0.01, 1.2, -0.05);
  s.placed[kNeck - kFirstPlacedJoint] = Eigen::Vector3d(0.0, 1.45, -0.04);
  EXPECT_EQ(rig_joint_positions(s)[kChest], Eigen::Vector3d(0.01, 1.2, -0.05));
  EXPECT_EQ(rig_joint_positions(s)[kSpine], rest[kSpine]);
  const std::string text = skeleton_to_json(s);
  EXPECT_NE(text.find("\"name\": \"chest\",\n      \"vrm\": \"chest\",\n      \"mixamo\": "
                      "\"mixamorig:Spine1\""),
            std::string::npos)
      << text;
  Result<Skeleton> back = parse_skeleton_json(text, "s.json");
  ASSERT_TRUE(back) << back.status().to_string();
  EXPECT_EQ(back->placed, s.placed);
  EXPECT_EQ(skeleton_to_json(*back), text);
  // The pelvis is the hips' midpoint; a non-finite placed position is refused.
  std::string bad = text;
  bad.replace(bad.find("\"id\": 36"), 8, "\"id\": 33");
  bad.replace(bad.find("\"name\": \"chest\""), 15, "\"name\": \"pelvis\"");
  Result<Skeleton> r = parse_skeleton_json(bad, "s.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("cannot be placed"), std::string::npos)
      << r.status().message();
  s.placed[kHeadJoint - kFirstPlacedJoint] = Eigen::Vector3d(0, NAN, 0);
  EXPECT_FALSE(s.validate());
}

}  // namespace
}  // namespace splatrig::rig
