// splatrig/pose/pose_overlay.h — drawing a detected skeleton onto an image.
#pragma once

#include <array>
#include <cstdint>
#include <utility>

#include "splatrig/io/image.h"
#include "splatrig/pose/pose_estimator.h"

namespace splatrig::pose {

// MediaPipe's POSE_CONNECTIONS: the 35 bones between the 33 landmarks.
inline constexpr std::array<std::pair<int, int>, 35> kPoseConnections{{
    {0, 1},   {1, 2},   {2, 3},   {3, 7},   {0, 4},   {4, 5},   {5, 6},   {6, 8},   {9, 10},
    {11, 12}, {11, 13}, {13, 15}, {15, 17}, {15, 19}, {15, 21}, {17, 19}, {12, 14}, {14, 16},
    {16, 18}, {16, 20}, {16, 22}, {18, 20}, {11, 23}, {12, 24}, {23, 24}, {23, 25}, {24, 26},
    {25, 27}, {26, 28}, {27, 29}, {28, 30}, {29, 31}, {30, 32}, {27, 31}, {28, 32},
}};

// Draws the bones (white; the person's left side orange, right side cyan) and landmarks of a
// detected pose onto `image` (RGB), thickness scaled to the image size. Landmarks with
// visibility below min_visibility, and bones touching them, are skipped. Nothing is drawn when
// the pose was not detected. Points outside the image are clipped.
void draw_pose(io::Image& image, const PoseResult& pose, float min_visibility = 0.5f);

// Fills the pixels within `radius` of the segment a-b (pixel coordinates; a == b: a dot) with an
// RGB colour, clipped to the image.
void draw_segment(io::Image& image, float ax, float ay, float bx, float by, float radius,
                  std::array<std::uint8_t, 3> rgb);

}  // namespace splatrig::pose
