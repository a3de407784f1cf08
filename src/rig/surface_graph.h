// Private to rig: the surface graph of a Gaussian cloud and its connected patches (contact-aware
// binding).
//
// Two flat Gaussians are joined when each lies in the other's tangent plane (within
// plane_tolerance_m along the other's normal), their normals agree (|n_p . n_q| >= normal_cos),
// they are among each other's `neighbours` nearest within radius_m, and, where colours are given,
// no colour channel differs by more than max_colour_step (band 0, as sRGB in 0..1). Two surfaces
// that merely touch (an arm against the flank, two thighs) face each other or cross at an angle,
// so few or no joins cross a contact; where they lie pressed in one plane (a palm on the thigh)
// their colours mostly differ (skin on trousers, a sleeve on a shirt of another colour); a
// surface that continues (around a limb, across the torso) stays joined. Joins through a cut disk
// (where a limb meets the torso) are dropped, so that a limb and the torso come apart there.
// Gaussians without a usable normal join nothing.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace splatrig::rig::detail {

struct CutDisk {
  std::array<float, 3> centre{};
  std::array<float, 3> normal{};  // unit
  float radius = 0;
};

struct SurfaceGraphOptions {
  float radius_m = 0.015f;
  float plane_tolerance_m = 0.0015f;
  float normal_cos = 0.9f;
  float max_colour_step = 0.1f;
  int neighbours = 10;  // 1..16
  int thread_count = 0;
};

// The joins of every Gaussian: join[i * k + b], b < k, the b-th neighbour i is joined to, in
// (distance, index) order, kNoJoin after the last.
inline constexpr std::uint32_t kNoJoin = 0xFFFFFFFFu;
struct SurfaceGraph {
  int k = 0;
  std::vector<std::uint32_t> join;  // [N * k]
  std::size_t size() const { return k > 0 ? join.size() / static_cast<std::size_t>(k) : 0; }
};

// The graph of a cloud: pos [N, 3], normal [N, 3] unit, flat [N], sh_dc [N, 3] (SH band 0, or
// empty: colours are not compared). The same for every thread count.
SurfaceGraph surface_graph(std::span<const float> pos, std::span<const float> normal,
                           std::span<const std::uint8_t> flat, std::span<const float> sh_dc,
                           std::span<const CutDisk> cuts, const SurfaceGraphOptions& options);

// Component id per Gaussian: the smallest Gaussian index in its component.
std::vector<std::uint32_t> surface_components(const SurfaceGraph& graph);

}  // namespace splatrig::rig::detail
