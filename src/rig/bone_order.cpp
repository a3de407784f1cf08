// Grouping a cloud's Gaussians by bone (a counting sort, stable).
#include <cstring>

#include "splatrig/rig/binding.h"

namespace splatrig::rig {

namespace {

// out[i * width ..] = in[order[i] * width ..] for every row.
void permute_rows(FloatArray& a, std::size_t width, const std::vector<std::uint32_t>& order) {
  if (a.empty()) return;
  FloatArray out(a.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    std::memcpy(out.data() + i * width, a.data() + order[i] * width, width * sizeof(float));
  a.swap(out);
}

}  // namespace

Result<std::vector<std::uint32_t>> sort_by_bone(GaussianCloud& cloud, Binding& binding) {
  if (Status s = cloud.validate(); !s) return usage_error(s.message());
  if (binding.size() != cloud.size())
    return usage_error("sort: the binding has " + std::to_string(binding.size()) +
                       " Gaussians, the cloud " + std::to_string(cloud.size()));
  if (cloud.size() > 0xFFFFFFFFu) return usage_error("sort: more than 2^32 Gaussians");
  // Buckets 0..bone_count-1, then one for unbound (and any out-of-range index).
  const std::size_t buckets = static_cast<std::size_t>(binding.bone_count) + 1;
  auto bucket_of = [&](std::uint16_t b) {
    return b < binding.bone_count ? static_cast<std::size_t>(b) : buckets - 1;
  };
  std::vector<std::size_t> start(buckets + 1, 0);
  for (std::uint16_t b : binding.bone) ++start[bucket_of(b) + 1];
  for (std::size_t k = 0; k < buckets; ++k) start[k + 1] += start[k];
  std::vector<std::uint32_t> order(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    order[start[bucket_of(binding.bone[i])]++] = static_cast<std::uint32_t>(i);

  const std::size_t k = static_cast<std::size_t>(cloud.rest_count()) * 3;
  permute_rows(cloud.pos, 3, order);
  permute_rows(cloud.log_scale, 3, order);
  permute_rows(cloud.quat_wxyz, 4, order);
  permute_rows(cloud.opacity_logit, 1, order);
  permute_rows(cloud.sh_dc, 3, order);
  if (k > 0) permute_rows(cloud.sh_rest, k, order);
  permute_rows(cloud.normal, 3, order);
  std::vector<std::uint16_t> bones(binding.size());
  for (std::size_t i = 0; i < order.size(); ++i) bones[i] = binding.bone[order[i]];
  binding.bone.swap(bones);
  return order;
}

}  // namespace splatrig::rig
