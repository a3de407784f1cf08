#include "splatrig/core/simd_dispatch.h"

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace splatrig::detail {

namespace {

bool cpu_supports_avx2() {
#if SPLATRIG_HAS_AVX2_BUILD
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

bool initial_avx2() {
  const char* env = std::getenv("SPLATRIG_SIMD");
  if (env != nullptr && std::strcmp(env, "baseline") == 0) return false;
  return cpu_supports_avx2();
}

std::atomic<bool>& avx2_flag() {
  static std::atomic<bool> flag{initial_avx2()};
  return flag;
}

}  // namespace

bool simd_avx2() {
  return avx2_flag().load(std::memory_order_relaxed);
}

void set_simd_avx2(bool enabled) {
  avx2_flag().store(enabled && cpu_supports_avx2(), std::memory_order_relaxed);
}

}  // namespace splatrig::detail
