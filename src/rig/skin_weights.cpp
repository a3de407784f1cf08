// Smooth skin weights across joints (see skin_weights.h for the formula) and the weight picture.
#include "splatrig/rig/skin_weights.h"

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "splatrig/core/landmark_ids.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/rig/body_regions.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::rig {

namespace {

constexpr std::size_t kMinGaussiansPerThread = 16384;
// Capacities, above what either bone set needs: at most 3 carriers meet at a joint, and at most
// 10 bones of one carrier (the tree's nose 0 with its 10 face bones). build_model() never writes
// past them (debug builds assert).
constexpr int kMaxGroupsPerEnd = 8;
constexpr int kMaxMembers = 16;
constexpr float kMaxZoneOfLength = 0.75f;  // a zone never reaches past 3/4 of a bone
// The armpits (shape_armpits): how far the clavicle's direction turns towards the hip, and how
// far from the shoulder the blend plane pivots, in the upper arm's thickness. Measured on the
// shared GT avatars (eval --skinning, DQS): animeboy's arms overhead open 1.69 -> 0.44 %; turns
// 0.4 / 0.6 and pivots 0.5 / 1.5 gave 0.51 / 0.58 / 0.49 / 0.45 %.
constexpr float kArmpitTurn = 0.5f;
constexpr float kArmpitPivotOfThickness = 1.0f;

struct Segment {
  float ax, ay, az, dx, dy, dz, inv_dd;
};

inline float distance_squared(const Segment& c, float x, float y, float z) {
  const float px = x - c.ax, py = y - c.ay, pz = z - c.az;
  float t = (px * c.dx + py * c.dy + pz * c.dz) * c.inv_dd;
  t = t < 0.0f ? 0.0f : t;
  t = t > 1.0f ? 1.0f : t;
  const float ex = px - t * c.dx, ey = py - t * c.dy, ez = pz - t * c.dz;
  return ex * ex + ey * ey + ez * ez;
}

// A bone seen from one of its joints.
struct BoneEnd {
  float jx = 0, jy = 0, jz = 0;  // the joint
  float ux = 0, uy = 0, uz = 0;  // unit direction from the joint along the bone (0 if degenerate)
  float shift_m = 0;             // the blend plane's pivot along u (0: the joint; the armpits)
};

// Bones of one other carrier meeting the bone at this joint; each member is (bone, its end index).
struct Group {
  int count = 0;
  std::array<std::uint16_t, kMaxMembers> bone{};
  std::array<std::uint8_t, kMaxMembers> end{};
};

struct EndGroups {
  int count = 0;
  std::array<Group, kMaxGroupsPerEnd> group{};
};

struct Model {
  std::vector<Segment> segment;             // [bone_count]
  std::vector<std::array<BoneEnd, 2>> end;  // [bone_count][2]: 0 = joint a, 1 = joint b
  std::vector<std::array<EndGroups, 2>> groups;
  std::vector<float> thickness;          // [bone_count]
  std::vector<float> length;             // [bone_count]
  std::vector<std::uint8_t> region_bit;  // [bone_count] region_bit(body_region_of_bone)
  float blend_factor = 1.0f;
};

Status check_inputs(std::span<const float> pos, const Binding& hard, const Skeleton& skeleton) {
  if (pos.size() % 3 != 0) return usage_error("skin weights: positions are not [N, 3]");
  if (pos.size() / 3 != hard.size())
    return usage_error("skin weights: " + std::to_string(pos.size() / 3) +
                       " positions but the binding has " + std::to_string(hard.size()) +
                       " Gaussians");
  if (Status s = hard.validate(); !s) return usage_error(s.message());
  if (Status s = skeleton.validate(); !s) return usage_error(s.message());
  for (std::size_t i = 0; i < pos.size(); ++i)
    if (!std::isfinite(pos[i]))
      return usage_error("skin weights: Gaussian " + std::to_string(i / 3) +
                         " has a non-finite position");
  return {};
}

using RestJoints = std::array<Eigen::Vector3d, kRigJointCount>;  // rig_joint_positions()

Model build_model(const RestJoints& rest, BoneSet set) {
  const std::span<const JointPair> bones = bones_of(set);
  Model m;
  m.segment.resize(bones.size());
  m.end.resize(bones.size());
  m.groups.resize(bones.size());
  m.length.resize(bones.size());
  std::vector<int> carrier(bones.size());
  for (std::size_t k = 0; k < bones.size(); ++k) {
    const Eigen::Vector3f a = rest[bones[k].a].cast<float>(), b = rest[bones[k].b].cast<float>();
    Segment& s = m.segment[k];
    s.ax = a.x();
    s.ay = a.y();
    s.az = a.z();
    s.dx = b.x() - a.x();
    s.dy = b.y() - a.y();
    s.dz = b.z() - a.z();
    const float dd = s.dx * s.dx + s.dy * s.dy + s.dz * s.dz;
    s.inv_dd = dd > 0.0f ? 1.0f / dd : 0.0f;
    const float len = std::sqrt(dd);
    m.length[k] = len;
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector3f j = e == 0 ? a : b;
      const Eigen::Vector3f u =
          len > 0.0f ? Eigen::Vector3f((e == 0 ? b - a : a - b) / len) : Eigen::Vector3f::Zero();
      m.end[k][e] = {j.x(), j.y(), j.z(), u.x(), u.y(), u.z()};
    }
    carrier[k] = bone_carrier(bones[k]);
    m.region_bit.push_back(rig::region_bit(body_region_of_bone(bones[k])));
  }
  for (std::size_t k = 0; k < bones.size(); ++k) {
    for (int e = 0; e < 2; ++e) {
      const int joint = e == 0 ? bones[k].a : bones[k].b;
      EndGroups& eg = m.groups[k][e];
      for (std::size_t o = 0; o < bones.size(); ++o) {  // ascending: members sorted by index
        if (o == k || carrier[o] == carrier[k]) continue;
        const int oe = bones[o].a == joint ? 0 : bones[o].b == joint ? 1 : -1;
        if (oe < 0) continue;
        int g = 0;
        while (g < eg.count && carrier[eg.group[g].bone[0]] != carrier[o]) ++g;
        if (g == eg.count) {
          assert(eg.count < kMaxGroupsPerEnd);
          if (eg.count == kMaxGroupsPerEnd) continue;
          ++eg.count;
        }
        Group& group = eg.group[g];
        assert(group.count < kMaxMembers);
        if (group.count == kMaxMembers) continue;
        group.bone[group.count] = static_cast<std::uint16_t>(o);
        group.end[group.count] = static_cast<std::uint8_t>(oe);
        ++group.count;
      }
    }
  }
  return m;
}

// The fraction of a Gaussian that goes across the joint: 0.5 (1 - S(d / h)).
inline float across(float d, float h) {
  if (!(h > 0.0f)) return 0.0f;
  const float x = d / h;
  if (x >= 1.0f) return 0.0f;
  if (x <= -1.0f) return 1.0f;
  return 0.5f * (1.0f - 0.5f * x * (3.0f - x * x));
}

struct Entry {
  std::uint16_t bone;
  float weight;
};

void weigh_one(const Model& m, std::uint16_t b, float x, float y, float z, std::uint8_t ruled_out,
               std::array<std::uint16_t, 4>& out_bone, std::array<float, 4>& out_weight) {
  std::array<Entry, 1 + 2 * kMaxGroupsPerEnd> entry{};
  int n = 1;
  float moved = 0.0f;  // total weight that leaves b
  for (int e = 0; e < 2; ++e) {
    const EndGroups& eg = m.groups[b][e];
    if (eg.count == 0) continue;
    const BoneEnd& own = m.end[b][e];
    const float px = x - own.jx, py = y - own.jy, pz = z - own.jz;
    const float s_b = px * own.ux + py * own.uy + pz * own.uz - own.shift_m;
    std::array<float, kMaxGroupsPerEnd> a{};
    std::array<std::uint16_t, kMaxGroupsPerEnd> rep{};
    float a_max = 0.0f, a_sum = 0.0f;
    for (int g = 0; g < eg.count; ++g) {
      const Group& group = eg.group[g];
      int best = 0;
      float best_d2 = distance_squared(m.segment[group.bone[0]], x, y, z);
      for (int q = 1; q < group.count; ++q) {
        const float d2 = distance_squared(m.segment[group.bone[q]], x, y, z);
        if (d2 < best_d2) {
          best_d2 = d2;
          best = q;
        }
      }
      rep[g] = group.bone[best];
      if (ruled_out & m.region_bit[rep[g]]) continue;  // a part this Gaussian merely touches
      const BoneEnd& other = m.end[rep[g]][group.end[best]];
      const float s_n = px * other.ux + py * other.uy + pz * other.uz - other.shift_m;
      const float ex = own.ux - other.ux, ey = own.uy - other.uy, ez = own.uz - other.uz;
      const float norm = std::sqrt(ex * ex + ey * ey + ez * ez);
      const float dist = norm > 1e-6f ? (s_b - s_n) / norm : 0.0f;  // to the bisector plane
      const float h = std::min(0.5f * m.blend_factor * (m.thickness[b] + m.thickness[rep[g]]),
                               kMaxZoneOfLength * std::min(m.length[b], m.length[rep[g]]));
      a[g] = across(dist, h);
      a_max = std::max(a_max, a[g]);
      a_sum += a[g];
    }
    if (a_max <= 0.0f) continue;
    for (int g = 0; g < eg.count; ++g)
      if (a[g] > 0.0f) entry[n++] = {rep[g], a_max * (a[g] / a_sum)};
    moved += a_max;
  }
  if (moved > 1.0f) {
    for (int k = 1; k < n; ++k) entry[k].weight /= moved;
    entry[0] = {b, 0.0f};
  } else {
    entry[0] = {b, 1.0f - moved};
  }
  // Top 4 by falling weight, ties to the lower bone; zero weights dropped.
  std::sort(entry.begin(), entry.begin() + n, [](const Entry& p, const Entry& q) {
    return p.weight != q.weight ? p.weight > q.weight : p.bone < q.bone;
  });
  int kept = std::min(n, kMaxBonesPerGaussian);
  while (kept > 1 && !(entry[kept - 1].weight > 0.0f)) --kept;
  float sum = 0.0f;
  for (int k = 0; k < kept; ++k) sum += entry[k].weight;
  for (int k = 0; k < kMaxBonesPerGaussian; ++k) {
    out_bone[k] = k < kept ? entry[k].bone : entry[0].bone;
    out_weight[k] = k < kept ? entry[k].weight / sum : 0.0f;
  }
}

std::vector<float> thickness_of(std::span<const float> pos, const Binding& hard, const Model& m,
                                float min_thickness_m, int thread_count) {
  const std::size_t n = hard.size();
  std::vector<float> d2(n, 0.0f);
  splatrig::detail::parallel_for(
      n, thread_count, kMinGaussiansPerThread, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          const std::uint16_t b = hard.bone[i];
          if (b == kUnbound) continue;
          d2[i] = distance_squared(m.segment[b], pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]);
        }
      });
  // Bucket by bone (counting sort), then the median per bone.
  std::vector<std::size_t> start(hard.bone_count + 1, 0);
  for (std::uint16_t b : hard.bone)
    if (b != kUnbound) ++start[b + 1u];
  for (std::size_t k = 0; k < hard.bone_count; ++k) start[k + 1] += start[k];
  std::vector<float> bucket(start.back());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (hard.bone[i] != kUnbound) bucket[fill[hard.bone[i]]++] = d2[i];
  std::vector<float> r(hard.bone_count, min_thickness_m);
  for (std::size_t k = 0; k < hard.bone_count; ++k) {
    const auto first = bucket.begin() + static_cast<std::ptrdiff_t>(start[k]);
    const auto last = bucket.begin() + static_cast<std::ptrdiff_t>(start[k + 1]);
    if (first == last) continue;
    const auto mid = first + (last - first) / 2;
    std::nth_element(first, mid, last);
    r[k] = std::max(min_thickness_m, std::sqrt(*mid));
  }
  return r;
}

// The armpits (skin_weights.h): at each shoulder of the humanoid bone set, the clavicle's
// direction from the shoulder turns towards the same-side hip and the plane pivots at the top of
// the arm, both faded by how far the arm is raised from the torso's side.
void shape_armpits(Model& m, const RestJoints& rest, std::span<const JointPair> bones) {
  for (int side = 0; side < 2; ++side) {
    const int shoulder = landmark::kLeftShoulder + side, elbow = landmark::kLeftElbow + side;
    const int hip = landmark::kLeftHip + side, clavicle_joint = kLeftClavicle + side;
    const int clavicle = bone_index(bones, shoulder, clavicle_joint);
    const int arm = bone_index(bones, shoulder, elbow);
    if (clavicle < 0 || arm < 0) continue;  // not the humanoid set
    const Eigen::Vector3f j = rest[shoulder].cast<float>();
    const Eigen::Vector3f to_elbow = rest[elbow].cast<float>() - j;
    const Eigen::Vector3f to_hip = rest[hip].cast<float>() - j;
    const Eigen::Vector3f to_clavicle = rest[clavicle_joint].cast<float>() - j;
    if (!(to_elbow.norm() > 0.0f && to_hip.norm() > 0.0f && to_clavicle.norm() > 0.0f)) continue;
    const Eigen::Vector3f u_arm = to_elbow.normalized(), u_hip = to_hip.normalized();
    const float raised = std::clamp(1.0f - u_arm.dot(u_hip), 0.0f, 1.0f);
    const float turn = kArmpitTurn * raised;
    const Eigen::Vector3f turned = (1.0f - turn) * to_clavicle.normalized() + turn * u_hip;
    if (!(turned.norm() > 1e-3f)) continue;
    const Eigen::Vector3f u_clavicle = turned.normalized();
    // Away from the hip, across the arm: the top of a raised arm's shoulder.
    const Eigen::Vector3f across_arm = u_hip - u_hip.dot(u_arm) * u_arm;
    const Eigen::Vector3f pivot =
        across_arm.norm() > 1e-3f
            ? Eigen::Vector3f(-kArmpitPivotOfThickness * raised *
                              m.thickness[static_cast<std::size_t>(arm)] * across_arm.normalized())
            : Eigen::Vector3f::Zero();
    const int clavicle_end = bones[static_cast<std::size_t>(clavicle)].a == shoulder ? 0 : 1;
    const int arm_end = bones[static_cast<std::size_t>(arm)].a == shoulder ? 0 : 1;
    BoneEnd& c = m.end[static_cast<std::size_t>(clavicle)][static_cast<std::size_t>(clavicle_end)];
    c.ux = u_clavicle.x();
    c.uy = u_clavicle.y();
    c.uz = u_clavicle.z();
    c.shift_m = pivot.dot(u_clavicle);
    m.end[static_cast<std::size_t>(arm)][static_cast<std::size_t>(arm_end)].shift_m =
        pivot.dot(u_arm);
  }
}

Status check_options(const SmoothWeightOptions& o) {
  if (!std::isfinite(o.blend_factor) || o.blend_factor < 0.0f)
    return usage_error("skin weights: blend factor must be a finite number >= 0");
  if (!std::isfinite(o.min_thickness_m) || !(o.min_thickness_m > 0.0f))
    return usage_error("skin weights: minimum thickness must be a finite number > 0");
  return {};
}

}  // namespace

Result<std::vector<float>> bone_thickness(std::span<const float> pos, const Binding& hard,
                                          const Skeleton& skeleton, float min_thickness_m,
                                          int thread_count) {
  if (Status s = check_inputs(pos, hard, skeleton); !s) return s;
  if (!std::isfinite(min_thickness_m) || !(min_thickness_m > 0.0f))
    return usage_error("skin weights: minimum thickness must be a finite number > 0");
  const Model m = build_model(rig_joint_positions(skeleton), hard.bone_set);
  return thickness_of(pos, hard, m, min_thickness_m, thread_count);
}

Result<SkinWeights> smooth_weights(std::span<const float> pos, const Binding& hard,
                                   const Skeleton& skeleton, const SmoothWeightOptions& options,
                                   std::span<const std::uint8_t> ruled_out) {
  if (Status s = check_inputs(pos, hard, skeleton); !s) return s;
  if (Status s = check_options(options); !s) return s;
  if (!ruled_out.empty() && ruled_out.size() != hard.size())
    return usage_error("skin weights: the ruled-out mask has " + std::to_string(ruled_out.size()) +
                       " entries, the binding " + std::to_string(hard.size()) + " Gaussians");
  const RestJoints rest = rig_joint_positions(skeleton);
  Model m = build_model(rest, hard.bone_set);
  m.thickness = thickness_of(pos, hard, m, options.min_thickness_m, options.thread_count);
  m.blend_factor = options.blend_factor;
  shape_armpits(m, rest, bones_of(hard.bone_set));
  SkinWeights w;
  w.bone_set = hard.bone_set;
  w.bone_count = hard.bone_count;
  w.bone.resize(hard.size());
  w.weight.resize(hard.size());
  splatrig::detail::parallel_for(hard.size(), options.thread_count, kMinGaussiansPerThread,
                                 [&](std::size_t begin, std::size_t end) {
                                   for (std::size_t i = begin; i < end; ++i) {
                                     const std::uint16_t b = hard.bone[i];
                                     if (b == kUnbound) {
                                       w.bone[i] = {kUnbound, kUnbound, kUnbound, kUnbound};
                                       w.weight[i] = {0.0f, 0.0f, 0.0f, 0.0f};
                                       continue;
                                     }
                                     const std::uint8_t ruled =
                                         ruled_out.empty() ? std::uint8_t{0} : ruled_out[i];
                                     if (ruled & kRigidBit) {  // attached: the bound bone alone
                                       w.bone[i] = {b, b, b, b};
                                       w.weight[i] = {1.0f, 0.0f, 0.0f, 0.0f};
                                       continue;
                                     }
                                     weigh_one(m, b, pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2],
                                               ruled, w.bone[i], w.weight[i]);
                                   }
                                 });
  return w;
}

std::array<float, 3> heat_colour(float t) {
  const float v = std::isfinite(t) ? std::clamp(t, 0.0f, 1.0f) : 0.0f;
  return {std::clamp(3.0f * v, 0.0f, 1.0f), std::clamp(3.0f * v - 1.0f, 0.0f, 1.0f),
          std::clamp(3.0f * v - 2.0f, 0.0f, 1.0f)};
}

Status paint_weight(GaussianCloud& cloud, const SkinWeights& weights, int joint) {
  if (Status s = cloud.validate(); !s) return usage_error(s.message());
  if (weights.size() != cloud.size() || weights.weight.size() != cloud.size())
    return usage_error("weight picture: the weights have " + std::to_string(weights.size()) +
                       " Gaussians, the cloud " + std::to_string(cloud.size()));
  if (joint < 0 || joint >= kRigJointCount)
    return usage_error("weight picture: joint " + std::to_string(joint) + " is outside 0..40");
  const std::span<const JointPair> bones = bones_of(weights.bone_set);
  if (weights.bone_count != bones.size())
    return usage_error("weight picture: bone count does not match the bone set");
  std::vector<char> carried(bones.size());
  for (std::size_t k = 0; k < bones.size(); ++k) carried[k] = bone_carrier(bones[k]) == joint;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    float total = 0.0f;
    for (int k = 0; k < kMaxBonesPerGaussian; ++k) {
      const std::uint16_t b = weights.bone[i][k];
      if (b < bones.size() && carried[b]) total += weights.weight[i][k];
    }
    paint_flat_colour(cloud, i, heat_colour(total));
  }
  std::fill(cloud.sh_rest.begin(), cloud.sh_rest.end(), 0.0f);
  return {};
}

}  // namespace splatrig::rig
