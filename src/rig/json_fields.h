// Private helpers of the rig module for reading JSON written by others: every value is checked
// before use and every error names its JSON path ("joints[3].position[1]").
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "splatrig/core/status.h"

namespace splatrig::rig::detail {

using Json = nlohmann::json;

// format_error("JSON field '<path>': <what>").
Status field_error(const std::string& path, const std::string& what);

// "<parent>.<key>" or "<key>" at the root.
std::string child_path(const std::string& parent, const std::string& key);
std::string index_path(const std::string& parent, std::size_t index);

// Parses text; a format_error naming source_name (and the byte) when it is not JSON.
Result<Json> parse_json_text(std::string_view text, const std::string& source_name);
// Reads a whole file and parses it.
Result<Json> read_json_file(const std::string& path);

// A member of an object, or field_error(path, "missing").
Result<const Json*> member(const Json& object, const std::string& parent, const char* key);

// A finite number.
Result<double> finite_number(const Json& value, const std::string& path);
// An array of 3 finite numbers.
Result<Eigen::Vector3d> vector3(const Json& value, const std::string& path);
// An integer joint id (0..max_joint) or a joint name.
Result<int> joint_ref(const Json& value, const std::string& path, int max_joint);

// Checks the optional (or required) "format" member equals `format`.
Status check_format(const Json& object, const char* format, bool required);

}  // namespace splatrig::rig::detail
