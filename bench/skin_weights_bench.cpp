// Skin weights target: smooth weights for 1M Gaussians in <= 2 s on the 2-core dev machine (a 1M
// synthetic humanoid with its own joints as the skeleton, hard-bound with bind_gaussians), and
// weights.bin parsing for the same 1M.
#include <benchmark/benchmark.h>

#include "splatrig/rig/skin_weights.h"
#include "synthetic_person.h"

namespace {

using namespace splatrig;
using namespace splatrig::rig;

struct Input {
  const SyntheticHuman& human;
  const Skeleton& skeleton;
  Binding tree, mediapipe;
};

const Input& input() {
  static const Input in = [] {
    const bench::SyntheticPerson& p = bench::synthetic_person_1m();
    Input v{p.human, p.skeleton, {}, {}};
    const auto rest = rig_joint_positions(v.skeleton);
    v.tree = *bind_gaussians(v.human.cloud.pos, bone_segments(rest, BoneSet::kTree),
                             BoneSet::kTree);
    v.mediapipe = *bind_gaussians(v.human.cloud.pos, bone_segments(rest, BoneSet::kMediaPipe),
                                  BoneSet::kMediaPipe);
    return v;
  }();
  return in;
}

// range(0) = thread count (0: all), range(1) = bone set (0 mediapipe, 1 tree).
void BM_SmoothWeights(benchmark::State& state) {
  const Input& in = input();
  const Binding& hard = state.range(1) == 1 ? in.tree : in.mediapipe;
  const SmoothWeightOptions options{.thread_count = static_cast<int>(state.range(0))};
  std::size_t blended = 0;
  for (auto _ : state) {
    Result<SkinWeights> w = smooth_weights(in.human.cloud.pos, hard, in.skeleton, options);
    if (!w) {
      state.SkipWithError(w.status().to_string().c_str());
      break;
    }
    blended = 0;
    for (const auto& row : w->weight) blended += row[1] > 0.0f;
    benchmark::DoNotOptimize(w->weight.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * hard.size()));
  state.counters["blended"] = static_cast<double>(blended);
}
BENCHMARK(BM_SmoothWeights)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ParseWeightsBin(benchmark::State& state) {
  const Input& in = input();
  const std::vector<std::byte> bytes =
      weights_to_bytes(*smooth_weights(in.human.cloud.pos, in.tree, in.skeleton));
  for (auto _ : state) {
    Result<SkinWeights> w = parse_weights_bin(bytes, "bench.bin");
    if (!w) {
      state.SkipWithError(w.status().to_string().c_str());
      break;
    }
    benchmark::DoNotOptimize(w->weight.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * in.tree.size()));
}
BENCHMARK(BM_ParseWeightsBin)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
