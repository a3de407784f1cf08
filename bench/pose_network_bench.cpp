// Inference latency per frame (ms) of MediaPipe's pose models through the Network interface:
// XNNPACK with 1 and 2 threads, and the reference interpreter (the slow oracle, few iterations)
// for comparison. Target context: the full landmark model plus the per-frame work of tracking
// mode within 30 ms/frame on the 2-core CI machine. Skips with a message when
// scripts/fetch_models.sh has not been run.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "splatrig/pose/model_files.h"
#include "splatrig/pose/network.h"
#include "splatrig/pose/tflite_model.h"

namespace {

using namespace splatrig;
using namespace splatrig::pose;

// range(0) = ModelKind, range(1) = Backend, range(2) = threads.
void BM_PoseNetworkInvoke(benchmark::State& state) {
  const auto kind = static_cast<ModelKind>(state.range(0));
  const auto backend = static_cast<Backend>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  state.SetLabel(std::string(model_file_name(kind)) + " " + backend_name(backend) + " " +
                 std::to_string(threads) + (threads == 1 ? " thread" : " threads"));
  auto path = model_path(kind);
  if (!path) return state.SkipWithError(path.status().to_string().c_str());
  auto model = load_tflite_model(*path);
  if (!model) return state.SkipWithError(model.status().to_string().c_str());
  auto net = create_network(std::make_shared<const TfliteModel>(std::move(*model)),
                            {.backend = backend, .threads = threads});
  if (!net) return state.SkipWithError(net.status().to_string().c_str());
  auto input = (*net)->input(0);
  for (std::size_t i = 0; i < input.size(); ++i) input[i] = static_cast<float>(i % 251) / 250.0f;
  for (auto _ : state) {
    if (Status s = (*net)->invoke(); !s) return state.SkipWithError(s.to_string().c_str());
    benchmark::DoNotOptimize((*net)->output(0).data());
  }
}

void xnnpack_args(benchmark::internal::Benchmark* b) {
  for (ModelKind kind : {ModelKind::kPoseDetection, ModelKind::kPoseLandmarkLite,
                         ModelKind::kPoseLandmarkFull, ModelKind::kPoseLandmarkHeavy}) {
    for (int threads : {1, 2}) {
      b->Args({static_cast<int>(kind), static_cast<int>(Backend::kXnnpack), threads});
    }
  }
}
BENCHMARK(BM_PoseNetworkInvoke)
    ->Apply(xnnpack_args)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void reference_args(benchmark::internal::Benchmark* b) {
  for (ModelKind kind : {ModelKind::kPoseDetection, ModelKind::kPoseLandmarkLite,
                         ModelKind::kPoseLandmarkFull, ModelKind::kPoseLandmarkHeavy}) {
    b->Args({static_cast<int>(kind), static_cast<int>(Backend::kReference), 1});
  }
}
BENCHMARK(BM_PoseNetworkInvoke)
    ->Apply(reference_args)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
