#include "splatrig/autorig/auto_rig.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <numbers>

#include "splatrig/autorig/orientation.h"
#include "splatrig/core/landmark_ids.h"
#include "splatrig/core/transform.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/alignment.h"
#include "splatrig/rig/binding.h"

namespace splatrig::autorig {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// kBadFormat naming the first non-finite value, else ok.
Status check_finite(const GaussianCloud& c, const std::string& source_name) {
  const std::pair<const char*, const FloatArray*> arrays[] = {
      {"position", &c.pos},        {"log-scale", &c.log_scale}, {"rotation", &c.quat_wxyz},
      {"opacity", &c.opacity_logit}, {"colour", &c.sh_dc},        {"SH", &c.sh_rest}};
  for (const auto& [name, a] : arrays) {
    const std::size_t n = c.size();
    const std::size_t stride = n == 0 ? 1 : a->size() / n;
    for (std::size_t k = 0; k < a->size(); ++k)
      if (!std::isfinite((*a)[k]))
        return format_error(source_name + ": Gaussian " + std::to_string(k / std::max<std::size_t>(1, stride)) +
                            " has a non-finite " + name + " (NaN or infinity); clean the file first");
  }
  return Status::ok();
}

std::vector<std::array<double, 2>> view_angles(int views, double pitch_deg) {
  std::vector<std::array<double, 2>> out;
  for (int k = 0; k < views; ++k) out.push_back({360.0 * k / views, pitch_deg});
  return out;
}

// How plausible the detections are as an upright person: upright views first, then their score.
bool better_votes(const UprightVotes& a, const UprightVotes& b) {
  if (a.upright != b.upright) return a.upright > b.upright;
  return a.score > b.score;
}

// Paper mode: the front view of the oriented avatar → image-space skeleton → Procrustes.
Result<rig::Skeleton> paper_skeleton(const GaussianCloud& avatar_rig, const AutoRigOptions& o,
                                     pose::PoseEstimator& estimator, AutoRigResult& result) {
  render::FramingOptions framing;
  framing.width = framing.height = o.view.image_size;
  RenderedView v;
  v.camera = render::view_camera(avatar_rig, render::View::kFront, framing);
  render::Renderer renderer;
  render::RenderOptions ro;
  ro.background = o.view.backgrounds.empty() ? std::array<float, 3>{1, 1, 1} : o.view.backgrounds[0];
  ro.thread_count = o.threads;
  render::Frame frame;
  auto t0 = Clock::now();
  if (Status s = renderer.render(avatar_rig, v.camera, ro, &frame); !s) return s;
  v.image = render::to_image(frame);
  v.render_ms = ms_since(t0);
  t0 = Clock::now();
  Result<pose::PoseResult> pose = estimator.detect(v.image);
  if (!pose) return pose.status();
  v.pose = *pose;
  v.detect_ms = ms_since(t0);
  result.timings.render_ms += v.render_ms;
  result.timings.detect_ms += v.detect_ms;
  ++result.timings.views_rendered;
  result.paper_view = v;
  if (!v.pose.detected) return Status(ErrorCode::kBadFormat, "no person in the front view");

  // Image space, made right-handed in the rig's sense: x image right (the avatar's left in a
  // front view), y image up, z towards the camera (MediaPipe's z is negative there, on x's scale).
  rig::Skeleton image_space = rig::Skeleton::with_mediapipe_connections();
  const double w = v.camera.width, h = v.camera.height;
  for (int j = 0; j < 33; ++j) {
    const pose::Landmark& l = v.pose.landmarks[static_cast<std::size_t>(j)];
    image_space.position[static_cast<std::size_t>(j)] =
        Eigen::Vector3d(l.x * w, -l.y * h, -l.z * w * o.paper_depth_factor);
  }
  Result<rig::Alignment> al = rig::align_avatar(avatar_rig, image_space);
  if (!al) return al.status();
  const Similarity back = inverse(al->fit.transform);
  rig::Skeleton sk = rig::Skeleton::with_mediapipe_connections();
  for (int j = 0; j < 33; ++j)
    sk.position[static_cast<std::size_t>(j)] =
        transform_point(back, image_space.position[static_cast<std::size_t>(j)]);
  return sk;
}

}  // namespace

Result<SkeletonMethod> parse_skeleton_method(std::string_view name) {
  if (name == "multiview") return SkeletonMethod::kMultiview;
  if (name == "paper") return SkeletonMethod::kPaper;
  return usage_error("--method '" + std::string(name) + "': expected multiview or paper");
}

const char* skeleton_method_name(SkeletonMethod method) {
  return method == SkeletonMethod::kPaper ? "paper" : "multiview";
}

Status AutoRigOptions::validate() const {
  if (views < 2 || views > 64) return usage_error("--views must be in 2..64");
  if (!(pitch_deg >= -60 && pitch_deg <= 60)) return usage_error("--pitch must be in -60..60 degrees");
  if (!(paper_depth_factor >= 0 && paper_depth_factor <= 1))
    return usage_error("--depth-factor must be in 0..1");
  if (view.image_size < 64 || view.image_size > 4096)
    return usage_error("--view-size must be in 64..4096 pixels");
  if (up_world && !(up_world->allFinite() && std::abs(up_world->norm() - 1) < 1e-6))
    return usage_error("--up must be a unit axis");
  if (facing_world) {
    if (!(facing_world->allFinite() && std::abs(facing_world->norm() - 1) < 1e-6))
      return usage_error("--front must be a unit axis");
    if (up_world && std::abs(up_world->dot(*facing_world)) > 1e-6)
      return usage_error("--front must be perpendicular to --up");
  }
  return Status::ok();
}

Result<AutoRigResult> auto_rig(GaussianCloud cloud, const std::string& source_name,
                               const AutoRigOptions& o) {
  if (Status s = o.validate(); !s) return s;
  if (Status s = cloud.validate(); !s) return Status(s).with_file(source_name);
  if (cloud.empty()) return format_error(source_name + ": the avatar has no Gaussians");
  if (Status s = check_finite(cloud, source_name); !s) return s;
  const auto t_start = Clock::now();
  auto progress = [&](std::string_view stage, int done, int total) {
    if (o.progress) o.progress(stage, done, total);
  };

  AutoRigResult result;
  auto t0 = Clock::now();
  Result<BodyAxes> axes = body_axes(cloud, source_name);
  if (!axes) return axes.status();
  result.axes = *axes;
  result.timings.axes_ms = ms_since(t0);

  pose::PoseEstimatorOptions eo;
  eo.landmark_model = o.landmark_model;
  eo.model_dir = o.model_dir;
  eo.network.threads = o.threads;
  t0 = Clock::now();
  Result<std::unique_ptr<pose::PoseEstimator>> estimator = pose::PoseEstimator::create(eo);
  if (!estimator) return estimator.status();
  result.timings.load_models_ms = ms_since(t0);

  // Views about the vertical; --up fixes it, else the first guess and, if unconvincing, its twin.
  OrbitFrame frame = orbit_frame(result.axes, false);
  if (o.up_world) {
    frame.up_world = *o.up_world;
    Eigen::Vector3d f = result.axes.axes_world.col(2);
    f -= f.dot(frame.up_world) * frame.up_world;
    if (f.norm() < 0.1) {
      f = result.axes.axes_world.col(1);
      f -= f.dot(frame.up_world) * frame.up_world;
    }
    frame.front_world = f.normalized();
    result.up_flipped = frame.up_world.dot(result.axes.axes_world.col(0)) < 0;
  }
  const std::vector<std::array<double, 2>> angles = view_angles(o.views, o.pitch_deg);
  auto run_views = [&](const OrbitFrame& f, const char* stage) -> Result<std::vector<RenderedView>> {
    auto views = render_and_detect(cloud, f, angles, o.view, **estimator,
                                   [&](int done, int total) { progress(stage, done, total); });
    if (!views) return views.status();
    for (const RenderedView& v : *views) {
      result.timings.render_ms += v.render_ms;
      result.timings.detect_ms += v.detect_ms;
      ++result.timings.views_rendered;
    }
    return views;
  };
  Result<std::vector<RenderedView>> views = run_views(frame, "views");
  if (!views) return views.status();
  UprightVotes votes = upright_votes(*views, frame.up_world);
  if (!o.up_world && (votes.upright < 2 || votes.inverted >= votes.upright)) {
    OrbitFrame flipped = orbit_frame(result.axes, true);
    Result<std::vector<RenderedView>> other = run_views(flipped, "views (upside down)");
    if (!other) return other.status();
    const UprightVotes other_votes = upright_votes(*other, flipped.up_world);
    if (better_votes(other_votes, votes)) {
      frame = flipped;
      result.up_flipped = true;
      votes = other_votes;
      std::swap(*views, *other);
    }
    // Keep every view for the report: the chosen ones first.
    for (RenderedView& v : *other) views->push_back(std::move(v));
  }
  result.views = std::move(*views);
  result.up_world = frame.up_world;
  const std::span<const RenderedView> used(result.views.data(),
                                           std::min<std::size_t>(result.views.size(), angles.size()));
  if (votes.upright == 0) {
    result.failure = "no upright person detected in any of the " +
                     std::to_string(result.views.size()) + " views of " + source_name;
    result.timings.total_ms = ms_since(t_start);
    return result;
  }

  if (o.facing_world) {
    if (std::abs(o.facing_world->dot(frame.up_world)) > 0.9)
      return usage_error("--front is (nearly) parallel to the up axis found; give --up too");
    result.facing_world = *o.facing_world;
  } else {
    const std::optional<Eigen::Vector3d> facing = facing_from_views(used, frame.up_world);
    if (!facing) return format_error(source_name + ": could not tell which way the avatar faces");
    result.facing_world = *facing;
    // BlazePose's world landmarks give the facing within ~5°; a standing body's front-back
    // principal axis gives it better, so it is taken when it agrees within 20°.
    Eigen::Vector3d depth = result.axes.axes_world.col(2);
    depth -= depth.dot(frame.up_world) * frame.up_world;
    if (depth.norm() > 0.5) {
      depth.normalize();
      const double c = depth.dot(*facing);
      if (std::abs(c) >= std::cos(20.0 * std::numbers::pi / 180.0))
        result.facing_world = c > 0 ? depth : Eigen::Vector3d(-depth);
    }
  }
  Eigen::Vector3d& facing = result.facing_world;
  facing = (facing - facing.dot(result.up_world) * result.up_world).normalized();
  const Eigen::Vector3d left = result.up_world.cross(facing);

  const double height = result.axes.height();
  result.units = height >= 0.5 && height <= 2.6 ? "m" : "avatar units";
  const double col0_sign = result.axes.axes_world.col(0).dot(result.up_world) >= 0 ? 1 : -1;
  // The floor under the body: the lowest inlier level along up, below the median.
  const double floor_offset = col0_sign > 0 ? result.axes.low : result.axes.high;
  Eigen::Vector3d origin = result.axes.median_world + result.axes.axes_world.col(0) * floor_offset;

  std::array<Eigen::Vector3d, 33> joints_world{};
  if (o.method == SkeletonMethod::kMultiview) {
    t0 = Clock::now();
    progress("triangulate", 0, 1);
    Result<SkeletonTriangulation> tri = triangulate_skeleton(used, left);
    if (!tri) {
      result.failure = tri.status().message();
      result.timings.total_ms = ms_since(t_start);
      return result;
    }
    for (int j = 0; j < 33; ++j) joints_world[static_cast<std::size_t>(j)] = tri->joints[static_cast<std::size_t>(j)].position_world;
    result.triangulation = std::move(*tri);
    result.timings.triangulate_ms = ms_since(t0);
    if (o.center_joints) {
      t0 = Clock::now();
      result.centering_shift = center_limb_joints(cloud, height, joints_world);
      result.timings.center_ms = ms_since(t0);
    }
    // Centre the rig on the pelvis.
    const Eigen::Vector3d pelvis =
        0.5 * (joints_world[landmark::kLeftHip] + joints_world[landmark::kRightHip]);
    origin += (pelvis - origin) - (pelvis - origin).dot(result.up_world) * result.up_world;
  }

  t0 = Clock::now();
  const Similarity to_rig = rig_frame_transform(result.up_world, facing, origin);
  result.rig.alignment = to_rig;
  result.rig.avatar = std::move(cloud);
  if (Status s = apply_similarity(result.rig.avatar, to_rig, o.threads); !s) return s;
  result.timings.transform_ms = ms_since(t0);

  rig::Skeleton skeleton = rig::Skeleton::with_mediapipe_connections();
  if (o.method == SkeletonMethod::kMultiview) {
    for (int j = 0; j < 33; ++j)
      skeleton.position[static_cast<std::size_t>(j)] = transform_point(to_rig, joints_world[static_cast<std::size_t>(j)]);
  } else {
    progress("front view", 0, 1);
    Result<rig::Skeleton> sk = paper_skeleton(result.rig.avatar, o, **estimator, result);
    if (!sk) {
      result.failure = "paper method: " + sk.status().message();
      result.timings.total_ms = ms_since(t_start);
      return result;
    }
    skeleton = std::move(*sk);
  }
  result.rig.skeleton = std::move(skeleton);

  t0 = Clock::now();
  progress("bind", 0, 1);
  rig::ContactBindOptions co;
  co.contact_aware = o.contact_binding;
  // 0.25 m for a person; in other units the same share of the height.
  co.max_distance_m = static_cast<float>(result.units == "m" ? 0.25 : 0.25 * height / 1.75);
  co.thread_count = o.threads;
  Result<rig::ContactBinding> cb =
      rig::bind_contact_aware(result.rig.avatar, result.rig.skeleton, o.bones, co);
  if (!cb) return cb.status();
  result.rig.binding = std::move(cb->binding);
  result.rig.ruled_out = std::move(cb->ruled_out);
  if (o.contact_binding) result.contact = std::move(*cb);
  result.timings.bind_ms = ms_since(t0);
  result.person_found = true;
  result.timings.total_ms = ms_since(t_start);
  return result;
}

}  // namespace splatrig::autorig
