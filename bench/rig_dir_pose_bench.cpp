// rig::pose_avatar on a rig directory given by $SPLATRIG_BENCH_RIG (skipped without it): the
// C++ side of bench/python_pose.py, which times the Python module's Rig.pose on the same rig
// and the same commands (right hip -75 about x, right knee 45 about x, left shoulder 30 about
// (0, 1, 0.2)), so the two are compared call for call.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/rig_posing.h"

namespace {

using namespace splatrig;

void BM_RigDirPose(benchmark::State& state) {
  const char* dir = std::getenv("SPLATRIG_BENCH_RIG");
  if (!dir || !*dir) {
    state.SkipWithError("set SPLATRIG_BENCH_RIG to a rig directory (bench/python_pose.py does)");
    return;
  }
  Result<rig::RigData> r = rig::read_rig_dir(dir);
  if (!r) {
    state.SkipWithError(r.status().to_string().c_str());
    return;
  }
  std::vector<rig::RotationCommand> commands;
  for (const char* text : {"right_hip:x:-75", "26:x:45", "left_shoulder:0,1,0.2:30"})
    commands.push_back(*rig::parse_command_string(text));
  const auto mode = static_cast<rig::Skinning>(state.range(0));
  for (auto _ : state) {
    // As the Python call does: commands to a pose, then a new posed cloud.
    Result<rig::Pose> pose = rig::pose_from_commands(commands);
    GaussianCloud posed;
    if (Status s = rig::pose_avatar(*r, *pose, mode, 0, posed); !s) {
      state.SkipWithError(s.to_string().c_str());
      break;
    }
    benchmark::DoNotOptimize(posed.pos.data());
    // Freed untimed, as the Python side frees its result after the call.
    state.PauseTiming();
    posed = GaussianCloud();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * r->avatar.size()));
}
BENCHMARK(BM_RigDirPose)
    ->Arg(static_cast<int>(rig::Skinning::kHard))
    ->Arg(static_cast<int>(rig::Skinning::kDualQuaternion))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
