// BVH forward kinematics and landmark extraction (the convention is stated in bvh.h).
#include <Eigen/Geometry>
#include <cassert>
#include <numbers>

#include "splatrig/motion/bvh.h"

namespace splatrig::motion {

std::vector<Eigen::Vector3d> bvh_world_positions(const BvhClip& clip, int frame) {
  assert(frame >= 0 && frame < clip.frame_count);
  const double* row = clip.frame(frame);
  const std::size_t n = clip.joints.size();
  std::vector<Eigen::Vector3d> pos(n);
  std::vector<Eigen::Matrix3d> rot(n);  // world rotation of each joint's frame
  for (std::size_t i = 0; i < n; ++i) {
    const BvhJoint& j = clip.joints[i];
    const bool root = j.parent < 0;
    Eigen::Vector3d t = j.offset;
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      const double v = row[static_cast<std::size_t>(j.first_channel) + c];
      const int axis = static_cast<int>(j.channels[c]) % 3;
      if (j.channels[c] <= BvhChannel::kZposition) {
        t[axis] = root ? v : t[axis] + v;
      } else {
        const double rad = v * (std::numbers::pi / 180.0);
        r = r * Eigen::AngleAxisd(rad, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      }
    }
    if (root) {
      pos[i] = t;
      rot[i] = r;
    } else {
      const auto p = static_cast<std::size_t>(j.parent);
      pos[i] = pos[p] + rot[p] * t;
      rot[i] = rot[p] * r;
    }
  }
  return pos;
}

MappedPositions bvh_landmarks(const BvhClip& clip, const BvhMapping& mapping, int frame) {
  const std::vector<Eigen::Vector3d> pos = bvh_world_positions(clip, frame);
  MappedPositions out;
  for (std::size_t id = 0; id < out.size(); ++id) {
    const int j = mapping.joint[id];
    if (j >= 0 && static_cast<std::size_t>(j) < pos.size()) out[id] = pos[static_cast<std::size_t>(j)];
  }
  return out;
}

}  // namespace splatrig::motion
