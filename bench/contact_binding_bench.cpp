// Contact-aware binding (rig/contact_binding.h) for 1M Gaussians, and with the smooth weights
// that follow (issue target: binding + weights <= 300 ms on 2 threads). A 1M synthetic humanoid
// in the A pose with its own joints as the skeleton. Counters break the time down: nearest-bone
// binding and the part models ("model_ms"), the surface patches and props ("patch_ms").
#include <benchmark/benchmark.h>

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
  double model_ms = 0, patch_ms = 0;
  std::size_t changed = 0;
  for (auto _ : state) {
    Result<ContactBinding> b = bind_contact_aware(in.human.cloud, in.skeleton, kDefaultBoneSet, o);
    if (!b) {
      state.SkipWithError(b.status().to_string().c_str());
      break;
    }
    if (state.range(1) == 1) {
      Result<SkinWeights> w = smooth_weights(in.human.cloud.pos, b->binding, in.skeleton,
                                             {.thread_count = o.thread_count}, b->ruled_out);
      if (!w) {
        state.SkipWithError(w.status().to_string().c_str());
        break;
      }
      benchmark::DoNotOptimize(w->weight.data());
    }
    model_ms = b->model_ms;
    patch_ms = b->patch_ms;
    changed = b->changed;
    benchmark::DoNotOptimize(b->binding.bone.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * in.human.cloud.size()));
  state.counters["model_ms"] = model_ms;
  state.counters["patch_ms"] = patch_ms;
  state.counters["changed"] = static_cast<double>(changed);
}
BENCHMARK(BM_ContactBinding)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
