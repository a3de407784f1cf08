// The LBS block kernel's own exp and log (lbs_block.h, private to the rig module): accurate to a
// few float ulps against double libm over the range of 3DGS log scales and far beyond, exact at
// the points that matter, and +inf / NaN passed through.
#include "../../src/rig/lbs_block.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace splatrig::rig::detail {
namespace {

// |got - want| in units of the float spacing at want.
double ulps(float got, double want) {
  const double spacing =
      std::nextafter(static_cast<float>(want), std::numeric_limits<float>::infinity()) -
      static_cast<float>(want);
  return std::abs(static_cast<double>(got) - want) / spacing;
}

TEST(LbsBlock, ExpIsWithinTwoUlpsOverItsRange) {
  double worst = 0;
  for (int i = 0; i <= 1'000'000; ++i) {
    const float x = -87.0f + 175.0f * static_cast<float>(i) / 1e6f;
    worst = std::max(worst, ulps(exp_lanes(x), std::exp(static_cast<double>(x))));
  }
  std::printf("[ info ] exp_lanes: worst %.2f ulp\n", worst);
  EXPECT_LT(worst, 2.0);
  EXPECT_EQ(exp_lanes(0.0f), 1.0f);
  EXPECT_EQ(exp_lanes(-200.0f), exp_lanes(-87.0f));  // clamped, still a normal float
  EXPECT_GT(exp_lanes(-200.0f), 0.0f);
  EXPECT_TRUE(std::isfinite(exp_lanes(200.0f)));
  EXPECT_TRUE(std::isnan(exp_lanes(std::numeric_limits<float>::quiet_NaN())));
}

TEST(LbsBlock, LogIsWithinTwoUlpsOverItsRange) {
  double worst = 0;
  // Every octave from FLT_MIN to FLT_MAX, and densely around 1 (where log is small).
  for (float y = std::numeric_limits<float>::min(); y < 1e38f; y *= 1.0001f)
    worst = std::max(worst, ulps(log_lanes(y), std::log(static_cast<double>(y))));
  for (int i = -100000; i <= 100000; ++i) {
    const float y = 1.0f + static_cast<float>(i) * 1e-6f;
    if (y == 1.0f) continue;
    worst = std::max(worst, ulps(log_lanes(y), std::log(static_cast<double>(y))));
  }
  std::printf("[ info ] log_lanes: worst %.2f ulp\n", worst);
  EXPECT_LT(worst, 2.0);
  EXPECT_EQ(log_lanes(1.0f), 0.0f);
  EXPECT_EQ(log_lanes(std::numeric_limits<float>::infinity()),
            std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(log_lanes(std::numeric_limits<float>::quiet_NaN())));
}

TEST(LbsBlock, LogUndoesExp) {
  double worst = 0;
  for (int i = 0; i <= 100000; ++i) {
    const float x = -40.0f + 50.0f * static_cast<float>(i) / 1e5f;
    worst = std::max(worst, double{std::abs(log_lanes(exp_lanes(x)) - x)});
  }
  EXPECT_LT(worst, 1e-5);
}

}  // namespace
}  // namespace splatrig::rig::detail
