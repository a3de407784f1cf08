// parallel_for: the documented partition for every thread count (what keeps results the same
// bytes), every element once, nested loops and concurrent callers.
#include "splatrig/core/parallel_for.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace splatrig::detail {
namespace {

using Chunks = std::vector<std::pair<std::size_t, std::size_t>>;

// The chunks parallel_for hands out, sorted.
Chunks chunks_of(std::size_t n, int threads, std::size_t min_chunk) {
  std::mutex m;
  Chunks out;
  parallel_for(n, threads, min_chunk, [&](std::size_t b, std::size_t e) {
    std::lock_guard<std::mutex> lock(m);
    out.emplace_back(b, e);
  });
  std::sort(out.begin(), out.end());
  return out;
}

// The documented partition: min(threads, n / min_chunk) workers, equal chunks rounded up to
// kParallelForAlign, the last one the remainder.
Chunks expected_chunks(std::size_t n, int threads, std::size_t min_chunk) {
  const std::size_t wanted =
      static_cast<std::size_t>(threads > 0 ? threads : default_thread_count());
  const std::size_t workers =
      std::min(wanted, std::max<std::size_t>(1, n / std::max<std::size_t>(1, min_chunk)));
  if (n == 0) return {};
  if (workers <= 1) return {{0, n}};
  std::size_t chunk = (n + workers - 1) / workers;
  chunk = (chunk + kParallelForAlign - 1) / kParallelForAlign * kParallelForAlign;
  Chunks out;
  for (std::size_t b = 0; b < n; b += chunk) out.emplace_back(b, std::min(n, b + chunk));
  return out;
}

TEST(ParallelFor, ChunksAreTheDocumentedPartitionForEveryThreadCount) {
  for (std::size_t n : {0u, 1u, 63u, 64u, 1000u, 4096u, 100001u})
    for (int threads : {0, 1, 2, 3, 7, 64})
      for (std::size_t min_chunk : {1u, 100u, 4096u}) {
        SCOPED_TRACE(::testing::Message()
                     << "n " << n << " threads " << threads << " min_chunk " << min_chunk);
        EXPECT_EQ(chunks_of(n, threads, min_chunk), expected_chunks(n, threads, min_chunk));
      }
}

TEST(ParallelFor, EveryElementOnceWithNestedLoops) {
  std::vector<std::atomic<int>> hits(50000);
  parallel_for(hits.size(), 8, 64, [&](std::size_t b, std::size_t e) {
    // A loop inside a loop covers its part of the range.
    parallel_for(e - b, 4, 16, [&](std::size_t ib, std::size_t ie) {
      for (std::size_t i = b + ib; i < b + ie; ++i) hits[i].fetch_add(1);
    });
  });
  for (std::size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 1) << i;
}

TEST(ParallelFor, ConcurrentCallers) {
  constexpr std::size_t kN = 20000;
  std::vector<std::vector<int>> out(4, std::vector<int>(kN, 0));
  std::vector<std::thread> callers;
  for (std::size_t t = 0; t < out.size(); ++t)
    callers.emplace_back([&, t] {
      for (int round = 0; round < 20; ++round)
        parallel_for(kN, 3, 128, [&](std::size_t b, std::size_t e) {
          for (std::size_t i = b; i < e; ++i) out[t][i] += 1;
        });
    });
  for (std::thread& c : callers) c.join();
  for (const auto& v : out) EXPECT_EQ(std::count(v.begin(), v.end(), 20), static_cast<long>(kN));
}

// The pool's threads do not survive fork(): a child makes its own pool on first use.
TEST(ParallelFor, WorksInAForkedChild) {
  std::vector<int> v(10000, 0);
  parallel_for(v.size(), 0, 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) v[i] = 1;
  });
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::vector<int> w(10000, 0);
    parallel_for(w.size(), 0, 64, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) w[i] = 2;
    });
    _exit(std::count(w.begin(), w.end(), 2) == 10000 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

// Tasks on the pool: every index once, more tasks than threads.
TEST(RunOnPool, EveryTaskOnce) {
  std::vector<std::atomic<int>> hits(37);
  run_on_pool(hits.size(), [](void* c, std::size_t i) {
    (*static_cast<std::vector<std::atomic<int>>*>(c))[i].fetch_add(1);
  }, &hits);
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
}

}  // namespace
}  // namespace splatrig::detail
