// Rig evaluation against ground truth: both ground-truth JSON forms (partial gt.json, skeleton
// JSON), bad inputs naming the file and field, exact errors through a non-trivial similarity,
// group membership and summaries, the JSON report, and `splatrig eval` end to end.
#include "splatrig/eval/rig_eval.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "splatrig/core/synthetic_human.h"
#include "splatrig/core/transform.h"
#include "splatrig/rig/skeleton.h"
#include "test_support.h"

namespace splatrig {
namespace {

using eval::ErrorSummary;
using eval::GroundTruthJoints;
using eval::JointGroup;
using eval::RigEvaluation;
using testing::count_lines;
using testing::run_cli;
using testing::TempDir;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The synthetic human's A-pose joints as a full ground truth (metres, its own frame).
GroundTruthJoints synthetic_truth() {
  const auto joints = synthetic_human_joints(SyntheticPose::kA);
  GroundTruthJoints gt;
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) gt.position[j] = joints[j].cast<double>();
  return gt;
}

// A rotation about a skew axis, a scale and a translation: every part of the mapping matters.
Similarity skew_similarity() {
  Result<Similarity> r = rotation_about(Eigen::Vector3d(1, 2, 3), 37.0);
  EXPECT_TRUE(r.is_ok());
  Similarity xf = *r;
  xf.scale = 1.7;
  xf.translation = Eigen::Vector3d(0.3, -1.2, 2.5);
  return xf;
}

// The rig skeleton a perfect rig would hold: the truth mapped into the rig frame.
rig::Skeleton rig_skeleton_of(const GroundTruthJoints& gt, const Similarity& file_to_rig) {
  rig::Skeleton s = rig::Skeleton::with_mediapipe_connections();
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
    if (gt.position[j]) s.position[j] = transform_point(file_to_rig, *gt.position[j]);
  return s;
}

Status parse_error_of(const std::string& text) {
  return eval::parse_ground_truth_joints(text, "bad.json").status();
}

// ---- reading ----

TEST(GroundTruthRead, PartialGtJsonForm) {
  const std::string text = R"({
    "units": "m", "up": "+y", "facing": "+z", "bones": {"x": 1},
    "joints": {
      "11": {"name": "left_shoulder", "position": [0.18, 1.41, -0.02], "source": "x", "exact": true},
      "27": {"position": [0.1, 0.05, -0.03]},
      "right_wrist": {"position": [-0.5, 1.0, 0.25]}
    }})";
  Result<GroundTruthJoints> gt = eval::parse_ground_truth_joints(text, "gt.json");
  ASSERT_TRUE(gt.is_ok()) << gt.status().to_string();
  EXPECT_EQ(gt->units, "m");
  EXPECT_EQ(gt->count(), 3);
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
    EXPECT_EQ(gt->position[j].has_value(), j == 11 || j == 27 || j == 16) << j;
  EXPECT_EQ(*gt->position[11], Eigen::Vector3d(0.18, 1.41, -0.02));
  EXPECT_EQ(*gt->position[27], Eigen::Vector3d(0.1, 0.05, -0.03));
  EXPECT_EQ(*gt->position[16], Eigen::Vector3d(-0.5, 1.0, 0.25));
}

TEST(GroundTruthRead, SkeletonJsonFormRoundTrips) {
  const GroundTruthJoints truth = synthetic_truth();
  rig::Skeleton s = rig_skeleton_of(truth, Similarity{});
  TempDir tmp;
  ASSERT_TRUE(rig::write_skeleton_json(s, tmp.file("s.json")).is_ok());
  Result<GroundTruthJoints> gt = eval::read_ground_truth_joints(tmp.file("s.json"));
  ASSERT_TRUE(gt.is_ok()) << gt.status().to_string();
  EXPECT_EQ(gt->units, "m");
  EXPECT_EQ(gt->count(), 33);
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) EXPECT_EQ(*gt->position[j], s.position[j]);
}

TEST(GroundTruthRead, PartialArrayFormAndOtherUnits) {
  const std::string text = R"({"format": "splatrig.skeleton/1", "units": "mm", "joints": [
    {"id": 3, "name": "left_eye_outer", "position": [1, 2, 3]},
    {"name": "left_knee", "position": [4, 5, 6]},
    {"id": "right_heel", "position": [7, 8, 9]}]})";
  Result<GroundTruthJoints> gt = eval::parse_ground_truth_joints(text, "s.json");
  ASSERT_TRUE(gt.is_ok()) << gt.status().to_string();
  EXPECT_EQ(gt->units, "mm");
  EXPECT_EQ(gt->count(), 3);
  EXPECT_EQ(*gt->position[3], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(*gt->position[25], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(*gt->position[30], Eigen::Vector3d(7, 8, 9));
}

TEST(GroundTruthRead, BadInputsNameTheFileAndField) {
  struct Case {
    const char* text;
    const char* message;
  };
  const std::vector<Case> cases = {
      {R"({"joints": {"11": )", "not valid JSON"},
      {R"([1, 2])", "expected a JSON object"},
      {R"({"units": "m"})", "JSON field 'joints': missing"},
      {R"({"joints": {}})", "JSON field 'joints': holds no joint"},
      {R"({"joints": 3})", "JSON field 'joints': must be an array or an object"},
      {R"({"joints": {"11": {"position": [0, null, 0]}}})",
       "JSON field 'joints.11.position[1]': must be a number"},
      {R"({"joints": {"11": {"position": [0, 1]}}})", "'joints.11.position': must be an array of 3"},
      {R"({"joints": {"11": {"name": "left_shoulder"}}})", "'joints.11.position': missing"},
      {R"({"joints": {"33": {"position": [0, 0, 0]}}})", "'joints.33': key must be a joint id"},
      {R"({"joints": {"-1": {"position": [0, 0, 0]}}})", "'joints.-1': key must be a joint id"},
      {R"({"joints": {"pelvis": {"position": [0, 0, 0]}}})", "'joints.pelvis': key must be"},
      {R"({"joints": {" 11": {"position": [0, 0, 0]}}})", "'joints. 11': key must be"},
      {R"({"joints": [{"id": 40, "position": [0, 0, 0]}]})", "'joints[0].id': must be a joint id"},
      {R"({"joints": [{"id": 2.5, "position": [0, 0, 0]}]})", "'joints[0].id': must be a joint id"},
      {R"({"joints": [{"position": [0, 0, 0]}]})", "'joints[0].id': missing"},
      {R"({"joints": {"11": [0, 0, 0]}})", "'joints.11': must be an object"},
      {R"({"joints": {"11": {"name": "right_shoulder", "position": [0, 0, 0]}}})",
       "'joints.11.name': must be \"left_shoulder\" for joint 11"},
      {R"({"joints": {"11": {"id": 12, "position": [0, 0, 0]}}})",
       "'joints.11.id': contradicts the key"},
      {R"({"joints": [{"id": 11, "position": [0, 0, 0]}, {"id": 11, "position": [1, 0, 0]}]})",
       "'joints[1]': duplicate joint id 11"},
      {R"({"joints": {"11": {"position": [0, 0, 0]}, "left_shoulder": {"position": [0, 0, 0]}}})",
       "duplicate joint id 11"},
      {R"({"format": "splatrig.rig/1", "joints": {"11": {"position": [0, 0, 0]}}})",
       "JSON field 'format': unsupported"},
      {R"({"units": 5, "joints": {"11": {"position": [0, 0, 0]}}})", "JSON field 'units'"},
      {R"({"units": "", "joints": {"11": {"position": [0, 0, 0]}}})", "JSON field 'units'"},
  };
  for (const Case& c : cases) {
    const Status s = parse_error_of(c.text);
    EXPECT_EQ(s.code(), ErrorCode::kBadFormat) << c.text;
    const std::string m = s.to_string();
    EXPECT_NE(m.find("bad.json"), std::string::npos) << m;
    EXPECT_NE(m.find(c.message), std::string::npos) << c.text << "\n  gave: " << m;
  }
}

// NaN is not JSON; 1e999 (inf) is how a non-finite position arrives. Depending on the JSON
// library's version it is refused while parsing or read as inf and refused as a field.
TEST(GroundTruthRead, NonFinitePositionIsRejected) {
  const Status s = parse_error_of(R"({"joints": {"11": {"position": [0, 1e999, 0]}}})");
  EXPECT_EQ(s.code(), ErrorCode::kBadFormat);
  const std::string m = s.to_string();
  EXPECT_NE(m.find("bad.json"), std::string::npos) << m;
  EXPECT_TRUE(m.find("JSON field 'joints.11.position[1]': must be finite") != std::string::npos ||
              m.find("1e999") != std::string::npos)
      << m;
}

TEST(GroundTruthRead, EveryTruncationIsRejected) {
  const std::string text =
      R"({"units": "m", "joints": {"11": {"name": "left_shoulder", "position": [0.5, 1.25, -2]},)"
      R"( "12": {"position": [1e-3, 2, 3]}}})";
  ASSERT_TRUE(eval::parse_ground_truth_joints(text, "t.json").is_ok());
  for (std::size_t n = 0; n < text.size(); ++n)
    EXPECT_EQ(eval::parse_ground_truth_joints(text.substr(0, n), "t.json").status().code(),
              ErrorCode::kBadFormat)
        << n;
}

TEST(GroundTruthRead, MissingFileIsUnreadable) {
  TempDir tmp;
  const Status s = eval::read_ground_truth_joints(tmp.file("none.json")).status();
  EXPECT_EQ(s.code(), ErrorCode::kUnreadable);
  EXPECT_NE(s.to_string().find("none.json"), std::string::npos) << s.to_string();
  write_text(tmp.file("bad.json"), R"({"joints": {"11": {"position": [0, 0]}}})");
  const Status b = eval::read_ground_truth_joints(tmp.file("bad.json")).status();
  EXPECT_EQ(b.code(), ErrorCode::kBadFormat);
  EXPECT_NE(b.to_string().find(tmp.file("bad.json")), std::string::npos) << b.to_string();
}

TEST(GroundTruthRead, EverySharedGtJsonReads) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const std::filesystem::path avatars = shared / "data" / "avatars";
  int files = 0;
  for (const auto& dir : std::filesystem::directory_iterator(avatars)) {
    const std::filesystem::path gt_path = dir.path() / "gt.json";
    if (!std::filesystem::exists(gt_path)) continue;
    Result<GroundTruthJoints> gt = eval::read_ground_truth_joints(gt_path.string());
    ASSERT_TRUE(gt.is_ok()) << gt.status().to_string();
    EXPECT_EQ(gt->units, "m") << gt_path;
    EXPECT_GE(gt->count(), 16) << gt_path;
    // Cross-check against a plain reading of the same file.
    std::ifstream in(gt_path);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(static_cast<std::size_t>(gt->count()), j["joints"].size()) << gt_path;
    for (const auto& [key, entry] : j["joints"].items()) {
      const int id = std::stoi(key);
      ASSERT_TRUE(gt->position[id].has_value()) << gt_path << " " << key;
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ((*gt->position[id])[k], entry["position"][k].get<double>()) << gt_path;
    }
    ++files;
  }
  EXPECT_GT(files, 0) << "no gt.json under " << avatars;
}

// ---- evaluation ----

TEST(JointGroups, Membership) {
  for (int j = 0; j <= 10; ++j) EXPECT_EQ(eval::joint_group(j), JointGroup::kFace) << j;
  for (int j = 11; j <= 16; ++j) EXPECT_EQ(eval::joint_group(j), JointGroup::kCore) << j;
  for (int j = 17; j <= 22; ++j) EXPECT_EQ(eval::joint_group(j), JointGroup::kHands) << j;
  for (int j = 23; j <= 26; ++j) EXPECT_EQ(eval::joint_group(j), JointGroup::kCore) << j;
  for (int j = 27; j <= 32; ++j) EXPECT_EQ(eval::joint_group(j), JointGroup::kExtremities) << j;
  EXPECT_STREQ(eval::joint_group_name(JointGroup::kExtremities), "extremities");
}

TEST(EvaluateRig, ExactErrorsThroughASimilarity) {
  const GroundTruthJoints truth = synthetic_truth();
  const Similarity xf = skew_similarity();
  ASSERT_TRUE(xf.validate().is_ok());
  rig::Skeleton s = rig_skeleton_of(truth, xf);
  // Offsets in the rig frame; in the file frame they are |offset| / scale.
  const std::vector<std::pair<int, Eigen::Vector3d>> offsets = {
      {15, {0.03, 0.0, 0.0}},    {24, {0.0, -0.012, 0.005}}, {27, {0.0, -0.02, 0.01}},
      {19, {0.0, 0.0, 0.05}},    {0, {0.01, 0.01, 0.01}},    {32, {-0.04, 0.0, 0.0}},
  };
  std::array<double, rig::kMediaPipeJointCount> expected{};
  for (const auto& [j, d] : offsets) {
    s.position[j] += d;
    expected[j] = d.norm() / xf.scale;
  }
  Result<RigEvaluation> e = eval::evaluate_rig(s, xf, truth);
  ASSERT_TRUE(e.is_ok()) << e.status().to_string();
  ASSERT_EQ(e->joints.size(), 33u);
  for (int j = 0; j < 33; ++j) {
    const eval::JointError& je = e->joints[j];
    EXPECT_EQ(je.joint, j);
    EXPECT_NEAR(je.error, expected[j], 1e-12) << j;
    EXPECT_EQ(je.truth, *truth.position[j]);
    EXPECT_NEAR((je.estimate - je.truth).norm(), je.error, 1e-15);
  }
  // The summaries, from the expected errors.
  auto expect_summary = [&](const ErrorSummary& got, const std::vector<int>& ids, int worst) {
    double sum = 0, max = 0;
    for (int j : ids) {
      sum += expected[j];
      max = std::max(max, expected[j]);
    }
    EXPECT_EQ(got.count, static_cast<int>(ids.size()));
    EXPECT_NEAR(got.mean, sum / static_cast<double>(ids.size()), 1e-12);
    EXPECT_NEAR(got.max, max, 1e-12);
    EXPECT_EQ(got.max_joint, worst);
  };
  expect_summary(e->core, {11, 12, 13, 14, 15, 16, 23, 24, 25, 26}, 15);
  expect_summary(e->extremities, {27, 28, 29, 30, 31, 32}, 32);
  expect_summary(e->hands, {17, 18, 19, 20, 21, 22}, 19);
  std::vector<int> face, all;
  for (int j = 0; j <= 10; ++j) face.push_back(j);
  for (int j = 0; j < 33; ++j) all.push_back(j);
  expect_summary(e->face, face, 0);
  expect_summary(e->all, all, 19);
}

TEST(EvaluateRig, OnlyPresentJointsAreCompared) {
  GroundTruthJoints truth = synthetic_truth();
  for (int j = 0; j <= 10; ++j) truth.position[j].reset();
  for (int j = 17; j <= 22; ++j) truth.position[j].reset();
  const Similarity xf = skew_similarity();
  rig::Skeleton s = rig_skeleton_of(synthetic_truth(), xf);
  s.position[5] += Eigen::Vector3d(1, 1, 1);  // not in the truth: must not count
  s.position[26] += Eigen::Vector3d(0, 0.017, 0);
  Result<RigEvaluation> e = eval::evaluate_rig(s, xf, truth);
  ASSERT_TRUE(e.is_ok()) << e.status().to_string();
  ASSERT_EQ(e->joints.size(), 16u);
  for (std::size_t i = 1; i < e->joints.size(); ++i)
    EXPECT_LT(e->joints[i - 1].joint, e->joints[i].joint);
  EXPECT_EQ(e->all.count, 16);
  EXPECT_EQ(e->core.count, 10);
  EXPECT_EQ(e->extremities.count, 6);
  for (const ErrorSummary* g : {&e->hands, &e->face}) {
    EXPECT_EQ(g->count, 0);
    EXPECT_EQ(g->mean, 0.0);
    EXPECT_EQ(g->max, 0.0);
    EXPECT_EQ(g->max_joint, -1);
  }
  EXPECT_EQ(e->all.max_joint, 26);
  EXPECT_NEAR(e->all.max, 0.017 / xf.scale, 1e-12);
  EXPECT_NEAR(e->core.mean, 0.017 / xf.scale / 10, 1e-12);
}

TEST(EvaluateRig, TiesGoToTheLowestId) {
  const GroundTruthJoints truth = synthetic_truth();
  const rig::Skeleton s = rig_skeleton_of(truth, Similarity{});
  Result<RigEvaluation> e = eval::evaluate_rig(s, Similarity{}, truth);
  ASSERT_TRUE(e.is_ok());
  EXPECT_EQ(e->all.max, 0.0);
  EXPECT_EQ(e->all.max_joint, 0);
  EXPECT_EQ(e->core.max_joint, 11);
  EXPECT_EQ(e->hands.max_joint, 17);
  EXPECT_EQ(e->extremities.max_joint, 27);
}

TEST(EvaluateRig, RejectsInvalidArguments) {
  const GroundTruthJoints truth = synthetic_truth();
  const rig::Skeleton s = rig_skeleton_of(truth, Similarity{});
  Similarity zero_scale;
  zero_scale.scale = 0;
  Similarity reflection;
  reflection.rotation.diagonal() << 1, 1, -1;
  Similarity nan_t;
  nan_t.translation.x() = std::numeric_limits<double>::quiet_NaN();
  for (const Similarity& bad : {zero_scale, reflection, nan_t}) {
    const Status st = eval::evaluate_rig(s, bad, truth).status();
    EXPECT_EQ(st.code(), ErrorCode::kUsage);
    EXPECT_NE(st.message().find("alignment"), std::string::npos) << st.message();
  }
  EXPECT_EQ(eval::evaluate_rig(s, Similarity{}, GroundTruthJoints{}).status().code(),
            ErrorCode::kUsage);
  rig::Skeleton inf = s;
  inf.position[3].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(eval::evaluate_rig(inf, Similarity{}, truth).status().code(), ErrorCode::kUsage);
}

TEST(EvaluationJson, FieldsAndUnits) {
  GroundTruthJoints truth = synthetic_truth();
  for (int j = 17; j <= 22; ++j) truth.position[j].reset();
  const Similarity xf = skew_similarity();
  rig::Skeleton s = rig_skeleton_of(truth, xf);
  s.position[13] += Eigen::Vector3d(0.034, 0, 0);
  Result<RigEvaluation> e = eval::evaluate_rig(s, xf, truth);
  ASSERT_TRUE(e.is_ok());
  const nlohmann::json j = nlohmann::json::parse(eval::evaluation_to_json(*e, {"RIG", "gt.json"}));
  EXPECT_EQ(j["format"], "splatrig.eval/1");
  EXPECT_EQ(j["rig"], "RIG");
  EXPECT_EQ(j["ground_truth"], "gt.json");
  EXPECT_EQ(j["units"], "m");
  ASSERT_EQ(j["joints"].size(), e->joints.size());
  for (std::size_t i = 0; i < e->joints.size(); ++i) {
    const auto& r = j["joints"][i];
    const eval::JointError& je = e->joints[i];
    EXPECT_EQ(r["id"], je.joint);
    EXPECT_EQ(r["name"], rig::joint_name(je.joint));
    EXPECT_EQ(r["group"], eval::joint_group_name(eval::joint_group(je.joint)));
    EXPECT_EQ(r["error"].get<double>(), je.error);
    EXPECT_EQ(r["error_cm"].get<double>(), 100.0 * je.error);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(r["estimate"][k].get<double>(), je.estimate[k]);
      EXPECT_EQ(r["truth"][k].get<double>(), je.truth[k]);
    }
  }
  const auto& core = j["groups"]["core"];
  EXPECT_EQ(core["count"], 10);
  EXPECT_EQ(core["max_joint"], 13);
  EXPECT_EQ(core["max_joint_name"], "left_elbow");
  EXPECT_NEAR(core["max_cm"].get<double>(), 3.4 / xf.scale, 1e-9);
  EXPECT_NEAR(core["mean_cm"].get<double>(), 0.34 / xf.scale, 1e-9);
  EXPECT_EQ(j["groups"]["hands"]["count"], 0);
  EXPECT_TRUE(j["groups"]["hands"]["max_joint"].is_null());
  EXPECT_EQ(j["groups"]["all"]["count"], 27);
  for (const char* g : {"core", "extremities", "hands", "face", "all"})
    EXPECT_TRUE(j["groups"].contains(g)) << g;

  e->units = "mm";
  const nlohmann::json mm = nlohmann::json::parse(eval::evaluation_to_json(*e));
  EXPECT_EQ(mm["units"], "mm");
  EXPECT_FALSE(mm.contains("rig"));
  EXPECT_FALSE(mm["joints"][0].contains("error_cm"));
  EXPECT_FALSE(mm["groups"]["core"].contains("max_cm"));
}

// ---- the CLI ----

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto r =
        run_cli({"synth", "-o", avatar, "--gaussians", "5000", "--skeleton", skeleton});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto b = run_cli({"bind", avatar, skeleton, "-o", rig, "--no-align", "--seg-size", "32"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
  }
  TempDir tmp;
  std::string avatar = tmp.file("A.ply"), skeleton = tmp.file("S.json"), rig = tmp.file("RIG");
};

TEST_F(EvalCli, AgainstItsOwnSkeletonIsExact) {
  const auto r = run_cli({"eval", rig, "--gt", skeleton});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("33 joints, errors in cm"), std::string::npos) << r.out;
  for (const char* g : {"core", "extremities", "hands", "face", "all"})
    EXPECT_NE(r.out.find(std::string("\n") + g + " "), std::string::npos) << g << "\n" << r.out;
  EXPECT_NE(r.out.find("left_foot_index"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("(no ground truth)"), std::string::npos) << r.out;

  const auto js = run_cli({"eval", rig, "--gt", skeleton, "--json"});
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const nlohmann::json j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["format"], "splatrig.eval/1");
  EXPECT_EQ(j["joints"].size(), 33u);
  EXPECT_EQ(j["groups"]["all"]["count"], 33);
  EXPECT_LT(j["groups"]["all"]["max"].get<double>(), 1e-9);
}

// An avatar moved by a known similarity, bound with alignment: the rig maps it back onto the
// skeleton, and eval, comparing in the moved file's frame, must see only the alignment's residual
// (in that file's units: here 2 per metre), not the move itself.
TEST_F(EvalCli, MovedAvatarIsComparedInItsOwnFrame) {
  const std::string moved = tmp.file("B.ply"), rig_b = tmp.file("RIG_B");
  ASSERT_EQ(run_cli({"transform", avatar, moved, "--rotate", "y:30", "--scale", "2", "--translate",
                     "0.5,0.1,-0.3"})
                .exit_code,
            0);
  const auto b = run_cli({"bind", moved, skeleton, "-o", rig_b, "--seg-size", "32"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  // The truth in B's frame: the skeleton moved by the same transform.
  Result<rig::Skeleton> s = rig::read_skeleton_json(skeleton);
  ASSERT_TRUE(s.is_ok());
  Similarity xf = *rotation_about('y', 30);
  xf.scale = 2;
  xf.translation = Eigen::Vector3d(0.5, 0.1, -0.3);
  nlohmann::json gt;
  gt["units"] = "half-metres";
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) {
    const Eigen::Vector3d p = transform_point(xf, s->position[j]);
    gt["joints"][std::to_string(j)]["position"] = {p.x(), p.y(), p.z()};
  }
  write_text(tmp.file("gt_b.json"), gt.dump());
  const auto js = run_cli({"eval", rig_b, "--gt", tmp.file("gt_b.json"), "--json"});
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const nlohmann::json j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["units"], "half-metres");
  EXPECT_FALSE(j["groups"]["all"].contains("mean_cm"));
  // 0.1 half-metres = 5 cm: far below the move (about a metre), well above alignment noise.
  EXPECT_LT(j["groups"]["core"]["mean"].get<double>(), 0.1) << js.out;
  EXPECT_LT(j["groups"]["all"]["max"].get<double>(), 0.3) << js.out;

  const auto t = run_cli({"eval", rig_b, "--gt", tmp.file("gt_b.json")});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("errors in half-metres"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find(" cm"), std::string::npos) << t.out;
}

TEST_F(EvalCli, ErrorsGiveTheirExitCodeAndOneLine) {
  auto expect_failure = [](const std::vector<std::string>& args, int code, const std::string& in) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(in), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  };
  expect_failure({"eval", rig}, 2, "--gt");
  expect_failure({"eval", rig, "--gt", tmp.file("none.json")}, 3, "none.json");
  write_text(tmp.file("bad.json"), R"({"joints": {"11": {"position": [0, "x", 0]}}})");
  expect_failure({"eval", rig, "--gt", tmp.file("bad.json")}, 4, "joints.11.position[1]");
  expect_failure({"eval", tmp.file("norig"), "--gt", skeleton}, 3, "norig");
}

TEST_F(EvalCli, SharedPartialGroundTruthRuns) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const std::string gt = (shared / "data" / "avatars" / "cesiumman" / "gt.json").string();
  if (!std::filesystem::exists(gt)) GTEST_SKIP() << gt << " is absent";
  const auto r = run_cli({"eval", rig, "--gt", gt});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("16 joints"), std::string::npos) << r.out;
  for (const char* g : {"core", "extremities", "hands", "face", "all"})
    EXPECT_NE(r.out.find(std::string("\n") + g + " "), std::string::npos) << g << "\n" << r.out;
  EXPECT_NE(r.out.find("(no ground truth)"), std::string::npos) << r.out;  // hands and face
}

}  // namespace
}  // namespace splatrig
