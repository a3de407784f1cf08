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

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "splatrig/rig/body_regions.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig::detail {

inline constexpr int kSectors = 16;
inline constexpr int kMaxStations = 12;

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

struct LocalCoords {
  float t = 0;       // projection parameter along the bone (unclamped)
  float rho = 0;     // distance to the segment (the clamped projection)
  float sector = 0;  // continuous sector index in [0, kSectors)
  float align = 0;   // |normal . radial direction|, 0 without a normal
  float facing = 0;  // normal . radial direction (signed), 0 without a normal
};

LocalCoords local_coords(const BoneFrame& f, const float* p, const float* normal);

// Squared distance to the bone segment, the binding's formula (binding.h).
float segment_distance_squared(const BoneFrame& f, const float* p);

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
};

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
