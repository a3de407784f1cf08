// Video decoding: frames written by our MP4 writer come back in order, sized and timed; bad
// files give their error class.
#include "splatrig/io/video_reader.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "test_support.h"

namespace splatrig::io {
namespace {

Image flat(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  Image im{w, h, 3, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (std::size_t i = 0; i < im.pixels.size(); i += 3) {
    im.pixels[i] = r;
    im.pixels[i + 1] = g;
    im.pixels[i + 2] = b;
  }
  return im;
}

TEST(VideoReader, ReadsBackWhatTheMp4WriterWrote) {
  testing::TempDir tmp;
  const std::string path = tmp.file("clip.mp4");
  {
    auto w = open_animation(path, {64, 48, 10});
    ASSERT_TRUE(w) << w.status().to_string();
    for (int i = 0; i < 5; ++i)
      ASSERT_TRUE((*w)->add_frame(flat(64, 48, static_cast<std::uint8_t>(i * 50), 100, 200)));
    ASSERT_TRUE((*w)->finish());
  }
  auto r = VideoReader::open(path);
  ASSERT_TRUE(r) << r.status().to_string();
  EXPECT_EQ((*r)->width(), 64);
  EXPECT_EQ((*r)->height(), 48);
  EXPECT_NEAR((*r)->fps(), 10.0, 0.01);
  int n = 0;
  double last_t = -1;
  for (;;) {
    auto f = (*r)->next();
    ASSERT_TRUE(f) << f.status().to_string();
    if (!*f) break;
    EXPECT_EQ((*f)->index, n);
    EXPECT_EQ((*f)->image.width, 64);
    EXPECT_EQ((*f)->image.channels, 3);
    EXPECT_GT((*f)->timestamp_s, last_t);
    last_t = (*f)->timestamp_s;
    const auto& px = (*f)->image.pixels;
    const std::size_t mid = (24 * 64 + 32) * 3;
    EXPECT_NEAR(px[mid], n * 50, 12) << "frame " << n;  // lossy codec: close, not exact
    EXPECT_NEAR(px[mid + 2], 200, 12);
    ++n;
  }
  EXPECT_EQ(n, 5);
  EXPECT_NEAR(last_t, 0.4, 1e-6);
  auto again = (*r)->next();  // stays at the end
  ASSERT_TRUE(again);
  EXPECT_FALSE(again->has_value());
}

TEST(VideoReader, MissingAndCorruptFiles) {
  testing::TempDir tmp;
  auto missing = VideoReader::open(tmp.file("none.mp4"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.status().code(), ErrorCode::kUnreadable);
  EXPECT_NE(missing.status().to_string().find("none.mp4"), std::string::npos);
  std::ofstream(tmp.file("junk.mp4")) << "this is not a video at all, just some text";
  auto junk = VideoReader::open(tmp.file("junk.mp4"));
  ASSERT_FALSE(junk);
  EXPECT_EQ(junk.status().code(), ErrorCode::kBadFormat);
}

}  // namespace
}  // namespace splatrig::io
