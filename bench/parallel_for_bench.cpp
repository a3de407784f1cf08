// The fork-join loop's own cost (core/parallel_for.h): a light per-element body (one
// multiply-add per float) over small and large ranges, so what is measured is mostly starting
// the chunks' threads and waiting for them. range(0) = elements, range(1) = threads (0: all).
// Real jobs that use it: BM_Transform (1M Gaussians), BM_SpzDecode, BM_PlyParseMemory.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "splatrig/core/parallel_for.h"

namespace {

constexpr std::size_t kMinChunk = 1024;

void BM_ParallelFor(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  std::vector<float> x(n, 1.0f);
  for (auto _ : state) {
    splatrig::detail::parallel_for(n, threads, kMinChunk, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) x[i] = x[i] * 0.999f + 0.001f;
    });
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
}
BENCHMARK(BM_ParallelFor)
    ->ArgsProduct({{4096, 65536, 1 << 20}, {0, 8}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
