// Private to rig: the body-part surface model behind contact-aware binding (contact_binding.h).
//
// Each bone gets a cross-section radius field r(t, theta): t in [0, 1] along the bone in
// `stations` slabs, theta around it in kSectors sectors. A bin's radius is the first strong
// peak of the distances rho of the Gaussians in it, each weighted by how well its normal (its
// thinnest axis) points along the radial direction (a surface seen edge-on says little about
// the radius). The first peak, not the highest: an arm hanging beside the torso puts more torso
// surface than arm surface into the arm's inner sectors, but farther out. Empty bins take their
// neighbours' values, then a 3x3 median (circular in theta) removes single-bin outliers.
// The surface cost of a Gaussian for a bone is |rho - r(t, theta)| plus a term for a normal
// across the radial direction: small on the bone's surface, large inside or outside it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "splatrig/rig/body_regions.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig::detail {

inline constexpr int kSectors = 16;
inline constexpr int kMaxStations = 12;
inline constexpr float kPartPi = 3.14159265358979f;

struct BoneFrame {
  std::array<float, 3> a{};   // joint a (rig frame)
  std::array<float, 3> u{};   // unit direction a -> b (0 for a zero-length bone)
  std::array<float, 3> e1{};  // unit, perpendicular to u (towards the front where possible)
  std::array<float, 3> e2{};  // u x e1
  float length = 0;
  float inv_dd = 0;  // 1 / length^2, 0 for a zero-length bone
  int stations = 2;
  float reach = 0.2f;  // fitting region: rho < reach
  int bins = 40;       // radius histogram bins of bin_m each
  BodyRegion part = BodyRegion::kTorso;
};

// The bones' segments by component (a, d = b - a = u length, 1 / |d|^2), for distances to
// every bone at once (vectorised across bones).
struct BoneSegmentLanes {
  std::vector<float> ax, ay, az, dx, dy, dz, inv_dd;
};

struct LocalCoords {
  float t = 0;       // projection parameter along the bone (unclamped)
  float rho = 0;     // distance to the segment (the clamped projection)
  float sector = 0;  // continuous sector index in [0, kSectors)
  float align = 0;   // |normal . radial direction|, 0 without a normal
  float facing = 0;  // normal . radial direction (signed), 0 without a normal
};

// atan2 to about 1e-5 rad, the same float operations everywhere (deterministic).
inline float fast_atan2(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (!(mx > 0.0f)) return 0.0f;
  const float a = mn / mx, s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  if (ay > ax) r = 1.57079637f - r;
  if (x < 0.0f) r = 3.14159274f - r;
  return y < 0.0f ? -r : r;
}

// A point's coordinates in a bone's frame (normal: its unit thinnest axis, or nullptr).
inline LocalCoords local_coords(const BoneFrame& f, const float* p, const float* normal) {
  const float vx = p[0] - f.a[0], vy = p[1] - f.a[1], vz = p[2] - f.a[2];
  const float s = vx * f.u[0] + vy * f.u[1] + vz * f.u[2];
  LocalCoords c;
  c.t = f.length > 0.0f ? s / f.length : 0.0f;
  const float sc = std::clamp(s, 0.0f, f.length);
  const float rx = vx - sc * f.u[0], ry = vy - sc * f.u[1], rz = vz - sc * f.u[2];
  c.rho = std::sqrt(rx * rx + ry * ry + rz * rz);
  const float x1 = rx * f.e1[0] + ry * f.e1[1] + rz * f.e1[2];
  const float x2 = rx * f.e2[0] + ry * f.e2[1] + rz * f.e2[2];
  float sector = (fast_atan2(x2, x1) + kPartPi) * (static_cast<float>(kSectors) / (2.0f * kPartPi));
  if (!(sector >= 0.0f)) sector = 0.0f;
  if (sector >= static_cast<float>(kSectors)) sector -= static_cast<float>(kSectors);
  c.sector = sector;
  if (normal != nullptr && c.rho > 0.0f) {
    c.facing = (normal[0] * rx + normal[1] * ry + normal[2] * rz) / c.rho;
    c.align = std::fabs(c.facing);
  }
  return c;
}

// Squared distance from (x, y, z) to the segment from a to a + d (inv_dd = 1 / |d|^2, 0 for a
// zero-length one), the binding's formula (binding.h); written once for one bone and for all.
inline float segment_distance2(float x, float y, float z, float ax, float ay, float az, float dx,
                               float dy, float dz, float inv_dd) {
  const float px = x - ax, py = y - ay, pz = z - az;
  float t = (px * dx + py * dy + pz * dz) * inv_dd;
  t = std::min(std::max(t, 0.0f), 1.0f);  // std::clamp(t, 0, 1), NaN as NaN
  const float ex = px - t * dx, ey = py - t * dy, ez = pz - t * dz;
  return ex * ex + ey * ey + ez * ez;
}

// Squared distance to the bone segment.
inline float segment_distance_squared(const BoneFrame& f, const float* p) {
  return segment_distance2(p[0], p[1], p[2], f.a[0], f.a[1], f.a[2], f.u[0] * f.length,
                           f.u[1] * f.length, f.u[2] * f.length, f.inv_dd);
}

// segment_distance_squared to every bone of `lanes` at once: d2_m2[k], k < lanes.ax.size();
// vectorised across bones (8 lanes where the CPU has AVX2, the same bytes: simd_dispatch.h).
void segment_distances_squared(const BoneSegmentLanes& lanes, const float* p,
                               float* __restrict d2_m2);

// A Gaussian whose outward normal (normal_orientation.h) points at a bone this much or more
// (normal . radial <= -0.5) lies on a surface facing that part from outside.
inline constexpr float kFacingInward = -0.5f;

struct PartModelOptions {
  float scale = 1.0f;  // lengths below are for a 1.75 m person, times scale
  float normal_weight_m = 0.02f;
  float facing_m = 0.02f;  // cost added for a surface facing the part from outside
};

struct PartModel {
  std::vector<BoneFrame> frame;            // [bones]
  BoneSegmentLanes lanes;                  // the frames' segments, set by make_part_model
  std::vector<std::vector<float>> radius;  // [bones][stations * kSectors], metres
  float bin_m = 0.005f;
  float normal_weight_m = 0.02f;
  float facing_m = 0.02f;

  // |rho - r| + normal_weight_m (1 - align) (the normal term only with a normal; facing_m
  // instead where the outward normal points at the bone, facing <= kFacingInward).
  // `sure`: the normal's sign is known (normal_orientation.h); without it no facing term.
  float surface_cost(int bone, const float* p, const float* normal, bool sure) const;
  // Signed distance to the bone's modelled surface (rho - r): < 0 inside.
  float surface_distance(int bone, const float* p) const;
  // The modelled radius at a Gaussian's local coordinates (bilinear in t and theta).
  float radius_at(int bone, const LocalCoords& c) const;
  // A lower bound of surface_cost(bone, p, ...) for a point d2_m2 (squared) from the bone's
  // segment: how far sqrt(d2) lies outside the bone's range of radii, less a rounding slack.
  float cost_lower_bound(int bone, float d2_m2) const {
    const auto& r = radius_range[static_cast<std::size_t>(bone)];
    const float rho = std::sqrt(d2_m2);
    return std::max(rho - r[1], r[0] - rho) - kLowerBoundSlackM;
  }
  // Per bone the least and greatest of its radii (finite ones; +inf, -inf for none), set by
  // make_part_model and fit_radii.
  std::vector<std::array<float, 2>> radius_range;
  void update_radius_range();
  static constexpr float kLowerBoundSlackM = 1e-5f;  // far above float rounding at metres
};

inline float PartModel::radius_at(int bone, const LocalCoords& c) const {
  const BoneFrame& f = frame[static_cast<std::size_t>(bone)];
  const std::vector<float>& r = radius[static_cast<std::size_t>(bone)];
  const float ft = std::clamp(std::clamp(c.t, 0.0f, 1.0f) * static_cast<float>(f.stations) - 0.5f,
                              0.0f, static_cast<float>(f.stations - 1));
  const int t0 = static_cast<int>(ft), t1 = std::min(t0 + 1, f.stations - 1);
  const float wt = ft - static_cast<float>(t0);
  float fs = c.sector - 0.5f;
  if (fs < 0.0f) fs += static_cast<float>(kSectors);
  const int fi = static_cast<int>(fs);  // fs >= 0: floor
  const int s0 = fi % kSectors, s1 = (s0 + 1) % kSectors;
  const float ws = fs - static_cast<float>(fi);
  const auto at = [&](int a, int s) { return r[static_cast<std::size_t>(a * kSectors + s)]; };
  return (1.0f - wt) * ((1.0f - ws) * at(t0, s0) + ws * at(t0, s1)) +
         wt * ((1.0f - ws) * at(t1, s0) + ws * at(t1, s1));
}

inline float PartModel::surface_cost(int bone, const float* p, const float* normal,
                                     bool sure) const {
  const LocalCoords c = local_coords(frame[static_cast<std::size_t>(bone)], p, normal);
  const float cost = std::fabs(c.rho - radius_at(bone, c));
  if (normal == nullptr) return cost;
  // An outward normal pointing at the bone: the surface faces this part from outside.
  if (sure && c.facing < kFacingInward) return cost + facing_m;
  return cost + normal_weight_m * (1.0f - c.align);
}

// Frames for the bones of a set, from the skeleton's rest joints.
PartModel make_part_model(const Skeleton& skeleton, BoneSet set, const PartModelOptions& o);

// Fits every bone's radius field from the Gaussians listed in `sample`.
//   pos     [N, 3]; normal [N, 3] unit thinnest axes; flat [N] 1 where the normal is usable.
//   member  empty: every Gaussian counts for every bone; else [N] part per Gaussian (0xFF:
//           none), and a Gaussian counts only for the bones of its part.
// Deterministic for every thread count (integer histograms).
void fit_radii(PartModel& model, std::span<const float> pos, std::span<const float> normal,
               std::span<const std::uint8_t> flat, std::span<const std::uint32_t> sample,
               std::span<const std::uint8_t> member, int thread_count);

}  // namespace splatrig::rig::detail
