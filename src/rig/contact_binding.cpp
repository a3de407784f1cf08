// Contact-aware binding: part models, rival parts ruled out, surface-patch votes
// (contact_binding.h).
#include "splatrig/rig/contact_binding.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "normal_orientation.h"
#include "part_model.h"
#include "splatrig/core/landmark_ids.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/rig/skin_weights.h"
#include "surface_graph.h"

namespace splatrig::rig {

namespace {

using detail::PartModel;
constexpr std::size_t kMinPerThread = 8192;
constexpr std::uint8_t kNoPart = 0xFF;
constexpr float kCostReach = 0.25f;  // a part counts for a Gaussian within this of its bones
constexpr float kFlatRatioLog = -0.916290732f;  // log(0.4)
constexpr float kCutDiskThickness = 1.6f;       // cut disk radius, in root-bone thicknesses
constexpr float kSkinAreaM2 = 1.9f;             // a 1.75 m person's skin
constexpr float kAirVoxel = 0.01f;  // open-air grid cells (normal_orientation.h), or 1.8 spacings
constexpr float kDiscReach = 1.5f;  // a flat Gaussian's disc, in its middle scales
// The largest colour step a surface join crosses (sRGB, per channel; surface_graph.h). On the
// 25-case sweep (bench/contact_sweep.sh) 0.1 / 0.05 / 0.03 gave the same 32 better / 3 worse
// figures against no colour test, the sum of the relaxed rests' worst means 23.72 -> 22.34 /
// 22.15 / 22.11 cm: 0.1, the loosest, leaves most room for a trained capture's noisy colours.
constexpr float kColourStep = 0.1f;
constexpr double kClosedArmDeg = 40.0;    // an arm this near straight down closes the armpit
constexpr float kSeamAlongLimb = 0.25f;   // a seam lies around the limb's first quarter
constexpr double kPropBeyondHand = 1.25;  // a prop reaches this many palm lengths from the wrist

constexpr std::size_t kMaxBones = 40;         // both bone sets have 34 or 35
constexpr std::array<int, 4> kLimbJoints = {  // where the limbs meet the torso
    landmark::kLeftShoulder, landmark::kRightShoulder, landmark::kLeftHip, landmark::kRightHip};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Status check_options(const ContactBindOptions& o) {
  const auto positive = [](float v) { return std::isfinite(v) && v > 0.0f; };
  if (!positive(o.max_distance_m))
    return usage_error("contact binding: max distance must be a finite number > 0");
  if (!positive(o.margin_m) || !positive(o.junction_m) || !(o.normal_weight_m >= 0.0f) ||
      !std::isfinite(o.normal_weight_m) || !(o.facing_m >= 0.0f) || !std::isfinite(o.facing_m))
    return usage_error(
        "contact binding: margin and junction must be > 0, the normal and facing weights >= 0");
  if (o.iterations < 1 || o.iterations > 8)
    return usage_error("contact binding: iterations must be 1..8");
  if (!(o.patch_share > 0.5f && o.patch_share <= 1.0f))
    return usage_error("contact binding: patch share must be in (0.5, 1]");
  if (!(o.min_flat_fraction >= 0.0f && o.min_flat_fraction <= 1.0f))
    return usage_error("contact binding: minimum flat fraction must be in [0, 1]");
  if (o.max_fit_samples < 1000)
    return usage_error("contact binding: at least 1000 fitting samples");
  return Status::ok();
}

double distance2(const float* p, const Eigen::Vector3d& j) {
  const double dx = p[0] - j.x(), dy = p[1] - j.y(), dz = p[2] - j.z();
  return dx * dx + dy * dy + dz * dz;
}

// For each limb joint of kLimbJoints the limb's root bone in `set` (that joint to the next one
// down: upper arm, thigh), -1 if the set has none.
std::array<int, 4> limb_root_bones(BoneSet set) {
  std::array<int, 4> out{-1, -1, -1, -1};
  const std::span<const JointPair> bones = bones_of(set);
  for (std::size_t q = 0; q < kLimbJoints.size(); ++q)
    out[q] = bone_index(bones, kLimbJoints[q], kLimbJoints[q] + 2);
  return out;
}

// Everything one Gaussian's decision needs.
struct Decider {
  const PartModel& model;
  std::span<const float> pos, normal;
  std::span<const std::uint8_t> flat;
  std::span<const std::uint8_t> sure;  // [N] 1: the normal is known to point outwards
  std::array<Eigen::Vector3d, kRigJointCount> rest;
  float cost_reach = kCostReach, margin = 0.01f, junction = 0.08f;
  // Per region the limb's root bone (the attachment joint to the next joint down: upper arm,
  // thigh), -1 for the torso and head.
  std::array<int, kBodyRegionCount> root_bone{-1, -1, -1, -1, -1, -1};
  // Per region: an arm hanging within kClosedArmDeg of straight down beside the torso closes
  // its armpit; the skin there touches rather than joins, so it does not blend either.
  std::array<bool, kBodyRegionCount> closed{};

  // Near the joint where a limb meets the torso and around the limb's root, not alongside the
  // limb: a seam of skin there, not a contact (false for two limbs, which never meet).
  bool seam(const float* p, BodyRegion a, BodyRegion b) const {
    if (a != BodyRegion::kTorso && b != BodyRegion::kTorso) return false;
    const BodyRegion limb = a == BodyRegion::kTorso ? b : a;
    const int joint = attachment_joint(limb);
    if (joint < 0) return false;
    if (distance2(p, rest[static_cast<std::size_t>(joint)]) >
        4.0 * static_cast<double>(junction) * junction)
      return false;
    const int k = root_bone[static_cast<std::size_t>(limb)];
    if (k < 0) return true;
    if (closed[static_cast<std::size_t>(limb)]) return false;  // an armpit closed by the arm
    const detail::LocalCoords c =
        detail::local_coords(model.frame[static_cast<std::size_t>(k)], p, nullptr);
    return c.t < kSeamAlongLimb;
  }

  // The part model's cost of Gaussian i per part: the least over the part's bones within
  // cost_reach (infinity if none is); d2[k] gets the squared distance to every bone k.
  std::array<float, kBodyRegionCount> part_costs(std::size_t i,
                                                 std::array<float, kMaxBones>& d2) const {
    const float* p = &pos[3 * i];
    const float* n = flat[i] ? &normal[3 * i] : nullptr;
    std::array<float, kBodyRegionCount> cost;
    cost.fill(std::numeric_limits<float>::infinity());
    const float reach2 = cost_reach * cost_reach;
    detail::segment_distances_squared(model.lanes, p, d2.data());
    for (std::size_t k = 0; k < model.frame.size(); ++k) {
      const detail::BoneFrame& f = model.frame[k];
      if (d2[k] >= reach2) continue;
      float& c = cost[static_cast<std::size_t>(f.part)];
      // A bone whose radii all lie farther from the point than its part's best cost so far
      // cannot lower it.
      if (model.cost_lower_bound(static_cast<int>(k), d2[k]) >= c) continue;
      c = std::min(c, model.surface_cost(static_cast<int>(k), p, n, sure[i] != 0));
    }
    return cost;
  }

  // The part-model decision for Gaussian i, nearest bone `nearest`: writes the bone and the
  // mask of the regions it must not blend into (ruled out, but for seam()s).
  void decide(std::size_t i, std::uint16_t nearest, std::uint16_t& bone,
              std::uint8_t& touching) const {
    bone = nearest;
    touching = 0;
    std::uint8_t ruled = 0;
    if (nearest == kUnbound) return;
    const float* p = &pos[3 * i];
    std::array<float, kMaxBones> d2;
    const std::array<float, kBodyRegionCount> cost = part_costs(i, d2);
    static constexpr BodyRegion kRivals[] = {BodyRegion::kTorso, BodyRegion::kLeftArm,
                                             BodyRegion::kRightArm, BodyRegion::kLeftLeg,
                                             BodyRegion::kRightLeg};
    for (std::size_t x = 0; x < std::size(kRivals); ++x)
      for (std::size_t y = x + 1; y < std::size(kRivals); ++y) {
        const BodyRegion a = kRivals[x], b = kRivals[y];
        const float ca = cost[static_cast<std::size_t>(a)], cb = cost[static_cast<std::size_t>(b)];
        if (!std::isfinite(ca) || !std::isfinite(cb)) continue;
        // Where a limb meets the torso the joint decides. A little farther out the binding may
        // change, but around the limb's root the weights still blend across the joint (seam()).
        if (a == BodyRegion::kTorso &&
            distance2(p, rest[static_cast<std::size_t>(attachment_joint(b))]) <=
                static_cast<double>(junction) * junction)
          continue;
        if (cb - ca > margin) {
          ruled |= region_bit(b);
          if (!seam(p, a, b)) touching |= region_bit(b);
        } else if (ca - cb > margin) {
          ruled |= region_bit(a);
          if (!seam(p, a, b)) touching |= region_bit(a);
        }
      }
    if (ruled == 0) return;
    const std::uint16_t best = nearest_allowed(d2, ruled);
    if (best == kUnbound) {  // every part ruled out: keep the nearest bone
      touching = 0;
      return;
    }
    bone = best;
  }

  // The bone of least squared distance d2[k] whose region is not in `excluded` (ties to the
  // lower index); kUnbound if none.
  std::uint16_t nearest_allowed(const std::array<float, kMaxBones>& d2,
                                std::uint8_t excluded) const {
    float best = std::numeric_limits<float>::infinity();
    std::uint16_t best_k = kUnbound;
    for (std::size_t k = 0; k < model.frame.size(); ++k) {
      if (excluded & region_bit(model.frame[k].part)) continue;
      if (d2[k] < best) {
        best = d2[k];
        best_k = static_cast<std::uint16_t>(k);
      }
    }
    return best_k;
  }

  // Nearest bone of one part (kUnbound if the part has none).
  std::uint16_t nearest_of_part(std::size_t i, BodyRegion part) const {
    std::array<float, kMaxBones> d2;
    detail::segment_distances_squared(model.lanes, &pos[3 * i], d2.data());
    return nearest_allowed(d2, static_cast<std::uint8_t>(~region_bit(part)));
  }
};

// Cut disks where each limb meets the torso: at the attachment joint, across the limb's root
// bone, its radius a multiple of that bone's thickness.
std::vector<detail::CutDisk> cut_disks(BoneSet set,
                                       const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                                       const std::vector<float>& thickness) {
  std::vector<detail::CutDisk> cuts;
  const std::array<int, 4> roots = limb_root_bones(set);
  for (std::size_t q = 0; q < kLimbJoints.size(); ++q) {
    const int j = kLimbJoints[q], k = roots[q];
    if (k < 0) continue;
    const Eigen::Vector3d d =
        rest[static_cast<std::size_t>(j + 2)] - rest[static_cast<std::size_t>(j)];
    if (d.norm() <= 0) continue;
    detail::CutDisk c;
    const Eigen::Vector3d u = d.normalized();
    for (int a = 0; a < 3; ++a) {
      c.centre[static_cast<std::size_t>(a)] =
          static_cast<float>(rest[static_cast<std::size_t>(j)][a]);
      c.normal[static_cast<std::size_t>(a)] = static_cast<float>(u[a]);
    }
    c.radius = kCutDiskThickness * thickness[static_cast<std::size_t>(k)];
    cuts.push_back(c);
  }
  return cuts;
}

// Step 4 (see the header): surface patches, mostly off every modelled body surface, held in a
// hand and reaching past its fingers.
std::vector<Attachment> detect_props(const GaussianCloud& cloud, const PartModel& model,
                                     const Binding& binding, const std::vector<std::uint32_t>& comp,
                                     const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                                     const ContactBindOptions& o, float scale) {
  const std::size_t n = cloud.size();
  const float gap = o.prop_gap_m * scale;
  const float reach2 = 0.35f * scale * 0.35f * scale;
  const std::size_t bones = model.frame.size();
  namespace lm = landmark;
  // Side h's wrist (0 left, 1 right), as an index into rest.
  const auto wrist = [](std::size_t h) { return static_cast<std::size_t>(lm::kLeftWrist) + h; };
  std::array<std::vector<int>, 2> hand_bones;  // carried by the wrists
  const std::span<const JointPair> set = bones_of(binding.bone_set);
  for (std::size_t k = 0; k < bones; ++k) {
    const int c = bone_carrier(set[k]);
    if (c == lm::kLeftWrist || c == lm::kRightWrist)
      hand_bones[c == lm::kLeftWrist ? 0 : 1].push_back(static_cast<int>(k));
  }
  // A palm's length: wrist to its farther knuckle (pinky, index).
  std::array<double, 2> hand_length{0, 0};
  for (std::size_t h = 0; h < 2; ++h)
    for (const int f : {lm::kLeftPinky, lm::kLeftIndex})
      hand_length[h] =
          std::max(hand_length[h], (rest[static_cast<std::size_t>(f) + h] - rest[wrist(h)]).norm());
  // Unexplained Gaussians near a wrist.
  std::vector<std::uint8_t> odd(n, 0);
  splatrig::detail::parallel_for(
      n, o.thread_count, kMinPerThread, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
          if (binding.bone[i] == kUnbound) continue;
          const float* p = &cloud.pos[3 * i];
          if (!(distance2(p, rest[lm::kLeftWrist]) < static_cast<double>(reach2) ||
                distance2(p, rest[lm::kRightWrist]) < static_cast<double>(reach2)))
            continue;
          float best = std::numeric_limits<float>::infinity();
          for (std::size_t k = 0; k < bones && best > gap; ++k) {
            if (detail::segment_distance_squared(model.frame[k], p) >= reach2) continue;
            best = std::min(best, std::fabs(model.surface_distance(static_cast<int>(k), p)));
          }
          odd[i] = best > gap ? 1 : 0;
        }
      });
  // Per patch with unexplained members: counts, extent, how near a hand, how far from its wrist.
  struct Patch {
    std::size_t size = 0, odd = 0;
    std::array<float, 3> lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
    std::array<float, 2> touch2{1e30f, 1e30f};
    std::array<double, 2> far{0, 0};
  };
  std::map<std::uint32_t, Patch> patches;
  for (std::size_t i = 0; i < n; ++i)
    if (odd[i]) patches[comp[i]].odd++;
  for (auto it = patches.begin(); it != patches.end();)
    it = it->second.odd < kMinProp ? patches.erase(it) : std::next(it);
  if (patches.empty()) return {};
  for (std::size_t i = 0; i < n; ++i) {
    const auto it = patches.find(comp[i]);
    if (it == patches.end()) continue;
    Patch& q = it->second;
    ++q.size;
    const float* p = &cloud.pos[3 * i];
    for (std::size_t a = 0; a < 3; ++a) {
      q.lo[a] = std::min(q.lo[a], p[a]);
      q.hi[a] = std::max(q.hi[a], p[a]);
    }
    for (std::size_t h = 0; h < 2; ++h) {
      for (const int k : hand_bones[h])
        q.touch2[h] = std::min(q.touch2[h], detail::segment_distance_squared(
                                                model.frame[static_cast<std::size_t>(k)], p));
      const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - rest[wrist(h)];
      q.far[h] = std::max(q.far[h], d.norm());
    }
  }
  std::vector<Attachment> props;
  const float touch = o.prop_touch_m * scale;
  for (const auto& [root, q] : patches) {
    const float ex = q.hi[0] - q.lo[0], ey = q.hi[1] - q.lo[1], ez = q.hi[2] - q.lo[2];
    if (std::sqrt(ex * ex + ey * ey + ez * ez) > o.prop_max_extent_m * scale) continue;
    if (static_cast<double>(q.odd) < o.prop_min_share * static_cast<double>(q.size)) continue;
    const std::size_t h = q.touch2[0] <= q.touch2[1] ? 0 : 1;
    if (!(q.touch2[h] <= touch * touch)) continue;
    if (q.far[h] < kPropBeyondHand * hand_length[h]) continue;  // the hand's own fingers
    Attachment a;
    a.kind = Attachment::Kind::kDetected;
    a.joint = static_cast<int>(wrist(h));
    const auto& hb = hand_bones[h];
    for (std::size_t i = 0; i < n; ++i)
      if (comp[i] == root && binding.bone[i] != kUnbound &&
          (odd[i] || std::find(hb.begin(), hb.end(), binding.bone[i]) != hb.end()))
        a.indices.push_back(static_cast<std::uint32_t>(i));
    props.push_back(std::move(a));
  }
  return props;
}

}  // namespace

void gaussian_normals(const GaussianCloud& cloud, std::vector<float>& normal,
                      std::vector<std::uint8_t>& flat) {
  const std::size_t n = cloud.size();
  normal.assign(3 * n, 0.0f);
  flat.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const float* q = &cloud.quat_wxyz[4 * i];
    const float* s = &cloud.log_scale[3 * i];
    const float qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(qn > 0.0f) || !std::isfinite(qn) || !std::isfinite(s[0]) || !std::isfinite(s[1]) ||
        !std::isfinite(s[2]))
      continue;
    const float w = q[0] / qn, x = q[1] / qn, y = q[2] / qn, z = q[3] / qn;
    int thin = 0;
    if (s[1] < s[thin]) thin = 1;
    if (s[2] < s[thin]) thin = 2;
    const float mid = std::min(s[(thin + 1) % 3], s[(thin + 2) % 3]);
    // Column `thin` of the rotation matrix.
    float c[3];
    if (thin == 0) {
      c[0] = 1 - 2 * (y * y + z * z);
      c[1] = 2 * (x * y + z * w);
      c[2] = 2 * (x * z - y * w);
    } else if (thin == 1) {
      c[0] = 2 * (x * y - z * w);
      c[1] = 1 - 2 * (x * x + z * z);
      c[2] = 2 * (y * z + x * w);
    } else {
      c[0] = 2 * (x * z + y * w);
      c[1] = 2 * (y * z - x * w);
      c[2] = 1 - 2 * (x * x + y * y);
    }
    for (int a = 0; a < 3; ++a) normal[3 * i + static_cast<std::size_t>(a)] = c[a];
    flat[i] = s[thin] - mid < kFlatRatioLog ? 1 : 0;
  }
}

double skeleton_height(const Skeleton& skeleton) {
  Eigen::Vector3d up = skeleton.up;
  if (!(up.norm() > 0) || !up.allFinite()) return 1.75;
  up.normalize();
  double eyes = -1e300, feet = 1e300;
  for (int j = landmark::kLeftEyeInner; j <= landmark::kRightEyeOuter; ++j)
    eyes = std::max(eyes, skeleton.position[static_cast<std::size_t>(j)].dot(up));
  for (int j = landmark::kLeftAnkle; j <= landmark::kRightFootIndex; ++j)
    feet = std::min(feet, skeleton.position[static_cast<std::size_t>(j)].dot(up));
  const double h = (eyes - feet) / 0.93;  // the eyes sit at about 93 % of a person's height
  return std::isfinite(h) && h > 0.05 ? h : 1.75;
}

Result<ContactBinding> bind_contact_aware(const GaussianCloud& cloud, const Skeleton& skeleton,
                                          BoneSet set, const ContactBindOptions& o) {
  if (Status s = check_options(o); !s) return s;
  if (Status s = cloud.validate(); !s) return usage_error(s.message());
  if (Status s = skeleton.validate(); !s) return usage_error(s.message());
  if (bones_of(set).size() > kMaxBones)
    return usage_error("contact binding: the bone set has more than " + std::to_string(kMaxBones) +
                       " bones");
  const std::size_t n = cloud.size();
  const auto t_nearest = std::chrono::steady_clock::now();
  const auto rest = rig_joint_positions(skeleton);
  BindOptions bo;
  bo.max_distance_m = o.max_distance_m;
  bo.thread_count = o.thread_count;
  const std::vector<BoneSegment> segments = bone_segments(rest, set);
  Result<Binding> nearest = bind_gaussians(cloud.pos, segments, set, bo);
  if (!nearest) return nearest.status();
  ContactBinding out;
  if (nearest->unbound_count() > 0) {  // a bone reaches max_distance_m past its thickness
    Result<std::vector<float>> reach = bone_thickness(
        cloud.pos, *nearest, skeleton, SmoothWeightOptions{}.min_thickness_m, o.thread_count);
    if (!reach) return reach.status();
    for (float& r : *reach) r += o.max_distance_m;
    Result<std::size_t> reached = bind_within_reach(cloud.pos, segments, *reach, *nearest);
    if (!reached) return reached.status();
    out.reached = *reached;
  }
  out.binding = *nearest;
  out.ruled_out.assign(n, 0);
  out.contact_aware = o.contact_aware;
  out.nearest_ms = ms_since(t_nearest);
  if (n == 0 || !o.contact_aware) return out;

  const auto t_normals = std::chrono::steady_clock::now();
  std::vector<float> normal;
  std::vector<std::uint8_t> flat;
  gaussian_normals(cloud, normal, flat);
  std::size_t flat_count = 0;
  for (std::uint8_t f : flat) flat_count += f;
  out.flat_fraction = static_cast<double>(flat_count) / static_cast<double>(n);
  out.normals_ms = ms_since(t_normals);
  if (out.flat_fraction < o.min_flat_fraction) {
    out.normals_used = false;
    return out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const float scale = static_cast<float>(std::clamp(skeleton_height(skeleton) / 1.75, 0.25, 4.0));
  out.scale = scale;
  detail::PartModelOptions mo;
  mo.scale = scale;
  mo.normal_weight_m = o.normal_weight_m;
  mo.facing_m = o.facing_m;
  PartModel model = detail::make_part_model(skeleton, set, mo);

  // The surface graph, cut where the limbs meet the torso, and the normals turned outwards
  // (normal_orientation.h).
  Result<std::vector<float>> thickness =
      bone_thickness(cloud.pos, *nearest, skeleton, 0.005f, o.thread_count);
  if (!thickness) return thickness.status();
  const std::vector<detail::CutDisk> cuts = cut_disks(set, rest, *thickness);
  detail::SurfaceGraphOptions go;
  // Neighbours within about 3.5 sample spacings (a person's skin is about 1.9 m^2 at 1.75 m):
  // 1.5 cm at 100k Gaussians, less for denser clouds, so that a neighbourhood stays ~10-30.
  const float spacing = std::sqrt(kSkinAreaM2 * scale * scale / static_cast<float>(n));
  go.radius_m = std::min(0.015f * scale, 3.5f * spacing);
  go.plane_tolerance_m = 0.1f * go.radius_m;
  go.thread_count = o.thread_count;
  go.max_colour_step = kColourStep;
  const detail::SurfaceGraph graph =
      detail::surface_graph(cloud.pos, normal, flat, cloud.sh_dc, cuts, go);
  out.graph_ms = ms_since(t0);
  const auto t_orient = std::chrono::steady_clock::now();
  std::vector<std::uint8_t> sure;  // [N] 1 where the outward sign is known
  {
    std::vector<float> hint(n, 0.0f), disc(n, 0.0f);
    splatrig::detail::parallel_for(
        n, o.thread_count, kMinPerThread, [&](std::size_t begin, std::size_t end) {
          for (std::size_t i = begin; i < end; ++i) {
            const std::uint16_t b = nearest->bone[i];
            if (!flat[i]) continue;
            if (b != kUnbound)
              hint[i] =
                  detail::local_coords(model.frame[b], &cloud.pos[3 * i], &normal[3 * i]).facing;
            // The disc's radius: its middle scale (the thinnest is the normal).
            const float* ls = &cloud.log_scale[3 * i];
            const float mid =
                std::max(std::min(ls[0], ls[1]), std::min(std::max(ls[0], ls[1]), ls[2]));
            disc[i] = kDiscReach * std::exp(mid);
          }
        });
    const std::vector<std::int8_t> open = detail::open_side(
        cloud.pos, normal, flat, disc, std::max(kAirVoxel * scale, 1.8f * spacing), o.thread_count);
    out.flipped = detail::orient_normals(graph, normal, flat, open, hint, sure);
    for (const std::int8_t v : open) out.open_air += v != 0;
    for (const std::uint8_t v : sure) out.oriented += v;
  }
  out.orient_ms = ms_since(t_orient);
  const auto t_fit = std::chrono::steady_clock::now();
  Decider decider{model,
                  cloud.pos,
                  normal,
                  flat,
                  sure,
                  rest,
                  kCostReach * scale,
                  o.margin_m * scale,
                  o.junction_m * scale};
  {
    const std::array<int, 4> roots = limb_root_bones(set);
    for (std::size_t q = 0; q < kLimbJoints.size(); ++q)
      decider.root_bone[static_cast<std::size_t>(body_region_of_joint(kLimbJoints[q]))] = roots[q];
    const Eigen::Vector3d down = (rest[kPelvis] - rest[kNeck]).normalized();  // neck to pelvis
    for (const int j : {landmark::kLeftShoulder, landmark::kRightShoulder}) {
      const int elbow = landmark::kLeftElbow + (j - landmark::kLeftShoulder);
      const Eigen::Vector3d arm =
          (rest[static_cast<std::size_t>(elbow)] - rest[static_cast<std::size_t>(j)]).normalized();
      decider.closed[static_cast<std::size_t>(body_region_of_joint(j))] =
          arm.allFinite() && down.allFinite() &&
          arm.dot(down) > std::cos(kClosedArmDeg * 3.14159265358979 / 180.0);
    }
  }

  // Fitting samples: every stride-th Gaussian, bound ones only.
  const std::size_t stride = (n + o.max_fit_samples - 1) / o.max_fit_samples;
  std::vector<std::uint32_t> sample;
  for (std::size_t i = 0; i < n; i += stride)
    if (out.binding.bone[i] != kUnbound) sample.push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint8_t> member;  // empty in the first fit: every Gaussian for every bone
  for (int it = 0; it < o.iterations; ++it) {
    detail::fit_radii(model, cloud.pos, normal, flat, sample, member, o.thread_count);
    if (it + 1 == o.iterations) break;
    member.assign(n, kNoPart);
    splatrig::detail::parallel_for(
        sample.size(), o.thread_count, kMinPerThread, [&](std::size_t begin, std::size_t end) {
          for (std::size_t q = begin; q < end; ++q) {
            const std::size_t i = sample[q];
            std::uint16_t bone;
            std::uint8_t ruled;
            decider.decide(i, nearest->bone[i], bone, ruled);
            member[i] = static_cast<std::uint8_t>(model.frame[bone].part);
          }
        });
  }
  out.fit_ms = ms_since(t_fit);
  const auto t_decide = std::chrono::steady_clock::now();
  splatrig::detail::parallel_for(
      n, o.thread_count, kMinPerThread, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
          decider.decide(i, nearest->bone[i], out.binding.bone[i], out.ruled_out[i]);
      });
  out.decide_ms = ms_since(t_decide);
  out.model_ms = ms_since(t0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t a = nearest->bone[i], b = out.binding.bone[i];
    if (a != kUnbound && model.frame[a].part != model.frame[b].part) ++out.by_model;
  }

  if (o.patches) {
    const auto t1 = std::chrono::steady_clock::now();
    const std::vector<std::uint32_t> comp = detail::surface_components(graph);
    // Part counts of the large patches (compact ids by root).
    std::vector<std::uint32_t> size(n, 0);
    for (std::size_t i = 0; i < n; ++i) ++size[comp[i]];
    std::vector<std::uint32_t> id(n, 0xFFFFFFFFu);
    std::vector<std::array<std::uint32_t, kBodyRegionCount>> counts;
    for (std::size_t i = 0; i < n; ++i)
      if (comp[i] == i && size[i] >= kMinPatch) {
        id[i] = static_cast<std::uint32_t>(counts.size());
        counts.push_back({});
      }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t c = id[comp[i]];
      if (c == 0xFFFFFFFFu || out.binding.bone[i] == kUnbound) continue;
      ++counts[c][static_cast<std::size_t>(model.frame[out.binding.bone[i]].part)];
    }
    std::vector<std::uint8_t> majority(counts.size(), kNoPart);
    for (std::size_t c = 0; c < counts.size(); ++c) {
      std::uint32_t total = 0, top = 0;
      int best = 0;
      for (int p = 0; p < kBodyRegionCount; ++p) {
        total += counts[c][static_cast<std::size_t>(p)];
        if (counts[c][static_cast<std::size_t>(p)] > top) {
          top = counts[c][static_cast<std::size_t>(p)];
          best = p;
        }
      }
      if (total > 0 && static_cast<double>(top) >= o.patch_share * static_cast<double>(total) &&
          static_cast<BodyRegion>(best) != BodyRegion::kHead)
        majority[c] = static_cast<std::uint8_t>(best);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t c = id[comp[i]];
      if (c == 0xFFFFFFFFu || majority[c] == kNoPart || out.binding.bone[i] == kUnbound) continue;
      const BodyRegion to = static_cast<BodyRegion>(majority[c]);
      const BodyRegion from = model.frame[out.binding.bone[i]].part;
      if (!are_rivals(from, to)) continue;
      // A patch does not give skin to the torso where the part model is sure it is not the
      // torso's: a patch can run from the flank round a closed armpit's fold onto the arm, where
      // no cut disk lies. Towards a limb the patch decides: the part model does not model the
      // fingers, so fingertips resting on the thigh are the thigh's to it, while their patch is
      // the hand's (on the 25-case sweep, guarding every move instead: 18 figures worse, 1
      // better, the relaxed rests' worst means 21.35 -> 22.34 cm in sum).
      if (to == BodyRegion::kTorso) {
        std::array<float, kMaxBones> d2;
        const std::array<float, kBodyRegionCount> cost = decider.part_costs(i, d2);
        if (cost[static_cast<std::size_t>(to)] >
            cost[static_cast<std::size_t>(from)] + decider.margin)
          continue;
      }
      const std::uint16_t bone = decider.nearest_of_part(i, to);
      if (bone == kUnbound) continue;
      out.binding.bone[i] = bone;
      std::uint8_t mask = out.ruled_out[i] & static_cast<std::uint8_t>(~region_bit(to));
      if (!decider.seam(&cloud.pos[3 * i], from, to)) mask |= region_bit(from);
      out.ruled_out[i] = mask;
      ++out.by_patch;
    }
    if (o.detect_props) {
      out.props = detect_props(cloud, model, out.binding, comp, rest, o, scale);
      if (!out.props.empty())
        if (Status s = apply_attachments(out.props, cloud, out.binding, out.ruled_out); !s)
          return s;
    }
    out.patch_ms = ms_since(t1);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t a = nearest->bone[i], b = out.binding.bone[i];
    if (a == kUnbound || a == b) continue;
    if (model.frame[a].part != model.frame[b].part) ++out.changed;
  }
  return out;
}

}  // namespace splatrig::rig
