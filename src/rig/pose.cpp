// Rotation commands, poses and forward kinematics (the double-precision, per-joint part).
// Posing the Gaussians themselves is in pose_apply.cpp.
#include "splatrig/rig/pose.h"

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <sstream>

#include "command_json.h"
#include "splatrig/io/file_bytes.h"

namespace splatrig::rig {

namespace {

using detail::field_error;
using detail::Json;

constexpr const char* kPoseFormat = "splatrig.pose/1";

bool exactly_identity(const Eigen::Quaterniond& q) {
  return q.w() == 1.0 && q.x() == 0.0 && q.y() == 0.0 && q.z() == 0.0;
}

// A double from the whole of text, or nullopt (trailing characters, empty, out of range).
std::optional<double> whole_number(std::string_view text) {
  if (text.empty() || text.size() > 64) return std::nullopt;
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return v;
}

Result<int> joint_from_text(std::string_view text) {
  if (std::optional<int> id = joint_from_name(text)) return *id;
  std::optional<double> v = whole_number(text);
  if (v && *v >= 0 && *v < kRigJointCount && *v == std::floor(*v)) return static_cast<int>(*v);
  return usage_error("unknown joint \"" + std::string(text) +
                     "\" (expected an id 0..40 or a name such as left_hip)");
}

std::string format_double(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

nlohmann::ordered_json command_json(const RotationCommand& c) {
  nlohmann::ordered_json j;
  j["joint"] = c.joint;
  if (c.axis_name == 'x' || c.axis_name == 'y' || c.axis_name == 'z')
    j["axis"] = std::string(1, c.axis_name);
  else
    j["axis"] = {c.axis.x(), c.axis.y(), c.axis.z()};
  j["angle"] = c.angle_deg;
  return j;
}

}  // namespace

Status validate_command(const RotationCommand& command) {
  if (command.joint < 0 || command.joint >= kRigJointCount)
    return usage_error("command: joint " + std::to_string(command.joint) + " is not in 0..40");
  if (!command.axis.allFinite()) return usage_error("command: axis is not finite");
  if (command.axis.norm() == 0) return usage_error("command: axis is zero");
  if (!std::isfinite(command.angle_deg)) return usage_error("command: angle is not finite");
  return {};
}

Result<RotationCommand> parse_command_string(std::string_view text) {
  const std::string whole(text);
  auto fail = [&](const std::string& what) {
    return usage_error("rotation \"" + whole + "\": " + what +
                       " (expected JOINT:AXIS:DEGREES, e.g. 24:x:-75 or 24:0.2,1,0:30)");
  };
  // Fields split from the right: a joint name may carry a "prefix:" (mixamorig:LeftArm).
  const auto c2 = text.rfind(':');
  const auto c1 =
      c2 == std::string_view::npos || c2 == 0 ? std::string_view::npos : text.rfind(':', c2 - 1);
  if (c1 == std::string_view::npos) return fail("needs exactly three ':'-separated fields");
  RotationCommand c;
  Result<int> joint = joint_from_text(text.substr(0, c1));
  if (!joint) return fail(joint.status().message());
  c.joint = *joint;
  const std::string_view axis = text.substr(c1 + 1, c2 - c1 - 1);
  if (axis.size() == 1 && (axis[0] == 'x' || axis[0] == 'X' || axis[0] == 'y' || axis[0] == 'Y' ||
                           axis[0] == 'z' || axis[0] == 'Z')) {
    const char a = static_cast<char>(axis[0] | 0x20);
    c.axis_name = a;
    c.axis = a == 'x' ? Eigen::Vector3d::UnitX()
                      : (a == 'y' ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ());
  } else {
    Eigen::Vector3d v;
    std::size_t start = 0;
    for (int i = 0; i < 3; ++i) {
      const std::size_t comma = axis.find(',', start);
      const bool last = i == 2;
      if (last != (comma == std::string_view::npos))
        return fail("axis \"" + std::string(axis) + "\" must be x, y, z or three numbers ax,ay,az");
      const std::string_view part =
          axis.substr(start, last ? std::string_view::npos : comma - start);
      const std::optional<double> d = whole_number(part);
      if (!d || !std::isfinite(*d))
        return fail("axis component \"" + std::string(part) + "\" is not a finite number");
      v[i] = *d;
      start = comma + 1;
    }
    if (v.cwiseAbs().maxCoeff() == 0) return fail("axis is zero");
    c.axis = v.stableNormalized();
    c.axis_name = 0;
  }
  const std::string_view angle = text.substr(c2 + 1);
  const std::optional<double> a = whole_number(angle);
  if (!a || !std::isfinite(*a))
    return fail("angle \"" + std::string(angle) + "\" is not a finite number of degrees");
  c.angle_deg = *a;
  return c;
}

std::string command_to_string(const RotationCommand& command) {
  std::string axis;
  if (command.axis_name == 'x' || command.axis_name == 'y' || command.axis_name == 'z')
    axis = std::string(1, command.axis_name);
  else
    axis = format_double(command.axis.x()) + "," + format_double(command.axis.y()) + "," +
           format_double(command.axis.z());
  return std::to_string(command.joint) + ":" + axis + ":" + format_double(command.angle_deg);
}

namespace detail {

Result<RotationCommand> parse_command_json(const Json& j, const std::string& path) {
  if (!j.is_object()) return field_error(path, "must be an object {joint, axis, angle}");
  RotationCommand c;
  Result<const Json*> joint = member(j, path, "joint");
  if (!joint) return joint.status();
  Result<int> id = joint_ref(**joint, child_path(path, "joint"), kRigJointCount - 1);
  if (!id) return id.status();
  c.joint = *id;
  Result<const Json*> axis = member(j, path, "axis");
  if (!axis) return axis.status();
  const std::string axis_path = child_path(path, "axis");
  if ((*axis)->is_string()) {
    const std::string a = (*axis)->get<std::string>();
    if (a == "x")
      c.axis = Eigen::Vector3d::UnitX();
    else if (a == "y")
      c.axis = Eigen::Vector3d::UnitY();
    else if (a == "z")
      c.axis = Eigen::Vector3d::UnitZ();
    else
      return field_error(axis_path, "must be \"x\", \"y\", \"z\" or [x, y, z]");
    c.axis_name = a[0];
  } else {
    Result<Eigen::Vector3d> v = vector3(**axis, axis_path);
    if (!v) return v.status();
    if (v->cwiseAbs().maxCoeff() == 0) return field_error(axis_path, "must not be zero");
    c.axis = v->stableNormalized();
    c.axis_name = 0;
  }
  Result<const Json*> angle = member(j, path, "angle");
  if (!angle) return angle.status();
  Result<double> deg = finite_number(**angle, child_path(path, "angle"));
  if (!deg) return deg.status();
  c.angle_deg = *deg;
  return c;
}

Result<std::vector<RotationCommand>> parse_command_list(const Json& list, const std::string& path) {
  if (!list.is_array()) return field_error(path, "must be an array of commands");
  std::vector<RotationCommand> out;
  out.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    Result<RotationCommand> c = parse_command_json(list[i], index_path(path, i));
    if (!c) return c.status();
    out.push_back(*c);
  }
  return out;
}

nlohmann::ordered_json commands_array(std::span<const RotationCommand> commands) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const RotationCommand& c : commands) a.push_back(command_json(c));
  return a;
}

}  // namespace detail

namespace {

Result<std::vector<RotationCommand>> parse_commands_document(const Json& root) {
  if (root.is_array()) return detail::parse_command_list(root, "");
  if (!root.is_object()) return format_error("not a command list (expected an array or an object)");
  if (Status s = detail::check_format(root, kPoseFormat, false); !s) return s;
  Result<const Json*> list = detail::member(root, "", "commands");
  if (!list) return list.status();
  return detail::parse_command_list(**list, "commands");
}

}  // namespace

Result<std::vector<RotationCommand>> parse_commands_json(std::string_view text,
                                                         const std::string& source_name) {
  Result<Json> root = detail::parse_json_text(text, source_name);
  if (!root) return root.status();
  auto out = parse_commands_document(*root);
  if (!out) return out.status().with_file(source_name);
  return out;
}

Result<std::vector<RotationCommand>> read_commands_json(const std::string& path) {
  Result<Json> root = detail::read_json_file(path);
  if (!root) return root.status();
  auto out = parse_commands_document(*root);
  if (!out) return out.status().with_file(path);
  return out;
}

std::string commands_to_json(std::span<const RotationCommand> commands) {
  nlohmann::ordered_json j;
  j["format"] = kPoseFormat;
  j["commands"] = detail::commands_array(commands);
  return j.dump(2) + "\n";
}

Status write_commands_json(std::span<const RotationCommand> commands, const std::string& path) {
  for (const RotationCommand& c : commands)
    if (Status s = validate_command(c); !s) return s;
  return io::write_text_file_atomic(path, commands_to_json(commands), "pose JSON");
}

// ---- poses ----

Pose::Pose() {
  local.fill(Eigen::Quaterniond::Identity());
}

bool Pose::is_rest() const {
  for (const Eigen::Quaterniond& q : local)
    if (!exactly_identity(q)) return false;
  return root_translation.x() == 0 && root_translation.y() == 0 && root_translation.z() == 0;
}

Status apply_command(const RotationCommand& command, Pose& pose) {
  if (Status s = validate_command(command); !s) return s;
  const double turn = std::fmod(command.angle_deg, 360.0);
  if (turn == 0.0) return {};
  const Eigen::Quaterniond d(
      Eigen::AngleAxisd(turn * (std::numbers::pi / 180.0), command.axis.normalized()));
  // World rotation of the parent: the product of the locals from the root down.
  const JointTree& tree = joint_tree();
  Eigen::Quaterniond parent_world = Eigen::Quaterniond::Identity();
  std::array<int, kRigJointCount> chain{};
  int depth = 0;
  for (int p = tree.parent[command.joint]; p >= 0; p = tree.parent[p]) chain[depth++] = p;
  for (int k = depth - 1; k >= 0; --k) parent_world = parent_world * pose.local[chain[k]];
  Eigen::Quaterniond& l = pose.local[command.joint];
  if (depth == 0 || exactly_identity(parent_world))
    l = d * l;
  else
    l = parent_world.conjugate() * d * parent_world * l;
  l.normalize();
  return {};
}

Result<Pose> pose_from_commands(std::span<const RotationCommand> commands) {
  Pose pose;
  for (std::size_t i = 0; i < commands.size(); ++i)
    if (Status s = apply_command(commands[i], pose); !s)
      return usage_error("command " + std::to_string(i) + ": " + s.message());
  return pose;
}

Pose interpolate_poses(const Pose& a, const Pose& b, double t) {
  if (t == 0.0) return a;
  if (t == 1.0) return b;
  Pose out;
  for (int j = 0; j < kRigJointCount; ++j) out.local[j] = a.local[j].slerp(t, b.local[j]);
  out.root_translation = (1.0 - t) * a.root_translation + t * b.root_translation;
  return out;
}

PosedSkeleton forward_kinematics(const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                                 const Pose& pose) {
  const JointTree& tree = joint_tree();
  PosedSkeleton out;
  const bool translated = !(pose.root_translation.x() == 0 && pose.root_translation.y() == 0 &&
                            pose.root_translation.z() == 0);
  for (int k = 0; k < kRigJointCount; ++k) {
    const int j = tree.order[k];
    const int p = tree.parent[j];
    const Eigen::Quaterniond& l = pose.local[j];
    RigidTransform& g = out.transform[j];
    if (p < 0) {
      out.position[j] = translated ? Eigen::Vector3d(rest[j] + pose.root_translation) : rest[j];
      if (exactly_identity(l) && !translated) continue;  // stays the identity
      g.identity = false;
      g.quat = l.normalized();
      g.rotation = g.quat.toRotationMatrix();
      g.translation = rest[j] + pose.root_translation - g.rotation * rest[j];
      if (exactly_identity(l)) {
        g.quat = Eigen::Quaterniond::Identity();
        g.rotation.setIdentity();
        g.translation = pose.root_translation;
      }
      continue;
    }
    const RigidTransform& gp = out.transform[p];
    out.position[j] = gp.identity ? rest[j] : gp.apply(rest[j]);
    if (exactly_identity(l)) {
      g = gp;  // the identity stays exact; otherwise the parent's map
      continue;
    }
    g.identity = false;
    const Eigen::Matrix3d rl = l.normalized().toRotationMatrix();
    if (gp.identity) {
      g.quat = l.normalized();
      g.rotation = rl;
      g.translation = rest[j] - rl * rest[j];
    } else {
      g.quat = (gp.quat * l).normalized();
      g.rotation = g.quat.toRotationMatrix();
      g.translation = gp.rotation * (rest[j] - rl * rest[j]) + gp.translation;
    }
  }
  return out;
}

std::vector<RigidTransform> bone_transforms(const PosedSkeleton& posed, BoneSet set) {
  std::vector<RigidTransform> out;
  for (const JointPair& b : bones_of(set)) out.push_back(posed.transform[bone_carrier(b)]);
  return out;
}

}  // namespace splatrig::rig
