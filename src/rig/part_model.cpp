// Body-part cross-section radius fields (part_model.h).
#include "part_model.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "splatrig/core/parallel_for.h"
#include "splatrig/core/simd_dispatch.h"

namespace splatrig::rig::detail {

namespace {

constexpr std::size_t kMinSamplesPerThread = 8192;
constexpr float kFlatWeight = 256.0f;       // histogram weight of a perfectly radial flat Gaussian
constexpr std::uint32_t kRoundWeight = 77;  // a Gaussian without a normal: 0.3 of that
constexpr int kMinPerBin = 3;               // fewer Gaussians: the bin is empty
constexpr float kPeakShare = 0.3f;          // the first peak must reach this share of the highest

[[gnu::always_inline]] inline void segment_distances_impl(const BoneSegmentLanes& lanes,
                                                          const float* p, float* __restrict d2_m2) {
  const std::size_t n = lanes.ax.size();
  const float x = p[0], y = p[1], z = p[2];
  const float *ax = lanes.ax.data(), *ay = lanes.ay.data(), *az = lanes.az.data();
  const float *dx = lanes.dx.data(), *dy = lanes.dy.data(), *dz = lanes.dz.data();
  const float* inv_dd = lanes.inv_dd.data();
  for (std::size_t k = 0; k < n; ++k)
    d2_m2[k] = segment_distance2(x, y, z, ax[k], ay[k], az[k], dx[k], dy[k], dz[k], inv_dd[k]);
}

SPLATRIG_AVX2 void segment_distances_avx2(const BoneSegmentLanes& lanes, const float* p,
                                          float* __restrict d2_m2) {
  segment_distances_impl(lanes, p, d2_m2);
}

inline float dot3(const std::array<float, 3>& a, const float* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Fills empty bins (NaN): circularly along theta within a station, then along t per sector.
void fill_holes(std::vector<float>& r, int stations, float fallback) {
  for (int a = 0; a < stations; ++a) {
    float* row = &r[static_cast<std::size_t>(a) * kSectors];
    std::array<int, kSectors> valid{};
    int nv = 0;
    for (int s = 0; s < kSectors; ++s)
      if (!std::isnan(row[s])) valid[static_cast<std::size_t>(nv++)] = s;
    if (nv == 0 || nv == kSectors) continue;
    std::array<float, kSectors> out{};
    for (int s = 0; s < kSectors; ++s) {
      if (!std::isnan(row[s])) {
        out[static_cast<std::size_t>(s)] = row[s];
        continue;
      }
      // Nearest valid sector before and after (circular), linear between them.
      int before = -1, after = -1;
      for (int d = 1; d < kSectors && (before < 0 || after < 0); ++d) {
        if (before < 0 && !std::isnan(row[(s - d + kSectors) % kSectors])) before = d;
        if (after < 0 && !std::isnan(row[(s + d) % kSectors])) after = d;
      }
      const float rb = row[(s - before + kSectors) % kSectors], ra = row[(s + after) % kSectors];
      out[static_cast<std::size_t>(s)] =
          rb + (ra - rb) * static_cast<float>(before) / static_cast<float>(before + after);
    }
    std::copy(out.begin(), out.end(), row);
  }
  for (int s = 0; s < kSectors; ++s) {
    int first = -1;
    for (int a = 0; a < stations; ++a)
      if (!std::isnan(r[static_cast<std::size_t>(a * kSectors + s)])) {
        first = a;
        break;
      }
    if (first < 0) {
      for (int a = 0; a < stations; ++a) r[static_cast<std::size_t>(a * kSectors + s)] = fallback;
      continue;
    }
    int last = first;
    for (int a = 0; a < stations; ++a) {
      float& v = r[static_cast<std::size_t>(a * kSectors + s)];
      if (!std::isnan(v)) {
        // Linear between the previous valid station and this one.
        for (int q = last + 1; q < a; ++q) {
          const float w = static_cast<float>(q - last) / static_cast<float>(a - last);
          r[static_cast<std::size_t>(q * kSectors + s)] =
              r[static_cast<std::size_t>(last * kSectors + s)] * (1.0f - w) + v * w;
        }
        last = a;
      }
    }
    for (int a = 0; a < stations; ++a) {
      float& v = r[static_cast<std::size_t>(a * kSectors + s)];
      if (std::isnan(v)) v = r[static_cast<std::size_t>((a < first ? first : last) * kSectors + s)];
    }
  }
}

// 3x3 median, circular in theta, clamped in t.
void median3x3(std::vector<float>& r, int stations) {
  std::vector<float> out(r.size());
  for (int a = 0; a < stations; ++a)
    for (int s = 0; s < kSectors; ++s) {
      std::array<float, 9> v{};
      int n = 0;
      for (int da = -1; da <= 1; ++da) {
        const int aa = std::clamp(a + da, 0, stations - 1);
        for (int ds = -1; ds <= 1; ++ds)
          v[static_cast<std::size_t>(n++)] =
              r[static_cast<std::size_t>(aa * kSectors + (s + ds + kSectors) % kSectors)];
      }
      std::nth_element(v.begin(), v.begin() + 4, v.end());
      out[static_cast<std::size_t>(a * kSectors + s)] = v[4];
    }
  r.swap(out);
}

}  // namespace

void segment_distances_squared(const BoneSegmentLanes& lanes, const float* p,
                               float* __restrict d2_m2) {
  if (splatrig::detail::simd_avx2())
    segment_distances_avx2(lanes, p, d2_m2);
  else
    segment_distances_impl(lanes, p, d2_m2);
}

void PartModel::update_radius_range() {
  radius_range.assign(radius.size(), {std::numeric_limits<float>::infinity(),
                                      -std::numeric_limits<float>::infinity()});
  for (std::size_t k = 0; k < radius.size(); ++k)
    for (const float r : radius[k])
      if (std::isfinite(r)) {
        radius_range[k][0] = std::min(radius_range[k][0], r);
        radius_range[k][1] = std::max(radius_range[k][1], r);
      }
}

float PartModel::surface_distance(int bone, const float* p) const {
  const LocalCoords c = local_coords(frame[static_cast<std::size_t>(bone)], p, nullptr);
  return c.rho - radius_at(bone, c);
}

PartModel make_part_model(const Skeleton& skeleton, BoneSet set, const PartModelOptions& o) {
  const auto rest = rig_joint_positions(skeleton);
  const std::span<const JointPair> bones = bones_of(set);
  PartModel m;
  m.bin_m = 0.005f * o.scale;
  m.normal_weight_m = o.normal_weight_m * o.scale;
  m.facing_m = o.facing_m * o.scale;
  m.frame.resize(bones.size());
  m.radius.resize(bones.size());
  for (std::size_t k = 0; k < bones.size(); ++k) {
    BoneFrame& f = m.frame[k];
    const Eigen::Vector3f a = rest[static_cast<std::size_t>(bones[k].a)].cast<float>();
    const Eigen::Vector3f b = rest[static_cast<std::size_t>(bones[k].b)].cast<float>();
    const Eigen::Vector3f d = b - a;
    f.length = d.norm();
    f.inv_dd = f.length > 0.0f ? 1.0f / (f.length * f.length) : 0.0f;
    const Eigen::Vector3f u =
        f.length > 0.0f ? Eigen::Vector3f(d / f.length) : Eigen::Vector3f::UnitY();
    Eigen::Vector3f ref = Eigen::Vector3f::UnitZ();
    if (std::fabs(u.dot(ref)) > 0.9f) ref = Eigen::Vector3f::UnitX();
    const Eigen::Vector3f e1 = (ref - ref.dot(u) * u).normalized();
    const Eigen::Vector3f e2 = u.cross(e1);
    for (int c = 0; c < 3; ++c) {
      f.a[static_cast<std::size_t>(c)] = a[c];
      f.u[static_cast<std::size_t>(c)] = f.length > 0.0f ? u[c] : 0.0f;
      f.e1[static_cast<std::size_t>(c)] = e1[c];
      f.e2[static_cast<std::size_t>(c)] = e2[c];
    }
    f.stations =
        std::clamp(static_cast<int>(std::lround(f.length / (0.04f * o.scale))), 2, kMaxStations);
    f.part = body_region_of_bone(bones[k]);
    const int carrier = bone_carrier(bones[k]);
    f.reach = (carrier == kPelvis || carrier == kNeck ? 0.35f : 0.2f) * o.scale;
    f.bins = static_cast<int>(std::ceil(f.reach / m.bin_m)) + 1;
    m.radius[k].assign(static_cast<std::size_t>(f.stations * kSectors), 0.03f * o.scale);
  }
  m.update_radius_range();
  for (const BoneFrame& f : m.frame) {
    m.lanes.ax.push_back(f.a[0]);
    m.lanes.ay.push_back(f.a[1]);
    m.lanes.az.push_back(f.a[2]);
    m.lanes.dx.push_back(f.u[0] * f.length);
    m.lanes.dy.push_back(f.u[1] * f.length);
    m.lanes.dz.push_back(f.u[2] * f.length);
    m.lanes.inv_dd.push_back(f.inv_dd);
  }
  return m;
}

void fit_radii(PartModel& model, std::span<const float> pos, std::span<const float> normal,
               std::span<const std::uint8_t> flat, std::span<const std::uint32_t> sample,
               std::span<const std::uint8_t> member, int thread_count) {
  const std::size_t bones = model.frame.size();
  std::vector<std::size_t> offset(bones + 1, 0);  // into the flat histogram
  for (std::size_t k = 0; k < bones; ++k)
    offset[k + 1] = offset[k] + static_cast<std::size_t>(model.frame[k].stations * kSectors *
                                                         model.frame[k].bins);
  std::vector<std::uint32_t> hist(offset.back(), 0);
  std::vector<std::uint32_t> bin_count(bones * kMaxStations * kSectors, 0);
  // The bones each Gaussian counts for: all in the first fit, those of its part after.
  std::vector<std::size_t> all_bones(bones);
  std::array<std::vector<std::size_t>, kBodyRegionCount + 1> part_bones;  // the last: none
  for (std::size_t k = 0; k < bones; ++k) {
    all_bones[k] = k;
    part_bones[static_cast<std::size_t>(model.frame[k].part)].push_back(k);
  }
  std::mutex merge;
  splatrig::detail::parallel_for(
      sample.size(), thread_count, kMinSamplesPerThread, [&](std::size_t begin, std::size_t end) {
        std::vector<std::uint32_t> h(hist.size(), 0), c(bin_count.size(), 0);
        std::vector<float> d2(bones);
        for (std::size_t q = begin; q < end; ++q) {
          const std::size_t i = sample[q];
          const float* p = &pos[3 * i];
          const bool has_normal = flat[i] != 0;
          if (member.empty()) segment_distances_squared(model.lanes, p, d2.data());  // all at once
          const std::vector<std::size_t>& counted =
              member.empty() ? all_bones
                             : part_bones[std::min<std::size_t>(member[i], kBodyRegionCount)];
          for (const std::size_t k : counted) {
            const BoneFrame& f = model.frame[k];
            const float dk = member.empty() ? d2[k] : segment_distance_squared(f, p);
            if (dk >= f.reach * f.reach) continue;
            const LocalCoords lc = local_coords(f, p, has_normal ? &normal[3 * i] : nullptr);
            if (lc.t < 0.0f || lc.t > 1.0f) continue;
            const int bin = static_cast<int>(lc.rho / model.bin_m);
            if (bin >= f.bins) continue;
            const int ti =
                std::min(static_cast<int>(lc.t * static_cast<float>(f.stations)), f.stations - 1);
            const int si = std::min(static_cast<int>(lc.sector), kSectors - 1);
            const float a2 = lc.align * lc.align;
            const std::uint32_t w =
                has_normal ? static_cast<std::uint32_t>(std::lround(kFlatWeight * a2 * a2))
                           : kRoundWeight;
            h[offset[k] + static_cast<std::size_t>((ti * kSectors + si) * f.bins + bin)] += w;
            ++c[(k * kMaxStations + static_cast<std::size_t>(ti)) * kSectors +
                static_cast<std::size_t>(si)];
          }
        }
        const std::lock_guard<std::mutex> lock(merge);
        for (std::size_t x = 0; x < h.size(); ++x) hist[x] += h[x];
        for (std::size_t x = 0; x < c.size(); ++x) bin_count[x] += c[x];
      });
  for (std::size_t k = 0; k < bones; ++k) {
    const BoneFrame& f = model.frame[k];
    std::vector<float>& r = model.radius[k];
    r.assign(static_cast<std::size_t>(f.stations * kSectors), std::nanf(""));
    std::vector<float> sm(static_cast<std::size_t>(f.bins));
    for (int a = 0; a < f.stations; ++a)
      for (int s = 0; s < kSectors; ++s) {
        if (bin_count[(k * kMaxStations + static_cast<std::size_t>(a)) * kSectors +
                      static_cast<std::size_t>(s)] < kMinPerBin)
          continue;
        const std::uint32_t* h =
            &hist[offset[k] + static_cast<std::size_t>((a * kSectors + s) * f.bins)];
        float top = 0.0f;
        for (int b = 0; b < f.bins; ++b) {
          const float left = b > 0 ? static_cast<float>(h[b - 1]) : 0.0f;
          const float right = b + 1 < f.bins ? static_cast<float>(h[b + 1]) : 0.0f;
          sm[static_cast<std::size_t>(b)] =
              0.25f * left + 0.5f * static_cast<float>(h[b]) + 0.25f * right;
          top = std::max(top, sm[static_cast<std::size_t>(b)]);
        }
        if (!(top > 0.0f)) continue;
        int peak = f.bins - 1;
        for (int b = 0; b < f.bins; ++b) {
          const float v = sm[static_cast<std::size_t>(b)];
          const bool up = b == 0 || v >= sm[static_cast<std::size_t>(b - 1)];
          const bool down = b + 1 >= f.bins || v >= sm[static_cast<std::size_t>(b + 1)];
          if (v >= kPeakShare * top && up && down) {
            peak = b;
            break;
          }
        }
        r[static_cast<std::size_t>(a * kSectors + s)] =
            (static_cast<float>(peak) + 0.5f) * model.bin_m;
      }
    fill_holes(r, f.stations, 6.0f * model.bin_m);
    median3x3(r, f.stations);
  }
  model.update_radius_range();
}

}  // namespace splatrig::rig::detail
