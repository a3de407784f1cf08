// Checked JSON access (json_fields.h), shared by every reader of JSON written by others.
#include "splatrig/io/json_fields.h"

#include <cmath>

#include "splatrig/io/file_bytes.h"

namespace splatrig::io::json_fields {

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

std::string child_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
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
  } catch (const Json::exception& e) {  // e.g. a number too large for a double
    return format_error("not valid JSON: " + without_id(e.what())).with_file(source_name);
  }
}

Result<Json> read_json_file(const std::string& path) {
  Result<FileBytes> bytes = FileBytes::open(path);
  if (!bytes) return bytes.status();
  const auto span = bytes->bytes();
  return parse_json_text(std::string_view(reinterpret_cast<const char*>(span.data()), span.size()),
                         path);
}

Result<const Json*> member(const Json& object, const std::string& parent, const char* key) {
  if (!object.is_object())
    return field_error(parent.empty() ? std::string("(root)") : parent, "must be an object");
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

Result<double> positive_number(const Json& value, const std::string& path) {
  Result<double> d = finite_number(value, path);
  if (d && !(*d > 0)) return field_error(path, "must be a finite number > 0");
  return d;
}

Result<int> integer_in_range(const Json& value, const std::string& path, int lo, int hi) {
  const std::string range =
      "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
  if (!value.is_number()) return field_error(path, range);
  const double d = value.get<double>();
  if (!(d >= lo && d <= hi && d == std::floor(d))) return field_error(path, range);
  return static_cast<int>(d);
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

Result<Eigen::Matrix3d> matrix3(const Json& value, const std::string& path) {
  const char* shape = "must be 3 rows of 3 numbers";
  if (!value.is_array() || value.size() != 3) return field_error(path, shape);
  Eigen::Matrix3d out;
  for (std::size_t r = 0; r < 3; ++r) {
    const Json& row = value[r];
    const std::string row_path = index_path(path, r);
    if (!row.is_array() || row.size() != 3) return field_error(row_path, shape);
    for (std::size_t c = 0; c < 3; ++c) {
      Result<double> d = finite_number(row[c], index_path(row_path, c));
      if (!d) return d.status();
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = *d;
    }
  }
  return out;
}

Status check_format(const Json& object, const char* format, bool required,
                    const std::string& parent) {
  const std::string path = child_path(parent, "format");
  const auto it = object.find("format");
  if (it == object.end()) {
    if (required) return field_error(path, std::string("missing (expected \"") + format + "\")");
    return {};
  }
  if (!it->is_string() || it->get<std::string>() != format)
    return field_error(path, std::string("unsupported, expected \"") + format + "\"");
  return {};
}

}  // namespace splatrig::io::json_fields
