// Contact-aware binding (rig/contact_binding.h) for 1M Gaussians, and with the smooth weights
// that follow (issue target: binding + weights <= 300 ms on 2 threads). A 1M synthetic humanoid
// in the A pose with its own joints as the skeleton. Counters break the time down: nearest-bone
// binding with the reach ("nearest_ms"), the normals, the surface graph ("graph_ms", with the
// thicknesses and cut disks), orienting the normals, fitting and deciding the part model, the
// surface patches and props ("patch_ms"), and the smooth weights ("weights_ms").
#include <benchmark/benchmark.h>

#include <chrono>

#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/skin_weights.h"
#include "synthetic_person.h"

namespace {

using namespace splatrig;
using namespace splatrig::rig;

// range(0) = thread count (0: all), range(1) = 1: the smooth weights too.
void BM_ContactBinding(benchmark::State& state) {
  const bench::SyntheticPerson& in = bench::synthetic_person_1m();
  ContactBindOptions o;
  o.thread_count = static_cast<int>(state.range(0));
  ContactBinding last;  // the last iteration's, for the counters
  double weights_ms = 0;
  for (auto _ : state) {
    Result<ContactBinding> b = bind_contact_aware(in.human.cloud, in.skeleton, kDefaultBoneSet, o);
    if (!b) {
      state.SkipWithError(b.status().to_string().c_str());
      break;
    }
    if (state.range(1) == 1) {
      const auto t0 = std::chrono::steady_clock::now();
      Result<SkinWeights> w = smooth_weights(in.human.cloud.pos, b->binding, in.skeleton,
                                             {.thread_count = o.thread_count}, b->ruled_out);
      if (!w) {
        state.SkipWithError(w.status().to_string().c_str());
        break;
      }
      benchmark::DoNotOptimize(w->weight.data());
      weights_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    benchmark::DoNotOptimize(b->binding.bone.data());
    last = std::move(*b);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * in.human.cloud.size()));
  state.counters["nearest_ms"] = last.nearest_ms;
  state.counters["normals_ms"] = last.normals_ms;
  state.counters["graph_ms"] = last.graph_ms;
  state.counters["orient_ms"] = last.orient_ms;
  state.counters["fit_ms"] = last.fit_ms;
  state.counters["decide_ms"] = last.decide_ms;
  state.counters["patch_ms"] = last.patch_ms;
  if (state.range(1) == 1) state.counters["weights_ms"] = weights_ms;
  state.counters["changed"] = static_cast<double>(last.changed);
}
BENCHMARK(BM_ContactBinding)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
