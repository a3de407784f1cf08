// splatrig/pose/pose_compare.h — our landmarks against the official MediaPipe output.
//
// Reads the JSON written by ../shared/tools/mediapipe-ref (run.mjs): static
// {"runs": [{"modelComplexity": 0|1|2, "results": [{"image", "detected", "poseLandmarks": [33 ×
// {x, y, z, visibility}], "poseWorldLandmarks": [...]}]}]} and video, where results carry
// "frame" and "timestamp_ms" instead of "image". Also reads our own splatrig.landmarks/1 files.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/pose/pose_estimator.h"

namespace splatrig::pose {

struct ReferencePose {
  std::string image;    // file name as given (static), empty for video
  int frame = -1;       // video frame index, -1 for static
  bool detected = false;
  std::array<Landmark, kPoseLandmarkCount> landmarks{}, world{};
};

struct ReferenceRun {
  int model_complexity = -1;  // 0 lite, 1 full, 2 heavy
  std::vector<ReferencePose> results;
};

// Safe for untrusted input: every field is type-checked; errors (kUnreadable, kBadFormat) name
// the file and the JSON path.
Result<std::vector<ReferenceRun>> read_reference_poses(const std::string& path);

// 0, 1, 2 for the lite, full and heavy landmark models; -1 otherwise.
int model_complexity(ModelKind kind);

struct PoseDelta {
  double mean_xy = 0;     // mean of |Δx| and |Δy| over the 33 landmarks (fraction of image size)
  double max_xy = 0;      // largest of them
  double world_mean = 0;  // mean 3D distance of the world landmarks, metres
};
PoseDelta compare_poses(const std::array<Landmark, kPoseLandmarkCount>& landmarks,
                        const std::array<Landmark, kPoseLandmarkCount>& world,
                        const ReferencePose& reference);

// The accuracy bar: mean ≤ 0.01, max ≤ 0.03 of image size, world mean ≤ 3 cm.
struct AccuracyBounds {
  double mean_xy = 0.01, max_xy = 0.03, world_mean = 0.03;
};
bool within(const PoseDelta& d, const AccuracyBounds& bounds = {});

}  // namespace splatrig::pose
