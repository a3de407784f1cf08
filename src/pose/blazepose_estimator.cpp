// BlazePose pipeline: model loading, detection → ROI → landmarks, tracking and smoothing.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "splatrig/pose/pose_estimator.h"
#include "splatrig/pose/roi_crop.h"
#include "splatrig/pose/tflite_model.h"

namespace splatrig::pose {

namespace {

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

std::int64_t element_count(std::span<const int> shape) {
  std::int64_t n = 1;
  for (int d : shape) n *= d;
  return n;
}

// The output whose element count is `count`, or -1.
int output_with_count(const Network& net, std::int64_t count) {
  for (std::size_t i = 0; i < net.output_count(); ++i)
    if (element_count(net.output_shape(i)) == count) return static_cast<int>(i);
  return -1;
}

// Whether the output is a sigmoid already (LOGISTIC, possibly followed by RESHAPEs), so that
// its value is a probability; the pose flag of MediaPipe's models is (ends LOGISTIC, RESHAPE).
bool produced_by_logistic(const Network& net, int output) {
  const TfliteModel& m = net.model();
  int tensor = m.outputs[static_cast<std::size_t>(output)];
  for (std::size_t hops = 0; hops <= m.operators.size(); ++hops) {
    const Operator* producer = nullptr;
    for (const Operator& op : m.operators)
      if (op.output == tensor) producer = &op;
    if (!producer) return false;
    if (producer->kind == OpKind::kLogistic) return true;
    if (producer->kind != OpKind::kReshape || producer->inputs.empty()) return false;
    tensor = producer->inputs[0];
  }
  return false;
}

Result<std::unique_ptr<Network>> open_network(ModelKind kind, const PoseEstimatorOptions& o) {
  auto path = model_path(kind, o.model_dir);
  if (!path) return path.status();
  auto model = load_tflite_model(*path);
  if (!model) {
    Status s = model.status();
    return Status(s.code(), s.message() + " (re-fetch it with scripts/fetch_models.sh)")
        .with_file(s.file());
  }
  return create_network(std::make_shared<const TfliteModel>(std::move(*model)), o.network);
}

Status shape_error(const Network& net, const std::string& what) {
  return format_error("not the MediaPipe pose model expected: " + what).with_file(net.model().path);
}

}  // namespace

struct PoseEstimator::Impl {
  std::unique_ptr<Network> detector, landmarker;
  std::vector<Anchor> anchors;
  int det_boxes = -1, det_scores = -1;
  int lm_landmarks = -1, lm_flag = -1, lm_heatmap = -1, lm_world = -1;
  bool flag_is_probability = true;

  // Video mode state.
  std::optional<Roi> tracked_roi;
  LandmarkSmoother screen{kPoseLandmarkCount, 3, kPoseLandmarkSmoothing};
  LandmarkSmoother aux{2, 3, kPoseAuxiliarySmoothing};
  LandmarkSmoother world{kPoseLandmarkCount, 3, kPoseWorldSmoothing};

  void reset_tracking() {
    tracked_roi.reset();
    screen.reset();
    aux.reset();
    world.reset();
  }

  // The best detection in image coordinates, or nullopt.
  Result<std::optional<Detection>> run_detector(const io::Image& image, float min_score) {
    const CropOptions crop{kDetectorInputSize, kDetectorInputSize, -1.0f, 1.0f, BorderMode::kZero};
    if (Status s = crop_to_tensor(image, full_image_square_roi(image.width, image.height), crop,
                                  detector->input(0));
        !s)
      return s;
    if (Status s = detector->invoke(); !s) return s;
    DetectionDecodeOptions decode;
    decode.min_score = min_score;
    auto detections = decode_detections(detector->output(static_cast<std::size_t>(det_boxes)),
                                        detector->output(static_cast<std::size_t>(det_scores)),
                                        anchors, decode);
    if (detections.empty()) return std::optional<Detection>{};
    const auto merged = weighted_nms(std::move(detections), 0.3f);
    return std::optional<Detection>{
        remove_letterbox(merged.front(), square_letterbox(image.width, image.height))};
  }

  Status run_landmarks(const io::Image& image, const Roi& roi, bool refine, PoseResult& out) {
    // Replicated edges, as MediaPipe's default border mode (the ROI often leaves the image).
    const CropOptions crop{kLandmarkInputSize, kLandmarkInputSize, 0.0f, 1.0f,
                           BorderMode::kReplicate};
    if (Status s = crop_to_tensor(image, roi, crop, landmarker->input(0)); !s) return s;
    if (Status s = landmarker->invoke(); !s) return s;
    LandmarkTensors t;
    t.landmarks = landmarker->output(static_cast<std::size_t>(lm_landmarks));
    t.world = landmarker->output(static_cast<std::size_t>(lm_world));
    if (refine && lm_heatmap >= 0)
      t.heatmap = landmarker->output(static_cast<std::size_t>(lm_heatmap));
    const float flag = landmarker->output(static_cast<std::size_t>(lm_flag))[0];
    t.pose_flag = flag_is_probability ? flag : sigmoid(flag);
    decode_landmarks(t, roi, out);
    return Status::ok();
  }
};

void refine_from_heatmap(std::span<const float> heatmap, int height, int width, int channels,
                         int kernel_size, float min_confidence, std::span<float> xy) {
  const int offset = (kernel_size - 1) / 2;
  const int n = static_cast<int>(xy.size() / 2);
  for (int i = 0; i < n && i < channels; ++i) {
    float& x = xy[static_cast<std::size_t>(2 * i)];
    float& y = xy[static_cast<std::size_t>(2 * i + 1)];
    const float fx = x * static_cast<float>(width), fy = y * static_cast<float>(height);
    if (!(fx >= 0 && fx < static_cast<float>(width) && fy >= 0 && fy < static_cast<float>(height)))
      continue;  // outside the heatmap (or NaN): left as is
    const int col = static_cast<int>(fx), row = static_cast<int>(fy);
    float sum = 0, wcol = 0, wrow = 0, peak = 0;
    for (int r = std::max(0, row - offset); r < std::min(height, row + offset + 1); ++r)
      for (int c = std::max(0, col - offset); c < std::min(width, col + offset + 1); ++c) {
        const float conf = sigmoid(
            heatmap[(static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
                     static_cast<std::size_t>(c)) *
                        static_cast<std::size_t>(channels) +
                    static_cast<std::size_t>(i)]);
        sum += conf;
        peak = std::max(peak, conf);
        wcol += static_cast<float>(c) * conf;
        wrow += static_cast<float>(r) * conf;
      }
    if (peak >= min_confidence && sum > 0) {
      x = wcol / static_cast<float>(width) / sum;
      y = wrow / static_cast<float>(height) / sum;
    }
  }
}

void decode_landmarks(const LandmarkTensors& t, const Roi& roi, PoseResult& out) {
  constexpr float kSize = kLandmarkInputSize;
  std::array<float, 2 * kModelLandmarkCount> xy{};
  for (std::size_t i = 0; i < kModelLandmarkCount; ++i) {
    xy[2 * i] = t.landmarks[i * 5] / kSize;
    xy[2 * i + 1] = t.landmarks[i * 5 + 1] / kSize;
  }
  constexpr int kHeatmapSide = 64;
  if (t.heatmap.size() ==
      static_cast<std::size_t>(kHeatmapSide) * kHeatmapSide * kModelLandmarkCount)
    refine_from_heatmap(t.heatmap, kHeatmapSide, kHeatmapSide, kModelLandmarkCount, 7, 0.5f, xy);
  auto image_landmark = [&](std::size_t i) {
    Landmark lm;
    const auto p = crop_to_image(roi, xy[2 * i], xy[2 * i + 1]);
    lm.x = p[0];
    lm.y = p[1];
    lm.z = t.landmarks[i * 5 + 2] / kSize * roi.width;
    lm.visibility = sigmoid(t.landmarks[i * 5 + 3]);
    lm.presence = sigmoid(t.landmarks[i * 5 + 4]);
    return lm;
  };
  const float c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  for (std::size_t i = 0; i < kPoseLandmarkCount; ++i) {
    out.landmarks[i] = image_landmark(i);
    Landmark w;
    const float x = t.world[i * 3], y = t.world[i * 3 + 1];
    w.x = c * x - s * y;
    w.y = s * x + c * y;
    w.z = t.world[i * 3 + 2];
    w.visibility = out.landmarks[i].visibility;
    w.presence = out.landmarks[i].presence;
    out.world[i] = w;
  }
  for (std::size_t k = 0; k < 2; ++k) out.auxiliary[k] = image_landmark(kPoseLandmarkCount + k);
  out.pose_flag = t.pose_flag;
  out.roi = roi;
}

PoseEstimator::PoseEstimator(std::unique_ptr<Impl> impl, const PoseEstimatorOptions& options)
    : impl_(std::move(impl)), options_(options) {}
PoseEstimator::~PoseEstimator() = default;

Backend PoseEstimator::backend() const { return impl_->landmarker->backend(); }

Result<std::unique_ptr<PoseEstimator>> PoseEstimator::create(const PoseEstimatorOptions& o) {
  if (o.landmark_model == ModelKind::kPoseDetection)
    return usage_error("PoseEstimator: landmark_model must be a landmark model");
  auto impl = std::make_unique<Impl>();
  auto det = open_network(ModelKind::kPoseDetection, o);
  if (!det) return det.status();
  impl->detector = std::move(*det);
  auto lm = open_network(o.landmark_model, o);
  if (!lm) return lm.status();
  impl->landmarker = std::move(*lm);

  const Network& d = *impl->detector;
  impl->anchors = ssd_anchors();
  const auto n = static_cast<std::int64_t>(impl->anchors.size());
  if (d.input_count() != 1 || element_count(d.input_shape(0)) !=
                                  std::int64_t{kDetectorInputSize} * kDetectorInputSize * 3)
    return shape_error(d, "the detector input must be [1,224,224,3]");
  impl->det_boxes = output_with_count(d, n * 12);
  impl->det_scores = output_with_count(d, n);
  if (impl->det_boxes < 0 || impl->det_scores < 0)
    return shape_error(d, "the detector outputs must be [1,2254,12] and [1,2254,1]");

  const Network& l = *impl->landmarker;
  if (l.input_count() != 1 || element_count(l.input_shape(0)) !=
                                  std::int64_t{kLandmarkInputSize} * kLandmarkInputSize * 3)
    return shape_error(l, "the landmark model input must be [1,256,256,3]");
  impl->lm_landmarks = output_with_count(l, kModelLandmarkCount * 5);
  impl->lm_world = output_with_count(l, kModelLandmarkCount * 3);
  impl->lm_flag = output_with_count(l, 1);
  impl->lm_heatmap = output_with_count(l, 64 * 64 * kModelLandmarkCount);
  if (impl->lm_landmarks < 0 || impl->lm_world < 0 || impl->lm_flag < 0)
    return shape_error(l, "the landmark model outputs must include [1,195], [1,117] and [1,1]");
  impl->flag_is_probability = produced_by_logistic(l, impl->lm_flag);
  return std::unique_ptr<PoseEstimator>(new PoseEstimator(std::move(impl), o));
}

namespace {

Status check_frame(const io::Image& image) {
  if (Status s = image.validate(); !s) return s;
  if (image.channels != 3) return usage_error("pose estimation needs an RGB image");
  return Status::ok();
}

}  // namespace

Result<PoseResult> PoseEstimator::detect(const io::Image& input) {
  if (Status s = check_frame(input); !s) return s;
  const bool big = std::max(input.width, input.height) > options_.max_image_side;
  const io::Image reduced = big ? downscale_to_fit(input, options_.max_image_side) : io::Image{};
  const io::Image& image = big ? reduced : input;
  PoseResult out;
  out.ran_detector = true;
  auto det = impl_->run_detector(image, options_.min_detection_score);
  if (!det) return det.status();
  if (!*det) return out;
  const Detection& best = **det;
  out.detection_score = best.score;
  const Roi roi = roi_from_alignment_points({best.keypoints[0], best.keypoints[1]},
                                            {best.keypoints[2], best.keypoints[3]}, image.width,
                                            image.height);
  if (Status s = impl_->run_landmarks(image, roi, options_.refine_with_heatmap, out); !s) return s;
  out.detected = out.pose_flag >= options_.min_pose_flag;
  if (!out.detected) {
    out.landmarks = {};
    out.world = {};
    out.auxiliary = {};
  }
  return out;
}

Result<PoseResult> PoseEstimator::track(const io::Image& input, std::int64_t timestamp_us) {
  if (Status s = check_frame(input); !s) return s;
  const bool big = std::max(input.width, input.height) > options_.max_image_side;
  const io::Image reduced = big ? downscale_to_fit(input, options_.max_image_side) : io::Image{};
  const io::Image& image = big ? reduced : input;
  Impl& m = *impl_;
  PoseResult out;
  Roi roi;
  if (m.tracked_roi) {
    roi = *m.tracked_roi;
  } else {
    out.ran_detector = true;
    auto det = m.run_detector(image, options_.min_detection_score);
    if (!det) return det.status();
    if (!*det) {
      m.reset_tracking();
      return out;
    }
    const Detection& best = **det;
    out.detection_score = best.score;
    roi = roi_from_alignment_points({best.keypoints[0], best.keypoints[1]},
                                    {best.keypoints[2], best.keypoints[3]}, image.width,
                                    image.height);
  }
  if (Status s = m.run_landmarks(image, roi, options_.refine_with_heatmap, out); !s) return s;
  if (out.pose_flag < options_.min_pose_flag) {
    // Lost: nothing this frame, the detector again on the next.
    const float flag = out.pose_flag;
    out = PoseResult{};
    out.ran_detector = !m.tracked_roi.has_value();
    out.pose_flag = flag;
    out.roi = roi;
    m.reset_tracking();
    return out;
  }
  out.detected = true;
  const float w = static_cast<float>(image.width), h = static_cast<float>(image.height);
  if (options_.smooth_video) {
    // Object size (pixels) from the unsmoothed auxiliary points scales the speed.
    const Roi object = alignment_rect({out.auxiliary[0].x, out.auxiliary[0].y},
                                      {out.auxiliary[1].x, out.auxiliary[1].y}, image.width,
                                      image.height);
    const float object_scale = (object.width * w + object.height * h) / 2;
    const float value_scale = object_scale > 1e-6f ? 1.0f / object_scale : 0.0f;
    auto smooth = [&](LandmarkSmoother& f, auto& lms, bool pixels, float scale) {
      std::vector<float> v(lms.size() * 3), vis(lms.size());
      const float sx = pixels ? w : 1, sy = pixels ? h : 1;
      for (std::size_t i = 0; i < lms.size(); ++i) {
        v[3 * i] = lms[i].x * sx;
        v[3 * i + 1] = lms[i].y * sy;
        v[3 * i + 2] = lms[i].z * sx;
        vis[i] = lms[i].visibility;
      }
      f.apply(timestamp_us, scale, v, vis);
      for (std::size_t i = 0; i < lms.size(); ++i) {
        lms[i].x = v[3 * i] / sx;
        lms[i].y = v[3 * i + 1] / sy;
        lms[i].z = v[3 * i + 2] / sx;
        lms[i].visibility = vis[i];
      }
    };
    smooth(m.screen, out.landmarks, true, value_scale);
    smooth(m.aux, out.auxiliary, true, value_scale);
    smooth(m.world, out.world, false, 1.0f);
  }
  m.tracked_roi = roi_from_alignment_points({out.auxiliary[0].x, out.auxiliary[0].y},
                                            {out.auxiliary[1].x, out.auxiliary[1].y},
                                            image.width, image.height);
  return out;
}

void PoseEstimator::reset() { impl_->reset_tracking(); }

}  // namespace splatrig::pose
