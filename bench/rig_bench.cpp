// Rig targets: binding 1M Gaussians to the 34 tree bones within 30 ms (2 cores), and posing 1M
// SH3 Gaussians with every joint moved within 3x a memcpy of the cloud (BM_Memcpy in
// transform_bench.cpp copies the same cloud: --benchmark_filter='PoseAllJoints|Memcpy' prints
// both). Export: the rigged 1M SH3 avatar with a 300-frame motion as a GLB (splats, skin,
// animation) against writing its INRIA ply (the bound: at most 2x).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "splatrig/core/synthetic_cloud.h"
#include "splatrig/handoff/gltf_avatar.h"
#include "splatrig/io/inria_ply.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skin_weights.h"

namespace {

using namespace splatrig;
using namespace splatrig::rig;

constexpr std::size_t kGaussians = 1'000'000;

// A 1.7 m T-pose skeleton whose bones pass through the synthetic cloud's ellipsoid person.
Skeleton bench_skeleton() {
  Skeleton s = Skeleton::with_mediapipe_connections();
  auto both = [&](int left, double x, double y, double z) {
    s.position[left] = Eigen::Vector3d(x, y, z);
    s.position[left + 1] = Eigen::Vector3d(-x, y, z);
  };
  s.position[0] = {0, 1.62, 0.10};
  for (int f = 1; f <= 6; ++f)
    s.position[f] = {(f <= 3 ? 1 : -1) * 0.015 * ((f - 1) % 3 + 1), 1.65, 0.09};
  both(7, 0.075, 1.63, 0.0);
  both(9, 0.025, 1.58, 0.085);
  both(11, 0.20, 1.45, 0.0);
  both(13, 0.48, 1.45, 0.0);
  both(15, 0.74, 1.45, 0.0);
  both(17, 0.82, 1.45, -0.03);
  both(19, 0.84, 1.45, 0.02);
  both(21, 0.79, 1.45, 0.05);
  both(23, 0.10, 0.95, 0.0);
  both(25, 0.10, 0.50, 0.01);
  both(27, 0.10, 0.08, 0.0);
  both(29, 0.10, 0.02, -0.05);
  both(31, 0.10, 0.02, 0.15);
  return s;
}

const GaussianCloud& source_cloud() {
  static const GaussianCloud c = make_synthetic_cloud({.count = kGaussians, .sh_degree = 3});
  return c;
}

const std::array<Eigen::Vector3d, kRigJointCount>& rest() {
  static const auto r = rig_joint_positions(bench_skeleton());
  return r;
}

const Binding& bench_binding() {
  static const Binding b =
      *bind_gaussians(source_cloud().pos, bone_segments(rest(), BoneSet::kTree), BoneSet::kTree,
                      {.max_distance_m = 10.0f, .thread_count = 0});
  return b;
}

// The cloud and binding grouped by bone, as a rig directory stores them.
struct Sorted {
  GaussianCloud cloud;
  Binding binding;
};
const Sorted& sorted_rig() {
  static const Sorted s = [] {
    Sorted out{source_cloud(), bench_binding()};
    (void)sort_by_bone(out.cloud, out.binding);
    return out;
  }();
  return s;
}

// range(0) = thread count (0: all).
void BM_BindTree(benchmark::State& state) {
  const GaussianCloud& cloud = source_cloud();
  const std::vector<BoneSegment> seg = bone_segments(rest(), BoneSet::kTree);
  const BindOptions options{.max_distance_m = 0.25f,
                            .thread_count = static_cast<int>(state.range(0))};
  std::size_t unbound = 0;
  for (auto _ : state) {
    Result<Binding> b = bind_gaussians(cloud.pos, seg, BoneSet::kTree, options);
    if (!b) state.SkipWithError(b.status().to_string().c_str());
    unbound = b->unbound_count();
    benchmark::DoNotOptimize(b->bone.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
  state.counters["unbound"] = static_cast<double>(unbound);
}
BENCHMARK(BM_BindTree)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BindReference(benchmark::State& state) {
  const GaussianCloud& cloud = source_cloud();
  const std::vector<BoneSegment> seg = bone_segments(rest(), BoneSet::kTree);
  for (auto _ : state) {
    Result<Binding> b = bind_gaussians_reference(cloud.pos, seg, BoneSet::kTree, {});
    benchmark::DoNotOptimize(b->bone.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
}
BENCHMARK(BM_BindReference)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// Every joint moved. Each iteration restores the rest arrays by memcpy outside the timed region
// (PauseTiming) and times only the posing. range(0) = thread count; range(1) = 1: the cloud sorted
// by bone (what a rig directory holds), 0: the synthetic cloud's arbitrary order.
void BM_PoseAllJoints(benchmark::State& state) {
  const bool sorted = state.range(1) != 0;
  const GaussianCloud& src = sorted ? sorted_rig().cloud : source_cloud();
  const Binding& binding = sorted ? sorted_rig().binding : bench_binding();
  GaussianCloud cloud = src;
  std::vector<RotationCommand> commands;
  for (int j = 0; j < kRigJointCount; ++j)
    commands.push_back({j, Eigen::Vector3d(0.3 * j - 4, 1, 0.5).normalized(), 5.0 + j, 0});
  const Pose pose = *pose_from_commands(commands);
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    std::memcpy(cloud.pos.data(), src.pos.data(), src.pos.size() * sizeof(float));
    std::memcpy(cloud.quat_wxyz.data(), src.quat_wxyz.data(), src.quat_wxyz.size() * sizeof(float));
    std::memcpy(cloud.sh_rest.data(), src.sh_rest.data(), src.sh_rest.size() * sizeof(float));
    if (!src.normal.empty())
      std::memcpy(cloud.normal.data(), src.normal.data(), src.normal.size() * sizeof(float));
    state.ResumeTiming();
    const Status s = apply_pose(cloud, binding, rest(), pose, threads);
    if (!s) state.SkipWithError(s.to_string().c_str());
    benchmark::DoNotOptimize(cloud.sh_rest.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * src.byte_size()));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * src.size()));
  state.counters["unbound"] = static_cast<double>(binding.unbound_count());
}
BENCHMARK(BM_PoseAllJoints)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Writes to /dev/null; the motion turns a shoulder, an elbow, the spine and a knee every frame.
void BM_ExportGlb(benchmark::State& state) {
  static const RigData rig = [] {
    RigData r;
    r.avatar = source_cloud();
    r.skeleton = bench_skeleton();
    r.binding = bench_binding();
    r.weights = SkinWeights::from_hard(r.binding);
    return r;
  }();
  handoff::NamedMotion motion{"bench", {}};
  motion.motion.fps = 30;
  for (int f = 0; f < 300; ++f) {
    const double a = 60.0 * std::sin(f * 0.05);
    motion::MotionFrame frame;
    frame.commands = {
        {.joint = 11, .axis = Eigen::Vector3d::UnitZ(), .angle_deg = a, .axis_name = 0},
        {.joint = 13, .axis = Eigen::Vector3d::UnitX(), .angle_deg = a / 2, .axis_name = 0},
        {.joint = kSpine, .axis = Eigen::Vector3d::UnitX(), .angle_deg = a / 6, .axis_name = 0},
        {.joint = 25, .axis = Eigen::Vector3d::UnitX(), .angle_deg = a / 3, .axis_name = 0}};
    motion.motion.frames.push_back(frame);
  }
  std::FILE* sink = std::fopen("/dev/null", "wb");
  for (auto _ : state)
    if (!handoff::write_gltf_avatar(rig, std::span(&motion, 1), {}, sink, true))
      state.SkipWithError("export failed");
  std::fclose(sink);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kGaussians));
}
BENCHMARK(BM_ExportGlb)->Unit(benchmark::kMillisecond)->UseRealTime();

// The baseline: the same avatar as an INRIA ply.
void BM_ExportPlyBaseline(benchmark::State& state) {
  std::FILE* sink = std::fopen("/dev/null", "wb");
  for (auto _ : state)
    if (!io::write_inria_ply(source_cloud(), sink)) state.SkipWithError("write failed");
  std::fclose(sink);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kGaussians));
}
BENCHMARK(BM_ExportPlyBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
