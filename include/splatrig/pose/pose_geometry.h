// splatrig/pose/pose_geometry.h — the BlazePose pipeline's geometry, without any model.
//
// MediaPipe Pose's published graph parameters (pose_detection, pose_detection_to_roi,
// pose_landmark_by_roi, pose_landmarks_to_roi), written as plain functions so each can be tested
// by hand: SSD anchors, decoding of the detector's raw boxes, weighted non-max suppression,
// letterbox removal, detection/landmarks → rotated square region of interest, and projection of
// crop landmarks back to the image.
//
// Coordinates: "normalised" means x in [0,1] of the image width, y in [0,1] of its height, from
// the top-left, y down. Rotations are radians, MediaPipe's NormalizedRect convention: a point
// (x, y) of the crop, centred, maps to (cos·x − sin·y, sin·x + cos·y) in the image, so with y
// down a positive rotation turns the crop clockwise on screen (π/2: the crop's up is the
// image's right).
#pragma once

#include <array>
#include <span>
#include <vector>

namespace splatrig::pose {

// One SSD anchor, normalised to the detector input.
struct Anchor {
  float x_center = 0, y_center = 0, width = 1, height = 1;
};

struct SsdAnchorOptions {
  int input_width = 224, input_height = 224;
  float min_scale = 0.1484375f, max_scale = 0.75f;
  float anchor_offset_x = 0.5f, anchor_offset_y = 0.5f;
  std::vector<int> strides = {8, 16, 32, 32, 32};  // one per layer
  std::vector<float> aspect_ratios = {1.0f};
  float interpolated_scale_aspect_ratio = 1.0f;  // > 0: one more anchor per cell
  bool fixed_anchor_size = true;                 // width = height = 1
};

// MediaPipe's SsdAnchorsCalculator: layers with the same stride share one grid; per grid cell
// (rows outer, columns, then anchors) one anchor per aspect ratio and layer, plus the
// interpolated one. The pose detector's options give 2254 anchors.
std::vector<Anchor> ssd_anchors(const SsdAnchorOptions& options = {});

// A person detection, normalised to the image it was decoded for.
struct Detection {
  float score = 0;                      // sigmoid of the clipped logit, [0, 1]
  float xmin = 0, ymin = 0, width = 0, height = 0;
  std::array<float, 8> keypoints{};     // 4 × (x, y): hip centre, full-body scale point,
                                        // shoulder centre, upper-body scale point
};

struct DetectionDecodeOptions {
  float scale = 224;                 // x/y/w/h scale: the input size in pixels
  float score_clipping = 100;        // logits clipped to ±this before the sigmoid
  float min_score = 0.5f;            // detections below are dropped
};

// MediaPipe's TensorsToDetectionsCalculator for the pose detector (num_coords 12, box first as
// x_center, y_center, w, h, then 4 keypoints; reverse_output_order).
//   raw_boxes  [anchors.size(), 12]   raw_scores [anchors.size()] logits
std::vector<Detection> decode_detections(std::span<const float> raw_boxes,
                                         std::span<const float> raw_scores,
                                         std::span<const Anchor> anchors,
                                         const DetectionDecodeOptions& options = {});

// Intersection over union of two boxes; 0 when they do not overlap.
float box_iou(const Detection& a, const Detection& b);

// MediaPipe's weighted non-max suppression: repeatedly takes the best remaining detection and
// every remaining one overlapping it by IoU > min_iou, and outputs their score-weighted mean box
// and keypoints with the best one's score. Output best first.
std::vector<Detection> weighted_nms(std::vector<Detection> detections, float min_iou = 0.3f);

// Fractions of the square model input that are padding when an image is letterboxed into it.
struct Letterbox {
  float left = 0, top = 0, right = 0, bottom = 0;
};
// The padding that fits an image of width × height into a square input, centred.
Letterbox square_letterbox(int width, int height);
// From the letterboxed input's coordinates back to the image's.
Detection remove_letterbox(const Detection& d, const Letterbox& pad);

// A rotated rectangle, normalised (MediaPipe's NormalizedRect).
struct Roi {
  float x_center = 0, y_center = 0;
  float width = 0, height = 0;  // normalised to the image's width / height
  float rotation = 0;           // radians, in (−π, π]
};

// Wraps an angle into [−π, π).
float normalize_radians(float angle);

// MediaPipe's AlignmentPointsRectsCalculator + RectTransformationCalculator as the pose graphs
// configure them: centre at `center`, size twice the distance to `scale_point` (pixels), rotated
// so that centre → scale_point points up (target angle 90°), made square on the long side and
// scaled by `scale` (1.25). Points normalised; image_width/height in pixels (>= 1).
Roi roi_from_alignment_points(std::array<float, 2> center, std::array<float, 2> scale_point,
                              int image_width, int image_height, float scale = 1.25f);
// The same without the square / scale step (the object-scale ROI used by landmark smoothing).
Roi alignment_rect(std::array<float, 2> center, std::array<float, 2> scale_point,
                   int image_width, int image_height);

// A point of the crop (normalised to the crop: [0,1]², y down) → normalised image coordinates.
std::array<float, 2> crop_to_image(const Roi& roi, float x, float y);

// 2×3 affine map from crop pixel coordinates (continuous, pixel centres at +0.5) of a
// crop_width × crop_height crop of `roi` to image pixel coordinates (same convention):
// image = [m0 m1 m2; m3 m4 m5] · (u, v, 1).
std::array<float, 6> crop_to_image_pixels(const Roi& roi, int image_width, int image_height,
                                          int crop_width, int crop_height);

}  // namespace splatrig::pose
