// MediaPipe-style 1€ smoothing: pass-through rules, smoothing at rest, responsiveness.
#include "splatrig/pose/one_euro_filter.h"

#include <gtest/gtest.h>

#include <cmath>

namespace splatrig::pose {
namespace {

constexpr std::int64_t kFrameUs = 33333;

TEST(OneEuroFilter, FirstSamplesPassThroughAndTimeMustAdvance) {
  OneEuroFilter f;
  EXPECT_EQ(f.apply(0, 1, 5.0f), 5.0f);        // t = 0 only sets the clock
  EXPECT_EQ(f.apply(kFrameUs, 1, 7.0f), 7.0f);  // first filtered sample initialises
  const float next = f.apply(2 * kFrameUs, 1, 9.0f);
  EXPECT_GT(next, 7.0f);
  EXPECT_LT(next, 9.0f);
  EXPECT_EQ(f.apply(2 * kFrameUs, 1, 100.0f), 100.0f);  // same time: unfiltered
  f.reset();
  EXPECT_EQ(f.apply(3 * kFrameUs, 1, 42.0f), 42.0f);
}

TEST(OneEuroFilter, ConstantStaysConstantAndJitterIsDamped) {
  OneEuroFilter f(kPoseLandmarkSmoothing);
  double in_var = 0, out_var = 0;
  for (int i = 1; i <= 200; ++i) {
    const float noise = (i % 2 ? 1.0f : -1.0f) * 0.5f;
    const float out = f.apply(i * kFrameUs, 1.0f / 200, 100.0f + noise);
    if (i > 20) {
      in_var += noise * noise;
      out_var += (out - 100.0) * (out - 100.0);
    }
  }
  EXPECT_LT(out_var, in_var * 0.1);
  OneEuroFilter c;
  for (int i = 1; i < 50; ++i) EXPECT_FLOAT_EQ(c.apply(i * kFrameUs, 1, 3.0f), 3.0f);
}

TEST(OneEuroFilter, FastMotionCutsThroughTheSmoothing) {
  // A step: with beta 0 the output lags far behind; with MediaPipe's beta it catches up fast.
  auto after_step = [](double beta) {
    OneEuroFilter f({0.05, beta, 1.0, 30});
    for (int i = 1; i <= 10; ++i) f.apply(i * kFrameUs, 1.0f / 100, 0.0f);
    float out = 0;
    for (int i = 11; i <= 14; ++i) out = f.apply(i * kFrameUs, 1.0f / 100, 100.0f);
    return out;
  };
  EXPECT_LT(after_step(0), 10.0f);
  EXPECT_GT(after_step(80), 60.0f);
}

TEST(LandmarkSmoother, FiltersEveryCoordinateAndVisibility) {
  LandmarkSmoother s(2, 3, kPoseLandmarkSmoothing);
  std::vector<float> v = {1, 2, 3, 4, 5, 6}, vis = {1.0f, 0.0f};
  s.apply(kFrameUs, 0.01f, v, vis);
  v = {2, 3, 4, 5, 6, 7};
  vis = {0.0f, 1.0f};
  s.apply(2 * kFrameUs, 0.01f, v, vis);
  for (float x : v) EXPECT_TRUE(std::isfinite(x));
  EXPECT_GT(v[0], 1.0f);
  EXPECT_LT(v[0], 2.0f);
  EXPECT_NEAR(vis[0], 0.9f, 1e-6);  // low-pass alpha 0.1
  EXPECT_NEAR(vis[1], 0.1f, 1e-6);
  s.reset();
  v = {9, 9, 9, 9, 9, 9};
  s.apply(3 * kFrameUs, 0.01f, v, vis);
  EXPECT_EQ(v[0], 9.0f);
}

}  // namespace
}  // namespace splatrig::pose
