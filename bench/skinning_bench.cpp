// Smooth skinning of 1M SH3 Gaussians, 4 bones each (weights 0.4 / 0.3 / 0.2 / 0.1 over random
// tree bones, random rigid bone transforms), LBS and DQS. Targets: DQS within 4x (issue 8) and
// LBS within 3x (issue 14) the time of a memcpy of the cloud, which is BM_Memcpy in
// transform_bench.cpp (the same 1M SH3 synthetic cloud): --benchmark_filter='Skinning|Memcpy'
// prints both. Bytes/s are over cloud.byte_size(), items/s in Gaussians, as there. BM_ShRotateQuat
// times the blended SH rotation alone (the largest share of DQS).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <span>

#include "splatrig/core/sh_rotation.h"
#include "splatrig/core/synthetic_cloud.h"
#include "splatrig/rig/skinning.h"

namespace {

using namespace splatrig;
using namespace splatrig::rig;

constexpr std::size_t kGaussians = 1'000'000;

const GaussianCloud& source_cloud() {
  static const GaussianCloud c = make_synthetic_cloud({.count = kGaussians, .sh_degree = 3});
  return c;
}

std::uint32_t tree_bones() {
  return static_cast<std::uint32_t>(bones_of(BoneSet::kTree).size());
}

const SkinWeights& bench_weights() {
  static const SkinWeights w = [] {
    SkinWeights out;
    out.bone_set = BoneSet::kTree;
    out.bone_count = tree_bones();
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pick(0, static_cast<int>(tree_bones()) - 1);
    out.bone.resize(kGaussians);
    out.weight.assign(kGaussians, {0.4f, 0.3f, 0.2f, 0.1f});
    for (auto& b : out.bone) {
      for (int s = 0; s < kMaxBonesPerGaussian; ++s) {
        bool dup = true;
        while (dup) {
          b[s] = static_cast<std::uint16_t>(pick(rng));
          dup = false;
          for (int k = 0; k < s; ++k) dup = dup || b[k] == b[s];
        }
      }
    }
    return out;
  }();
  return w;
}

std::vector<RigidTransform> bench_bones() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<RigidTransform> xf(tree_bones());
  for (RigidTransform& t : xf) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    t.rotation = Eigen::AngleAxisd(1.5 * u(rng), axis).toRotationMatrix();
    t.quat = Eigen::Quaterniond(t.rotation);
    t.translation = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.2;
    t.identity = false;
  }
  return xf;
}

// range(0) = mode (1 lbs, 2 dqs), range(1) = thread count (0: all). The rest arrays are restored
// by memcpy outside the timed region.
void BM_Skinning(benchmark::State& state) {
  const Skinning mode = state.range(0) == 1 ? Skinning::kLinear : Skinning::kDualQuaternion;
  const int threads = static_cast<int>(state.range(1));
  const GaussianCloud& src = source_cloud();
  const SkinWeights& weights = bench_weights();
  const std::vector<RigidTransform> xf = bench_bones();
  GaussianCloud cloud = src;
  auto copy = [](FloatArray& to, const FloatArray& from) {
    if (!from.empty()) std::memcpy(to.data(), from.data(), from.size() * sizeof(float));
  };
  for (auto _ : state) {
    state.PauseTiming();
    copy(cloud.pos, src.pos);
    copy(cloud.log_scale, src.log_scale);
    copy(cloud.quat_wxyz, src.quat_wxyz);
    copy(cloud.sh_rest, src.sh_rest);
    copy(cloud.normal, src.normal);
    state.ResumeTiming();
    const Status s = apply_skinning(cloud, weights, xf, mode, threads);
    if (!s) state.SkipWithError(s.to_string().c_str());
    benchmark::DoNotOptimize(cloud.sh_rest.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(skinning_name(mode));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * src.byte_size()));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * src.size()));
}
BENCHMARK(BM_Skinning)
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The per-Gaussian SH kernel of blended skinning alone: 1M SH3 sh_rest blocks, each rotated by
// its own random quaternion (make_sh_quat_rotations + rotate_sh_rest_each, in blocks of 128 as the
// skinning does). Bytes/s over sh_rest only.
void BM_ShRotateQuat(benchmark::State& state) {
  const GaussianCloud& src = source_cloud();
  std::vector<std::array<float, 4>> quat(src.size());
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (auto& q : quat) {
    q = {n(rng), n(rng), n(rng), n(rng)};
    const float len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (float& v : q) v /= len;
  }
  FloatArray sh = src.sh_rest;
  const std::size_t stride = static_cast<std::size_t>(src.rest_count()) * 3;
  constexpr std::size_t kBlock = 128;
  std::array<ShQuatRotation, kBlock> rot;
  std::array<float*, kBlock> block;
  for (auto _ : state) {
    for (std::size_t g = 0; g < src.size(); g += kBlock) {
      const std::size_t count = std::min(kBlock, src.size() - g);
      make_sh_quat_rotations(std::span(quat).subspan(g, count), std::span(rot).first(count));
      for (std::size_t j = 0; j < count; ++j) block[j] = sh.data() + (g + j) * stride;
      rotate_sh_rest_each(std::span(rot).first(count), src.sh_degree,
                          std::span(block).first(count));
    }
    benchmark::DoNotOptimize(sh.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(
      static_cast<int64_t>(state.iterations() * src.sh_rest.size() * sizeof(float)));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * src.size()));
}
BENCHMARK(BM_ShRotateQuat)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
