// BlazePose geometry: anchors, detection decoding, weighted NMS, ROIs, projections.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "splatrig/pose/pose_geometry.h"

namespace splatrig::pose {

namespace {

float anchor_scale(float min_scale, float max_scale, int index, int count) {
  if (count == 1) return (min_scale + max_scale) * 0.5f;
  return min_scale + (max_scale - min_scale) * static_cast<float>(index) /
                         static_cast<float>(count - 1);
}

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

}  // namespace

std::vector<Anchor> ssd_anchors(const SsdAnchorOptions& o) {
  std::vector<Anchor> anchors;
  const int layers = static_cast<int>(o.strides.size());
  int layer = 0;
  while (layer < layers) {
    std::vector<float> widths, heights;
    int last = layer;
    while (last < layers && o.strides[static_cast<std::size_t>(last)] ==
                                o.strides[static_cast<std::size_t>(layer)]) {
      const float scale = anchor_scale(o.min_scale, o.max_scale, last, layers);
      for (float ratio : o.aspect_ratios) {
        widths.push_back(scale * std::sqrt(ratio));
        heights.push_back(scale / std::sqrt(ratio));
      }
      if (o.interpolated_scale_aspect_ratio > 0) {
        const float next =
            last == layers - 1 ? 1.0f : anchor_scale(o.min_scale, o.max_scale, last + 1, layers);
        const float s = std::sqrt(scale * next);
        const float r = std::sqrt(o.interpolated_scale_aspect_ratio);
        widths.push_back(s * r);
        heights.push_back(s / r);
      }
      ++last;
    }
    const int stride = o.strides[static_cast<std::size_t>(layer)];
    const int rows = (o.input_height + stride - 1) / stride;
    const int cols = (o.input_width + stride - 1) / stride;
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x)
        for (std::size_t k = 0; k < widths.size(); ++k) {
          Anchor a;
          a.x_center = (static_cast<float>(x) + o.anchor_offset_x) / static_cast<float>(cols);
          a.y_center = (static_cast<float>(y) + o.anchor_offset_y) / static_cast<float>(rows);
          if (!o.fixed_anchor_size) {
            a.width = widths[k];
            a.height = heights[k];
          }
          anchors.push_back(a);
        }
    layer = last;
  }
  return anchors;
}

std::vector<Detection> decode_detections(std::span<const float> raw_boxes,
                                         std::span<const float> raw_scores,
                                         std::span<const Anchor> anchors,
                                         const DetectionDecodeOptions& o) {
  constexpr std::size_t kCoords = 12;
  std::vector<Detection> out;
  const std::size_t n = std::min({anchors.size(), raw_scores.size(), raw_boxes.size() / kCoords});
  for (std::size_t i = 0; i < n; ++i) {
    const float logit = std::clamp(raw_scores[i], -o.score_clipping, o.score_clipping);
    const float score = sigmoid(logit);
    if (score < o.min_score) continue;
    const float* r = raw_boxes.data() + i * kCoords;
    const Anchor& a = anchors[i];
    const float xc = r[0] / o.scale * a.width + a.x_center;
    const float yc = r[1] / o.scale * a.height + a.y_center;
    const float w = r[2] / o.scale * a.width;
    const float h = r[3] / o.scale * a.height;
    Detection d;
    d.score = score;
    d.xmin = xc - w / 2;
    d.ymin = yc - h / 2;
    d.width = w;
    d.height = h;
    for (std::size_t k = 0; k < 4; ++k) {
      d.keypoints[2 * k] = r[4 + 2 * k] / o.scale * a.width + a.x_center;
      d.keypoints[2 * k + 1] = r[5 + 2 * k] / o.scale * a.height + a.y_center;
    }
    out.push_back(d);
  }
  return out;
}

float box_iou(const Detection& a, const Detection& b) {
  const float x0 = std::max(a.xmin, b.xmin), y0 = std::max(a.ymin, b.ymin);
  const float x1 = std::min(a.xmin + a.width, b.xmin + b.width);
  const float y1 = std::min(a.ymin + a.height, b.ymin + b.height);
  if (x1 <= x0 || y1 <= y0) return 0;
  const float inter = (x1 - x0) * (y1 - y0);
  const float uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0 ? inter / uni : 0;
}

std::vector<Detection> weighted_nms(std::vector<Detection> detections, float min_iou) {
  // Stable: equal scores keep their decoding order, so the result is deterministic.
  std::stable_sort(detections.begin(), detections.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> out;
  std::vector<Detection> remaining = std::move(detections), rest;
  while (!remaining.empty()) {
    const Detection best = remaining.front();
    rest.clear();
    float total = 0, xmin = 0, ymin = 0, xmax = 0, ymax = 0;
    std::array<float, 8> kp{};
    for (const Detection& d : remaining) {
      if (box_iou(d, best) > min_iou) {
        total += d.score;
        xmin += d.xmin * d.score;
        ymin += d.ymin * d.score;
        xmax += (d.xmin + d.width) * d.score;
        ymax += (d.ymin + d.height) * d.score;
        for (std::size_t k = 0; k < kp.size(); ++k) kp[k] += d.keypoints[k] * d.score;
      } else {
        rest.push_back(d);
      }
    }
    Detection merged = best;
    if (total > 0) {
      merged.xmin = xmin / total;
      merged.ymin = ymin / total;
      merged.width = xmax / total - merged.xmin;
      merged.height = ymax / total - merged.ymin;
      for (std::size_t k = 0; k < kp.size(); ++k) merged.keypoints[k] = kp[k] / total;
    } else {
      // A degenerate (zero-area) best box overlaps nothing, not even itself: it went to `rest`
      // first; keep it alone.
      rest.erase(rest.begin());
    }
    out.push_back(merged);
    remaining.swap(rest);
  }
  return out;
}

Letterbox square_letterbox(int width, int height) {
  Letterbox pad;
  if (width <= 0 || height <= 0) return pad;
  if (width > height) {
    const float p = (1.0f - static_cast<float>(height) / static_cast<float>(width)) / 2;
    pad.top = pad.bottom = p;
  } else if (height > width) {
    const float p = (1.0f - static_cast<float>(width) / static_cast<float>(height)) / 2;
    pad.left = pad.right = p;
  }
  return pad;
}

Detection remove_letterbox(const Detection& d, const Letterbox& pad) {
  const float sx = 1.0f - pad.left - pad.right, sy = 1.0f - pad.top - pad.bottom;
  Detection out = d;
  out.xmin = (d.xmin - pad.left) / sx;
  out.ymin = (d.ymin - pad.top) / sy;
  out.width = d.width / sx;
  out.height = d.height / sy;
  for (std::size_t k = 0; k < 4; ++k) {
    out.keypoints[2 * k] = (d.keypoints[2 * k] - pad.left) / sx;
    out.keypoints[2 * k + 1] = (d.keypoints[2 * k + 1] - pad.top) / sy;
  }
  return out;
}

float normalize_radians(float angle) {
  constexpr float kPi = std::numbers::pi_v<float>;
  return angle - 2 * kPi * std::floor((angle + kPi) / (2 * kPi));
}

Roi alignment_rect(std::array<float, 2> center, std::array<float, 2> scale_point,
                   int image_width, int image_height) {
  const float w = static_cast<float>(image_width), h = static_cast<float>(image_height);
  const float x0 = center[0] * w, y0 = center[1] * h;
  const float x1 = scale_point[0] * w, y1 = scale_point[1] * h;
  const float size = 2 * std::hypot(x1 - x0, y1 - y0);
  Roi roi;
  roi.x_center = center[0];
  roi.y_center = center[1];
  roi.width = size / w;
  roi.height = size / h;
  constexpr float kTarget = std::numbers::pi_v<float> / 2;
  roi.rotation = normalize_radians(kTarget - std::atan2(-(y1 - y0), x1 - x0));
  return roi;
}

Roi roi_from_alignment_points(std::array<float, 2> center, std::array<float, 2> scale_point,
                              int image_width, int image_height, float scale) {
  Roi roi = alignment_rect(center, scale_point, image_width, image_height);
  const float w = static_cast<float>(image_width), h = static_cast<float>(image_height);
  const float long_side = std::max(roi.width * w, roi.height * h);
  roi.width = long_side / w * scale;
  roi.height = long_side / h * scale;
  return roi;
}

std::array<float, 2> crop_to_image(const Roi& roi, float x, float y) {
  const float c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  const float dx = x - 0.5f, dy = y - 0.5f;
  return {(c * dx - s * dy) * roi.width + roi.x_center,
          (s * dx + c * dy) * roi.height + roi.y_center};
}

std::array<float, 6> crop_to_image_pixels(const Roi& roi, int image_width, int image_height,
                                          int crop_width, int crop_height) {
  const float w = static_cast<float>(image_width), h = static_cast<float>(image_height);
  const float rw = roi.width * w, rh = roi.height * h;  // ROI size in image pixels
  const float c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  // crop (u, v) → ROI-centred pixels (p, q) = ((u/cw − ½)·rw, (v/ch − ½)·rh) → rotated + centre.
  const float a = rw / static_cast<float>(crop_width), b = rh / static_cast<float>(crop_height);
  const float cx = roi.x_center * w, cy = roi.y_center * h;
  return {c * a, -s * b, cx - (c * rw - s * rh) / 2,
          s * a, c * b,  cy - (s * rw + c * rh) / 2};
}

}  // namespace splatrig::pose
