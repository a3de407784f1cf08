// BlazePose geometry without models: anchors, decoding, NMS, letterbox, ROIs, projections.
#include "splatrig/pose/pose_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace splatrig::pose {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

TEST(SsdAnchors, PoseDetectorGridHas2254AnchorsInMediaPipeOrder) {
  const auto a = ssd_anchors();
  ASSERT_EQ(a.size(), 2254u);  // 28²·2 + 14²·2 + 7²·6
  EXPECT_FLOAT_EQ(a[0].x_center, 0.5f / 28);
  EXPECT_FLOAT_EQ(a[0].y_center, 0.5f / 28);
  EXPECT_FLOAT_EQ(a[0].width, 1.0f);  // fixed_anchor_size
  EXPECT_FLOAT_EQ(a[1].x_center, a[0].x_center);  // two anchors per stride-8 cell
  EXPECT_FLOAT_EQ(a[2].x_center, 1.5f / 28);
  EXPECT_FLOAT_EQ(a[1567].x_center, 27.5f / 28);
  EXPECT_FLOAT_EQ(a[1568].x_center, 0.5f / 14);  // first stride-16 anchor
  EXPECT_FLOAT_EQ(a[1960].x_center, 0.5f / 7);   // first stride-32 anchor (3 layers share it)
  EXPECT_FLOAT_EQ(a[1965].x_center, 0.5f / 7);   // 6 anchors per cell
  EXPECT_FLOAT_EQ(a[1966].x_center, 1.5f / 7);
  EXPECT_FLOAT_EQ(a.back().x_center, 6.5f / 7);
  EXPECT_FLOAT_EQ(a.back().y_center, 6.5f / 7);
}

TEST(SsdAnchors, OptionsChangeTheGrid) {
  SsdAnchorOptions o;
  o.strides = {16};
  o.interpolated_scale_aspect_ratio = 0;
  EXPECT_EQ(ssd_anchors(o).size(), 14u * 14u);
  o.fixed_anchor_size = false;
  EXPECT_FLOAT_EQ(ssd_anchors(o)[0].width, (o.min_scale + o.max_scale) / 2);
}

TEST(DecodeDetections, BoxesAndKeypointsAreAnchorRelativeAndScoresSigmoid) {
  const std::vector<Anchor> anchors = {{0.25f, 0.5f, 1, 1}, {0.75f, 0.5f, 1, 1},
                                       {0.5f, 0.5f, 1, 1}};
  std::vector<float> boxes(3 * 12, 0.0f);
  boxes[0] = 22.4f;   // x_center + 0.1
  boxes[2] = 44.8f;   // w 0.2
  boxes[3] = 112.0f;  // h 0.5
  boxes[4] = -22.4f;  // keypoint 0 x − 0.1
  boxes[11] = 224.0f;  // keypoint 3 y + 1
  const std::vector<float> scores = {0.0f, -1.0f, 1e9f};
  const auto d = decode_detections(boxes, scores, anchors);
  ASSERT_EQ(d.size(), 2u);  // sigmoid(−1) < 0.5 dropped
  EXPECT_FLOAT_EQ(d[0].score, 0.5f);
  EXPECT_NEAR(d[0].xmin, 0.35f - 0.1f, 1e-6);
  EXPECT_NEAR(d[0].ymin, 0.25f, 1e-6);
  EXPECT_NEAR(d[0].width, 0.2f, 1e-6);
  EXPECT_NEAR(d[0].height, 0.5f, 1e-6);
  EXPECT_NEAR(d[0].keypoints[0], 0.15f, 1e-6);
  EXPECT_NEAR(d[0].keypoints[7], 1.5f, 1e-6);
  EXPECT_FLOAT_EQ(d[1].score, 1.0f / (1.0f + std::exp(-100.0f)));  // clipped at 100
}

Detection box(float score, float x, float y, float w, float h) {
  Detection d;
  d.score = score;
  d.xmin = x;
  d.ymin = y;
  d.width = w;
  d.height = h;
  d.keypoints.fill(x);
  return d;
}

TEST(WeightedNms, MergesOverlapsByScoreAndKeepsSeparatePeople) {
  EXPECT_NEAR(box_iou(box(1, 0, 0, 1, 1), box(1, 0.1f, 0, 1, 1)), 0.9f / 1.1f, 1e-6);
  EXPECT_EQ(box_iou(box(1, 0, 0, 1, 1), box(1, 2, 2, 1, 1)), 0.0f);
  const auto out = weighted_nms({box(0.7f, 5, 5, 1, 1), box(0.9f, 0, 0, 1, 1),
                                 box(0.8f, 0.1f, 0, 1, 1)});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out[0].score, 0.9f);
  EXPECT_NEAR(out[0].xmin, 0.1f * 0.8f / 1.7f, 1e-6);
  EXPECT_NEAR(out[0].width, 1.0f, 1e-6);
  EXPECT_NEAR(out[0].keypoints[0], 0.1f * 0.8f / 1.7f, 1e-6);
  EXPECT_FLOAT_EQ(out[1].xmin, 5.0f);
  EXPECT_FLOAT_EQ(out[1].score, 0.7f);
}

TEST(WeightedNms, IouAtTheThresholdIsNotMergedAndEmptyBoxesSurvive) {
  // Two unit-height boxes overlapping by 0.6 of width 1: IoU 0.6/1.4 ≈ 0.43 > 0.3 merges;
  // threshold 0.5 keeps both.
  EXPECT_EQ(weighted_nms({box(0.9f, 0, 0, 1, 1), box(0.8f, 0.4f, 0, 1, 1)}, 0.5f).size(), 2u);
  EXPECT_EQ(weighted_nms({box(0.9f, 0, 0, 1, 1), box(0.8f, 0.4f, 0, 1, 1)}, 0.3f).size(), 1u);
  const auto out = weighted_nms({box(0.9f, 0, 0, 0, 0), box(0.8f, 0, 0, 0, 0)});
  EXPECT_EQ(out.size(), 2u);
  EXPECT_TRUE(weighted_nms({}).empty());
}

TEST(Letterbox, SquarePaddingAndItsRemoval) {
  const Letterbox wide = square_letterbox(200, 100);
  EXPECT_FLOAT_EQ(wide.top, 0.25f);
  EXPECT_FLOAT_EQ(wide.bottom, 0.25f);
  EXPECT_FLOAT_EQ(wide.left, 0.0f);
  const Letterbox tall = square_letterbox(100, 400);
  EXPECT_FLOAT_EQ(tall.left, 0.375f);
  const Detection d = remove_letterbox(box(1, 0.5f, 0.25f, 0.5f, 0.5f), wide);
  EXPECT_FLOAT_EQ(d.ymin, 0.0f);
  EXPECT_FLOAT_EQ(d.height, 1.0f);
  EXPECT_FLOAT_EQ(d.xmin, 0.5f);
  EXPECT_FLOAT_EQ(d.keypoints[1], 0.5f / 0.5f - 0.5f);  // y of keypoint 0: (0.5 − 0.25) / 0.5
}

TEST(Roi, AlignmentPointsGiveRotationSizeAndSquare) {
  // Scale point straight above the centre: upright, size twice the distance, ×1.25.
  Roi up = roi_from_alignment_points({0.5f, 0.5f}, {0.5f, 0.3f}, 100, 100);
  EXPECT_NEAR(up.rotation, 0.0f, 1e-6);
  EXPECT_NEAR(up.width, 0.5f, 1e-6);
  EXPECT_NEAR(up.height, 0.5f, 1e-6);
  // To the right: the crop's up points right, a quarter turn.
  Roi right = roi_from_alignment_points({0.5f, 0.5f}, {0.7f, 0.5f}, 100, 100);
  EXPECT_NEAR(right.rotation, kPi / 2, 1e-6);
  // Below: half a turn, wrapped into [−π, π).
  Roi down = roi_from_alignment_points({0.5f, 0.5f}, {0.5f, 0.7f}, 100, 100);
  EXPECT_NEAR(std::fabs(down.rotation), kPi, 1e-6);
  // A 200×100 image: square in pixels, so normalised width is half the height.
  Roi wide = roi_from_alignment_points({0.5f, 0.5f}, {0.5f, 0.3f}, 200, 100, 1.0f);
  EXPECT_NEAR(wide.width * 200, wide.height * 100, 1e-4);
  EXPECT_NEAR(wide.height * 100, 40.0f, 1e-4);
  EXPECT_NEAR(normalize_radians(3 * kPi / 2), -kPi / 2, 1e-6);
  EXPECT_NEAR(normalize_radians(-3 * kPi / 2), kPi / 2, 1e-6);
}

TEST(Roi, CropPointsProjectBackThroughTheRotation) {
  Roi roi{0.5f, 0.5f, 0.4f, 0.4f, kPi / 2};
  // The crop's top centre lies towards the scale point: to the right for a quarter turn.
  auto top = crop_to_image(roi, 0.5f, 0.0f);
  EXPECT_NEAR(top[0], 0.7f, 1e-6);
  EXPECT_NEAR(top[1], 0.5f, 1e-6);
  auto centre = crop_to_image(roi, 0.5f, 0.5f);
  EXPECT_NEAR(centre[0], 0.5f, 1e-6);
  // The pixel affine agrees with the normalised projection for a square ROI.
  const int w = 300, h = 200;
  Roi r = roi_from_alignment_points({0.4f, 0.6f}, {0.55f, 0.35f}, w, h);
  const auto m = crop_to_image_pixels(r, w, h, 256, 256);
  for (float u : {0.0f, 17.5f, 128.0f, 256.0f})
    for (float v : {0.0f, 200.25f, 256.0f}) {
      const auto n = crop_to_image(r, u / 256, v / 256);
      EXPECT_NEAR(m[0] * u + m[1] * v + m[2], n[0] * w, 1e-3);
      EXPECT_NEAR(m[3] * u + m[4] * v + m[5], n[1] * h, 1e-3);
      // Round trip through the inverse affine.
      const float x = m[0] * u + m[1] * v + m[2] - m[2], y = m[3] * u + m[4] * v + m[5] - m[5];
      const float det = m[0] * m[4] - m[1] * m[3];
      EXPECT_NEAR((m[4] * x - m[1] * y) / det, u, 1e-3);
      EXPECT_NEAR((-m[3] * x + m[0] * y) / det, v, 1e-3);
    }
}

}  // namespace
}  // namespace splatrig::pose
