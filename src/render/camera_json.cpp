// Camera JSON: ours ("splatrig.camera/1"), the shared avatars' render_*.camera.json (ours without
// "format"), and INRIA/3DGS cameras.json entries. Every field is checked before use; errors name
// the JSON field.
#include <nlohmann/json.hpp>
#include <string>

#include "splatrig/io/file_bytes.h"
#include "splatrig/io/json_fields.h"
#include "splatrig/render/camera.h"

namespace splatrig::render {

namespace {

namespace fields = io::json_fields;
using fields::field_error;
using fields::Json;

constexpr const char* kFormat = "splatrig.camera/1";

// An image width or height.
Result<int> image_side(const Json& value, const std::string& path) {
  return fields::integer_in_range(value, path, 1, kMaxCameraSide);
}

// Stores a parsed value, or passes its error on.
template <class T>
Status assign(Result<T> parsed, T* out) {
  if (!parsed) return parsed.status();
  *out = *parsed;
  return {};
}

// Intrinsics common to every form; cx, cy only where the form has them (else the centre). The
// camera object is at `path` ("" for the root, "[0]" for an INRIA list's first entry).
Status read_intrinsics(const Json& object, const std::string& path, bool has_principal_point,
                       Camera* camera) {
  const auto get = [&](const char* key, auto read) {
    return fields::read_member(object, path, key, read);
  };
  for (Status s : {assign(get("width", image_side), &camera->width),
                   assign(get("height", image_side), &camera->height),
                   assign(get("fx", fields::positive_number), &camera->fx),
                   assign(get("fy", fields::positive_number), &camera->fy)})
    if (!s) return s;
  camera->cx = 0.5 * camera->width;
  camera->cy = 0.5 * camera->height;
  if (!has_principal_point) return {};
  if (Status s = assign(get("cx", fields::finite_number), &camera->cx); !s) return s;
  return assign(get("cy", fields::finite_number), &camera->cy);
}

// The two layouts: ours (and the shared avatars') and INRIA's cameras.json entry.
struct Form {
  const char* rotation_key;
  const char* position_key;          // the camera centre in world coordinates
  bool rotation_is_camera_to_world;  // INRIA stores C2W (COLMAP/OpenCV axes)
  bool has_principal_point;          // INRIA assumes the image centre
};
constexpr Form kOurs{"world_to_camera_rotation", "camera_position", false, true};
constexpr Form kInria{"rotation", "position", true, false};

Result<Camera> parse_form(const Json& object, const std::string& path, const Form& form) {
  Camera camera;
  if (Status s = read_intrinsics(object, path, form.has_principal_point, &camera); !s) return s;
  Result<Eigen::Matrix3d> rotation =
      fields::read_member(object, path, form.rotation_key, fields::matrix3);
  if (!rotation) return rotation.status();
  Result<Eigen::Vector3d> position =
      fields::read_member(object, path, form.position_key, fields::vector3);
  if (!position) return position.status();
  camera.rotation_cam_world = form.rotation_is_camera_to_world ? rotation->transpose() : *rotation;
  camera.translation_cam_world = -(camera.rotation_cam_world * *position);
  if (!camera.translation_cam_world.allFinite())
    return field_error(fields::child_path(path, form.position_key),
                       "too large (the translation overflows)");
  // Sizes and focals are checked above, so what validate() can still refuse is the rotation.
  if (Status s = camera.validate(); !s)
    return field_error(fields::child_path(path, form.rotation_key), s.message());
  return camera;
}

Result<Camera> parse_document(const Json& root) {
  const Json* object = &root;
  std::string path;
  if (root.is_array()) {  // a whole INRIA cameras.json: take the first camera
    if (root.empty()) return field_error("[0]", "missing (the camera list is empty)");
    object = &root[0];
    path = "[0]";
  }
  if (!object->is_object()) return format_error("not a camera (expected a JSON object)");
  if (object->contains("format")) {
    if (Status s = fields::check_format(*object, kFormat, false, path); !s) return s;
    return parse_form(*object, path, kOurs);
  }
  const bool inria = !object->contains("world_to_camera_rotation") &&
                     (object->contains("rotation") || object->contains("position"));
  return parse_form(*object, path, inria ? kInria : kOurs);
}

// The camera in a parsed document; errors name source_name.
Result<Camera> camera_of(Result<Json> root, const std::string& source_name) {
  if (!root) return root.status();
  Result<Camera> camera = parse_document(*root);
  if (!camera) return camera.status().with_file(source_name);
  return camera;
}

}  // namespace

Result<Camera> parse_camera_json(std::string_view text, const std::string& source_name) {
  return camera_of(fields::parse_json_text(text, source_name), source_name);
}

Result<Camera> read_camera_json(const std::string& path) {
  return camera_of(fields::read_json_file(path), path);
}

nlohmann::ordered_json camera_to_json(const Camera& camera) {
  nlohmann::ordered_json j;
  j["width"] = camera.width;
  j["height"] = camera.height;
  j["fx"] = camera.fx;
  j["fy"] = camera.fy;
  j["cx"] = camera.cx;
  j["cy"] = camera.cy;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    rows.push_back({camera.rotation_cam_world(r, 0), camera.rotation_cam_world(r, 1),
                    camera.rotation_cam_world(r, 2)});
  j["world_to_camera_rotation"] = rows;
  const Eigen::Vector3d c = camera.position_world();
  j["camera_position"] = {c.x(), c.y(), c.z()};
  return j;
}

Status write_camera_json(const Camera& camera, const std::string& path) {
  if (Status s = camera.validate(); !s) return s;
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["model"] = "pinhole (OpenCV: x right, y down, z forward)";
  j.update(camera_to_json(camera));
  j["note"] =
      "pixel = (fx*Xc/Zc + cx, fy*Yc/Zc + cy), Xc = R (X - camera_position); pixel (0,0) covers "
      "[0,1)x[0,1)";
  const std::string text = j.dump(2) + "\n";
  return io::write_text_file_atomic(path, text, "camera JSON");
}

}  // namespace splatrig::render
