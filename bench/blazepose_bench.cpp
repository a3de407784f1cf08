// BlazePose per-frame latency, ms/frame, on whatever backend create_network gives (the label
// says which): image mode (detector + landmarks every frame) and tracking mode (landmarks from
// the previous frame's ROI, smoothing included) for the lite, full and heavy landmark models.
// The input is ../shared/data/pose/pose.jpg (SPLATRIG_SHARED_DIR, else ../shared next to the
// working directory); skips with a message when it or the models are absent.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "splatrig/io/image.h"
#include "splatrig/pose/pose_estimator.h"

namespace {

using namespace splatrig;
using namespace splatrig::pose;

std::string bench_image_path() {
  const char* env = std::getenv("SPLATRIG_SHARED_DIR");
  const std::filesystem::path base = env && *env ? env : "../shared";
  return (base / "data" / "pose" / "pose.jpg").string();
}

ModelKind kind_of(std::int64_t i) {
  return i == 0 ? ModelKind::kPoseLandmarkLite
                : i == 1 ? ModelKind::kPoseLandmarkFull : ModelKind::kPoseLandmarkHeavy;
}

void run_bench(benchmark::State& state, bool tracking) {
  auto image = io::read_image(bench_image_path());
  if (!image) return state.SkipWithError(image.status().to_string().c_str());
  PoseEstimatorOptions o;
  o.landmark_model = kind_of(state.range(0));
  auto est = PoseEstimator::create(o);
  if (!est) return state.SkipWithError(est.status().to_string().c_str());
  state.SetLabel(std::string(model_file_name(o.landmark_model)) + " " +
                 backend_name((*est)->backend()));
  std::int64_t t_us = 0;
  if (tracking) (*est)->track(*image, t_us);  // the first frame detects
  for (auto _ : state) {
    t_us += 33333;
    auto r = tracking ? (*est)->track(*image, t_us) : (*est)->detect(*image);
    if (!r || !r->detected) return state.SkipWithError("no pose found in the bench image");
    if (tracking && r->ran_detector) return state.SkipWithError("tracking lost the person");
    benchmark::DoNotOptimize(r->landmarks.data());
  }
}

void BM_BlazePoseImageMode(benchmark::State& state) { run_bench(state, false); }
void BM_BlazePoseTrackingMode(benchmark::State& state) { run_bench(state, true); }

BENCHMARK(BM_BlazePoseImageMode)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_BlazePoseTrackingMode)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
