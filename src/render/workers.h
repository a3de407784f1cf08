// src/render/workers.h — a fixed number of workers on the shared pool, for stages that balance
// their own work (an atomic tile counter) rather than split a range evenly.
#pragma once

#include <cstddef>

#include "splatrig/core/parallel_for.h"

namespace splatrig::render::cpu {

// Worker count for a RenderOptions::thread_count (<= 0: one per hardware thread).
inline int worker_count(int thread_count) {
  return thread_count > 0 ? thread_count : splatrig::detail::default_thread_count();
}

// Calls fn(worker) for worker = 0..workers-1 on core's shared pool (parallel_for.h: its threads
// in turn, the calling thread among them) and waits. fn must not throw.
template <class Fn>
void run_workers(int workers, const Fn& fn) {
  if (workers <= 1) {
    fn(0);
    return;
  }
  splatrig::detail::run_on_pool(
      static_cast<std::size_t>(workers),
      [](void* context, std::size_t w) { (*static_cast<const Fn*>(context))(static_cast<int>(w)); },
      const_cast<void*>(static_cast<const void*>(&fn)));
}

}  // namespace splatrig::render::cpu
