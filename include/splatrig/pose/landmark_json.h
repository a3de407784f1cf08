// splatrig/pose/landmark_json.h — BlazePose results as JSON, in the field names of MediaPipe's own
// results (what `splatrig detect` writes in splatrig.landmarks/1 and pose_compare.h reads back).
#pragma once

#include <array>

#include <nlohmann/json.hpp>

#include "splatrig/pose/pose_estimator.h"

namespace splatrig::pose {

inline constexpr const char* kLandmarksFormat = "splatrig.landmarks/1";

// [33 x {"x", "y", "z", "visibility"}].
nlohmann::ordered_json landmarks_json(const std::array<Landmark, kPoseLandmarkCount>& landmarks);

// One result: {"detected", "ranDetector", "detectionScore" (when the detector ran and found one),
// "poseFlag", and when detected "roi" {"xCenter", "yCenter", "width", "height", "rotation"},
// "poseLandmarks" (normalised image coordinates), "poseWorldLandmarks" (metres)}.
nlohmann::ordered_json pose_result_json(const PoseResult& result);

}  // namespace splatrig::pose
