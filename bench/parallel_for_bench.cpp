// The parallel loop's own cost (core/parallel_for.h, on the shared pool) against threads started
// per call (BM_ThreadsPerCall, the loop it replaced): a light per-element body (one
// multiply-add per float) over small and large ranges, so what is measured is mostly starting
// the chunks' threads and waiting for them. range(0) = elements, range(1) = threads (0: all).
// Real jobs that use it: BM_Transform (1M Gaussians), BM_SpzDecode, BM_PlyParseMemory.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstddef>
#include <thread>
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

// The baseline parallel_for replaced: the same partition, a thread started per chunk on every
// call and joined (what core did before the shared pool).
template <class Fn>
void threads_per_call(std::size_t n, int thread_count, std::size_t min_chunk, const Fn& fn) {
  const std::size_t wanted = static_cast<std::size_t>(
      thread_count > 0 ? thread_count : splatrig::detail::default_thread_count());
  const std::size_t workers = std::min(wanted, std::max<std::size_t>(1, n / min_chunk));
  if (workers <= 1) return fn(std::size_t{0}, n);
  std::size_t chunk = (n + workers - 1) / workers;
  chunk = (chunk + 63) / 64 * 64;
  std::vector<std::thread> threads;
  for (std::size_t begin = chunk; begin < n; begin += chunk)
    threads.emplace_back([&fn, begin, n, chunk] { fn(begin, std::min(n, begin + chunk)); });
  fn(std::size_t{0}, std::min(n, chunk));
  for (std::thread& t : threads) t.join();
}

void BM_ThreadsPerCall(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  std::vector<float> x(n, 1.0f);
  for (auto _ : state) {
    threads_per_call(n, threads, kMinChunk, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) x[i] = x[i] * 0.999f + 0.001f;
    });
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
}
BENCHMARK(BM_ThreadsPerCall)
    ->ArgsProduct({{4096, 65536, 1 << 20}, {0, 8}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
