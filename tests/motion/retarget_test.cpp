// Retargeting observed joints onto the rig: oracle tests against forward kinematics of known poses.
#include "splatrig/motion/retarget.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "../rig/stick_figure.h"
#include "splatrig/core/synthetic_human.h"
#include "test_support.h"

namespace splatrig::motion {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
using rig::kHeadJoint;
using rig::kNeck;
using rig::kPelvis;
using rig::kRigJointCount;
using rig::kUpperChest;
using splatrig::testing::TestRng;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

rig::Skeleton synthetic_rest() {
  rig::Skeleton s = rig::Skeleton::with_mediapipe_connections();
  const auto joints = synthetic_human_joints(SyntheticPose::kA);
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) s.position[j] = joints[j].cast<double>();
  return s;
}

ObservedJoints observed_from(const rig::Skeleton& rest, const rig::Pose& pose) {
  const rig::PosedSkeleton posed = rig::forward_kinematics(rig::rig_joint_positions(rest), pose);
  ObservedJoints o;
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) o[j] = posed.position[j];
  return o;
}

// The axis a with R(a, +angle) turning the upper segment's direction (root -> mid) towards
// forward * z: the anatomical hinge of a straight rest limb.
Vector3d hinge_axis(const rig::Skeleton& rest, int root, int mid, double forward) {
  const Vector3d u = (rest.position[mid] - rest.position[root]).normalized();
  return u.cross(forward * Vector3d::UnitZ()).normalized();
}

// The rig's hinge as retarget.h defines it: the rest limb's own bend plane when it is bent by 30
// degrees or more, else the anatomical hinge above.
Vector3d rig_hinge_axis(const rig::Skeleton& rest, int root, int mid, double forward) {
  const Vector3d u = (rest.position[mid] - rest.position[root]).normalized();
  const Vector3d f = (rest.position[mid + 2] - rest.position[mid]).normalized();
  if (u.cross(f).norm() > 0.6) return u.cross(f).normalized();
  return hinge_axis(rest, root, mid, forward);
}

// The synthetic human with elbows and knees bent 45 degrees about their anatomical hinges: a rest
// whose own bend plane gives the rig's hinge.
rig::Skeleton bent_rest() {
  const rig::Skeleton straight = synthetic_rest();
  rig::Pose bend;
  for (auto [root, mid, forward] :
       {std::tuple{11, 13, 1.0}, {12, 14, 1.0}, {23, 25, -1.0}, {24, 26, -1.0}})
    bend.local[mid] =
        Quaterniond(Eigen::AngleAxisd(45 * kDeg, hinge_axis(straight, root, mid, forward)));
  const ObservedJoints o = observed_from(straight, bend);
  rig::Skeleton s = straight;
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) s.position[j] = *o[j];
  return s;
}

std::vector<rig::Skeleton> rest_skeletons() {
  return {synthetic_rest(), rig::testing::t_pose_skeleton(), bent_rest()};
}

// Angle of the rotation taking a to b, degrees.
double rotation_angle_deg(const Quaterniond& a, const Quaterniond& b) {
  const Quaterniond d = a.conjugate() * b;
  return 2 * std::atan2(d.vec().norm(), std::abs(d.w())) / kDeg;
}

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

Quaterniond world_rotation(const rig::Pose& pose, int joint) {
  Quaterniond q = Quaterniond::Identity();
  for (int j = joint; j >= 0; j = rig::joint_tree().parent[j]) q = pose.local[j] * q;
  return q;
}

Vector3d random_axis(TestRng& rng) {
  for (;;) {
    const Vector3d v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (v.norm() > 0.2 && v.norm() <= 1) return v.normalized();
  }
}

Quaterniond random_rotation(TestRng& rng, double max_deg) {
  return Quaterniond(Eigen::AngleAxisd(rng.uniform(-max_deg, max_deg) * kDeg, random_axis(rng)));
}

// Random rotations at the pelvis (yaw up to 180 degrees), the upper chest (the shoulders against
// the hips), the neck, the head and every limb joint.
rig::Pose random_pose(TestRng& rng) {
  rig::Pose p;
  p.local[kPelvis] = Quaterniond(Eigen::AngleAxisd(rng.uniform(-kPi, kPi), Vector3d::UnitY())) *
                     random_rotation(rng, 30);
  p.local[kUpperChest] = random_rotation(rng, 30);
  for (int j : {kNeck, kHeadJoint, 11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28})
    p.local[j] = random_rotation(rng, 70);
  return p;
}

// The joints whose world rotation the retargeting recovers exactly from landmarks alone: the
// head, the limbs, hands and feet (the trunk's chain is shared out, not observed).
constexpr int kExactJoints[] = {kHeadJoint, 11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28};

// A pose whose elbows and knees bend only about their rest hinges (by 35..90 degrees), with
// arbitrary shoulders, hips, torso, hands and feet: the retargeting can recover it exactly.
rig::Pose random_hinge_pose(TestRng& rng, const rig::Skeleton& rest) {
  rig::Pose p = random_pose(rng);
  for (auto [root, mid, forward] :
       {std::tuple{11, 13, 1.0}, {12, 14, 1.0}, {23, 25, -1.0}, {24, 26, -1.0}})
    p.local[mid] = Quaterniond(
        Eigen::AngleAxisd(rng.uniform(35, 90) * kDeg, rig_hinge_axis(rest, root, mid, forward)));
  return p;
}

TEST(Retarget, RestObservationGivesTheRestPose) {
  for (const rig::Skeleton& rest : rest_skeletons()) {
    ObservedJoints o;
    for (int j = 0; j < rig::kMediaPipeJointCount; ++j) o[j] = rest.position[j];
    RetargetReport report;
    Result<rig::Pose> pose = retarget_frame(rest, o, {}, &report);
    ASSERT_TRUE(pose) << pose.status().to_string();
    EXPECT_TRUE(report.unaligned.empty());
    for (int j = 0; j < kRigJointCount; ++j)
      EXPECT_LT(rotation_angle_deg(pose->local[j], Quaterniond::Identity()), 1e-9) << "joint " << j;
    const BoneAngleStats s = bone_angle_errors(rest, *pose, o);
    EXPECT_EQ(s.bones, 8);
    EXPECT_LT(s.max_deg, 1e-9);
  }
}

TEST(Retarget, RandomPosesAreMatchedBoneForBone) {
  TestRng rng{42};
  for (const rig::Skeleton& rest : rest_skeletons()) {
    for (int trial = 0; trial < 50; ++trial) {
      const rig::Pose truth = random_pose(rng);
      const ObservedJoints o = observed_from(rest, truth);
      Result<rig::Pose> pose = retarget_frame(rest, o, {});
      ASSERT_TRUE(pose) << pose.status().to_string();
      const BoneAngleStats s = bone_angle_errors(rest, *pose, o);
      EXPECT_EQ(s.bones, 8);
      EXPECT_LE(s.max_deg, 1e-6) << "trial " << trial;
      EXPECT_LE(s.mean_deg, s.p95_deg);
      EXPECT_LE(s.p95_deg, s.max_deg);
      // Every humanoid bone below the trunk, head, hands and feet included, points the
      // observed way; the trunk's chord (pelvis -> shoulders' midpoint) too.
      const rig::PosedSkeleton posed =
          rig::forward_kinematics(rig::rig_joint_positions(rest), *pose);
      const rig::PosedSkeleton seen =
          rig::forward_kinematics(rig::rig_joint_positions(rest), truth);
      for (const rig::JointPair& b : rig::bones_of(rig::BoneSet::kHumanoid)) {
        if (b.b == 21 || b.b == 22) continue;  // thumbs: not used for the hand's roll
        const int carrier = rig::bone_carrier(b);
        if (carrier == kPelvis || (carrier >= rig::kSpine && carrier <= kUpperChest) ||
            carrier == rig::kLeftClavicle || carrier == rig::kRightClavicle)
          continue;  // the trunk's chain and the clavicles are shared out (the neck points at
                     // the head: its bone is exact)
        EXPECT_LE(angle_deg(posed.position[b.b] - posed.position[b.a],
                            seen.position[b.b] - seen.position[b.a]),
                  1e-6)
            << "bone " << b.a << "-" << b.b << " trial " << trial;
      }
      const auto chord = [](const rig::PosedSkeleton& ps) -> Vector3d {
        return 0.5 * (ps.position[11] + ps.position[12]) - ps.position[kPelvis];
      };
      EXPECT_LE(angle_deg(chord(posed), chord(seen)), 1e-6) << "trial " << trial;
      // Elbow and knee flexion (angle between the two segments) as observed.
      for (auto [a, m, e] : {std::tuple{11, 13, 15}, {12, 14, 16}, {23, 25, 27}, {24, 26, 28}}) {
        const double want = angle_deg(*o[m] - *o[a], *o[e] - *o[m]);
        const double got =
            angle_deg(posed.position[m] - posed.position[a], posed.position[e] - posed.position[m]);
        EXPECT_NEAR(got, want, 1e-6) << "joint " << m;
      }
    }
  }
}

// A clip with its own spine chain (observed spine, chest, upper chest, neck and head): the
// retargeted skeleton is the observed one, every joint in place about the pelvis, whatever the
// chain's bend and twist; with the chest and upper chest only (CMU's chain), the torso's bones
// still point as observed.
TEST(Retarget, ObservedSpineChainIsFollowedExactly) {
  TestRng rng{5};
  for (const rig::Skeleton& rest : rest_skeletons()) {
    const auto rest_pos = rig::rig_joint_positions(rest);
    for (int trial = 0; trial < 30; ++trial) {
      rig::Pose truth = random_pose(rng);
      for (int j : {rig::kSpine, rig::kChest}) truth.local[j] = random_rotation(rng, 25);
      const rig::PosedSkeleton seen = rig::forward_kinematics(rest_pos, truth);
      ObservedJoints o = observed_from(rest, truth);
      for (int j : {rig::kSpine, rig::kChest, kUpperChest, kNeck, kHeadJoint}) o[j] = seen.position[j];
      Result<rig::Pose> pose = retarget_frame(rest, o, {});
      ASSERT_TRUE(pose) << pose.status().to_string();
      const rig::PosedSkeleton posed = rig::forward_kinematics(rest_pos, *pose);
      for (int j = 0; j < kRigJointCount; ++j) {
        if (j == 21 || j == 22) continue;  // thumbs: not used for the hand's roll
        EXPECT_LT(((posed.position[j] - posed.position[kPelvis]) -
                   (seen.position[j] - seen.position[kPelvis])).norm(), 1e-9)
            << rig::joint_name(j) << " trial " << trial;
      }
      ObservedJoints cmu = o;
      cmu[rig::kSpine].reset();
      Result<rig::Pose> p2 = retarget_frame(rest, cmu, {});
      ASSERT_TRUE(p2);
      const std::vector<rig::Pose> poses = {*p2};
      const std::vector<ObservedJoints> frames = {cmu};
      Result<BoneAngleStats> torso = torso_angle_errors(rest, poses, frames);
      ASSERT_TRUE(torso);
      EXPECT_EQ(torso->bones, 3);
      EXPECT_LE(torso->max_deg, 1e-6) << "trial " << trial;
    }
  }
}

TEST(Retarget, HingePosesAreRecoveredExactly) {
  // When the elbows and knees of the truth bend about the rig's hinges, the retargeted pose is
  // the truth itself: the limb roll comes from the bend plane, the elbow is a pure hinge.
  TestRng rng{7};
  for (const rig::Skeleton& rest : rest_skeletons()) {
    for (int trial = 0; trial < 30; ++trial) {
      const rig::Pose truth = random_hinge_pose(rng, rest);
      Result<rig::Pose> pose = retarget_frame(rest, observed_from(rest, truth), {});
      ASSERT_TRUE(pose);
      for (int j : kExactJoints)
        EXPECT_LT(rotation_angle_deg(world_rotation(*pose, j), world_rotation(truth, j)), 1e-6)
            << "joint " << j << " trial " << trial;
    }
  }
  // Shortest arcs alone do not find the hinge: the oracle above tells the two apart.
  const rig::Skeleton rest = synthetic_rest();
  RetargetOptions arcs;
  arcs.limb_roll = false;
  double worst = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const rig::Pose truth = random_hinge_pose(rng, rest);
    Result<rig::Pose> pose = retarget_frame(rest, observed_from(rest, truth), arcs);
    ASSERT_TRUE(pose);
    worst = std::max(worst, rotation_angle_deg(pose->local[13], truth.local[13]));
  }
  EXPECT_GT(worst, 5.0);
}

TEST(Retarget, ShortestArcModeStillMatchesDirections) {
  TestRng rng{3};
  const rig::Skeleton rest = synthetic_rest();
  RetargetOptions opt;
  opt.limb_roll = false;
  for (int trial = 0; trial < 20; ++trial) {
    const ObservedJoints o = observed_from(rest, random_pose(rng));
    Result<rig::Pose> pose = retarget_frame(rest, o, opt);
    ASSERT_TRUE(pose);
    EXPECT_LE(bone_angle_errors(rest, *pose, o).max_deg, 1e-6);
  }
}

TEST(Retarget, ScaleAndOffsetOfTheObservationDoNotMatter) {
  TestRng rng{11};
  const rig::Skeleton rest = synthetic_rest();
  for (int trial = 0; trial < 20; ++trial) {
    const ObservedJoints o = observed_from(rest, random_pose(rng));
    ObservedJoints small = o;
    const Vector3d offset(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    for (auto& p : small)
      if (p) p = 0.5 * *p + offset;
    Result<rig::Pose> a = retarget_frame(rest, o, {});
    Result<rig::Pose> b = retarget_frame(rest, small, {});
    ASSERT_TRUE(a && b);
    for (int j = 0; j < kRigJointCount; ++j)
      EXPECT_LT(rotation_angle_deg(a->local[j], b->local[j]), 1e-7) << "joint " << j;
    EXPECT_LE(bone_angle_errors(rest, *b, small).max_deg, 1e-6);
  }
}

// Twist of the forearm's world rotation about its own axis: the rotation left after removing the
// shortest arc that takes the rest forearm direction to the posed one.
double forearm_twist_deg(const rig::Skeleton& rest, const rig::Pose& pose) {
  const Vector3d f = (rest.position[15] - rest.position[13]).normalized();
  const Quaterniond w = world_rotation(pose, 13);
  const Quaterniond swing = Quaterniond::FromTwoVectors(f, w * f);
  const Quaterniond twist = swing.conjugate() * w;  // about f
  return 2 * std::atan2(twist.vec().dot(f), twist.w()) / kDeg;
}

// A smooth left-arm motion: the arm swings forward and out, with a 60-degree upper-arm twist that
// comes and goes, and the elbow goes straight -> 110 degrees -> straight (held straight at both
// ends); every observed joint gets up to +-3 mm of noise.
std::vector<ObservedJoints> arm_sequence(const rig::Skeleton& rest, int frames) {
  TestRng rng{99};
  const Vector3d u = (rest.position[13] - rest.position[11]).normalized();
  const Vector3d hinge = hinge_axis(rest, 11, 13, 1.0);
  std::vector<ObservedJoints> seq;
  for (int t = 0; t < frames; ++t) {
    const double s = static_cast<double>(t) / (frames - 1);  // 0..1
    rig::Pose p;
    p.local[11] = Quaterniond(Eigen::AngleAxisd(-50 * kDeg * s, Vector3d::UnitX())) *
                  Quaterniond(Eigen::AngleAxisd(30 * kDeg * std::sin(kPi * s), Vector3d::UnitZ())) *
                  Quaterniond(Eigen::AngleAxisd(60 * kDeg * std::sin(kPi * s), u));
    const double bend = std::clamp(1.3 * std::sin(kPi * s) - 0.15, 0.0, 1.0);  // 0 near the ends
    p.local[13] = Quaterniond(Eigen::AngleAxisd(110 * kDeg * bend, hinge));
    ObservedJoints o = observed_from(rest, p);
    for (auto& q : o)
      if (q) *q += Vector3d(rng.uniform(-0.003, 0.003), rng.uniform(-0.003, 0.003),
                     rng.uniform(-0.003, 0.003));
    seq.push_back(o);
  }
  return seq;
}

double largest_twist_jump(const rig::Skeleton& rest, const std::vector<ObservedJoints>& seq,
                          const RetargetOptions& opt) {
  double previous = 0, largest = 0;
  for (std::size_t t = 0; t < seq.size(); ++t) {
    Result<rig::Pose> pose = retarget_frame(rest, seq[t], opt);
    EXPECT_TRUE(pose);
    if (!pose) return 1e9;
    const double twist = forearm_twist_deg(rest, *pose);
    if (t > 0) {
      const double jump = std::abs(std::remainder(twist - previous, 360.0));
      largest = std::max(largest, jump);
    }
    previous = twist;
  }
  return largest;
}

TEST(Retarget, ForearmRollIsStableThroughAStraighteningArm) {
  const rig::Skeleton rest = synthetic_rest();
  const std::vector<ObservedJoints> seq = arm_sequence(rest, 120);
  EXPECT_LT(largest_twist_jump(rest, seq, {}), 30.0);
  // The measure catches flips: a pure hinge roll (no blend near a straight arm) follows the noise
  // of the bend plane and spins the forearm.
  RetargetOptions hinge_only;
  hinge_only.roll_min_bend_deg = 0;
  hinge_only.roll_full_bend_deg = 1e-3;
  EXPECT_GT(largest_twist_jump(rest, seq, hinge_only), 30.0);
}

TEST(Retarget, MissingJointsKeepTheParentsRotation) {
  TestRng rng{5};
  const rig::Skeleton rest = synthetic_rest();
  const rig::Pose truth = random_pose(rng);
  ObservedJoints o = observed_from(rest, truth);
  o[15].reset();  // left wrist: the forearm and the hand cannot be aligned
  o[25].reset();  // left knee: neither the thigh nor the shin
  RetargetReport report;
  Result<rig::Pose> pose = retarget_frame(rest, o, {}, &report);
  ASSERT_TRUE(pose) << pose.status().to_string();
  EXPECT_EQ(report.unaligned, (std::vector<int>{13, 15, 23, 25}));
  for (int j : {13, 15, 23, 25})
    EXPECT_TRUE(pose->local[j].coeffs() == Quaterniond::Identity().coeffs()) << "joint " << j;
  // The rest is still aligned: 5 limb bones measurable (11-13, 12-14, 14-16, 24-26, 26-28;
  // 13-15 lacks 15, 23-25 and 25-27 lack 25).
  const BoneAngleStats s = bone_angle_errors(rest, *pose, o);
  EXPECT_EQ(s.bones, 5);
  EXPECT_LE(s.max_deg, 1e-6);
  // The left foot still follows its own landmarks.
  const rig::PosedSkeleton posed = rig::forward_kinematics(rig::rig_joint_positions(rest), *pose);
  EXPECT_LE(angle_deg(posed.position[31] - posed.position[27], *o[31] - *o[27]), 1e-6);

  // A missing shoulder: the upper chest cannot find the shoulder line and keeps the pelvis's
  // rotation (so do the spine, the chest and the neck); without a spine the neck is unaligned too.
  ObservedJoints no_shoulder = observed_from(rest, truth);
  no_shoulder[11].reset();
  ASSERT_TRUE(retarget_frame(rest, no_shoulder, {}, &report));
  EXPECT_EQ(report.unaligned, (std::vector<int>{11, kUpperChest}));
  RetargetOptions rigid;
  rigid.spine = false;
  ASSERT_TRUE(retarget_frame(rest, no_shoulder, rigid, &report));
  EXPECT_EQ(report.unaligned, (std::vector<int>{11, kNeck, kUpperChest}));

  ObservedJoints nothing;
  Result<rig::Pose> empty = retarget_frame(rest, nothing, {}, &report);
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->is_rest());
  EXPECT_EQ(bone_angle_errors(rest, *empty, nothing).bones, 0);
}

TEST(Retarget, CommandsReproduceThePose) {
  TestRng rng{17};
  const rig::Skeleton rest = synthetic_rest();
  for (int trial = 0; trial < 20; ++trial) {
    Result<rig::Pose> pose = retarget_frame(rest, observed_from(rest, random_pose(rng)), {});
    ASSERT_TRUE(pose);
    const std::vector<rig::RotationCommand> commands = pose_to_commands(*pose);
    // Parent before child, one command per joint.
    for (std::size_t i = 1; i < commands.size(); ++i)
      EXPECT_LT(rig::joint_tree().position_in_order[commands[i - 1].joint],
                rig::joint_tree().position_in_order[commands[i].joint]);
    ASSERT_FALSE(commands.empty());
    EXPECT_EQ(commands.front().joint, kPelvis);
    Result<rig::Pose> back = rig::pose_from_commands(commands);
    ASSERT_TRUE(back);
    for (int j = 0; j < kRigJointCount; ++j)
      EXPECT_LT(rotation_angle_deg(back->local[j], pose->local[j]), 1e-9) << "joint " << j;
  }
  EXPECT_TRUE(pose_to_commands(rig::Pose()).empty());
}

TEST(Retarget, SequenceFramesApplyToTheRestPose) {
  TestRng rng{23};
  const rig::Skeleton rest = synthetic_rest();
  std::vector<ObservedJoints> frames;
  for (int t = 0; t < 5; ++t) frames.push_back(observed_from(rest, random_pose(rng)));
  std::vector<RetargetReport> reports;
  Result<motion::Motion> motion = retarget_sequence(rest, frames, 25, {}, &reports);
  ASSERT_TRUE(motion) << motion.status().to_string();
  EXPECT_EQ(motion->fps, 25);
  ASSERT_EQ(motion->frames.size(), frames.size());
  EXPECT_EQ(reports.size(), frames.size());
  std::vector<rig::Pose> poses;
  for (const motion::MotionFrame& f : motion->frames) {
    Result<rig::Pose> p = rig::pose_from_commands(f.commands);
    ASSERT_TRUE(p);
    poses.push_back(*p);
  }
  Result<BoneAngleStats> s = bone_angle_errors(rest, poses, frames);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->bones, 40);
  EXPECT_LE(s->max_deg, 1e-6);
  EXPECT_FALSE(bone_angle_errors(rest, std::span(poses).first(2), frames));

  EXPECT_FALSE(retarget_sequence(rest, {}, 25, {}));
  EXPECT_FALSE(retarget_sequence(rest, frames, 0, {}));
  EXPECT_FALSE(retarget_sequence(rest, frames, std::nan(""), {}));
}

// Sum over frames of the rotation between consecutive local rotations of the left elbow.
double elbow_path_deg(const motion::Motion& m) {
  double sum = 0;
  Quaterniond prev = Quaterniond::Identity();
  for (std::size_t t = 0; t < m.frames.size(); ++t) {
    const Quaterniond q = rig::pose_from_commands(m.frames[t].commands)->local[13];
    if (t > 0) sum += rotation_angle_deg(prev, q);
    prev = q;
  }
  return sum;
}

TEST(Retarget, SmoothingAveragesQuaternionsAcrossFrames) {
  const rig::Skeleton rest = synthetic_rest();
  TestRng rng{31};
  // A constant pose: every smoothing leaves it as it is.
  const std::vector<ObservedJoints> still(6, observed_from(rest, random_pose(rng)));
  Result<motion::Motion> plain = retarget_sequence(rest, still, 30, {});
  ASSERT_TRUE(plain);
  for (RotationSmoothing mode :
       {RotationSmoothing::kExponential, RotationSmoothing::kMovingAverage}) {
    RetargetOptions opt;
    opt.smoothing = mode;
    Result<motion::Motion> smoothed = retarget_sequence(rest, still, 30, opt);
    ASSERT_TRUE(smoothed);
    for (std::size_t t = 0; t < still.size(); ++t) {
      const rig::Pose a = *rig::pose_from_commands(plain->frames[t].commands);
      const rig::Pose b = *rig::pose_from_commands(smoothed->frames[t].commands);
      for (int j = 0; j < kRigJointCount; ++j)
        EXPECT_LT(rotation_angle_deg(a.local[j], b.local[j]), 1e-9);
    }
  }
  // A jittery elbow: smoothing shortens its path.
  const rig::Pose base = random_hinge_pose(rng, rest);
  std::vector<ObservedJoints> jitter;
  for (int t = 0; t < 40; ++t) {
    rig::Pose p = base;
    p.local[13] = p.local[13] * random_rotation(rng, 8);
    jitter.push_back(observed_from(rest, p));
  }
  const double raw = elbow_path_deg(*retarget_sequence(rest, jitter, 30, {}));
  RetargetOptions avg;
  avg.smoothing = RotationSmoothing::kMovingAverage;
  RetargetOptions ema;
  ema.smoothing = RotationSmoothing::kExponential;
  ema.smoothing_alpha = 0.3;
  EXPECT_LT(elbow_path_deg(*retarget_sequence(rest, jitter, 30, avg)), 0.6 * raw);
  EXPECT_LT(elbow_path_deg(*retarget_sequence(rest, jitter, 30, ema)), 0.6 * raw);
  ema.smoothing_alpha = 1;  // no memory: the raw frames
  EXPECT_NEAR(elbow_path_deg(*retarget_sequence(rest, jitter, 30, ema)), raw, 1e-6);
}

TEST(Retarget, MovingAverageAlignsQuaternionSigns) {
  // The pelvis yaws from 200 to 280 degrees; the raw quaternions (from rotation matrices) change
  // sign on the way (near 240): the centred average of a steady turn is the centre frame itself.
  const rig::Skeleton rest = synthetic_rest();
  std::vector<ObservedJoints> frames;
  std::vector<Quaterniond> truth;
  for (int t = 0; t < 41; ++t) {
    rig::Pose p;
    p.local[kPelvis] = Quaterniond(Eigen::AngleAxisd((200 + 2 * t) * kDeg, Vector3d::UnitY()));
    truth.push_back(p.local[kPelvis]);
    frames.push_back(observed_from(rest, p));
  }
  RetargetOptions opt;
  opt.smoothing = RotationSmoothing::kMovingAverage;
  opt.smoothing_radius = 2;
  Result<motion::Motion> m = retarget_sequence(rest, frames, 30, opt);
  ASSERT_TRUE(m);
  for (std::size_t t = 2; t + 2 < frames.size(); ++t) {
    const rig::Pose p = *rig::pose_from_commands(m->frames[t].commands);
    EXPECT_LT(rotation_angle_deg(p.local[kPelvis], truth[t]), 1e-6) << "frame " << t;
  }
}

TEST(Retarget, RejectsBadInput) {
  const rig::Skeleton rest = synthetic_rest();
  ObservedJoints o;
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) o[j] = rest.position[j];
  o[25] = Vector3d(0, std::nan(""), 0);
  Result<rig::Pose> bad = retarget_frame(rest, o, {});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().code(), ErrorCode::kUsage);
  EXPECT_NE(bad.status().message().find("left_knee"), std::string::npos) << bad.status().message();
  RetargetOptions opt;
  opt.roll_min_bend_deg = 40;
  EXPECT_FALSE(opt.validate());
  opt = {};
  opt.smoothing_alpha = 0;
  EXPECT_FALSE(opt.validate());
  opt = {};
  opt.smoothing_radius = 0;
  EXPECT_FALSE(opt.validate());
  EXPECT_TRUE(RetargetOptions{}.validate());
}

TEST(Retarget, MediaPipeWorldLandmarksOfAFacingPerson) {
  // A person facing the camera, as MediaPipe reports it: the left hip on image right (+x), the
  // head above the hips (smaller y, y points down), the nose nearer the camera than the ears
  // (smaller z).
  const Vector3d left_hip = mediapipe_world_to_rig({0.1, 0.0, 0.01});
  const Vector3d right_hip = mediapipe_world_to_rig({-0.1, 0.0, -0.01});
  const Vector3d nose = mediapipe_world_to_rig({0.0, -0.6, -0.12});
  const Vector3d left_ear = mediapipe_world_to_rig({0.07, -0.62, -0.02});
  EXPECT_GT(left_hip.x(), 0);
  EXPECT_LT(right_hip.x(), 0);
  EXPECT_GT(nose.y(), left_hip.y());
  EXPECT_GT(nose.z(), left_ear.z());  // the face is on the facing side
  // A rest skeleton written as a facing person's MediaPipe landmarks retargets to the rest pose:
  // no yaw, no lean.
  const rig::Skeleton rest = synthetic_rest();
  ObservedJoints o;
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) {
    const Vector3d& r = rest.position[j];
    o[j] = mediapipe_world_to_rig(Vector3d(r.x(), -r.y(), -r.z()));
  }
  Result<rig::Pose> pose = retarget_frame(rest, o, {});
  ASSERT_TRUE(pose);
  EXPECT_LT(rotation_angle_deg(pose->local[kPelvis], Quaterniond::Identity()), 1e-9);
}

}  // namespace
}  // namespace splatrig::motion
