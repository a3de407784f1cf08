// Camera JSON: ours ("splatrig.camera/1"), the shared avatars' render_*.camera.json (ours without
// "format"), and INRIA/3DGS cameras.json entries. Every field is checked before use; errors name
// the JSON field.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "splatrig/io/file_bytes.h"
#include "splatrig/render/camera.h"

namespace splatrig::render {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "splatrig.camera/1";

Status field_error(const std::string& field, const std::string& what) {
  return format_error("JSON field '" + field + "': " + what);
}

// One JSON object and the path of it ("" for the root, "[0]." for INRIA array entries).
struct Fields {
  const json& object;
  std::string prefix;

  std::string path(const std::string& key) const { return prefix + key; }

  Result<const json*> get(const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) return field_error(path(key), "missing");
    return &*it;
  }

  Result<double> number(const char* key) const {
    Result<const json*> v = get(key);
    if (!v) return v.status();
    if (!(*v)->is_number()) return field_error(path(key), "must be a number");
    const double d = (*v)->get<double>();
    if (!std::isfinite(d)) return field_error(path(key), "must be finite");
    return d;
  }

  Result<double> positive(const char* key) const {
    Result<double> d = number(key);
    if (d && !(*d > 0)) return field_error(path(key), "must be a finite number > 0");
    return d;
  }

  Result<int> side(const char* key) const {
    Result<const json*> v = get(key);
    if (!v) return v.status();
    const std::string range = "must be an integer in 1.." + std::to_string(kMaxCameraSide);
    if (!(*v)->is_number()) return field_error(path(key), range);
    const double d = (*v)->get<double>();
    if (!(d >= 1 && d <= kMaxCameraSide && d == std::floor(d)))
      return field_error(path(key), range);
    return static_cast<int>(d);
  }

  Result<Eigen::Vector3d> vector3(const char* key) const {
    Result<const json*> v = get(key);
    if (!v) return v.status();
    const json& a = **v;
    if (!a.is_array() || a.size() != 3)
      return field_error(path(key), "must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      const std::string where = path(key) + "[" + std::to_string(i) + "]";
      if (!a[i].is_number()) return field_error(where, "must be a number");
      out[i] = a[i].get<double>();
      if (!std::isfinite(out[i])) return field_error(where, "must be finite");
    }
    return out;
  }

  // A 3×3 matrix given as 3 rows of 3 numbers.
  Result<Eigen::Matrix3d> matrix3(const char* key) const {
    Result<const json*> v = get(key);
    if (!v) return v.status();
    const json& rows = **v;
    const char* shape = "must be 3 rows of 3 numbers";
    if (!rows.is_array() || rows.size() != 3) return field_error(path(key), shape);
    Eigen::Matrix3d out;
    for (int r = 0; r < 3; ++r) {
      const json& row = rows[r];
      const std::string row_path = path(key) + "[" + std::to_string(r) + "]";
      if (!row.is_array() || row.size() != 3) return field_error(row_path, shape);
      for (int c = 0; c < 3; ++c) {
        const std::string where = row_path + "[" + std::to_string(c) + "]";
        if (!row[c].is_number()) return field_error(where, "must be a number");
        out(r, c) = row[c].get<double>();
        if (!std::isfinite(out(r, c))) return field_error(where, "must be finite");
      }
    }
    return out;
  }
};

// Stores a parsed value, or passes its error on.
template <class T>
Status assign(Result<T> parsed, T* out) {
  if (!parsed) return parsed.status();
  *out = *parsed;
  return {};
}

// Intrinsics common to every form; cx, cy only where the form has them (else the centre).
Status read_intrinsics(const Fields& f, bool has_principal_point, Camera* camera) {
  for (Status s :
       {assign(f.side("width"), &camera->width), assign(f.side("height"), &camera->height),
        assign(f.positive("fx"), &camera->fx), assign(f.positive("fy"), &camera->fy)})
    if (!s) return s;
  camera->cx = 0.5 * camera->width;
  camera->cy = 0.5 * camera->height;
  if (!has_principal_point) return {};
  if (Status s = assign(f.number("cx"), &camera->cx); !s) return s;
  return assign(f.number("cy"), &camera->cy);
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

Result<Camera> parse_form(const Fields& f, const Form& form) {
  Camera camera;
  if (Status s = read_intrinsics(f, form.has_principal_point, &camera); !s) return s;
  Result<Eigen::Matrix3d> rotation = f.matrix3(form.rotation_key);
  if (!rotation) return rotation.status();
  Result<Eigen::Vector3d> position = f.vector3(form.position_key);
  if (!position) return position.status();
  camera.rotation_cam_world = form.rotation_is_camera_to_world ? rotation->transpose() : *rotation;
  camera.translation_cam_world = -(camera.rotation_cam_world * *position);
  if (!camera.translation_cam_world.allFinite())
    return field_error(f.path(form.position_key), "too large (the translation overflows)");
  // Sizes and focals are checked above, so what validate() can still refuse is the rotation.
  if (Status s = camera.validate(); !s) return field_error(f.path(form.rotation_key), s.message());
  return camera;
}

Result<Camera> parse_document(const json& root) {
  const json* object = &root;
  std::string prefix;
  if (root.is_array()) {  // a whole INRIA cameras.json: take the first camera
    if (root.empty()) return field_error("[0]", "missing (the camera list is empty)");
    object = &root[0];
    prefix = "[0].";
  }
  if (!object->is_object()) return format_error("not a camera (expected a JSON object)");
  const Fields f{*object, prefix};
  if (const auto it = object->find("format"); it != object->end()) {
    if (!it->is_string() || it->get<std::string>() != kFormat)
      return field_error(f.path("format"),
                         "unsupported, expected \"" + std::string(kFormat) + "\"");
    return parse_form(f, kOurs);
  }
  const bool inria = !object->contains("world_to_camera_rotation") &&
                     (object->contains("rotation") || object->contains("position"));
  return parse_form(f, inria ? kInria : kOurs);
}

// nlohmann's messages start with "[json.exception.parse_error.101] ".
std::string without_id(std::string what) {
  if (const auto pos = what.find("] "); pos != std::string::npos) what.erase(0, pos + 2);
  return what;
}

}  // namespace

Result<Camera> parse_camera_json(std::string_view text, const std::string& source_name) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return format_error("not valid JSON: " + without_id(e.what()))
        .with_file(source_name)
        .at_byte(e.byte);
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    return format_error("not valid JSON: " + without_id(e.what())).with_file(source_name);
  }
  Result<Camera> camera = parse_document(root);
  if (!camera) return camera.status().with_file(source_name);
  return camera;
}

Result<Camera> read_camera_json(const std::string& path) {
  Result<io::FileBytes> bytes = io::FileBytes::open(path);
  if (!bytes) return bytes.status();
  const auto span = bytes->bytes();
  return parse_camera_json(
      std::string_view(reinterpret_cast<const char*>(span.data()), span.size()), path);
}

Status write_camera_json(const Camera& camera, const std::string& path) {
  if (Status s = camera.validate(); !s) return s;
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["model"] = "pinhole (OpenCV: x right, y down, z forward)";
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
  j["note"] =
      "pixel = (fx*Xc/Zc + cx, fy*Yc/Zc + cy), Xc = R (X - camera_position); pixel (0,0) covers "
      "[0,1)x[0,1)";
  const std::string text = j.dump(2) + "\n";
  return io::write_text_file_atomic(path, text, "camera JSON");
}

}  // namespace splatrig::render
