// Private to the rig module: rotation commands in JSON, shared by pose files (pose.cpp) and
// motions (motion.cpp).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "json_fields.h"
#include "splatrig/rig/pose.h"

namespace splatrig::rig::detail {

// One {"joint", "axis", "angle"} object; errors name `path`.
Result<RotationCommand> parse_command_json(const Json& j, const std::string& path);
// An array of them at `path`.
Result<std::vector<RotationCommand>> parse_command_list(const Json& list, const std::string& path);
// The array form for writing.
nlohmann::ordered_json commands_array(std::span<const RotationCommand> commands);

}  // namespace splatrig::rig::detail
