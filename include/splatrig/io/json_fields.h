// splatrig/io/json_fields.h — checked reading of JSON written by others (skeletons, poses,
// motions, rig.json, cameras, ground truth, MediaPipe reference output): every value is checked
// before use and every error names its JSON path.
//
// Paths are written as they are reached: "joints[3].position[1]", "[0].fx" for a member of an
// array's first entry; "" is the root. A reader that wants its root shown starts from a name
// ("$" gives "$.runs[0].results"). Errors are format_error("JSON field '<path>': <what>") with no
// file; the caller adds the file (Status::with_file) where it knows it.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "splatrig/core/status.h"

namespace splatrig::io::json_fields {

using Json = nlohmann::json;

// format_error("JSON field '<path>': <what>").
Status field_error(const std::string& path, const std::string& what);

// "<parent>.<key>", or "<key>" at the root ("").
std::string child_path(const std::string& parent, std::string_view key);
// "<parent>[<index>]".
std::string index_path(const std::string& parent, std::size_t index);

// Parses text; a format_error naming source_name (and the byte, for a syntax error) when it is
// not JSON. Safe for untrusted text.
Result<Json> parse_json_text(std::string_view text, const std::string& source_name);
// Reads a whole file (kUnreadable naming it) and parses it.
Result<Json> read_json_file(const std::string& path);

// Member `key` of `object`, the object being at path `parent`: "must be an object" (at parent,
// "(root)" for "") or "missing" (at the member's path).
Result<const Json*> member(const Json& object, const std::string& parent, const char* key);

// Checked values; `path` is the value's own path.
// A finite number: "must be a number", "must be finite".
Result<double> finite_number(const Json& value, const std::string& path);
// A finite number > 0: finite_number's errors, then "must be a finite number > 0".
Result<double> positive_number(const Json& value, const std::string& path);
// An integer in [lo, hi] (a JSON number with no fraction): "must be an integer in <lo>..<hi>".
Result<int> integer_in_range(const Json& value, const std::string& path, int lo, int hi);
// An array of 3 finite numbers: "must be an array of 3 numbers", or an element's error.
Result<Eigen::Vector3d> vector3(const Json& value, const std::string& path);
// A 3x3 matrix as 3 rows of 3 finite numbers: "must be 3 rows of 3 numbers" (at the matrix or
// the row), or an element's error ("m[1][2]").
Result<Eigen::Matrix3d> matrix3(const Json& value, const std::string& path);

// Member `key` of `object` (at `parent`) checked by read(value, path), e.g.
// read_member(camera, "", "fx", positive_number): member()'s errors, then read's.
template <class Read>
auto read_member(const Json& object, const std::string& parent, const char* key, Read read)
    -> decltype(read(object, parent)) {
  Result<const Json*> value = member(object, parent, key);
  if (!value) return value.status();
  return read(**value, child_path(parent, key));
}

// Checks the optional (or required) member "format" of `object` (at `parent`) equals `format`:
// "missing (expected \"<format>\")", "unsupported, expected \"<format>\"".
Status check_format(const Json& object, const char* format, bool required,
                    const std::string& parent = "");

}  // namespace splatrig::io::json_fields
