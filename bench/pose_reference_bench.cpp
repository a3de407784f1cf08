// Model load time of MediaPipe's pose models (verify, read, fold DEQUANTIZE/DENSIFY). Skips with
// a message when scripts/fetch_models.sh has not been run. Invoke latency, reference included:
// pose_network_bench.cpp.
#include <benchmark/benchmark.h>

#include "splatrig/pose/model_files.h"
#include "splatrig/pose/tflite_model.h"

namespace {

using namespace splatrig;
using namespace splatrig::pose;

void BM_PoseModelLoad(benchmark::State& state) {
  const auto kind = static_cast<ModelKind>(state.range(0));
  state.SetLabel(model_file_name(kind));
  auto path = model_path(kind);
  if (!path) return state.SkipWithError(path.status().to_string().c_str());
  for (auto _ : state) {
    auto model = load_tflite_model(*path);
    if (!model) return state.SkipWithError(model.status().to_string().c_str());
    benchmark::DoNotOptimize(model->tensors.data());
  }
}
BENCHMARK(BM_PoseModelLoad)
    ->Arg(static_cast<int>(ModelKind::kPoseDetection))
    ->Arg(static_cast<int>(ModelKind::kPoseLandmarkLite))
    ->Arg(static_cast<int>(ModelKind::kPoseLandmarkHeavy))
    ->Unit(benchmark::kMillisecond);

}  // namespace
