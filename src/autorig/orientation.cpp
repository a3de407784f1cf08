#include "splatrig/autorig/orientation.h"

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "splatrig/core/landmark_ids.h"

namespace splatrig::autorig {

namespace {

Eigen::Vector3d world_landmark(const RenderedView& v, int l) {
  const pose::Landmark& w = v.pose.world[static_cast<std::size_t>(l)];
  // World landmarks are metres along the camera's axes (x right, y down, z away).
  return v.camera.rotation_cam_world.transpose() *
         Eigen::Vector3d(double{w.x}, double{w.y}, double{w.z});
}

}  // namespace

UprightVotes upright_votes(std::span<const RenderedView> views, const Eigen::Vector3d& up_world) {
  UprightVotes votes;
  for (const RenderedView& v : views) {
    if (!v.pose.detected) {
      ++votes.undetected;
      continue;
    }
    // The image direction of up (near-orthographic: the camera's x, y of it).
    const Eigen::Vector3d up_cam = v.camera.rotation_cam_world * up_world;
    const Eigen::Vector2d up_img(up_cam.x(), up_cam.y());
    const Eigen::Vector2d torso =
        0.5 * (landmark_px(v, landmark::kLeftShoulder) + landmark_px(v, landmark::kRightShoulder)) -
        0.5 * (landmark_px(v, landmark::kLeftHip) + landmark_px(v, landmark::kRightHip));
    if (torso.dot(up_img) > 0) {
      ++votes.upright;
      votes.score += v.pose.detection_score;
    } else {
      ++votes.inverted;
    }
  }
  return votes;
}

std::optional<Eigen::Vector3d> facing_from_views(std::span<const RenderedView> views,
                                                 const Eigen::Vector3d& up_world) {
  const Eigen::Vector3d up = up_world.normalized();
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> weights;
  for (const RenderedView& v : views) {
    if (!v.pose.detected) continue;
    const Eigen::Vector3d left =
        world_landmark(v, landmark::kLeftShoulder) - world_landmark(v, landmark::kRightShoulder) +
        world_landmark(v, landmark::kLeftHip) - world_landmark(v, landmark::kRightHip);
    Eigen::Vector3d facing = left.cross(up);
    facing -= facing.dot(up) * up;
    if (facing.norm() < 1e-6) continue;
    dirs.push_back(facing.normalized());
    weights.push_back(std::max(1e-3, double{v.pose.detection_score}));
  }
  if (dirs.empty()) return std::nullopt;
  // The largest group: for each candidate, the weight of the facings within 45° of it.
  const double cos45 = std::sqrt(0.5);
  std::size_t best = 0;
  double best_w = -1;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    double w = 0;
    for (std::size_t k = 0; k < dirs.size(); ++k)
      if (dirs[i].dot(dirs[k]) >= cos45) w += weights[k];
    if (w > best_w) {
      best_w = w;
      best = i;
    }
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < dirs.size(); ++k)
    if (dirs[best].dot(dirs[k]) >= cos45) sum += weights[k] * dirs[k];
  return sum.normalized();
}

Result<Eigen::Vector3d> parse_axis(std::string_view text, const char* option) {
  std::string_view t = text;
  double sign = 1;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    sign = t[0] == '-' ? -1 : 1;
    t.remove_prefix(1);
  }
  if (t == "x") return Eigen::Vector3d(sign, 0, 0);
  if (t == "y") return Eigen::Vector3d(0, sign, 0);
  if (t == "z") return Eigen::Vector3d(0, 0, sign);
  return usage_error(std::string(option) + " '" + std::string(text) +
                     "': expected an axis: +x, -x, +y, -y, +z or -z");
}

Similarity rig_frame_transform(const Eigen::Vector3d& up_world, const Eigen::Vector3d& facing_world,
                               const Eigen::Vector3d& origin_world) {
  const Eigen::Vector3d up = up_world.normalized();
  Eigen::Vector3d facing = facing_world - facing_world.dot(up) * up;
  facing.normalize();
  const Eigen::Vector3d left = up.cross(facing);
  Similarity xf;
  xf.rotation.row(0) = left.transpose();
  xf.rotation.row(1) = up.transpose();
  xf.rotation.row(2) = facing.transpose();
  xf.translation = -(xf.rotation * origin_world);
  return xf;
}

}  // namespace splatrig::autorig
