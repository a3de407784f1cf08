// splatrig/rig/binding.h — binding Gaussians to bones (paper §III-D), and binding.bin.
//
// Each Gaussian goes to the bone nearest to its centre, distance measured to the bone segment
// (orthogonal projection clamped to the segment). Ties go to the lower bone index. A Gaussian
// farther than max_distance_m from every bone (floaters, a ground plane) is left unbound and stays
// static under posing.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig {

inline constexpr std::uint16_t kUnbound = 0xFFFF;

struct Binding {
  BoneSet bone_set = kDefaultBoneSet;
  std::uint32_t bone_count = 0;     // bones_of(bone_set).size()
  std::vector<std::uint16_t> bone;  // [N] bone index into bones_of(bone_set), or kUnbound

  std::size_t size() const { return bone.size(); }
  std::size_t unbound_count() const;
  // Gaussians per bone, [bone_count].
  std::vector<std::size_t> counts_per_bone() const;
  // ok, or format_error: bone_count differs from the bone set's, or an index is out of range
  // (names the first bad Gaussian).
  Status validate() const;
};

// One bone as a segment between two rig-frame points (the rest positions of its joints).
struct BoneSegment {
  Eigen::Vector3f a = Eigen::Vector3f::Zero();
  Eigen::Vector3f b = Eigen::Vector3f::Zero();
};

// The segments of a bone set for rest joint positions (rig_joint_positions()).
std::vector<BoneSegment> bone_segments(const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                                       BoneSet set);

struct BindOptions {
  float max_distance_m = 0.25f;  // > 0; farther from every bone -> kUnbound
  int thread_count = 0;          // <= 0: one per hardware thread
};

// Squared distance from p to the segment, in float, the formula both binders use:
//   d = b - a, t = clamp(dot(p - a, d) / dot(d, d), 0, 1) (t = 0 for a zero-length bone),
//   |p - (a + t d)|^2.
float segment_distance_squared(const Eigen::Vector3f& p, const BoneSegment& bone);

// Binds every Gaussian: every bone is tested (34 or 35 segments: a spatial index does not pay at
// this count), 8 Gaussians per step in SSE2 lanes where available, threaded over Gaussians.
// Byte-identical results for every thread count, and exactly equal to bind_gaussians_reference()
// (the same float operations in the same order; builds that contract multiply-adds into FMA
// could break that, and the test would say so). About 1M Gaussians in 34 ms on one core of the
// 2-core dev machine (bench/rig_bench.cpp BM_BindTree).
//   pos       [N, 3] rig-frame positions (GaussianCloud::pos).
//   bones     1..65535 segments, indices as bones_of(set).
//   set       recorded in the result (bones.size() must equal bones_of(set).size()).
// usage_error when pos.size() is not a multiple of 3, the bone count is wrong, a segment is not
// finite, or max_distance_m is not > 0.
Result<Binding> bind_gaussians(std::span<const float> pos, std::span<const BoneSegment> bones,
                               BoneSet set, const BindOptions& options = {});

// The plain nested loop (one thread), the oracle the fast binder is tested against.
Result<Binding> bind_gaussians_reference(std::span<const float> pos,
                                         std::span<const BoneSegment> bones, BoneSet set,
                                         const BindOptions& options = {});

// The second chance of the Gaussians `binding` left unbound: each goes to the nearest bone whose
// reach holds it (segment distance <= reach_m[k]; ties to the lower index), if any. Bound
// Gaussians are unchanged. Contact-aware binding gives each bone the reach max_distance_m plus
// its thickness, so the outer layer of a wide part (a cap on a big head, a coat on the torso)
// stays on it while floaters stay unbound. Returns how many Gaussians it bound; usage_error
// when the sizes disagree (reach_m has one entry per bone, pos is [binding.size(), 3]).
Result<std::size_t> bind_within_reach(std::span<const float> pos,
                                      std::span<const BoneSegment> bones,
                                      std::span<const float> reach_m, Binding& binding);

// Reorders the Gaussians of cloud and binding together by bone index, unbound last, stable
// (original order kept within a bone). Posing then runs each bone's Gaussians as one batch, about
// twice as fast as a cloud in arbitrary order (apply_bone_transforms works on any order and gives
// the same values per Gaussian). Returns the permutation: new Gaussian i was old order[i].
// usage_error (nothing changed) when the sizes disagree or the cloud is invalid.
Result<std::vector<std::uint32_t>> sort_by_bone(GaussianCloud& cloud, Binding& binding);

// binding.bin, little-endian:
//   offset 0  char[8]  magic "SPRGBIND"
//          8  u32      version (1)
//         12  u32      bone set (BoneSet value)
//         16  u64      gaussian count N
//         24  u32      bone count
//         28  u32      reserved, 0
//         32  u16[N]   bone index per Gaussian, 0xFFFF = unbound
// The file is exactly 32 + 2 N bytes.
inline constexpr std::size_t kBindingHeaderBytes = 32;

// Reader for untrusted bytes: checks magic, version, bone set, bone count against the set, the
// exact size (truncated or trailing bytes), and every index. kBadFormat naming the byte offset;
// nothing is allocated before the size is checked.
Result<Binding> parse_binding_bin(std::span<const std::byte> bytes, const std::string& source_name);
Result<Binding> read_binding_bin(const std::string& path);  // kUnreadable if it cannot open
std::vector<std::byte> binding_to_bytes(const Binding& binding);
Status write_binding_bin(const Binding& binding, const std::string& path);  // atomic

// The paper's JSON mapping, for inspection (large: one entry per Gaussian):
// {"format": "splatrig.binding/1", "bone_set": "tree", "bones": [[a,b],...],
//  "gaussians": N, "unbound": U, "bone_of_gaussian": [k | -1, ...]}. Atomic.
Status write_binding_json(const Binding& binding, const std::string& path);

}  // namespace splatrig::rig
