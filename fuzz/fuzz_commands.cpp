// libFuzzer: rotation commands, both forms: the whole input as commands JSON (an array, or a
// splatrig.pose/1 object), and each line as the CLI string form "24:x:-75". Commands that parse
// must validate, write -> parse must give them back, and posing the rest skeleton with them must
// stay finite.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/rig/pose.h"

namespace {

namespace rig = splatrig::rig;

// The axis of a vector command is normalised on every parse, so a round trip may move it by an
// ulp or two; everything else must come back exactly.
bool same(const rig::RotationCommand& a, const rig::RotationCommand& b) {
  return a.joint == b.joint && a.angle_deg == b.angle_deg && a.axis_name == b.axis_name &&
         (a.axis - b.axis).lpNorm<Eigen::Infinity>() <= 1e-15;
}

void check_posing(const std::vector<rig::RotationCommand>& commands) {
  static const auto rest = [] {
    rig::Skeleton s = rig::Skeleton::with_mediapipe_connections();
    for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
      s.position[j] = Eigen::Vector3d(0.01 * (j % 5) - 0.02, 0.05 * j, 0.003 * j);
    return rig::rig_joint_positions(s);
  }();
  auto pose = rig::pose_from_commands(commands);
  if (!pose) __builtin_trap();
  const rig::PosedSkeleton posed = rig::forward_kinematics(rest, *pose);
  for (const Eigen::Vector3d& p : posed.position)
    if (!p.allFinite()) __builtin_trap();
}

void check_string(std::string_view line) {
  auto c = rig::parse_command_string(line);
  if (!c) return;
  if (!rig::validate_command(*c)) __builtin_trap();
  auto again = rig::parse_command_string(rig::command_to_string(*c));
  if (!again || !same(*c, *again)) __builtin_trap();
  check_posing({*c});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    check_string(text.substr(start, end - start));
    start = end + 1;
  }
  auto r = rig::parse_commands_json(text, "fuzz.json");
  if (!r) return 0;
  for (const rig::RotationCommand& c : *r)
    if (!rig::validate_command(c)) __builtin_trap();
  auto again = rig::parse_commands_json(rig::commands_to_json(*r), "fuzz.json");
  if (!again || again->size() != r->size()) __builtin_trap();
  for (std::size_t i = 0; i < r->size(); ++i)
    if (!same((*r)[i], (*again)[i])) __builtin_trap();
  check_posing(*r);
  return 0;
}
