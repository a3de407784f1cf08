// Rig accuracy against ground-truth joints: the reader, the comparison, the JSON report.
#include "splatrig/eval/rig_eval.h"

#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "splatrig/core/landmark_ids.h"
#include "splatrig/io/json_fields.h"

// joint_ref: a joint id or name in the rig module's JSON (private to src/rig).
#include "../rig/json_fields.h"

namespace splatrig::eval {

namespace {

using io::json_fields::field_error;
using io::json_fields::Json;
using rig::detail::joint_ref;
namespace fields = io::json_fields;

constexpr int kMaxJoint = rig::kMediaPipeJointCount - 1;
constexpr const char* kSkeletonFormat = "splatrig.skeleton/1";
constexpr const char* kEvalFormat = "splatrig.eval/1";

// The id a joints-object key names: "11" or "left_shoulder".
Result<int> id_of_key(const std::string& key, const std::string& path) {
  if (const std::optional<int> by_name = rig::joint_from_name(key); by_name && *by_name <= kMaxJoint)
    return *by_name;
  // Digits only: strtol alone would accept " 11", "+11" or "11abc"-like prefixes.
  const bool digits = !key.empty() && key.size() <= 3 &&
                      key.find_first_not_of("0123456789") == std::string::npos;
  if (digits) {
    const long v = std::strtol(key.c_str(), nullptr, 10);
    if (v >= 0 && v <= kMaxJoint) return static_cast<int>(v);
  }
  return field_error(path, "key must be a joint id 0..32 or a joint name");
}

// One joint entry (an array element, or an object member whose key gave keyed_id).
Status read_entry(const Json& entry, const std::string& path, std::optional<int> keyed_id,
                  GroundTruthJoints& gt) {
  if (!entry.is_object()) return field_error(path, "must be an object");
  std::optional<int> id = keyed_id;
  if (const auto it = entry.find("id"); it != entry.end()) {
    Result<int> r = joint_ref(*it, fields::child_path(path, "id"), kMaxJoint);
    if (!r) return r.status();
    if (id && *id != *r) return field_error(fields::child_path(path, "id"), "contradicts the key");
    id = *r;
  }
  if (const auto it = entry.find("name"); it != entry.end()) {
    const std::string name_path = fields::child_path(path, "name");
    if (!it->is_string()) return field_error(name_path, "must be a joint name");
    if (id) {
      if (it->get<std::string>() != rig::joint_name(*id))
        return field_error(name_path, std::string("must be \"") + rig::joint_name(*id) +
                                          "\" for joint " + std::to_string(*id));
    } else {
      Result<int> r = joint_ref(*it, name_path, kMaxJoint);
      if (!r) return r.status();
      id = *r;
    }
  }
  if (!id) return field_error(fields::child_path(path, "id"), "missing (and no \"name\")");
  if (gt.position[*id]) return field_error(path, "duplicate joint id " + std::to_string(*id));
  Result<const Json*> pos = fields::member(entry, path, "position");
  if (!pos) return pos.status();
  Result<Eigen::Vector3d> p = fields::vector3(**pos, fields::child_path(path, "position"));
  if (!p) return p.status();
  gt.position[*id] = *p;
  return {};
}

Result<GroundTruthJoints> parse_document(const Json& root) {
  if (!root.is_object()) return format_error("not a ground-truth file (expected a JSON object)");
  if (Status st = fields::check_format(root, kSkeletonFormat, false); !st) return st;
  GroundTruthJoints gt;
  if (const auto it = root.find("units"); it != root.end()) {
    if (!it->is_string() || it->get<std::string>().empty())
      return field_error("units", "must be a non-empty string such as \"m\"");
    gt.units = it->get<std::string>();
  }
  Result<const Json*> joints = fields::member(root, "", "joints");
  if (!joints) return joints.status();
  const Json& js = **joints;
  if (js.is_array()) {
    for (std::size_t i = 0; i < js.size(); ++i)
      if (Status st = read_entry(js[i], fields::index_path("joints", i), std::nullopt, gt); !st)
        return st;
  } else if (js.is_object()) {
    for (auto it = js.begin(); it != js.end(); ++it) {
      const std::string path = "joints." + it.key();
      Result<int> id = id_of_key(it.key(), path);
      if (!id) return id.status();
      if (Status st = read_entry(it.value(), path, *id, gt); !st) return st;
    }
  } else {
    return field_error("joints", "must be an array or an object");
  }
  if (gt.count() == 0) return field_error("joints", "holds no joint");
  return gt;
}

void add_to(ErrorSummary& s, const JointError& e) {
  ++s.count;
  s.mean += e.error;  // the sum until finish()
  if (e.error > s.max || s.max_joint < 0) {
    s.max = e.error;
    s.max_joint = e.joint;
  }
}

void finish(ErrorSummary& s) {
  if (s.count > 0) s.mean /= s.count;
}

nlohmann::ordered_json vec_json(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

nlohmann::ordered_json summary_json(const ErrorSummary& s, bool metres) {
  nlohmann::ordered_json j;
  j["count"] = s.count;
  j["mean"] = s.mean;
  j["max"] = s.max;
  if (s.max_joint >= 0) {
    j["max_joint"] = s.max_joint;
    j["max_joint_name"] = rig::joint_name(s.max_joint);
  } else {
    j["max_joint"] = nullptr;
    j["max_joint_name"] = nullptr;
  }
  if (metres) {
    j["mean_cm"] = 100.0 * s.mean;
    j["max_cm"] = 100.0 * s.max;
  }
  return j;
}

}  // namespace

int GroundTruthJoints::count() const {
  int n = 0;
  for (const auto& p : position) n += p.has_value() ? 1 : 0;
  return n;
}

Result<GroundTruthJoints> parse_ground_truth_joints(std::string_view text,
                                                    const std::string& source_name) {
  Result<Json> root = fields::parse_json_text(text, source_name);
  if (!root) return root.status();
  Result<GroundTruthJoints> gt = parse_document(*root);
  if (!gt) return gt.status().with_file(source_name);
  return gt;
}

Result<GroundTruthJoints> read_ground_truth_joints(const std::string& path) {
  Result<Json> root = fields::read_json_file(path);
  if (!root) return root.status();
  Result<GroundTruthJoints> gt = parse_document(*root);
  if (!gt) return gt.status().with_file(path);
  return gt;
}

JointGroup joint_group(int joint) {
  namespace lm = landmark;
  if (joint >= lm::kLeftShoulder && joint <= lm::kRightWrist) return JointGroup::kCore;
  if (joint >= lm::kLeftHip && joint <= lm::kRightKnee) return JointGroup::kCore;
  if (joint >= lm::kLeftPinky && joint <= lm::kRightThumb) return JointGroup::kHands;
  if (joint >= lm::kLeftAnkle && joint <= lm::kRightFootIndex) return JointGroup::kExtremities;
  return JointGroup::kFace;
}

const char* joint_group_name(JointGroup group) {
  switch (group) {
    case JointGroup::kFace:
      return "face";
    case JointGroup::kCore:
      return "core";
    case JointGroup::kHands:
      return "hands";
    case JointGroup::kExtremities:
      return "extremities";
  }
  return "unknown";
}

Result<RigEvaluation> evaluate_rig(const rig::Skeleton& skeleton_rig_frame,
                                   const Similarity& file_to_rig, const GroundTruthJoints& truth) {
  if (Status s = file_to_rig.validate(); !s) return usage_error("alignment: " + s.message());
  if (Status s = skeleton_rig_frame.validate(); !s) return usage_error("skeleton: " + s.message());
  if (truth.count() == 0) return usage_error("ground truth: no joints to compare");
  RigEvaluation eval;
  eval.units = truth.units;
  const Eigen::Matrix3d rt = file_to_rig.rotation.transpose();
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) {
    if (!truth.position[j]) continue;
    if (!truth.position[j]->allFinite())
      return usage_error("ground truth: joint " + std::to_string(j) + " is not finite");
    JointError e;
    e.joint = j;
    e.estimate = rt * (skeleton_rig_frame.position[j] - file_to_rig.translation) /
                 file_to_rig.scale;
    e.truth = *truth.position[j];
    e.error = (e.estimate - e.truth).norm();
    eval.joints.push_back(e);
  }
  for (const JointError& e : eval.joints) {
    add_to(eval.all, e);
    switch (joint_group(e.joint)) {
      case JointGroup::kFace:
        add_to(eval.face, e);
        break;
      case JointGroup::kCore:
        add_to(eval.core, e);
        break;
      case JointGroup::kHands:
        add_to(eval.hands, e);
        break;
      case JointGroup::kExtremities:
        add_to(eval.extremities, e);
        break;
    }
  }
  for (ErrorSummary* s : {&eval.core, &eval.extremities, &eval.hands, &eval.face, &eval.all})
    finish(*s);
  return eval;
}

std::string evaluation_to_json(const RigEvaluation& eval, const EvaluationSources& sources) {
  const bool metres = eval.units == "m";
  nlohmann::ordered_json j;
  j["format"] = kEvalFormat;
  if (!sources.rig.empty()) j["rig"] = sources.rig;
  if (!sources.ground_truth.empty()) j["ground_truth"] = sources.ground_truth;
  j["units"] = eval.units;
  j["frame"] = "ground truth (input file); rig joints mapped by the inverse alignment";
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const JointError& e : eval.joints) {
    nlohmann::ordered_json r;
    r["id"] = e.joint;
    r["name"] = rig::joint_name(e.joint);
    r["group"] = joint_group_name(joint_group(e.joint));
    r["error"] = e.error;
    if (metres) r["error_cm"] = 100.0 * e.error;
    r["estimate"] = vec_json(e.estimate);
    r["truth"] = vec_json(e.truth);
    joints.push_back(std::move(r));
  }
  j["joints"] = std::move(joints);
  nlohmann::ordered_json groups;
  groups["core"] = summary_json(eval.core, metres);
  groups["extremities"] = summary_json(eval.extremities, metres);
  groups["hands"] = summary_json(eval.hands, metres);
  groups["face"] = summary_json(eval.face, metres);
  groups["all"] = summary_json(eval.all, metres);
  j["groups"] = std::move(groups);
  return j.dump(2) + "\n";
}

}  // namespace splatrig::eval
