// MediaPipe-compatible 1€ landmark smoothing.
#include "splatrig/pose/one_euro_filter.h"

#include <cmath>
#include <numbers>

namespace splatrig::pose {

float LowPassFilter::apply(float value, float alpha) {
  const float result = initialized_ ? alpha * value + (1.0f - alpha) * stored_ : value;
  initialized_ = true;
  raw_ = value;
  stored_ = result;
  return result;
}

double OneEuroFilter::alpha(double cutoff) const {
  const double te = 1.0 / frequency_;
  const double tau = 1.0 / (2 * std::numbers::pi * cutoff);
  return 1.0 / (1.0 + tau / te);
}

float OneEuroFilter::apply(std::int64_t timestamp_us, float value_scale, float value) {
  if (last_time_us_ >= timestamp_us) return value;  // not after the last one: pass through
  if (last_time_us_ != 0 && timestamp_us != 0)
    frequency_ = 1e6 / static_cast<double>(timestamp_us - last_time_us_);
  last_time_us_ = timestamp_us;
  const double speed =
      x_.has_last_raw() ? (value - x_.last_raw()) * static_cast<double>(value_scale) * frequency_
                        : 0.0;
  const double smoothed_speed =
      dx_.apply(static_cast<float>(speed), static_cast<float>(alpha(p_.derivate_cutoff)));
  const double cutoff = p_.min_cutoff + p_.beta * std::fabs(smoothed_speed);
  return x_.apply(value, static_cast<float>(alpha(cutoff)));
}

LandmarkSmoother::LandmarkSmoother(std::size_t count, int dims, const OneEuroParams& params)
    : filters_(count * static_cast<std::size_t>(dims), OneEuroFilter(params)),
      visibility_(count) {}

void LandmarkSmoother::apply(std::int64_t timestamp_us, float value_scale,
                             std::span<float> values, std::span<float> visibility) {
  for (std::size_t i = 0; i < visibility.size() && i < visibility_.size(); ++i)
    visibility[i] = visibility_[i].apply(visibility[i], kVisibilitySmoothingAlpha);
  if (value_scale <= 0) return;
  for (std::size_t i = 0; i < values.size() && i < filters_.size(); ++i)
    values[i] = filters_[i].apply(timestamp_us, value_scale, values[i]);
}

void LandmarkSmoother::reset() {
  for (auto& f : filters_) f.reset();
  for (auto& f : visibility_) f.reset();
}

}  // namespace splatrig::pose
