// Joint references in the rig module's JSON (json_fields.h).
#include "json_fields.h"

#include <cmath>

#include "splatrig/rig/skeleton.h"

namespace splatrig::rig::detail {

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

}  // namespace splatrig::rig::detail
