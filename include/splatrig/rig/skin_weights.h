// splatrig/rig/skin_weights.h — smooth skin weights for Gaussians (up to 4 bones each), made
// from a hard binding, and weights.bin.
//
// A hard binding moves every Gaussian with one bone, so the skin tears open at a bent joint.
// smooth_weights() blends each Gaussian near a joint with the bones on the other side of that
// joint, and only with those: bones that share the joint with the Gaussian's own bone (adjacent
// in the bone set's graph). An arm Gaussian never takes weight from the other arm or the far side
// of the torso.
//
// Blending happens between carrier groups (bone_carrier() in skeleton.h): bones with the same
// carrier move with the same rigid transform, so blending among them changes nothing. At a joint
// j of the Gaussian's own bone b (carrier c_b), each other carrier c met at j forms a group; its
// representative is the group's bone nearest to the Gaussian (segment distance, ties to the lower
// index). With u_b, u_n the unit directions from j along b and along the representative,
//   s_b = dot(p - j, u_b),  s_n = dot(p - j, u_n),  d = (s_b - s_n) / |u_b - u_n|
// (d is the signed distance to the bisector plane of the two bones, > 0 on b's side: for a
// straight limb d = s_b, the distance past the joint plane; nearest-bone binding cuts along that
// same plane), and the fraction that goes to n is
//   a = 0.5 (1 - S(d / h)),  S(x) = x (3 - x^2) / 2 on [-1, 1] (a cubic smoothstep), ±1 outside,
//   h = min(blend_factor * (r_b + r_n) / 2, 0.75 * min(length_b, length_n)),
// r = a bone's thickness: the median distance of its hard-bound Gaussians to its segment (bones
// without Gaussians use min_thickness_m); a zone never reaches past three quarters of either
// bone (the tree's short pelvis-hip bone meets the thigh at 90 degrees: without the cap its zone
// would reach the inner mid-thigh; 0.75 rather than the middle lets a short spine or clavicle
// bone blend as far as the GT skins do: the shared GT avatars' DQS means are 0-0.04 cm lower,
// CesiumMan's walk 0.81-0.99 cm instead of 0.84-1.02). a is 0.5 at the bisector, and the same
// whichever of the two bones a Gaussian was bound to, so weights are continuous across the
// binding's cut; it is exactly 0 from d >= h on (a Gaussian farther from a joint than the zone
// keeps weight 1 on its bone). Several groups at one joint (MediaPipe bones: the shoulder meets
// 11-12 and 11-23) share A_j = max a, in proportion to their a; if the two ends of a short bone
// together give more than 1, the neighbours are scaled to sum 1. The 4 largest are kept,
// renormalised.
//
// The armpits (humanoid set only): at a shoulder the clavicle and the upper arm are nearly
// collinear in a T pose, so their bisector would cut straight across the arm's root and the
// skin under a raised arm (which a real skin shares between arm and flank) would go all with one
// or the other, tearing open when the arm goes up. There the clavicle's u_n is turned towards the
// same-side hip, u_n = normalise((1 - t) u_clavicle + t u_hip), and the plane pivots one arm
// thickness r_arm from the shoulder on the side away from the hip (the top of the shoulder, which
// still bends at the joint): s_b and s_n are measured from that pivot. Both fade with how far the
// arm is raised from the torso's side, t = 0.5 f, pivot r_arm f, f = clamp(1 - dot(u_arm, u_hip),
// 0, 1): an arm hanging along the flank keeps the bones' bisector (its armpit is closed, a
// contact). Measured on the shared GT avatars: animeboy's arms overhead 1.69 -> 0.44 % open.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig {

inline constexpr int kMaxBonesPerGaussian = 4;

// Per Gaussian up to 4 (bone, weight) pairs. A bound Gaussian: weights >= 0 summing to 1 (within
// 1e-3), sorted by falling weight, slot 0 > 0; unused slots have weight 0 and repeat slot 0's
// bone. An unbound Gaussian (stays put when posed): every bone kUnbound, every weight 0.
struct SkinWeights {
  BoneSet bone_set = kDefaultBoneSet;
  std::uint32_t bone_count = 0;                                       // bones_of(set).size()
  std::vector<std::array<std::uint16_t, kMaxBonesPerGaussian>> bone;  // [N, 4]
  std::vector<std::array<float, kMaxBonesPerGaussian>> weight;        // [N, 4]

  std::size_t size() const { return bone.size(); }
  bool is_unbound(std::size_t i) const { return bone[i][0] == kUnbound; }
  std::size_t unbound_count() const;
  // ok, or format_error naming the first bad Gaussian: sizes differ, bone count differs from the
  // set's, an index out of range, a weight not finite or outside [0, 1], a sum off 1 by more
  // than 1e-3, slots not sorted by falling weight, an unused slot whose bone is not slot 0's, an
  // unbound Gaussian with a bone or a weight.
  Status validate() const;

  // Weight 1 on the bound bone in slot 0 (slots 1..3 weight 0, same bone); unbound stays unbound.
  static SkinWeights from_hard(const Binding& binding);
  // The slot-0 bone of each Gaussian (its dominant bone), as a Binding.
  Binding dominant() const;
};

struct SmoothWeightOptions {
  // >= 0, finite; 0 gives the hard binding back. 1.5 is closest to the shared GT avatars' skins
  // (mean region distance 0.091 against 0.094 for 1.0, 0.093 for 2.0 and 0.123 for the hard
  // binding: tests/rig/skin_weights_test.cpp SmoothWeightsGt).
  float blend_factor = 1.5f;
  float min_thickness_m = 0.005f;  // > 0; floor of every bone thickness r
  int thread_count = 0;            // <= 0: one per hardware thread
};

// Smooth weights as described above. Deterministic and byte-identical for every thread count
// (each Gaussian is computed from its own position and per-bone constants only). About 1M
// Gaussians in well under a second on the 2-core dev machine (bench/skin_weights_bench.cpp).
//   pos       [N, 3] rig-frame positions, the ones `hard` was bound from.
//   hard      hard.size() == N; must validate().
//   skeleton  the rest skeleton the binding was made with (rig_joint_positions() of it).
//   ruled_out optional, [N]: per Gaussian the body parts it must not follow (contact_binding.h:
//             part_bit() bits; it does not blend into a bone of those parts at a joint) and
//             kRigidBit (attached: weight 1 on its bound bone, no blending).
// usage_error when pos is not [N, 3], the sizes disagree, the binding is invalid, a position is
// not finite, or an option is out of range.
Result<SkinWeights> smooth_weights(std::span<const float> pos, const Binding& hard,
                                   const Skeleton& skeleton,
                                   const SmoothWeightOptions& options = {},
                                   std::span<const std::uint8_t> ruled_out = {});

// Bone thickness r per bone ([bone_count]): median segment distance of its hard-bound Gaussians,
// at least min_thickness_m. Exposed for tests and the CLI's report. Same argument checks; the
// same for every thread count (0: all).
Result<std::vector<float>> bone_thickness(std::span<const float> pos, const Binding& hard,
                                          const Skeleton& skeleton, float min_thickness_m,
                                          int thread_count = 0);

// Recolours the cloud by the total weight of the bones carried by `joint` (bone_carrier() ==
// joint), heat colours black -> red -> yellow -> white for 0 -> 1; sh_rest zeroed (a flat
// picture, like paint_segmentation in rig_dir.h). Unbound Gaussians are black.
// usage_error when the cloud is invalid, the sizes differ, or joint is outside 0..40.
Status paint_weight(GaussianCloud& cloud, const SkinWeights& weights, int joint);

// The heat colour of t in [0, 1] (clamped), sRGB in [0, 1]: black, red at 1/3, yellow at 2/3,
// white at 1.
std::array<float, 3> heat_colour(float t);

// weights.bin, little-endian:
//   offset 0  char[8]   magic "SPRGWGTS"
//          8  u32       version (1)
//         12  u32       bone set (BoneSet value)
//         16  u64       gaussian count N
//         24  u32       bone count
//         28  u32       reserved, 0
//         32  u16[N][4] bone indices, 0xFFFF = unbound
//   32 + 8 N  f32[N][4] weights
// The file is exactly 32 + 24 N bytes.
inline constexpr std::size_t kWeightsHeaderBytes = 32;

// Reader for untrusted bytes: magic, version, bone set, bone count against the set, exact size
// (truncated or trailing bytes), then every Gaussian as validate() says. kBadFormat naming the
// byte offset and the Gaussian; nothing is allocated before the size is checked.
Result<SkinWeights> parse_weights_bin(std::span<const std::byte> bytes,
                                      const std::string& source_name);
Result<SkinWeights> read_weights_bin(const std::string& path);  // kUnreadable if it cannot open
std::vector<std::byte> weights_to_bytes(const SkinWeights& weights);
Status write_weights_bin(const SkinWeights& weights, const std::string& path);  // atomic

}  // namespace splatrig::rig
