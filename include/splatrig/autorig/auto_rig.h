// splatrig/autorig/auto_rig.h — from any avatar to a rigged avatar: orientation → skeleton →
// binding, no manual step.
//
//   1. body_axes: the vertical line (robust principal axes) and a first guess of up.
//   2. K views orbiting the vertical (view_set.h), BlazePose on each; too few upright detections
//      and no --up given: the views upside down too, the sign with more upright votes wins.
//   3. facing from the detections' world landmarks (orientation.h), or --front.
//   4. skeleton, in the file's frame:
//        multiview  every landmark triangulated from the views that see it (triangulation.h),
//                   limb joints moved into their cross-section (joint_centering.h);
//        paper      the seed paper's way (§III-B/C): one frontal render of the oriented avatar,
//                   landmarks → 3D from image x, y and MediaPipe's z flattened by
//                   paper_depth_factor, then the rig core's Procrustes alignment on joints 19,
//                   20, 31, 32 against the avatar's extremal points, inverted onto the avatar.
//   5. the rig frame: +y up, +z facing, +x the avatar's left, origin on the floor under the body
//      (orientation.h rig_frame_transform); scale 1 (metres when the file is in metres);
//   6. binding (rig core, nearest bone).
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/autorig/body_axes.h"
#include "splatrig/autorig/joint_centering.h"
#include "splatrig/autorig/triangulation.h"
#include "splatrig/autorig/view_set.h"
#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/pose/model_files.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::autorig {

enum class SkeletonMethod { kMultiview, kPaper };
Result<SkeletonMethod> parse_skeleton_method(std::string_view name);  // "multiview", "paper"
const char* skeleton_method_name(SkeletonMethod method);

struct AutoRigOptions {
  SkeletonMethod method = SkeletonMethod::kMultiview;
  int views = 8;             // views orbiting the vertical, 2..64 (also orientation's)
  double pitch_deg = 10;     // their elevation, degrees, [-60, 60]
  // Heavy by default: on the shared avatars its landmarks put the multiview joints 0.7–1.6 cm
  // nearer the truth than full's, for ~0.4 s more on 8 views.
  pose::ModelKind landmark_model = pose::ModelKind::kPoseLandmarkHeavy;
  std::string model_dir;     // empty: pose::model_dir()
  std::optional<Eigen::Vector3d> up_world;     // given: the file's up axis (unit)
  std::optional<Eigen::Vector3d> facing_world;  // given: the file's facing axis (unit, ⊥ up)
  double paper_depth_factor = 0.1;  // paper mode: MediaPipe z multiplied by this, [0, 1] (*)
  bool center_joints = true;        // multiview: joint_centering.h
  rig::BoneSet bones = rig::kDefaultBoneSet;
  // Contact-aware binding (rig/contact_binding.h), or nearest-bone binding only (false).
  bool contact_binding = true;
  ViewOptions view;
  int threads = 0;  // <= 0: all cores
  // Optional: called as work advances (stage name, done, total).
  std::function<void(std::string_view, int, int)> progress;
  Status validate() const;  // kUsage saying why
};

struct AutoRigTimings {
  double axes_ms = 0, load_models_ms = 0, render_ms = 0, detect_ms = 0, triangulate_ms = 0, center_ms = 0,
         transform_ms = 0, bind_ms = 0, total_ms = 0;
  int views_rendered = 0;
};

struct AutoRigResult {
  bool person_found = false;
  std::string failure;  // why not, when !person_found
  BodyAxes axes;
  bool up_flipped = false;     // the first guess of up was wrong (or --up said so)
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitY();      // file frame, unit
  Eigen::Vector3d facing_world = Eigen::Vector3d::UnitZ();  // file frame, unit, ⊥ up
  std::string units = "m";     // "m" when the height is a person's in metres, else "avatar units"
  std::vector<RenderedView> views;  // every view rendered and detected (file frame cameras)
  // multiview: the triangulation (file frame) and the centring shifts; paper: the front view.
  std::optional<SkeletonTriangulation> triangulation;
  std::array<Eigen::Vector3d, 33> centering_shift{};
  std::optional<RenderedView> paper_view;  // rig frame camera
  rig::RigData rig;  // avatar and skeleton in the rig frame; alignment = file → rig
  // The contact-aware binding's figures (binding and ruled_out moved into rig), when used.
  std::optional<rig::ContactBinding> contact;
  AutoRigTimings timings;
};

// Rigs `cloud` (the input file's Gaussians, file frame; moved into the result's rig.avatar).
// Errors: kBadFormat naming source_name for an empty cloud, one with too few opaque Gaussians,
// or non-finite values; kUsage for bad options; the estimator's errors (missing models:
// kUnreadable). No person in any view is not an error: person_found = false, with the views.
Result<AutoRigResult> auto_rig(GaussianCloud cloud, const std::string& source_name,
                               const AutoRigOptions& options);

}  // namespace splatrig::autorig
