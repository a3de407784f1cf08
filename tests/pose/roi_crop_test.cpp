// ROI crop into the model tensor: identity, rotation, borders, value range; downscaling.
#include "splatrig/pose/roi_crop.h"

#include <gtest/gtest.h>

#include <numbers>

namespace splatrig::pose {
namespace {

io::Image gradient(int w, int h) {
  io::Image im{w, h, 3, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = im.row(y) + x * 3;
      p[0] = static_cast<std::uint8_t>(x * 255 / (w - 1));
      p[1] = static_cast<std::uint8_t>(y * 255 / (h - 1));
      p[2] = static_cast<std::uint8_t>((x * 7 + y * 13) % 256);
    }
  return im;
}

TEST(RoiCrop, WholeImageAtItsOwnSizeIsTheImage) {
  const io::Image im = gradient(16, 16);
  std::vector<float> out(16 * 16 * 3);
  ASSERT_TRUE(crop_to_tensor(im, {0.5f, 0.5f, 1, 1, 0}, {16, 16, 0, 1, BorderMode::kZero}, out));
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i], im.pixels[i] / 255.0f, 1e-6);
}

TEST(RoiCrop, HalfTurnFlipsBothAxesAndRangeIsApplied) {
  const io::Image im = gradient(8, 8);
  std::vector<float> out(8 * 8 * 3);
  ASSERT_TRUE(crop_to_tensor(im, {0.5f, 0.5f, 1, 1, std::numbers::pi_v<float>},
                             {8, 8, -1, 1, BorderMode::kReplicate}, out));
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(out[static_cast<std::size_t>((y * 8 + x) * 3 + c)],
                    im.row(7 - y)[(7 - x) * 3 + c] / 127.5f - 1.0f, 1e-4);
}

TEST(RoiCrop, LetterboxBordersAreZeroOrReplicated) {
  const io::Image im = gradient(8, 4);  // wide: the square ROI pads top and bottom
  std::vector<float> out(8 * 8 * 3);
  const Roi roi = full_image_square_roi(8, 4);
  EXPECT_FLOAT_EQ(roi.height, 2.0f);
  ASSERT_TRUE(crop_to_tensor(im, roi, {8, 8, -1, 1, BorderMode::kZero}, out));
  EXPECT_FLOAT_EQ(out[0], -1.0f);                       // top row: padding → pixel 0 → −1
  EXPECT_NEAR(out[(3 * 8 + 7) * 3], 1.0f, 1e-5);  // image row 1, last column: red 255
  ASSERT_TRUE(crop_to_tensor(im, roi, {8, 8, -1, 1, BorderMode::kReplicate}, out));
  EXPECT_NEAR(out[7 * 3], 1.0f, 1e-5);  // replicated top edge keeps red 255
}

TEST(RoiCrop, BilinearMidpointsAndBadArguments) {
  io::Image im{2, 1, 3, {0, 0, 0, 200, 100, 50}};
  std::vector<float> out(4 * 1 * 3);
  // A 4×1 crop of the 2×1 image: centres at 0.25, 0.75, 1.25, 1.75 px → weights 0, ¼, ¾, 1.
  ASSERT_TRUE(crop_to_tensor(im, {0.5f, 0.5f, 1, 1, 0}, {4, 1, 0, 255, BorderMode::kReplicate},
                             out));
  EXPECT_NEAR(out[0], 0, 1e-4);
  EXPECT_NEAR(out[3], 50, 1e-4);
  EXPECT_NEAR(out[6], 150, 1e-4);
  EXPECT_NEAR(out[9], 200, 1e-4);
  std::vector<float> wrong(5);
  EXPECT_EQ(crop_to_tensor(im, {}, {4, 1, 0, 1, BorderMode::kZero}, wrong).code(),
            ErrorCode::kUsage);
  io::Image grey{2, 1, 1, {1, 2}};
  EXPECT_EQ(crop_to_tensor(grey, {}, {4, 1, 0, 1, BorderMode::kZero}, out).code(),
            ErrorCode::kUsage);
  // A degenerate ROI (NaN) samples the border instead of reading out of bounds.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(crop_to_tensor(im, {nan, nan, nan, nan, nan}, {4, 1, 0, 1, BorderMode::kZero}, out));
}

TEST(DownscaleToFit, BoxFilterByAnIntegerFactor) {
  const io::Image im = gradient(100, 40);
  EXPECT_EQ(downscale_to_fit(im, 100).width, 100);
  const io::Image small = downscale_to_fit(im, 50);
  EXPECT_EQ(small.width, 50);
  EXPECT_EQ(small.height, 20);
  const int expect = (im.row(0)[0] + im.row(0)[3] + im.row(1)[0] + im.row(1)[3] + 2) / 4;
  EXPECT_EQ(small.row(0)[0], expect);
  EXPECT_EQ(downscale_to_fit(im, 33).width, 25);  // factor ceil(100 / 33) = 4
}

}  // namespace
}  // namespace splatrig::pose
