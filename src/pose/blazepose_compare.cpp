// Reading official MediaPipe pose output and comparing landmarks with it.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "splatrig/pose/pose_compare.h"

namespace splatrig::pose {

namespace {

using nlohmann::json;

Status bad(const std::string& path, const std::string& where, const std::string& what) {
  return format_error(where + ": " + what).with_file(path);
}

Status read_landmarks(const json& j, const std::string& path, const std::string& where,
                      std::array<Landmark, kPoseLandmarkCount>& out) {
  if (!j.is_array() || j.size() != kPoseLandmarkCount)
    return bad(path, where, "expected an array of 33 landmarks");
  for (std::size_t i = 0; i < kPoseLandmarkCount; ++i) {
    const json& p = j[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (!p.is_object()) return bad(path, at, "expected an object");
    auto num = [&](const char* key, float& v, bool required) -> Status {
      const auto it = p.find(key);
      if (it == p.end()) return required ? bad(path, at, std::string("missing \"") + key + "\"") : Status::ok();
      if (!it->is_number()) return bad(path, at + "." + key, "expected a number");
      v = it->get<float>();
      return Status::ok();
    };
    for (auto [key, dst] : {std::pair{"x", &out[i].x}, std::pair{"y", &out[i].y},
                            std::pair{"z", &out[i].z}})
      if (Status s = num(key, *dst, true); !s) return s;
    if (Status s = num("visibility", out[i].visibility, false); !s) return s;
  }
  return Status::ok();
}

}  // namespace

Result<std::vector<ReferenceRun>> read_reference_poses(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return unreadable_error("cannot open the reference pose file").with_file(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const json root = json::parse(ss.str(), nullptr, false);
  if (root.is_discarded()) return bad(path, "$", "not valid JSON");
  if (!root.is_object()) return bad(path, "$", "expected an object");
  std::vector<ReferenceRun> runs;
  auto read_results = [&](const json& results, const std::string& where,
                          ReferenceRun& run) -> Status {
    if (!results.is_array()) return bad(path, where, "expected an array");
    for (std::size_t i = 0; i < results.size(); ++i) {
      const json& r = results[i];
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (!r.is_object()) return bad(path, at, "expected an object");
      ReferencePose pose;
      if (auto it = r.find("image"); it != r.end() && it->is_string()) pose.image = *it;
      if (auto it = r.find("frame"); it != r.end() && it->is_number_integer()) pose.frame = *it;
      const auto det = r.find("detected");
      if (det == r.end() || !det->is_boolean()) return bad(path, at + ".detected", "expected a boolean");
      pose.detected = *det;
      if (pose.detected) {
        if (!r.contains("poseLandmarks") || !r.contains("poseWorldLandmarks"))
          return bad(path, at, "a detected pose needs poseLandmarks and poseWorldLandmarks");
        if (Status s = read_landmarks(r["poseLandmarks"], path, at + ".poseLandmarks", pose.landmarks); !s)
          return s;
        if (Status s = read_landmarks(r["poseWorldLandmarks"], path, at + ".poseWorldLandmarks",
                                      pose.world);
            !s)
          return s;
      }
      run.results.push_back(std::move(pose));
    }
    return Status::ok();
  };
  if (const auto it = root.find("runs"); it != root.end()) {
    if (!it->is_array()) return bad(path, "$.runs", "expected an array");
    for (std::size_t k = 0; k < it->size(); ++k) {
      const json& r = (*it)[k];
      const std::string at = "$.runs[" + std::to_string(k) + "]";
      if (!r.is_object() || !r.contains("modelComplexity") || !r["modelComplexity"].is_number_integer())
        return bad(path, at, "expected an object with an integer modelComplexity");
      ReferenceRun run;
      run.model_complexity = r["modelComplexity"];
      if (!r.contains("results")) return bad(path, at, "missing \"results\"");
      if (Status s = read_results(r["results"], at + ".results", run); !s) return s;
      runs.push_back(std::move(run));
    }
  } else if (const auto fmt = root.find("format");
             fmt != root.end() && fmt->is_string() && fmt->get<std::string>() == "splatrig.landmarks/1") {
    ReferenceRun run;
    if (auto m = root.find("modelComplexity"); m != root.end() && m->is_number_integer())
      run.model_complexity = *m;
    const char* key = root.contains("frames") ? "frames" : "images";
    if (!root.contains(key)) return bad(path, "$", "missing \"images\" or \"frames\"");
    if (Status s = read_results(root[key], std::string("$.") + key, run); !s) return s;
    runs.push_back(std::move(run));
  } else {
    return bad(path, "$", "neither MediaPipe reference output (\"runs\") nor splatrig.landmarks/1");
  }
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
