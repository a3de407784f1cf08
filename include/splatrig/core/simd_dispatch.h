// splatrig/core/simd_dispatch.h — wider vectors where the CPU has them, with the same bytes.
//
// A hot kernel is written once, as an always-inline function over arrays of lanes, and compiled
// twice: for baseline x86-64 (SSE2, 4 float lanes) and, in a wrapper marked SPLATRIG_AVX2, with
// AVX2 (8 float lanes). AVX2 brings no fused multiply-add (that is FMA, a separate extension,
// never enabled here), so every operation rounds as in the baseline build and both copies give
// bit-identical results: which one runs depends only on the CPU, never the output.
//
//   SPLATRIG_AVX2 void kernel_avx2(...) { kernel_impl(...); }
//   void kernel(...) { simd_avx2() ? kernel_avx2(...) : kernel_impl(...); }
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SPLATRIG_AVX2 [[gnu::target("avx2")]]
#define SPLATRIG_HAS_AVX2_BUILD 1
#else
#define SPLATRIG_AVX2
#define SPLATRIG_HAS_AVX2_BUILD 0
#endif

namespace splatrig::detail {

// True where the AVX2 copies run: the CPU supports AVX2 and they are not switched off (by
// set_simd_avx2(false), or SPLATRIG_SIMD=baseline in the environment at the first call).
bool simd_avx2();

// Switches the AVX2 copies off (false) or back on where the CPU supports them (true); for the
// tests that compare both copies' bytes. Not meant to be called while kernels run.
void set_simd_avx2(bool enabled);

}  // namespace splatrig::detail
