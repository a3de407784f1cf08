// Private to the rig module: io's checked JSON access (splatrig/io/json_fields.h) under the
// names the rig sources use, and joint references. Every error names its JSON path
// ("joints[3].position[1]").
#pragma once

#include <string>

#include "splatrig/io/json_fields.h"

namespace splatrig::rig::detail {

using io::json_fields::check_format;
using io::json_fields::child_path;
using io::json_fields::field_error;
using io::json_fields::finite_number;
using io::json_fields::index_path;
using io::json_fields::Json;
using io::json_fields::member;
using io::json_fields::parse_json_text;
using io::json_fields::read_json_file;
using io::json_fields::vector3;

// An integer joint id (0..max_joint) or a joint name.
Result<int> joint_ref(const Json& value, const std::string& path, int max_joint);

}  // namespace splatrig::rig::detail
