// splatrig/pose/pose_estimator.h — BlazePose: person detector + landmark model, image and video.
//
// MediaPipe Pose's pipeline run on our own Network (network.h):
//   image mode  detect(): the detector on the whole image (letterboxed to 224², range [−1,1]),
//               weighted NMS, the best detection → a rotated square ROI (hip centre, full-body
//               scale point, ×1.25), the landmark model on the 256² crop (range [0,1]), heatmap
//               refinement, projection back to the image.
//   video mode  track(): the same, but the next frame's ROI comes from this frame's (smoothed)
//               auxiliary landmarks; the detector runs again only when the pose flag drops below
//               min_pose_flag. Landmarks are smoothed with MediaPipe's 1€ parameters
//               (one_euro_filter.h), driven by the frame timestamps.
// No person: PoseResult::detected is false and no landmark is invented.
//
//   PoseEstimatorOptions options;
//   options.landmark_model = ModelKind::kPoseLandmarkFull;
//   auto est = PoseEstimator::create(options);   // Result<std::unique_ptr<PoseEstimator>>
//   auto pose = (*est)->detect(image);           // Result<PoseResult>
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "splatrig/core/landmark_ids.h"
#include "splatrig/core/status.h"
#include "splatrig/io/image.h"
#include "splatrig/pose/model_files.h"
#include "splatrig/pose/network.h"
#include "splatrig/pose/one_euro_filter.h"
#include "splatrig/pose/pose_geometry.h"

namespace splatrig::pose {

inline constexpr int kPoseLandmarkCount = landmark::kCount;  // MediaPipe's body landmarks
inline constexpr int kModelLandmarkCount = 39;  // the model's: 33 + 2 auxiliary (ROI) + 4 unused
inline constexpr int kLandmarkInputSize = 256;
inline constexpr int kDetectorInputSize = 224;

struct Landmark {
  float x = 0, y = 0, z = 0;  // image landmarks: x, y normalised, z on x's scale (hip-relative,
                              // negative towards the camera); world: metres, hip-centred
  float visibility = 0, presence = 0;  // sigmoid of the model's logits, [0, 1]
};

struct PoseResult {
  bool detected = false;
  bool ran_detector = false;   // this frame ran the person detector (always in image mode)
  float detection_score = 0;   // the detection's score when ran_detector and detected
  float pose_flag = 0;         // the landmark model's person-present score
  Roi roi;                     // the crop the landmarks were computed on
  std::array<Landmark, kPoseLandmarkCount> landmarks{};  // normalised image coordinates
  std::array<Landmark, kPoseLandmarkCount> world{};      // metres: +x image right, +y down,
                                                         // +z away from the camera
  std::array<Landmark, 2> auxiliary{};  // hip centre and scale point (next frame's ROI)
};

struct PoseEstimatorOptions {
  ModelKind landmark_model = ModelKind::kPoseLandmarkFull;
  std::string model_dir;       // empty: model_dir() default
  NetworkOptions network;      // backend and threads for both models
  float min_detection_score = 0.5f;
  float min_pose_flag = 0.5f;  // below: no person (and, in video mode, re-detect next frame)
  bool refine_with_heatmap = true;
  bool smooth_video = true;    // 1€ smoothing in track()
  // Images larger than this on their long side are box-downscaled before anything else, so
  // sampling stays cheap and bounded (results are normalised, so unaffected in kind).
  int max_image_side = 4096;
};

// The landmark model's raw outputs for one crop.
struct LandmarkTensors {
  std::span<const float> landmarks;  // [39 * 5]: x, y, z (crop pixels), visibility, presence logits
  std::span<const float> world;      // [39 * 3] metres, in the crop's rotated frame
  std::span<const float> heatmap;    // [64, 64, 39] logits, or empty (no refinement)
  float pose_flag = 0;               // already a probability
};

// MediaPipe's landmark post-processing: crop pixels / 256 → (heatmap refinement: kernel 7,
// refined only where the window's peak sigmoid >= 0.5) → projected through `roi` into the image
// (z scaled by roi.width) ; world landmarks rotated by roi.rotation. Fills landmarks, world,
// auxiliary, pose_flag and roi of `out`.
void decode_landmarks(const LandmarkTensors& tensors, const Roi& roi, PoseResult& out);

// The heatmap refinement alone, on landmarks normalised to the crop: xy [39 * 2] in place.
//   heatmap [height, width, channels] logits; channels >= xy.size() / 2.
void refine_from_heatmap(std::span<const float> heatmap, int height, int width, int channels,
                         int kernel_size, float min_confidence, std::span<float> xy);

class PoseEstimator {
 public:
  // Loads pose_detection.tflite and the landmark model from options.model_dir. kUnreadable
  // (with how to fetch them) when a model is missing, kBadFormat when one is corrupt or does not
  // have the shapes described in model_files.h.
  static Result<std::unique_ptr<PoseEstimator>> create(const PoseEstimatorOptions& options);

  // Image mode. image: RGB, validate()d (kUsage otherwise).
  Result<PoseResult> detect(const io::Image& image);
  // Video mode: frames in order, timestamps rising (microseconds).
  Result<PoseResult> track(const io::Image& image, std::int64_t timestamp_us);
  // Forgets the tracked ROI and the smoothing state (a new clip).
  void reset();

  Backend backend() const;
  const PoseEstimatorOptions& options() const { return options_; }

  ~PoseEstimator();
  PoseEstimator(const PoseEstimator&) = delete;
  PoseEstimator& operator=(const PoseEstimator&) = delete;

 private:
  struct Impl;
  explicit PoseEstimator(std::unique_ptr<Impl> impl, const PoseEstimatorOptions& options);
  std::unique_ptr<Impl> impl_;
  PoseEstimatorOptions options_;
};

}  // namespace splatrig::pose
