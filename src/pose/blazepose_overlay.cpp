// Skeleton overlay: thick anti-alias-free lines and dots, clipped to the image.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "splatrig/pose/pose_overlay.h"

namespace splatrig::pose {

namespace {

using Rgb = std::array<std::uint8_t, 3>;

// Odd landmark ids (1-31, except the face's 9/10 pair) are the person's left side.
Rgb side_colour(int a, int b) {
  auto side = [](int i) {
    return i == 0 ? 0 : (i <= 10 ? (i <= 3 || i == 7 || i == 9 ? 1 : 2) : (i % 2 == 1 ? 1 : 2));
  };
  const int sa = side(a), sb = side(b);
  if (sa == 1 && sb != 2) return {255, 138, 0};
  if (sa == 2 && sb != 1) return {0, 217, 231};
  return {255, 255, 255};
}

}  // namespace

void draw_segment(io::Image& im, float ax, float ay, float bx, float by, float radius, Rgb c) {
  const float x0 = std::max(0.0f, std::floor(std::min(ax, bx) - radius));
  const float x1 = std::min(static_cast<float>(im.width - 1), std::ceil(std::max(ax, bx) + radius));
  const float y0 = std::max(0.0f, std::floor(std::min(ay, by) - radius));
  const float y1 =
      std::min(static_cast<float>(im.height - 1), std::ceil(std::max(ay, by) + radius));
  if (!(x0 <= x1 && y0 <= y1)) return;  // off the image (or NaN)
  const float dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  for (int y = static_cast<int>(y0); y <= static_cast<int>(y1); ++y)
    for (int x = static_cast<int>(x0); x <= static_cast<int>(x1); ++x) {
      const float px = static_cast<float>(x) + 0.5f - ax, py = static_cast<float>(y) + 0.5f - ay;
      const float t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0f, 1.0f) : 0.0f;
      const float ex = px - t * dx, ey = py - t * dy;
      if (ex * ex + ey * ey > radius * radius) continue;
      std::uint8_t* p =
          im.row(y) + static_cast<std::size_t>(x) * static_cast<std::size_t>(im.channels);
      for (int k = 0; k < std::min(3, im.channels); ++k) p[k] = c[static_cast<std::size_t>(k)];
    }
}

void draw_pose(io::Image& image, const PoseResult& pose, float min_visibility) {
  if (!pose.detected || image.validate().code() != ErrorCode::kOk) return;
  const float w = static_cast<float>(image.width), h = static_cast<float>(image.height);
  const float radius = std::max(1.5f, std::max(w, h) / 300.0f);
  auto visible = [&](int i) {
    return pose.landmarks[static_cast<std::size_t>(i)].visibility >= min_visibility;
  };
  for (const auto& [a, b] : kPoseConnections) {
    if (!visible(a) || !visible(b)) continue;
    const Landmark& la = pose.landmarks[static_cast<std::size_t>(a)];
    const Landmark& lb = pose.landmarks[static_cast<std::size_t>(b)];
    draw_segment(image, la.x * w, la.y * h, lb.x * w, lb.y * h, radius, side_colour(a, b));
  }
  for (int i = 0; i < kPoseLandmarkCount; ++i) {
    if (!visible(i)) continue;
    const Landmark& l = pose.landmarks[static_cast<std::size_t>(i)];
    draw_segment(image, l.x * w, l.y * h, l.x * w, l.y * h, radius * 1.8f, {255, 255, 255});
    draw_segment(image, l.x * w, l.y * h, l.x * w, l.y * h, radius * 1.1f, {220, 30, 30});
  }
}

}  // namespace splatrig::pose
