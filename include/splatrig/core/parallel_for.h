// splatrig/core/parallel_for.h — a minimal fork-join parallel loop over an index range, for per-element jobs whose
// elements are independent (per-Gaussian transforms, per-row decoding). Used by core and io.
//
// Results are deterministic regardless of thread count as long as fn computes each element
// from that element alone: the range is only partitioned, never reduced. Chunk starts are
// multiples of kParallelForAlign so that a vectorised loop body meets the same head/tail split
// on every partition (a main-loop vs remainder split could otherwise round differently).
//
// The chunks run on one persistent pool of default_thread_count() - 1 threads (the calling thread
// takes part), started on first use and asleep between loops, instead of threads started per
// call. Which thread runs which chunk varies; the partition depends only on n, thread_count and
// min_chunk, so the results are the same bytes. (pthreadpool, which XNNPACK uses, was measured
// behind this loop too: 8-35 % slower on 1M-element jobs of a loaded 2-core machine.)
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>

namespace splatrig::detail {

inline constexpr std::size_t kParallelForAlign = 64;

// Worker count used for thread_count <= 0: one per hardware thread.
inline int default_thread_count() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

// Runs task(context, i) for every i in [0, count) on the shared pool and returns when all have
// finished; the calling thread takes part. From inside a task (a nested loop), or when the pool
// cannot be started, the tasks run one after another on the calling thread. Calls from several
// threads at once take turns. task must not throw.
void run_on_pool(std::size_t count, void (*task)(void* context, std::size_t i), void* context);

// Calls fn(begin, end) for contiguous chunks covering [0, n), one chunk per worker. Chunks hold
// at least min_chunk elements, so small jobs stay on the calling thread. thread_count <= 0 means
// default_thread_count(); a count above the pool's size gives as many chunks, run by the pool's
// threads in turn. fn must not throw.
template <class Fn>
void parallel_for(std::size_t n, int thread_count, std::size_t min_chunk, const Fn& fn) {
  if (n == 0) return;
  const std::size_t wanted =
      static_cast<std::size_t>(thread_count > 0 ? thread_count : default_thread_count());
  const std::size_t by_size = std::max<std::size_t>(1, n / std::max<std::size_t>(1, min_chunk));
  const std::size_t workers = std::min(wanted, by_size);
  if (workers <= 1) {
    fn(std::size_t{0}, n);
    return;
  }
  // Equal chunks rounded up to the alignment; the last one takes the remainder.
  std::size_t chunk = (n + workers - 1) / workers;
  chunk = (chunk + kParallelForAlign - 1) / kParallelForAlign * kParallelForAlign;
  struct Job {
    const Fn* fn;
    std::size_t n, chunk;
  } job{&fn, n, chunk};
  run_on_pool(
      (n + chunk - 1) / chunk,
      [](void* context, std::size_t i) {
        const Job& j = *static_cast<const Job*>(context);
        const std::size_t begin = i * j.chunk;
        (*j.fn)(begin, std::min(j.n, begin + j.chunk));
      },
      &job);
}

}  // namespace splatrig::detail
