// Checked JSON access for the rig module's readers.
#include "json_fields.h"

#include <cmath>

#include "splatrig/io/file_bytes.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig::detail {

namespace {

// nlohmann's messages start with "[json.exception.parse_error.101] ".
std::string without_id(std::string what) {
  if (const auto pos = what.find("] "); pos != std::string::npos) what.erase(0, pos + 2);
  return what;
}

}  // namespace

Status field_error(const std::string& path, const std::string& what) {
  return format_error("JSON field '" + path + "': " + what);
}

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

Result<Json> parse_json_text(std::string_view text, const std::string& source_name) {
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    return format_error("not valid JSON: " + without_id(e.what()))
        .with_file(source_name)
        .at_byte(e.byte);
  } catch (const Json::exception& e) {
    return format_error("not valid JSON: " + without_id(e.what())).with_file(source_name);
  }
}

Result<Json> read_json_file(const std::string& path) {
  Result<io::FileBytes> bytes = io::FileBytes::open(path);
  if (!bytes) return bytes.status();
  const auto span = bytes->bytes();
  return parse_json_text(std::string_view(reinterpret_cast<const char*>(span.data()), span.size()),
                         path);
}

Result<const Json*> member(const Json& object, const std::string& parent, const char* key) {
  if (!object.is_object()) {
    return field_error(parent.empty() ? std::string("(root)") : parent, "must be an object");
  }
  const auto it = object.find(key);
  if (it == object.end()) return field_error(child_path(parent, key), "missing");
  return &*it;
}

Result<double> finite_number(const Json& value, const std::string& path) {
  if (!value.is_number()) return field_error(path, "must be a number");
  const double d = value.get<double>();
  if (!std::isfinite(d)) return field_error(path, "must be finite");
  return d;
}

Result<Eigen::Vector3d> vector3(const Json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 3)
    return field_error(path, "must be an array of 3 numbers");
  Eigen::Vector3d out;
  for (std::size_t i = 0; i < 3; ++i) {
    Result<double> d = finite_number(value[i], index_path(path, i));
    if (!d) return d.status();
    out[static_cast<Eigen::Index>(i)] = *d;
  }
  return out;
}

Result<int> joint_ref(const Json& value, const std::string& path, int max_joint) {
  const std::string range = "must be a joint id 0.." + std::to_string(max_joint) + " or a name";
  if (value.is_string()) {
    const std::string name = value.get<std::string>();
    const std::optional<int> id = joint_from_name(name);
    if (!id || *id > max_joint) return field_error(path, "unknown joint \"" + name + "\"");
    return *id;
  }
  if (!value.is_number()) return field_error(path, range);
  const double d = value.get<double>();
  if (!(d >= 0 && d <= max_joint && d == std::floor(d))) return field_error(path, range);
  return static_cast<int>(d);
}

Status check_format(const Json& object, const char* format, bool required) {
  const auto it = object.find("format");
  if (it == object.end()) {
    if (required)
      return field_error("format", std::string("missing (expected \"") + format + "\")");
    return {};
  }
  if (!it->is_string() || it->get<std::string>() != format)
    return field_error("format", std::string("unsupported, expected \"") + format + "\"");
  return {};
}

}  // namespace splatrig::rig::detail
