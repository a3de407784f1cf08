// splatrig/render/camera.h — pinhole cameras (OpenCV axes: x right, y down, z forward) and
// automatic framing of a cloud.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"

namespace splatrig::render {

// Largest accepted image side, pixels (the same bound io's image decoders use).
inline constexpr int kMaxCameraSide = 32768;

// pixel = (fx·Xc/Zc + cx, fy·Yc/Zc + cy), Xc = R_cam_world·X + t_cam_world. Pixel (0,0) covers
// [0,1)×[0,1), so its centre is (0.5, 0.5): the renderer samples pixel (x, y) at (x+0.5, y+0.5).
// This is the convention of the shared avatars' render_*.camera.json files; INRIA's rasterizer
// samples at integer coordinates instead (half a pixel apart).
struct Camera {
  int width = 0, height = 0;  // pixels, 1..kMaxCameraSide
  double fx = 0, fy = 0;      // focal lengths, pixels, > 0
  double cx = 0, cy = 0;      // principal point, pixels (any finite value)
  Eigen::Matrix3d rotation_cam_world = Eigen::Matrix3d::Identity();  // world → camera, rigid
  Eigen::Vector3d translation_cam_world = Eigen::Vector3d::Zero();

  Eigen::Vector3d position_world() const;  // camera centre, −Rᵀt
  Eigen::Vector3d to_camera(const Eigen::Vector3d& x_world) const;
  // Projects a world point; false when it is behind the camera (Zc <= 0). xy_px: required.
  bool project(const Eigen::Vector3d& x_world, Eigen::Vector2d* xy_px) const;
  // Says why the camera is unusable (kUsage): a size outside 1..kMaxCameraSide, a non-positive
  // focal, a non-finite value, a rotation that is not orthonormal (max |RᵀR − I| > 1e-5) or
  // whose determinant is not +1 (within 1e-5).
  Status validate() const;
};

// A camera at eye looking at target, image up along up_hint projected (OpenCV: y down), centred
// principal point. eye must differ from target; when up_hint is (nearly) parallel to the view
// direction another perpendicular up is picked (world +z, else +x), so the result is always a
// proper rotation. focal_px: pixels, > 0.
Camera look_at(const Eigen::Vector3d& eye_world, const Eigen::Vector3d& target_world,
               const Eigen::Vector3d& up_hint_world, int width, int height, double focal_px);

// Named views in the rig frame (+y up, +z the avatar's facing direction, +x its left):
// front = camera on +z looking at the avatar (avatar's left on image right), back on −z,
// left = camera on the avatar's left (+x), right on −x, top = above, looking down (+z towards
// image bottom).
enum class View { kFront, kBack, kLeft, kRight, kTop };
Result<View> parse_view(const std::string& name);  // "front", "back", ... else kUsage
const char* view_name(View view);

struct FramingOptions {
  int width = 768, height = 768;  // pixels, 1..kMaxCameraSide
  double margin = 0.08;           // fraction of the image left free on each side, [0, 0.5)
  double vertical_fov_deg = 30;   // the camera's field of view, (0, 180); distance follows
  // Says why the options are unusable (kUsage). orbit_camera clamps margin and fov into range.
  Status validate() const;
};

// What the orbit cameras frame: the middle of the cloud's robust bounds (core's robust_bounds,
// 1–99 % per axis, so outlier floaters are ignored) — not the median, which for a person in a
// T-pose sits high and would put the feet out of frame — and the robust extent (its largest
// side, core's robust_extent). Zero vector and 0 for an empty cloud.
Eigen::Vector3d framing_center(const GaussianCloud& cloud);
double framing_extent(const GaussianCloud& cloud);

// Orbit camera looking at framing_center, far enough that framing_extent fills the image minus
// the margin: the extent, measured in the plane through the centre, spans (1 − 2·margin) of the
// image's smaller field of view.
// yaw 0, pitch 0 is the front view; yaw turns the camera about +y towards the avatar's left
// (+x) side, pitch raises it (degrees; pitch 90 looks straight down with +z at image bottom).
// An empty or degenerate cloud (extent 0) is framed as if its extent were 1 unit.
Camera orbit_camera(const GaussianCloud& cloud, double yaw_deg, double pitch_deg,
                    const FramingOptions& options);
Camera view_camera(const GaussianCloud& cloud, View view, const FramingOptions& options);

// Camera JSON. Reads three forms:
//  - ours, {"format": "splatrig.camera/1", width, height, fx, fy, cx, cy,
//    "world_to_camera_rotation": 3×3 rows, "camera_position": [3]} (what we write);
//  - the same without "format" (the shared avatars' render_*.camera.json);
//  - the INRIA/3DGS cameras.json entry {width, height, position, rotation (camera-to-world,
//    3×3 rows), fx, fy} with the principal point at the image centre, or the whole array of
//    them (entry 0 is taken).
// Safe for untrusted input. Errors are one line naming the file and the JSON field
// ("cam.json: JSON field 'fx': must be a finite number > 0"): kUnreadable when the file cannot
// be read, kBadFormat for its content (invalid JSON, missing fields, wrong types, non-finite
// values, non-positive sizes or focals, a rotation that is not one).
Result<Camera> read_camera_json(const std::string& path);
// The same from text in memory (for tests and fuzzers); source_name is used in messages.
Result<Camera> parse_camera_json(std::string_view text, const std::string& source_name);
// Writes our form, all or nothing (io::write_file_atomic). Every number is written so that it
// reads back as the same double; the translation, stored as the camera position, comes back
// within rounding (~1e-16 relative).
// Errors: kUsage when camera.validate() fails, kWriteFailed naming path.
Status write_camera_json(const Camera& camera, const std::string& path);

// The camera's fields as write_camera_json writes them, without "format", "model" and "note":
// {"width", "height", "fx", "fy", "cx", "cy", "world_to_camera_rotation", "camera_position"}
// (for documents that carry a camera, e.g. the browser player's rig.json).
nlohmann::ordered_json camera_to_json(const Camera& camera);

}  // namespace splatrig::render
