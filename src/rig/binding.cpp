// Binding Gaussians to bones: a lane-parallel brute force over bones (34 or 35 of them, too few
// for a spatial index to pay), threaded over Gaussians, plus the nested-loop reference and
// binding.bin.
#include "splatrig/rig/binding.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "json_fields.h"
#include "rig_file_header.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/io/file_bytes.h"

namespace splatrig::rig {

namespace {

constexpr char kMagic[8] = {'S', 'P', 'R', 'G', 'B', 'I', 'N', 'D'};
constexpr detail::RigFileFormat kBindingFormat = {
    kMagic, 1, 2, "binding", "not a splatrig binding (magic \"SPRGBIND\" missing)"};
constexpr std::size_t kMinGaussiansPerThread = 8192;

// Per-bone constants, rounded once; both binders compute exactly these.
struct SegmentConstants {
  float ax, ay, az, dx, dy, dz, inv_dd;
};

SegmentConstants constants_of(const BoneSegment& s) {
  SegmentConstants c;
  c.ax = s.a.x();
  c.ay = s.a.y();
  c.az = s.a.z();
  c.dx = s.b.x() - s.a.x();
  c.dy = s.b.y() - s.a.y();
  c.dz = s.b.z() - s.a.z();
  const float dd = c.dx * c.dx + c.dy * c.dy + c.dz * c.dz;
  c.inv_dd = dd > 0.0f ? 1.0f / dd : 0.0f;
  return c;
}

// The one formula (see segment_distance_squared in the header), written once for both paths.
inline float distance_squared(float x, float y, float z, float ax, float ay, float az, float dx,
                              float dy, float dz, float inv_dd) {
  const float px = x - ax, py = y - ay, pz = z - az;
  float t = (px * dx + py * dy + pz * dz) * inv_dd;
  t = t < 0.0f ? 0.0f : t;
  t = t > 1.0f ? 1.0f : t;
  const float ex = px - t * dx, ey = py - t * dy, ez = pz - t * dz;
  return ex * ex + ey * ey + ez * ez;
}

Status check_inputs(std::span<const float> pos, std::span<const BoneSegment> bones, BoneSet set,
                    const BindOptions& options) {
  if (pos.size() % 3 != 0) return usage_error("bind: positions are not [N, 3]");
  if (bones.size() != bones_of(set).size())
    return usage_error("bind: " + std::to_string(bones.size()) +
                       " bone segments given, bone set \"" + bone_set_name(set) + "\" has " +
                       std::to_string(bones_of(set).size()));
  for (std::size_t k = 0; k < bones.size(); ++k)
    if (!bones[k].a.allFinite() || !bones[k].b.allFinite())
      return usage_error("bind: bone " + std::to_string(k) + " has a non-finite end");
  if (!(options.max_distance_m > 0.0f) || !std::isfinite(options.max_distance_m))
    return usage_error("bind: max distance must be a finite number > 0");
  return {};
}

Binding empty_binding(std::size_t n, std::size_t bone_count, BoneSet set) {
  Binding b;
  b.bone_set = set;
  b.bone_count = static_cast<std::uint32_t>(bone_count);
  b.bone.assign(n, kUnbound);
  return b;
}

// One Gaussian against every bone: the scalar form of the comparison loop.
inline std::uint16_t bind_one(float x, float y, float z, const SegmentConstants* seg,
                              int bone_count, float max_d2) {
  float best = INFINITY;
  int index = 0;
  for (int k = 0; k < bone_count; ++k) {
    const SegmentConstants& c = seg[k];
    const float d2 = distance_squared(x, y, z, c.ax, c.ay, c.az, c.dx, c.dy, c.dz, c.inv_dd);
    if (d2 < best) {
      best = d2;
      index = k;
    }
  }
  return best <= max_d2 ? static_cast<std::uint16_t>(index) : kUnbound;
}

#if defined(__SSE2__)
// Four Gaussians per vector, two vectors per step. Every operation is the scalar formula's, in
// the same order: max(0, t) and min(1, t) with these operand orders are exactly the scalar
// selects (NaN included), so the result equals bind_one() bit for bit.
struct Lanes {
  __m128 x, y, z, best;
  __m128i index;
};

inline void lanes_step(Lanes& l, const SegmentConstants& c, __m128i k) {
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
  const __m128 px = _mm_sub_ps(l.x, _mm_set1_ps(c.ax));
  const __m128 py = _mm_sub_ps(l.y, _mm_set1_ps(c.ay));
  const __m128 pz = _mm_sub_ps(l.z, _mm_set1_ps(c.az));
  const __m128 dx = _mm_set1_ps(c.dx), dy = _mm_set1_ps(c.dy), dz = _mm_set1_ps(c.dz);
  __m128 t = _mm_add_ps(_mm_add_ps(_mm_mul_ps(px, dx), _mm_mul_ps(py, dy)), _mm_mul_ps(pz, dz));
  t = _mm_mul_ps(t, _mm_set1_ps(c.inv_dd));
  t = _mm_max_ps(zero, t);  // 0 > t ? 0 : t
  t = _mm_min_ps(one, t);   // 1 < t ? 1 : t
  const __m128 ex = _mm_sub_ps(px, _mm_mul_ps(t, dx));
  const __m128 ey = _mm_sub_ps(py, _mm_mul_ps(t, dy));
  const __m128 ez = _mm_sub_ps(pz, _mm_mul_ps(t, dz));
  const __m128 d2 =
      _mm_add_ps(_mm_add_ps(_mm_mul_ps(ex, ex), _mm_mul_ps(ey, ey)), _mm_mul_ps(ez, ez));
  const __m128 better = _mm_cmplt_ps(d2, l.best);
  l.best = _mm_or_ps(_mm_and_ps(better, d2), _mm_andnot_ps(better, l.best));
  const __m128i b = _mm_castps_si128(better);
  l.index = _mm_or_si128(_mm_and_si128(b, k), _mm_andnot_si128(b, l.index));
}

inline void lanes_store(const Lanes& l, float max_d2, std::uint16_t* out) {
  alignas(16) float best[4];
  alignas(16) std::int32_t index[4];
  _mm_store_ps(best, l.best);
  _mm_store_si128(reinterpret_cast<__m128i*>(index), l.index);
  for (int i = 0; i < 4; ++i)
    out[i] = best[i] <= max_d2 ? static_cast<std::uint16_t>(index[i]) : kUnbound;
}

inline Lanes lanes_load(const float* pos) {  // 4 Gaussians, [4, 3]
  Lanes l;
  l.x = _mm_setr_ps(pos[0], pos[3], pos[6], pos[9]);
  l.y = _mm_setr_ps(pos[1], pos[4], pos[7], pos[10]);
  l.z = _mm_setr_ps(pos[2], pos[5], pos[8], pos[11]);
  l.best = _mm_set1_ps(INFINITY);
  l.index = _mm_setzero_si128();
  return l;
}
#endif

// Gaussians [begin, end).
void bind_range(const float* pos, const SegmentConstants* seg, int bone_count, float max_d2,
                std::uint16_t* out, std::size_t begin, std::size_t end) {
  std::size_t i = begin;
#if defined(__SSE2__)
  for (; i + 8 <= end; i += 8) {
    Lanes a = lanes_load(pos + i * 3);
    Lanes b = lanes_load(pos + (i + 4) * 3);
    for (int k = 0; k < bone_count; ++k) {
      const __m128i kv = _mm_set1_epi32(k);
      lanes_step(a, seg[k], kv);
      lanes_step(b, seg[k], kv);
    }
    lanes_store(a, max_d2, out + i);
    lanes_store(b, max_d2, out + i + 4);
  }
#endif
  for (; i < end; ++i)
    out[i] = bind_one(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2], seg, bone_count, max_d2);
}

}  // namespace

std::size_t Binding::unbound_count() const {
  return static_cast<std::size_t>(std::count(bone.begin(), bone.end(), kUnbound));
}

std::vector<std::size_t> Binding::counts_per_bone() const {
  std::vector<std::size_t> counts(bone_count, 0);
  for (std::uint16_t b : bone)
    if (b != kUnbound && b < bone_count) ++counts[b];
  return counts;
}

Status Binding::validate() const {
  const std::size_t expected = bones_of(bone_set).size();
  if (!is_bone_set(static_cast<std::uint32_t>(bone_set)))
    return format_error("binding: unknown bone set " +
                        std::to_string(static_cast<std::uint32_t>(bone_set)));
  if (bone_count != expected)
    return format_error("binding: bone count " + std::to_string(bone_count) + " but bone set \"" +
                        bone_set_name(bone_set) + "\" has " + std::to_string(expected));
  for (std::size_t i = 0; i < bone.size(); ++i)
    if (bone[i] != kUnbound && bone[i] >= bone_count)
      return format_error("binding: Gaussian " + std::to_string(i) + " has bone index " +
                          std::to_string(bone[i]) + ", out of range 0.." +
                          std::to_string(bone_count - 1));
  return {};
}

std::vector<BoneSegment> bone_segments(const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                                       BoneSet set) {
  std::vector<BoneSegment> out;
  for (const JointPair& b : bones_of(set))
    out.push_back({rest[b.a].cast<float>(), rest[b.b].cast<float>()});
  return out;
}

float segment_distance_squared(const Eigen::Vector3f& p, const BoneSegment& bone) {
  const SegmentConstants c = constants_of(bone);
  return distance_squared(p.x(), p.y(), p.z(), c.ax, c.ay, c.az, c.dx, c.dy, c.dz, c.inv_dd);
}

Result<Binding> bind_gaussians(std::span<const float> pos, std::span<const BoneSegment> bones,
                               BoneSet set, const BindOptions& options) {
  if (Status s = check_inputs(pos, bones, set, options); !s) return s;
  const std::size_t n = pos.size() / 3;
  Binding binding = empty_binding(n, bones.size(), set);
  std::vector<SegmentConstants> seg;
  seg.reserve(bones.size());
  for (const BoneSegment& b : bones) seg.push_back(constants_of(b));
  const float max_d2 = options.max_distance_m * options.max_distance_m;
  const int bone_count = static_cast<int>(seg.size());
  splatrig::detail::parallel_for(
      n, options.thread_count, kMinGaussiansPerThread, [&](std::size_t begin, std::size_t end) {
        bind_range(pos.data(), seg.data(), bone_count, max_d2, binding.bone.data(), begin, end);
      });
  return binding;
}

Result<Binding> bind_gaussians_reference(std::span<const float> pos,
                                         std::span<const BoneSegment> bones, BoneSet set,
                                         const BindOptions& options) {
  if (Status s = check_inputs(pos, bones, set, options); !s) return s;
  const std::size_t n = pos.size() / 3;
  Binding binding = empty_binding(n, bones.size(), set);
  const float max_d2 = options.max_distance_m * options.max_distance_m;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]);
    float best = INFINITY;
    std::size_t best_bone = 0;
    for (std::size_t k = 0; k < bones.size(); ++k) {
      const float d2 = segment_distance_squared(p, bones[k]);
      if (d2 < best) {
        best = d2;
        best_bone = k;
      }
    }
    if (best <= max_d2) binding.bone[i] = static_cast<std::uint16_t>(best_bone);
  }
  return binding;
}

Result<std::size_t> bind_within_reach(std::span<const float> pos,
                                      std::span<const BoneSegment> bones,
                                      std::span<const float> reach_m, Binding& binding) {
  if (pos.size() != 3 * binding.size() || bones.size() != binding.bone_count ||
      reach_m.size() != bones.size())
    return usage_error("bind: " + std::to_string(pos.size() / 3) + " positions, " +
                       std::to_string(bones.size()) + " bones and " +
                       std::to_string(reach_m.size()) + " reaches for a binding of " +
                       std::to_string(binding.size()) + " Gaussians on " +
                       std::to_string(binding.bone_count) + " bones");
  std::vector<SegmentConstants> seg;
  for (const BoneSegment& b : bones) seg.push_back(constants_of(b));
  std::size_t bound = 0;
  for (std::size_t i = 0; i < binding.size(); ++i) {
    if (binding.bone[i] != kUnbound) continue;
    float best = INFINITY;
    std::uint16_t best_k = kUnbound;
    for (std::size_t k = 0; k < seg.size(); ++k) {
      const SegmentConstants& c = seg[k];
      const float d2 = distance_squared(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2], c.ax, c.ay,
                                        c.az, c.dx, c.dy, c.dz, c.inv_dd);
      if (d2 < best && d2 <= reach_m[k] * reach_m[k]) {
        best = d2;
        best_k = static_cast<std::uint16_t>(k);
      }
    }
    if (best_k != kUnbound) {
      binding.bone[i] = best_k;
      ++bound;
    }
  }
  return bound;
}

// ---- binding.bin ----

std::vector<std::byte> binding_to_bytes(const Binding& binding) {
  std::vector<std::byte> out(kBindingHeaderBytes + 2 * binding.size());
  detail::put_rig_file_header(out.data(), kBindingFormat, binding.bone_set, binding.size(),
                              binding.bone_count);
  std::byte* p = out.data() + kBindingHeaderBytes;
  for (std::uint16_t b : binding.bone) {
    store_u16_le(p, b);
    p += 2;
  }
  return out;
}

Result<Binding> parse_binding_bin(std::span<const std::byte> bytes,
                                  const std::string& source_name) {
  auto fail = [&](std::uint64_t at, const std::string& what) -> Status {
    return format_error(what).with_file(source_name).at_byte(at);
  };
  Result<detail::RigFileHeader> h =
      detail::parse_rig_file_header(bytes, kBindingFormat, source_name);
  if (!h) return h.status();
  const std::uint32_t bone_count = h->bone_count;
  Binding binding;
  binding.bone_set = h->bone_set;
  binding.bone_count = bone_count;
  binding.bone.resize(static_cast<std::size_t>(h->count));
  const std::byte* p = bytes.data() + kBindingHeaderBytes;
  for (std::size_t i = 0; i < binding.bone.size(); ++i) {
    const std::uint16_t v = load_u16_le(p + 2 * i);
    if (v != kUnbound && v >= bone_count)
      return fail(kBindingHeaderBytes + 2 * i, "Gaussian " + std::to_string(i) + ": bone index " +
                                                   std::to_string(v) + " out of range");
    binding.bone[i] = v;
  }
  return binding;
}

Result<Binding> read_binding_bin(const std::string& path) {
  Result<io::FileBytes> bytes = io::FileBytes::open(path);
  if (!bytes) return bytes.status();
  return parse_binding_bin(bytes->bytes(), path);
}

Status write_binding_bin(const Binding& binding, const std::string& path) {
  if (Status s = binding.validate(); !s) return usage_error(s.message());
  return io::write_bytes_file_atomic(path, binding_to_bytes(binding), "binding");
}

Status write_binding_json(const Binding& binding, const std::string& path) {
  if (Status s = binding.validate(); !s) return usage_error(s.message());
  nlohmann::ordered_json j;
  j["format"] = "splatrig.binding/1";
  j["bone_set"] = bone_set_name(binding.bone_set);
  nlohmann::ordered_json bones = nlohmann::ordered_json::array();
  for (const JointPair& b : bones_of(binding.bone_set)) bones.push_back({b.a, b.b});
  j["bones"] = bones;
  j["gaussians"] = binding.size();
  j["unbound"] = binding.unbound_count();
  nlohmann::ordered_json map = nlohmann::ordered_json::array();
  for (std::uint16_t b : binding.bone) map.push_back(b == kUnbound ? -1 : static_cast<int>(b));
  j["bone_of_gaussian"] = map;
  return io::write_text_file_atomic(path, j.dump() + "\n", "binding JSON");
}

}  // namespace splatrig::rig
