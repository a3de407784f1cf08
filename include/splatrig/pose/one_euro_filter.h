// splatrig/pose/one_euro_filter.h — MediaPipe's landmark smoothing for video mode.
//
// The 1€ filter (Casiez et al. 2012) as MediaPipe's LandmarksSmoothingCalculator runs it:
// timestamps in microseconds; a sample whose timestamp is not after the previous one passes
// through unfiltered (so the very first sample at t = 0 only sets the clock); the sampling
// frequency starts at 30 Hz and then follows the timestamps; the speed is multiplied by
// value_scale (1 / object size in pixels for image landmarks, 1 for world landmarks) before it
// raises the cutoff.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace splatrig::pose {

// First-order exponential smoothing; the first sample passes through.
class LowPassFilter {
 public:
  float apply(float value, float alpha);
  bool has_last_raw() const { return initialized_; }
  float last_raw() const { return raw_; }
  void reset() { initialized_ = false; }

 private:
  bool initialized_ = false;
  float raw_ = 0, stored_ = 0;
};

struct OneEuroParams {
  double min_cutoff = 0.05;     // Hz: smoothing at rest (lower: smoother)
  double beta = 80;             // cutoff increase per unit of scaled speed (higher: less lag)
  double derivate_cutoff = 1;   // Hz: smoothing of the speed estimate
  double frequency = 30;        // Hz: assumed until two timestamps give the real one
};

class OneEuroFilter {
 public:
  explicit OneEuroFilter(const OneEuroParams& params = {})
      : p_(params), frequency_(params.frequency) {}
  float apply(std::int64_t timestamp_us, float value_scale, float value);
  void reset() { *this = OneEuroFilter(p_); }

 private:
  double alpha(double cutoff) const;

  OneEuroParams p_;
  double frequency_;
  std::int64_t last_time_us_ = 0;
  LowPassFilter x_, dx_;
};

// MediaPipe's pose smoothing parameters.
inline constexpr OneEuroParams kPoseLandmarkSmoothing{0.05, 80, 1, 30};
inline constexpr OneEuroParams kPoseAuxiliarySmoothing{0.01, 10, 1, 30};
inline constexpr OneEuroParams kPoseWorldSmoothing{0.1, 40, 1, 30};
inline constexpr float kVisibilitySmoothingAlpha = 0.1f;

// One filter per coordinate of `count` landmarks of `dims` coordinates, plus a low-pass filter
// on their visibility (alpha kVisibilitySmoothingAlpha).
class LandmarkSmoother {
 public:
  LandmarkSmoother(std::size_t count, int dims, const OneEuroParams& params);
  // values [count, dims] filtered in place; visibility [count] (may be empty) too. value_scale:
  // see above (<= 0 leaves the values unfiltered, as MediaPipe does for a tiny object).
  void apply(std::int64_t timestamp_us, float value_scale, std::span<float> values,
             std::span<float> visibility);
  void reset();

 private:
  std::vector<OneEuroFilter> filters_;   // [count * dims]
  std::vector<LowPassFilter> visibility_;  // [count]
};

}  // namespace splatrig::pose
