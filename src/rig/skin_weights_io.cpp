// SkinWeights checks, conversions, and weights.bin.
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "rig_file_header.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::rig {

namespace {

constexpr char kMagic[8] = {'S', 'P', 'R', 'G', 'W', 'G', 'T', 'S'};
constexpr detail::RigFileFormat kWeightsFormat = {
    kMagic, 1, 24, "skin weights", "not splatrig skin weights (magic \"SPRGWGTS\" missing)"};
constexpr float kSumTolerance = 1e-3f;

using BoneSlots = std::array<std::uint16_t, kMaxBonesPerGaussian>;
using WeightSlots = std::array<float, kMaxBonesPerGaussian>;

// Why one Gaussian's slots are invalid, or "" when they are fine; `slot` gets the bad slot (for
// the byte offset), 0 when the problem is the Gaussian as a whole.
std::string check_slots(const BoneSlots& bone, const WeightSlots& weight, std::uint32_t bone_count,
                        int* slot) {
  *slot = 0;
  if (bone[0] == kUnbound) {
    for (int k = 0; k < kMaxBonesPerGaussian; ++k) {
      *slot = k;
      if (bone[k] != kUnbound)
        return "unbound (slot 0 is 0xFFFF) but slot " + std::to_string(k) + " names bone " +
               std::to_string(bone[k]);
      if (std::bit_cast<std::uint32_t>(weight[k]) != 0u)
        return "unbound but slot " + std::to_string(k) + " has a weight";
    }
    return {};
  }
  float sum = 0.0f;
  for (int k = 0; k < kMaxBonesPerGaussian; ++k) {
    *slot = k;
    if (bone[k] >= bone_count)
      return "slot " + std::to_string(k) + ": bone index " + std::to_string(bone[k]) +
             " out of range 0.." + std::to_string(bone_count - 1);
    const float w = weight[k];
    if (!std::isfinite(w) || w < 0.0f || w > 1.0f)
      return "slot " + std::to_string(k) + ": weight " + std::to_string(w) + " not in [0, 1]";
    if (k > 0 && w > weight[k - 1])
      return "slot " + std::to_string(k) + ": weights not sorted by falling weight";
    if (w == 0.0f && bone[k] != bone[0])
      return "slot " + std::to_string(k) + ": unused slot names bone " + std::to_string(bone[k]) +
             ", not slot 0's bone " + std::to_string(bone[0]);
    sum += w;
  }
  *slot = 0;
  if (!(std::fabs(sum - 1.0f) <= kSumTolerance))
    return "weights sum to " + std::to_string(sum) + ", not 1";
  return {};
}

}  // namespace

std::size_t SkinWeights::unbound_count() const {
  std::size_t n = 0;
  for (const BoneSlots& b : bone) n += b[0] == kUnbound;
  return n;
}

Status SkinWeights::validate() const {
  if (!is_bone_set(static_cast<std::uint32_t>(bone_set)))
    return format_error("skin weights: unknown bone set " +
                        std::to_string(static_cast<std::uint32_t>(bone_set)));
  const std::size_t expected = bones_of(bone_set).size();
  if (bone_count != expected)
    return format_error("skin weights: bone count " + std::to_string(bone_count) +
                        " but bone set \"" + bone_set_name(bone_set) + "\" has " +
                        std::to_string(expected));
  if (bone.size() != weight.size())
    return format_error("skin weights: " + std::to_string(bone.size()) + " bone rows but " +
                        std::to_string(weight.size()) + " weight rows");
  for (std::size_t i = 0; i < bone.size(); ++i) {
    int slot = 0;
    const std::string why = check_slots(bone[i], weight[i], bone_count, &slot);
    if (!why.empty())
      return format_error("skin weights: Gaussian " + std::to_string(i) + ": " + why);
  }
  return {};
}

SkinWeights SkinWeights::from_hard(const Binding& binding) {
  SkinWeights w;
  w.bone_set = binding.bone_set;
  w.bone_count = binding.bone_count;
  w.bone.resize(binding.size());
  w.weight.resize(binding.size());
  for (std::size_t i = 0; i < binding.size(); ++i) {
    const std::uint16_t b = binding.bone[i];
    w.bone[i] = {b, b, b, b};
    w.weight[i] = {b == kUnbound ? 0.0f : 1.0f, 0.0f, 0.0f, 0.0f};
  }
  return w;
}

Binding SkinWeights::dominant() const {
  Binding b;
  b.bone_set = bone_set;
  b.bone_count = bone_count;
  b.bone.resize(size());
  for (std::size_t i = 0; i < size(); ++i) b.bone[i] = bone[i][0];
  return b;
}

// ---- weights.bin ----

std::vector<std::byte> weights_to_bytes(const SkinWeights& weights) {
  const std::size_t n = weights.size();
  std::vector<std::byte> out(kWeightsHeaderBytes + 24 * n);
  detail::put_rig_file_header(out.data(), kWeightsFormat, weights.bone_set, n, weights.bone_count);
  std::byte* p = out.data() + kWeightsHeaderBytes;
  for (const BoneSlots& b : weights.bone)
    for (std::uint16_t v : b) {
      store_u16_le(p, v);
      p += 2;
    }
  for (const WeightSlots& w : weights.weight)
    for (float v : w) {
      store_f32_le(p, v);
      p += 4;
    }
  return out;
}

Result<SkinWeights> parse_weights_bin(std::span<const std::byte> bytes,
                                      const std::string& source_name) {
  auto fail = [&](std::uint64_t at, const std::string& what) -> Status {
    return format_error(what).with_file(source_name).at_byte(at);
  };
  Result<detail::RigFileHeader> h =
      detail::parse_rig_file_header(bytes, kWeightsFormat, source_name);
  if (!h) return h.status();
  const std::uint32_t bone_count = h->bone_count;
  SkinWeights w;
  w.bone_set = h->bone_set;
  w.bone_count = bone_count;
  w.bone.resize(static_cast<std::size_t>(h->count));
  w.weight.resize(static_cast<std::size_t>(h->count));
  const std::byte* bp = bytes.data() + kWeightsHeaderBytes;
  const std::size_t weight_offset = kWeightsHeaderBytes + 8 * w.size();
  const std::byte* wp = bytes.data() + weight_offset;
  for (std::size_t i = 0; i < w.size(); ++i) {
    for (int k = 0; k < kMaxBonesPerGaussian; ++k) {
      const std::byte* q = bp + 8 * i + 2 * static_cast<std::size_t>(k);
      w.bone[i][k] = load_u16_le(q);
      w.weight[i][k] = load_f32_le(wp + 16 * i + 4 * static_cast<std::size_t>(k));
    }
    int slot = 0;
    const std::string why = check_slots(w.bone[i], w.weight[i], bone_count, &slot);
    if (!why.empty()) {
      // Point at the bone slot for index problems, at the weight slot otherwise.
      const bool index_problem = why.find("bone") != std::string::npos;
      const std::uint64_t at =
          index_problem ? kWeightsHeaderBytes + 8 * i + 2 * static_cast<std::size_t>(slot)
                        : weight_offset + 16 * i + 4 * static_cast<std::size_t>(slot);
      return fail(at, "Gaussian " + std::to_string(i) + ": " + why);
    }
  }
  return w;
}

Result<SkinWeights> read_weights_bin(const std::string& path) {
  Result<io::FileBytes> bytes = io::FileBytes::open(path);
  if (!bytes) return bytes.status();
  return parse_weights_bin(bytes->bytes(), path);
}

Status write_weights_bin(const SkinWeights& weights, const std::string& path) {
  if (Status s = weights.validate(); !s) return usage_error(s.message());
  return io::write_bytes_file_atomic(path, weights_to_bytes(weights), "skin weights");
}

}  // namespace splatrig::rig
