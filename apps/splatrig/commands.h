// One function per subcommand; each adds its CLI11 subcommand and sets `run` to its action
// when that subcommand is chosen. main.cpp is the only place that lists them.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace splatrig::cli {

using Action = std::function<int()>;  // returns the process exit code

void add_info_command(CLI::App& app, Action& run);
void add_convert_command(CLI::App& app, Action& run);
void add_transform_command(CLI::App& app, Action& run);
void add_synth_command(CLI::App& app, Action& run);
void add_render_command(CLI::App& app, Action& run);
void add_turntable_command(CLI::App& app, Action& run);
void add_encode_command(CLI::App& app, Action& run);
void add_align_command(CLI::App& app, Action& run);
void add_bind_command(CLI::App& app, Action& run);
void add_pose_command(CLI::App& app, Action& run);
void add_animate_command(CLI::App& app, Action& run);
void add_detect_command(CLI::App& app, Action& run);
void add_rig_command(CLI::App& app, Action& run);
void add_transfer_command(CLI::App& app, Action& run);
void add_eval_command(CLI::App& app, Action& run);
void add_export_command(CLI::App& app, Action& run);
void add_view_command(CLI::App& app, Action& run);

}  // namespace splatrig::cli
