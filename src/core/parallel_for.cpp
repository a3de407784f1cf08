// The shared pool behind parallel_for (parallel_for.h): threads started once, asleep on a
// condition variable between loops, each loop's tasks handed out through an atomic counter.
#include "splatrig/core/parallel_for.h"

#include <pthread.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <system_error>
#include <thread>

namespace splatrig::detail {

namespace {

// True on a thread while it runs a pool task: a loop inside one runs inline (the pool serves one
// loop at a time, and waiting for it from its own task would never return).
thread_local bool t_in_task = false;

class Pool {
 public:
  // Starts up to `threads` workers (fewer if the system refuses some).
  explicit Pool(std::size_t threads) {
    for (; size_ < threads; ++size_) {
      try {
        std::thread([this] { work(); }).detach();  // they live as long as the process
      } catch (const std::system_error&) {
        break;
      }
    }
  }

  std::size_t size() const { return size_; }

  void run(std::size_t count, void (*task)(void*, std::size_t), void* context) {
    std::lock_guard<std::mutex> turn(turn_);  // one loop at a time
    Loop loop{task, context, count};
    {
      std::lock_guard<std::mutex> lock(mutex_);
      loop_ = loop;
      next_.store(0, std::memory_order_relaxed);
      done_ = 0;
      ++generation_;
    }
    wake_.notify_all();
    const std::size_t mine = take_tasks(loop);
    std::unique_lock<std::mutex> lock(mutex_);
    done_ += mine;
    // Every task done and every worker that joined this loop out of it, so that none is left
    // taking indices when the next loop resets the counter.
    finished_.wait(lock, [&] { return done_ == count && active_ == 0; });
    loop_ = {};
  }

 private:
  struct Loop {
    void (*task)(void*, std::size_t) = nullptr;
    void* context = nullptr;
    std::size_t count = 0;
  };

  // Runs tasks of the loop until none is left; returns how many it ran.
  std::size_t take_tasks(const Loop& loop) {
    std::size_t ran = 0;
    t_in_task = true;
    for (;;) {
      const std::size_t i = next_.fetch_add(1, std::memory_order_relaxed);
      if (i >= loop.count) break;
      loop.task(loop.context, i);
      ++ran;
    }
    t_in_task = false;
    return ran;
  }

  void work() {
    std::uint64_t seen = 0;
    for (;;) {
      Loop loop;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return generation_ != seen && loop_.task != nullptr; });
        seen = generation_;
        loop = loop_;
        ++active_;
      }
      const std::size_t ran = take_tasks(loop);
      std::lock_guard<std::mutex> lock(mutex_);
      done_ += ran;
      --active_;
      if (done_ == loop.count && active_ == 0) finished_.notify_one();
    }
  }

  std::size_t size_ = 0;  // workers started
  std::mutex turn_;
  std::mutex mutex_;  // guards what follows but next_
  std::condition_variable wake_, finished_;
  std::uint64_t generation_ = 0;
  Loop loop_;
  std::size_t done_ = 0, active_ = 0;
  std::atomic<std::size_t> next_{0};
};

// The pool, made on first use and never destroyed (its threads sleep until the process ends).
// Plain pthread state so that a forked child can reset it: after fork() only the forking thread
// exists, so the child abandons the parent's pool and makes its own on first use.
pthread_mutex_t g_mutex = PTHREAD_MUTEX_INITIALIZER;
Pool* g_pool = nullptr;

void forget_pool_in_child() {
  g_mutex = PTHREAD_MUTEX_INITIALIZER;
  g_pool = nullptr;
}

Pool* shared_pool() {
  pthread_mutex_lock(&g_mutex);
  if (g_pool == nullptr) {
    static const bool at_fork = pthread_atfork(nullptr, nullptr, forget_pool_in_child) == 0;
    (void)at_fork;
    const int threads = default_thread_count();
    g_pool = new Pool(threads > 1 ? static_cast<std::size_t>(threads - 1) : 0);
  }
  Pool* pool = g_pool;
  pthread_mutex_unlock(&g_mutex);
  return pool;
}

}  // namespace

void run_on_pool(std::size_t count, void (*task)(void* context, std::size_t i), void* context) {
  Pool* pool = count > 1 && !t_in_task ? shared_pool() : nullptr;
  if (pool == nullptr || pool->size() == 0) {
    for (std::size_t i = 0; i < count; ++i) task(context, i);
    return;
  }
  pool->run(count, task, context);
}

}  // namespace splatrig::detail
