// splatrig/eval/rig_eval.h — rig accuracy against ground-truth joints.
//
// A rig directory holds its skeleton in the rig frame and `alignment`, the similarity that maps
// the input avatar file's frame to the rig frame (x_rig = s R x_file + t). Ground-truth joints
// (the shared avatars' gt.json, or any skeleton JSON) are given in the input file's frame, so
// each rig joint is mapped back with the inverse similarity, x_file = R^T (x_rig - t) / s, and
// compared there: errors are in the ground truth's own units.
//
// Groups (MediaPipe ids): core 11-16 and 23-26 (shoulders, elbows, wrists, hips, knees),
// extremities 27-32 (ankles, heels, foot index), hands 17-22 (pinky, index, thumb), face 0-10.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/core/transform.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::eval {

// Ground-truth joint positions, any subset of MediaPipe's 33, in the input file's frame.
struct GroundTruthJoints {
  std::array<std::optional<Eigen::Vector3d>, rig::kMediaPipeJointCount> position;  // by joint id
  std::string units = "m";  // the file's "units" ("m" when it gives none)

  int count() const;  // joints present
};

// Parses ground-truth joints from either
//   the shared avatars' gt.json: {"units": "m", "joints": {"11": {"name": "left_shoulder",
//     "position": [x, y, z], ...}, ...}} — keys are ids "0".."32" (or joint names), any subset;
//     extra members ("source", "exact", "bones", ...) are ignored;
//   or skeleton JSON (rig/skeleton.h, "format": "splatrig.skeleton/1" or the plain form):
//     "joints": [{"id", "name", "position"}...], here too any subset.
// An entry's "name", when given, must be the MediaPipe name of its id; "units", when given, must
// be a non-empty string (kept, any value: errors are reported in these units). Safe for untrusted
// input. Errors are kBadFormat naming source_name and the JSON field
// ("gt.json: JSON field 'joints.40': key must be a joint id 0..32 or a joint name"): invalid
// JSON, a "format" other than splatrig.skeleton/1, missing or empty "joints", ids outside 0..32,
// duplicate ids, a name contradicting its id, positions that are not 3 finite numbers.
Result<GroundTruthJoints> parse_ground_truth_joints(std::string_view text,
                                                    const std::string& source_name);
// The same for a file; kUnreadable naming path when it cannot be opened or read.
Result<GroundTruthJoints> read_ground_truth_joints(const std::string& path);

// The evaluation group of a joint.
enum class JointGroup { kFace, kCore, kHands, kExtremities };
// The group of a MediaPipe id 0..32 (ids outside give kFace; callers pass valid ids).
JointGroup joint_group(int joint);
const char* joint_group_name(JointGroup group);  // "face", "core", "hands", "extremities"

// One compared joint, in the ground truth's frame and units.
struct JointError {
  int joint = 0;                                       // MediaPipe id 0..32
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();  // the rig's joint mapped to the file frame
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  double error = 0;  // |estimate - truth|
};

// Over the compared joints of a group; count 0 gives mean = max = 0 and max_joint -1.
struct ErrorSummary {
  int count = 0;
  double mean = 0;
  double max = 0;
  int max_joint = -1;  // the joint with the largest error (the lowest id on a tie)
};

struct RigEvaluation {
  std::vector<JointError> joints;  // every ground-truth joint present, ascending id
  ErrorSummary core;               // 11-16, 23-26
  ErrorSummary extremities;        // 27-32
  ErrorSummary hands;              // 17-22
  ErrorSummary face;               // 0-10
  ErrorSummary all;
  std::string units = "m";  // the ground truth's units, which the errors are in
};

// Compares the rig skeleton with the ground truth in the input file's frame.
//   skeleton_rig_frame  the rig's skeleton (RigData::skeleton); must pass validate().
//   file_to_rig         RigData::alignment; must pass validate() (kUsage naming why otherwise).
//   truth               at least one joint present, all finite (kUsage otherwise).
Result<RigEvaluation> evaluate_rig(const rig::Skeleton& skeleton_rig_frame,
                                   const Similarity& file_to_rig, const GroundTruthJoints& truth);

// Where the compared data came from, recorded in the JSON (optional, empty strings are left out).
struct EvaluationSources {
  std::string rig;           // the rig directory
  std::string ground_truth;  // the ground-truth file
};

// {"format": "splatrig.eval/1", "rig", "ground_truth", "units",
//  "joints": [{"id", "name", "group", "error", "error_cm", "estimate": [x,y,z],
//              "truth": [x,y,z]}...],
//  "groups": {"core": {"count", "mean", "max", "max_joint", "max_joint_name", "mean_cm",
//             "max_cm"}, "extremities", "hands", "face", "all"}}
// Figures are in eval.units; the "_cm" figures (x100) are given only when the units are "m".
// max_joint is null in a group with no joints.
std::string evaluation_to_json(const RigEvaluation& eval, const EvaluationSources& sources = {});

}  // namespace splatrig::eval
