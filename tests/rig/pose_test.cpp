// Forward kinematics and posing: zero angles are the identity (bytes), a subtree rotation moves
// its joints and bound Gaussians exactly, Gaussians outside it never move, SH colour follows the
// rotation, commands compose, and results do not depend on the thread count.
#include "splatrig/rig/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "splatrig/core/sh.h"
#include "stick_figure.h"

namespace splatrig::rig {
namespace {

using testing::same_bytes;

Eigen::Vector3d row3(const FloatArray& a, std::size_t i) {
  return Eigen::Vector3d(a[i * 3], a[i * 3 + 1], a[i * 3 + 2]);
}

// Binding the stick cloud by construction (each Gaussian to the bone it was sampled on).
Binding construction_binding(const testing::StickCloud& s) {
  Binding b;
  b.bone_set = BoneSet::kTree;
  b.bone_count = static_cast<std::uint32_t>(bones_of(BoneSet::kTree).size());
  for (int bone : s.bone) b.bone.push_back(static_cast<std::uint16_t>(bone));
  return b;
}

Eigen::Matrix3d rotation_deg(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, axis.normalized()).toRotationMatrix();
}

TEST(Commands, ParsesTheCliForm) {
  Result<RotationCommand> c = parse_command_string("24:x:-75");
  ASSERT_TRUE(c.is_ok()) << c.status().to_string();
  EXPECT_EQ(c->joint, 24);
  EXPECT_EQ(c->axis, Eigen::Vector3d::UnitX());
  EXPECT_EQ(c->angle_deg, -75);
  c = parse_command_string("24:0.2,1,0:30");
  ASSERT_TRUE(c.is_ok()) << c.status().to_string();
  EXPECT_NEAR((c->axis - Eigen::Vector3d(0.2, 1, 0).normalized()).norm(), 0, 1e-15);
  EXPECT_EQ(c->angle_deg, 30);
  c = parse_command_string("left_knee:Z:90.5");
  ASSERT_TRUE(c.is_ok());
  EXPECT_EQ(c->joint, 25);
  EXPECT_EQ(c->axis, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(parse_command_string("neck:y:1")->joint, kNeck);
  // Round trip through the string form.
  for (const char* text : {"24:x:-75", "3:0.2,1,0:30.25", "33:z:1e-3"}) {
    const RotationCommand a = *parse_command_string(text);
    const RotationCommand b = *parse_command_string(command_to_string(a));
    EXPECT_EQ(a.joint, b.joint);
    EXPECT_LT((a.axis - b.axis).norm(), 1e-15) << text;  // re-normalised: last bits
    EXPECT_EQ(a.angle_deg, b.angle_deg);
  }
  for (const char* bad : {"24:x", "24:x:1:2", "41:x:10", "-1:x:10", "left_hipp:x:10", "24:w:10",
                          "24:0,0,0:10", "24:1,2:10", "24:1,a,0:10", "24:x:ten", "24:x:nan",
                          "24:x:inf", "24:x:", ":x:10", "2.5:x:10"}) {
    Result<RotationCommand> r = parse_command_string(bad);
    EXPECT_FALSE(r.is_ok()) << bad;
    if (!r.is_ok()) {
      EXPECT_EQ(r.status().code(), ErrorCode::kUsage) << bad;
    }
  }
  EXPECT_NE(parse_command_string("24:0,0,0:10").status().message().find("axis is zero"),
            std::string::npos);
  EXPECT_NE(parse_command_string("99:x:1").status().message().find("unknown joint"),
            std::string::npos);
}

TEST(Commands, JsonFormAndErrorsWithPaths) {
  Result<std::vector<RotationCommand>> c = parse_commands_json(
      R"([{"joint": 24, "axis": "x", "angle": -75},
          {"joint": "left_elbow", "axis": [0, 2, 0], "angle": 30}])",
      "p.json");
  ASSERT_TRUE(c.is_ok()) << c.status().to_string();
  ASSERT_EQ(c->size(), 2u);
  EXPECT_EQ((*c)[1].joint, 13);
  EXPECT_EQ((*c)[1].axis, Eigen::Vector3d::UnitY());
  // The written pose file reads back the same.
  Result<std::vector<RotationCommand>> back = parse_commands_json(commands_to_json(*c), "p.json");
  ASSERT_TRUE(back.is_ok()) << back.status().to_string();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ((*back)[0].axis_name, 'x');
  EXPECT_EQ((*back)[1].axis, (*c)[1].axis);
  EXPECT_EQ((*back)[1].angle_deg, 30);

  auto error_of = [](const std::string& text) {
    Result<std::vector<RotationCommand>> r = parse_commands_json(text, "p.json");
    EXPECT_FALSE(r.is_ok()) << text;
    if (r.is_ok()) return std::string();
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    return r.status().to_string();
  };
  auto has = [](const std::string& m, const char* what) {
    EXPECT_NE(m.find(what), std::string::npos) << m;
  };
  has(error_of(R"({"commands": [{"joint": 99, "axis": "x", "angle": 1}]})"), "'commands[0].joint'");
  has(error_of(R"({"commands": [{"joint": "hipp", "axis": "x", "angle": 1}]})"),
      "unknown joint \"hipp\"");
  has(error_of(R"({"commands": [{}, {"joint": 1, "axis": [0, 0, 0], "angle": 1}]})"),
      "'commands[0].joint': missing");
  has(error_of(R"([{"joint": 1, "axis": [0, 0, 0], "angle": 1}])"), "'[0].axis': must not be zero");
  has(error_of(R"([{"joint": 1, "axis": "w", "angle": 1}])"), "'[0].axis'");
  has(error_of(R"([{"joint": 1, "axis": "x", "angle": "ten"}])"), "'[0].angle': must be a number");
  has(error_of(R"([{"joint": 1, "axis": [1, 0], "angle": 1}])"), "'[0].axis'");
  has(error_of(R"({"format": "splatrig.pose/2", "commands": []})"), "'format'");
  has(error_of(R"({"commands": 3})"), "'commands'");
  has(error_of("[{"), "not valid JSON");
}

TEST(Pose, ZeroAnglesAreTheIdentityByteForByte) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  const testing::StickCloud s = testing::stick_cloud(sk, 50, 0.04, 3, 11);
  const Binding binding = construction_binding(s);
  std::vector<RotationCommand> commands;
  for (int j = 0; j < kRigJointCount; ++j) {
    commands.push_back({j, Eigen::Vector3d(0.3, 1, -0.2).normalized(), 0.0, 0});
    commands.push_back({j, Eigen::Vector3d::UnitX(), 360.0, 'x'});
  }
  Result<Pose> pose = pose_from_commands(commands);
  ASSERT_TRUE(pose.is_ok());
  EXPECT_TRUE(pose->is_rest());
  GaussianCloud cloud = s.cloud;
  ASSERT_TRUE(apply_pose(cloud, binding, rest, *pose).is_ok());
  EXPECT_TRUE(same_bytes(cloud, s.cloud));
  const PosedSkeleton posed = forward_kinematics(rest, *pose);
  for (int j = 0; j < kRigJointCount; ++j) {
    EXPECT_TRUE(posed.transform[j].identity);
    EXPECT_EQ(posed.position[j], rest[j]);
  }
}

// 90 degrees about z at the left shoulder: the left arm swings up about the shoulder.
TEST(Pose, SubtreeRotationMovesJointsAndGaussiansExactly) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  const testing::StickCloud s = testing::stick_cloud(sk, 60, 0.04, 3, 12);
  const Binding binding = construction_binding(s);
  for (const RotationCommand& cmd :
       {RotationCommand{11, Eigen::Vector3d::UnitZ(), 90.0, 'z'},
        RotationCommand{23, Eigen::Vector3d::UnitX(), -90.0, 'x'},
        RotationCommand{kNeck, Eigen::Vector3d(1, 1, 0).normalized(), 90.0, 0},
        RotationCommand{kPelvis, Eigen::Vector3d::UnitY(), 90.0, 'y'}}) {
    SCOPED_TRACE(cmd.joint);
    Result<Pose> pose = pose_from_commands(std::span(&cmd, 1));
    ASSERT_TRUE(pose.is_ok());
    const Eigen::Matrix3d r = rotation_deg(cmd.axis, cmd.angle_deg);
    const Eigen::Vector3d pivot = rest[cmd.joint];
    const JointTree& tree = joint_tree();
    const PosedSkeleton posed = forward_kinematics(rest, *pose);
    for (int j = 0; j < kRigJointCount; ++j) {
      const Eigen::Vector3d want =
          tree.in_subtree(j, cmd.joint) ? Eigen::Vector3d(pivot + r * (rest[j] - pivot)) : rest[j];
      EXPECT_LT((posed.position[j] - want).norm(), 1e-12) << "joint " << j;
    }
    GaussianCloud cloud = s.cloud;
    ASSERT_TRUE(apply_pose(cloud, binding, rest, *pose).is_ok());
    const auto bones = bones_of(BoneSet::kTree);
    int moved = 0, still = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const JointPair bone = bones[s.bone[i]];
      const bool inside = tree.in_subtree(bone.a, cmd.joint) &&
                          tree.in_subtree(bone.b, cmd.joint) &&
                          bone_carrier(bone) != tree.parent[cmd.joint];
      const Eigen::Vector3d p0 = row3(s.cloud.pos, i);
      if (inside) {
        ++moved;
        EXPECT_LT((row3(cloud.pos, i) - (pivot + r * (p0 - pivot))).norm(), 1e-6) << i;
        // The covariance turns with the bone.
        const float* q0 = &s.cloud.quat_wxyz[i * 4];
        const float* q1 = &cloud.quat_wxyz[i * 4];
        const Eigen::Matrix3d r0 =
            Eigen::Quaterniond(q0[0], q0[1], q0[2], q0[3]).normalized().toRotationMatrix();
        const Eigen::Matrix3d r1 =
            Eigen::Quaterniond(q1[0], q1[1], q1[2], q1[3]).normalized().toRotationMatrix();
        EXPECT_LT((r1 - r * r0).norm(), 1e-5) << i;
      } else {
        ++still;
        // Bit-exact: the bone's transform is the identity, so the Gaussian is not touched.
        EXPECT_EQ(std::memcmp(&cloud.pos[i * 3], &s.cloud.pos[i * 3], 12), 0) << i;
        EXPECT_EQ(std::memcmp(&cloud.quat_wxyz[i * 4], &s.cloud.quat_wxyz[i * 4], 16), 0) << i;
        EXPECT_EQ(std::memcmp(&cloud.sh_rest[i * 45], &s.cloud.sh_rest[i * 45], 180), 0) << i;
      }
      // Never changed by posing.
      EXPECT_EQ(std::memcmp(&cloud.log_scale[i * 3], &s.cloud.log_scale[i * 3], 12), 0);
      EXPECT_EQ(cloud.opacity_logit[i], s.cloud.opacity_logit[i]);
      EXPECT_EQ(std::memcmp(&cloud.sh_dc[i * 3], &s.cloud.sh_dc[i * 3], 12), 0);
    }
    EXPECT_GT(moved, 0);
    if (cmd.joint != kPelvis) {
      EXPECT_GT(still, 0);
    }
  }
}

// A hip rotation moves the leg bones (thigh, shin, foot), not pelvis-hip.
TEST(Pose, HipRotationMovesTheLegOnly) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  const RotationCommand cmd{23, Eigen::Vector3d::UnitX(), -45.0, 'x'};
  const PosedSkeleton posed = forward_kinematics(rest, *pose_from_commands(std::span(&cmd, 1)));
  const std::vector<RigidTransform> xf = bone_transforms(posed, BoneSet::kTree);
  const auto bones = bones_of(BoneSet::kTree);
  for (std::size_t b = 0; b < bones.size(); ++b) {
    const bool leg = bones[b] == JointPair{23, 25} || bones[b] == JointPair{25, 27} ||
                     bones[b] == JointPair{27, 29} || bones[b] == JointPair{27, 31};
    EXPECT_EQ(!xf[b].identity, leg) << bones[b].a << "-" << bones[b].b;
  }
  const std::vector<RigidTransform> mp = bone_transforms(posed, BoneSet::kMediaPipe);
  const auto mp_bones = bones_of(BoneSet::kMediaPipe);
  for (std::size_t b = 0; b < mp_bones.size(); ++b)
    if (mp_bones[b] == JointPair{23, 24} || mp_bones[b] == JointPair{11, 23}) {
      EXPECT_TRUE(mp[b].identity);  // torso connections stay
    }
}

// SH colour of a moved Gaussian seen from R d equals the original seen from d.
TEST(Pose, ShColourFollowsTheBoneRotation) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  const testing::StickCloud s = testing::stick_cloud(sk, 20, 0.04, 3, 13);
  const Binding binding = construction_binding(s);
  const std::vector<RotationCommand> cmds = {
      {13, Eigen::Vector3d(0.2, 1, 0.5).normalized(), 70.0, 0},
      {11, Eigen::Vector3d::UnitZ(), 40.0, 'z'}};
  const Pose pose = *pose_from_commands(cmds);
  const PosedSkeleton posed = forward_kinematics(rest, pose);
  const std::vector<RigidTransform> xf = bone_transforms(posed, BoneSet::kTree);
  GaussianCloud cloud = s.cloud;
  ASSERT_TRUE(apply_bone_transforms(cloud, binding, xf).is_ok());
  int checked = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const RigidTransform& t = xf[binding.bone[i]];
    if (t.identity) continue;
    for (const Eigen::Vector3d& d0 : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-0.5, 0.1, 0.9)}) {
      const Eigen::Vector3d d = d0.normalized();
      const Eigen::Vector3d rd = t.rotation * d;
      const auto before = eval_sh(3, &s.cloud.sh_dc[i * 3], &s.cloud.sh_rest[i * 45],
                                  {float(d.x()), float(d.y()), float(d.z())});
      const auto after = eval_sh(3, &cloud.sh_dc[i * 3], &cloud.sh_rest[i * 45],
                                 {float(rd.x()), float(rd.y()), float(rd.z())});
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(after[c], before[c], 2e-5) << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// Two commands on the same joint about the same axis compose to their sum; a command on a child
// after one on the parent uses the parent's moved frame (world axes, current pivot).
TEST(Pose, CommandsCompose) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -1, 0.2).normalized();
  const std::vector<RotationCommand> two = {{13, axis, 25.0, 0}, {13, axis, 35.0, 0}};
  const std::vector<RotationCommand> one = {{13, axis, 60.0, 0}};
  const PosedSkeleton a = forward_kinematics(rest, *pose_from_commands(two));
  const PosedSkeleton b = forward_kinematics(rest, *pose_from_commands(one));
  for (int j = 0; j < kRigJointCount; ++j) EXPECT_LT((a.position[j] - b.position[j]).norm(), 1e-12);

  // Shoulder 90 about z, then elbow 90 about world x at the elbow's new place.
  const std::vector<RotationCommand> chain = {{11, Eigen::Vector3d::UnitZ(), 90.0, 'z'},
                                              {13, Eigen::Vector3d::UnitX(), 90.0, 'x'}};
  const PosedSkeleton c = forward_kinematics(rest, *pose_from_commands(chain));
  const Eigen::Matrix3d rz = rotation_deg(Eigen::Vector3d::UnitZ(), 90);
  const Eigen::Matrix3d rx = rotation_deg(Eigen::Vector3d::UnitX(), 90);
  const Eigen::Vector3d elbow = rest[11] + rz * (rest[13] - rest[11]);
  const Eigen::Vector3d wrist1 = rest[11] + rz * (rest[15] - rest[11]);
  const Eigen::Vector3d wrist = elbow + rx * (wrist1 - elbow);
  EXPECT_LT((c.position[13] - elbow).norm(), 1e-12);
  EXPECT_LT((c.position[15] - wrist).norm(), 1e-12);
}

TEST(Pose, ThreadCountDoesNotChangeBytes) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  const testing::StickCloud s = testing::stick_cloud(sk, 1500, 0.05, 3, 14);  // 51k Gaussians
  Binding binding = construction_binding(s);
  for (std::size_t i = 0; i < binding.size(); i += 17) binding.bone[i] = kUnbound;
  std::vector<RotationCommand> cmds;
  for (int j = 0; j < kRigJointCount; ++j)
    cmds.push_back({j, Eigen::Vector3d(std::sin(j), 1, std::cos(j)).normalized(), 7.0 + j, 0});
  const Pose pose = *pose_from_commands(cmds);
  GaussianCloud one = s.cloud, many = s.cloud, all = s.cloud;
  ASSERT_TRUE(apply_pose(one, binding, rest, pose, 1).is_ok());
  ASSERT_TRUE(apply_pose(many, binding, rest, pose, 3).is_ok());
  ASSERT_TRUE(apply_pose(all, binding, rest, pose, 0).is_ok());
  EXPECT_TRUE(same_bytes(one, many));
  EXPECT_TRUE(same_bytes(one, all));
  EXPECT_FALSE(same_bytes(one, s.cloud));
  for (std::size_t i = 0; i < binding.size(); i += 17)
    EXPECT_EQ(std::memcmp(&one.pos[i * 3], &s.cloud.pos[i * 3], 12), 0);  // unbound: static
}

// Sorting by bone permutes Gaussians and binding together; posing the sorted cloud gives each
// Gaussian exactly the values it gets unsorted.
TEST(Pose, SortByBoneKeepsPerGaussianResults) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  testing::StickCloud s = testing::stick_cloud(sk, 30, 0.05, 3, 16);
  s.cloud.resize(s.cloud.size(), true);
  for (std::size_t i = 0; i < s.cloud.normal.size(); ++i)
    s.cloud.normal[i] = static_cast<float>(i % 7) - 3;
  // Shuffle so the bones are interleaved.
  Binding binding =
      *bind_gaussians(s.cloud.pos, bone_segments(rest, BoneSet::kTree), BoneSet::kTree);
  binding.bone[5] = kUnbound;
  GaussianCloud sorted = s.cloud;
  Binding sorted_binding = binding;
  Result<std::vector<std::uint32_t>> order = sort_by_bone(sorted, sorted_binding);
  ASSERT_TRUE(order.is_ok());
  for (std::size_t i = 1; i < sorted_binding.size(); ++i)
    ASSERT_LE(sorted_binding.bone[i - 1], sorted_binding.bone[i]);  // unbound (0xFFFF) last
  EXPECT_EQ(sorted_binding.bone.back(), kUnbound);
  std::vector<RotationCommand> cmds;
  for (int j = 0; j < kRigJointCount; ++j)
    cmds.push_back({j, Eigen::Vector3d(1, j, 2).normalized(), 3.0 * j + 1, 0});
  const Pose pose = *pose_from_commands(cmds);
  GaussianCloud a = s.cloud;
  ASSERT_TRUE(apply_pose(a, binding, rest, pose).is_ok());
  ASSERT_TRUE(apply_pose(sorted, sorted_binding, rest, pose).is_ok());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const std::size_t o = (*order)[i];
    ASSERT_EQ(sorted_binding.bone[i], binding.bone[o]);
    EXPECT_EQ(std::memcmp(&sorted.pos[i * 3], &a.pos[o * 3], 12), 0) << i;
    EXPECT_EQ(std::memcmp(&sorted.quat_wxyz[i * 4], &a.quat_wxyz[o * 4], 16), 0) << i;
    EXPECT_EQ(std::memcmp(&sorted.sh_rest[i * 45], &a.sh_rest[o * 45], 180), 0) << i;
    EXPECT_EQ(std::memcmp(&sorted.normal[i * 3], &a.normal[o * 3], 12), 0) << i;
    EXPECT_EQ(sorted.opacity_logit[i], a.opacity_logit[o]);
  }
}

TEST(Pose, RootTranslationMovesEverything) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  Pose pose;
  pose.root_translation = {0.25, -0.5, 1.0};
  EXPECT_FALSE(pose.is_rest());
  const PosedSkeleton posed = forward_kinematics(rest, pose);
  for (int j = 0; j < kRigJointCount; ++j) {
    EXPECT_EQ(posed.position[j], rest[j] + pose.root_translation) << j;
    EXPECT_FALSE(posed.transform[j].identity);
    EXPECT_EQ(posed.transform[j].rotation, Eigen::Matrix3d::Identity());
  }
  // With a pelvis turn as well, the pelvis stays at its translated place.
  ASSERT_TRUE(apply_command({kPelvis, Eigen::Vector3d::UnitY(), 90.0, 'y'}, pose).is_ok());
  const PosedSkeleton turned = forward_kinematics(rest, pose);
  EXPECT_LT((turned.position[kPelvis] - (rest[kPelvis] + pose.root_translation)).norm(), 1e-15);
  const Eigen::Vector3d hip =
      rest[kPelvis] + pose.root_translation +
      rotation_deg(Eigen::Vector3d::UnitY(), 90) * (rest[23] - rest[kPelvis]);
  EXPECT_LT((turned.position[23] - hip).norm(), 1e-12);
}

TEST(Pose, InterpolationEndpointsAndMidpoint) {
  const RotationCommand c{13, Eigen::Vector3d::UnitY(), 80.0, 'y'};
  const Pose rest_pose;
  const Pose bent = *pose_from_commands(std::span(&c, 1));
  const Pose mid = interpolate_poses(rest_pose, bent, 0.5);
  const RotationCommand half{13, Eigen::Vector3d::UnitY(), 40.0, 'y'};
  const Pose want = *pose_from_commands(std::span(&half, 1));
  EXPECT_LT(mid.local[13].angularDistance(want.local[13]), 1e-12);
  EXPECT_TRUE(interpolate_poses(rest_pose, bent, 0.0).is_rest());
  EXPECT_EQ(interpolate_poses(rest_pose, bent, 1.0).local[13].coeffs(), bent.local[13].coeffs());
}

TEST(Pose, BadArgumentsLeaveTheCloudAlone) {
  const Skeleton sk = testing::t_pose_skeleton();
  const auto rest = rig_joint_positions(sk);
  const testing::StickCloud s = testing::stick_cloud(sk, 5, 0.04, 1, 15);
  Binding binding = construction_binding(s);
  GaussianCloud cloud = s.cloud;
  const RotationCommand c{13, Eigen::Vector3d::UnitY(), 80.0, 'y'};
  const Pose pose = *pose_from_commands(std::span(&c, 1));
  binding.bone.pop_back();
  EXPECT_EQ(apply_pose(cloud, binding, rest, pose).code(), ErrorCode::kUsage);
  binding = construction_binding(s);
  binding.bone[3] = 40;
  EXPECT_EQ(apply_pose(cloud, binding, rest, pose).code(), ErrorCode::kUsage);
  EXPECT_TRUE(same_bytes(cloud, s.cloud));
  Pose p;
  EXPECT_EQ(apply_command({41, Eigen::Vector3d::UnitX(), 1.0, 'x'}, p).code(), ErrorCode::kUsage);
  EXPECT_EQ(apply_command({3, Eigen::Vector3d::Zero(), 1.0, 0}, p).code(), ErrorCode::kUsage);
  EXPECT_EQ(apply_command({3, Eigen::Vector3d::UnitX(), NAN, 'x'}, p).code(), ErrorCode::kUsage);
  EXPECT_TRUE(p.is_rest());
}

}  // namespace
}  // namespace splatrig::rig
