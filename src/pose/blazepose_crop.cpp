// ROI crop into a float tensor (bilinear, pixel-centre aligned) and image downscaling.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "splatrig/pose/roi_crop.h"

namespace splatrig::pose {

Status crop_to_tensor(const io::Image& image, const Roi& roi, const CropOptions& o,
                      std::span<float> out) {
  if (image.channels != 3) return usage_error("crop_to_tensor: the image must be RGB");
  if (Status s = image.validate(); !s) return s;
  if (o.out_width <= 0 || o.out_height <= 0)
    return usage_error("crop_to_tensor: the output size must be positive");
  if (out.size() != static_cast<std::size_t>(o.out_width) * o.out_height * 3)
    return usage_error("crop_to_tensor: the output buffer has the wrong size");
  const std::array<float, 6> m =
      crop_to_image_pixels(roi, image.width, image.height, o.out_width, o.out_height);
  const float scale = (o.range_max - o.range_min) / 255.0f;
  const int w = image.width, h = image.height;
  const bool zero = o.border == BorderMode::kZero;
  // One texel: nullptr when it reads as black (outside, zero border).
  auto texel = [&](int x, int y) -> const std::uint8_t* {
    if (x < 0 || x >= w || y < 0 || y >= h) {
      if (zero) return nullptr;
      x = std::clamp(x, 0, w - 1);
      y = std::clamp(y, 0, h - 1);
    }
    return image.pixels.data() + (static_cast<std::size_t>(y) * w + x) * 3;
  };
  float* dst = out.data();
  for (int v = 0; v < o.out_height; ++v) {
    for (int u = 0; u < o.out_width; ++u, dst += 3) {
      const float cu = static_cast<float>(u) + 0.5f, cv = static_cast<float>(v) + 0.5f;
      float sx = m[0] * cu + m[1] * cv + m[2] - 0.5f;
      float sy = m[3] * cu + m[4] * cv + m[5] - 0.5f;
      // Far outside (or NaN from a degenerate ROI) samples the same as just outside: keeps the
      // int conversion below defined.
      sx = sx >= -2.0f ? std::min(sx, static_cast<float>(w) + 1) : -2.0f;
      sy = sy >= -2.0f ? std::min(sy, static_cast<float>(h) + 1) : -2.0f;
      const float fx0 = std::floor(sx), fy0 = std::floor(sy);
      const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
      const float ax = sx - fx0, ay = sy - fy0;
      const std::uint8_t* p00 = texel(x0, y0);
      const std::uint8_t* p10 = texel(x0 + 1, y0);
      const std::uint8_t* p01 = texel(x0, y0 + 1);
      const std::uint8_t* p11 = texel(x0 + 1, y0 + 1);
      for (int c = 0; c < 3; ++c) {
        auto val = [c](const std::uint8_t* p) { return p ? static_cast<float>(p[c]) : 0.0f; };
        const float top = val(p00) + (val(p10) - val(p00)) * ax;
        const float bottom = val(p01) + (val(p11) - val(p01)) * ax;
        dst[c] = o.range_min + (top + (bottom - top) * ay) * scale;
      }
    }
  }
  return Status::ok();
}

Roi full_image_square_roi(int width, int height) {
  const float side = static_cast<float>(std::max(width, height));
  Roi roi;
  roi.x_center = 0.5f;
  roi.y_center = 0.5f;
  roi.width = side / static_cast<float>(width);
  roi.height = side / static_cast<float>(height);
  return roi;
}

io::Image downscale_to_fit(const io::Image& image, int max_side) {
  const int side = std::max(image.width, image.height);
  if (side <= max_side || max_side <= 0) return image;
  const int f = (side + max_side - 1) / max_side;
  io::Image out;
  out.width = std::max(1, image.width / f);
  out.height = std::max(1, image.height / f);
  out.channels = 3;
  out.pixels.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  const int ch = image.channels;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        std::uint32_t sum = 0;
        for (int dy = 0; dy < f; ++dy) {
          const std::uint8_t* row = image.row(y * f + dy);
          for (int dx = 0; dx < f; ++dx)
            sum += row[static_cast<std::size_t>(x * f + dx) * ch + (ch >= 3 ? c : 0)];
        }
        out.row(y)[static_cast<std::size_t>(x) * 3 + c] =
            static_cast<std::uint8_t>((sum + static_cast<std::uint32_t>(f * f) / 2) /
                                      static_cast<std::uint32_t>(f * f));
      }
  return out;
}

}  // namespace splatrig::pose
