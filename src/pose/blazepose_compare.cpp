// Reading official MediaPipe pose output and comparing landmarks with it.
#include <algorithm>
#include <cmath>

#include "splatrig/io/json_fields.h"
#include "splatrig/pose/pose_compare.h"

namespace splatrig::pose {

namespace {

namespace fields = io::json_fields;
using fields::child_path;
using fields::field_error;
using fields::index_path;
using fields::Json;

// Paths start at "$", the document: "$.runs[0].results[3].poseLandmarks[11].x".
constexpr const char* kRoot = "$";

Status read_landmarks(const Json& j, const std::string& where,
                      std::array<Landmark, kPoseLandmarkCount>& out) {
  if (!j.is_array() || j.size() != kPoseLandmarkCount)
    return field_error(where, "expected an array of 33 landmarks");
  for (std::size_t i = 0; i < kPoseLandmarkCount; ++i) {
    const Json& p = j[i];
    const std::string at = index_path(where, i);
    if (!p.is_object()) return field_error(at, "expected an object");
    auto num = [&](const char* key, float& v, bool required) -> Status {
      if (!required && !p.contains(key)) return Status::ok();
      Result<double> d = fields::read_member(p, at, key, fields::finite_number);
      if (!d) return d.status();
      v = static_cast<float>(*d);
      return Status::ok();
    };
    for (auto [key, dst] : {std::pair{"x", &out[i].x}, std::pair{"y", &out[i].y},
                            std::pair{"z", &out[i].z}})
      if (Status s = num(key, *dst, true); !s) return s;
    if (Status s = num("visibility", out[i].visibility, false); !s) return s;
  }
  return Status::ok();
}

Status read_results(const Json& results, const std::string& where, ReferenceRun& run) {
  if (!results.is_array()) return field_error(where, "expected an array");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Json& r = results[i];
    const std::string at = index_path(where, i);
    if (!r.is_object()) return field_error(at, "expected an object");
    ReferencePose pose;
    if (auto it = r.find("image"); it != r.end() && it->is_string()) pose.image = *it;
    if (auto it = r.find("frame"); it != r.end() && it->is_number_integer()) pose.frame = *it;
    const auto det = r.find("detected");
    if (det == r.end() || !det->is_boolean())
      return field_error(child_path(at, "detected"), "expected a boolean");
    pose.detected = *det;
    if (pose.detected) {
      if (!r.contains("poseLandmarks") || !r.contains("poseWorldLandmarks"))
        return field_error(at, "a detected pose needs poseLandmarks and poseWorldLandmarks");
      if (Status s =
              read_landmarks(r["poseLandmarks"], child_path(at, "poseLandmarks"), pose.landmarks);
          !s)
        return s;
      if (Status s = read_landmarks(r["poseWorldLandmarks"], child_path(at, "poseWorldLandmarks"),
                                    pose.world);
          !s)
        return s;
    }
    run.results.push_back(std::move(pose));
  }
  return Status::ok();
}

Result<std::vector<ReferenceRun>> read_document(const Json& root) {
  if (!root.is_object()) return field_error(kRoot, "expected an object");
  std::vector<ReferenceRun> runs;
  if (const auto it = root.find("runs"); it != root.end()) {
    const std::string where = child_path(kRoot, "runs");
    if (!it->is_array()) return field_error(where, "expected an array");
    for (std::size_t k = 0; k < it->size(); ++k) {
      const Json& r = (*it)[k];
      const std::string at = index_path(where, k);
      if (!r.is_object() || !r.contains("modelComplexity") ||
          !r["modelComplexity"].is_number_integer())
        return field_error(at, "expected an object with an integer modelComplexity");
      ReferenceRun run;
      run.model_complexity = r["modelComplexity"];
      Result<const Json*> results = fields::member(r, at, "results");
      if (!results) return results.status();
      if (Status s = read_results(**results, child_path(at, "results"), run); !s) return s;
      runs.push_back(std::move(run));
    }
  } else if (const auto fmt = root.find("format");
             fmt != root.end() && fmt->is_string() &&
             fmt->get<std::string>() == "splatrig.landmarks/1") {
    ReferenceRun run;
    if (auto m = root.find("modelComplexity"); m != root.end() && m->is_number_integer())
      run.model_complexity = *m;
    const char* key = root.contains("frames") ? "frames" : "images";
    if (!root.contains(key)) return field_error(kRoot, "missing \"images\" or \"frames\"");
    if (Status s = read_results(root[key], child_path(kRoot, key), run); !s) return s;
    runs.push_back(std::move(run));
  } else {
    return field_error(kRoot,
                       "neither MediaPipe reference output (\"runs\") nor splatrig.landmarks/1");
  }
  return runs;
}

}  // namespace

Result<std::vector<ReferenceRun>> read_reference_poses(const std::string& path) {
  Result<Json> root = fields::read_json_file(path);
  if (!root) return root.status();
  Result<std::vector<ReferenceRun>> runs = read_document(*root);
  if (!runs) return runs.status().with_file(path);
  return runs;
}

int model_complexity(ModelKind kind) {
  switch (kind) {
    case ModelKind::kPoseLandmarkLite: return 0;
    case ModelKind::kPoseLandmarkFull: return 1;
    case ModelKind::kPoseLandmarkHeavy: return 2;
    case ModelKind::kPoseDetection: break;
  }
  return -1;
}

PoseDelta compare_poses(const std::array<Landmark, kPoseLandmarkCount>& landmarks,
                        const std::array<Landmark, kPoseLandmarkCount>& world,
                        const ReferencePose& ref) {
  PoseDelta d;
  for (std::size_t i = 0; i < kPoseLandmarkCount; ++i) {
    const double dx = std::fabs(double{landmarks[i].x} - ref.landmarks[i].x);
    const double dy = std::fabs(double{landmarks[i].y} - ref.landmarks[i].y);
    d.mean_xy += dx + dy;
    d.max_xy = std::max({d.max_xy, dx, dy});
    d.world_mean += std::hypot(double{world[i].x} - ref.world[i].x,
                               double{world[i].y} - ref.world[i].y,
                               double{world[i].z} - ref.world[i].z);
  }
  d.mean_xy /= 2.0 * kPoseLandmarkCount;
  d.world_mean /= kPoseLandmarkCount;
  return d;
}

bool within(const PoseDelta& d, const AccuracyBounds& b) {
  return d.mean_xy <= b.mean_xy && d.max_xy <= b.max_xy && d.world_mean <= b.world_mean;
}

}  // namespace splatrig::pose
