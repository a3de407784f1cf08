// A ground-truth avatar folder in the shared avatars' layout, made from our synthetic human, so
// the GT reader and the skinning evaluation run without ../shared. The "model" skeleton is our
// own 35-joint tree (model joint i = rig joint i, named "rig_<name>"), the GT weights are our
// smooth weights summed per carrier joint, and each pose's skinning matrices are our forward
// kinematics: posing with the same weights must then reproduce it (LBS exactly).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "splatrig/core/byte_codec.h"
#include "splatrig/core/synthetic_human.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skeleton.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::eval::synthetic_gt {

struct Folder {
  rig::Skeleton skeleton;
  rig::SkinWeights weights;  // ours, from which the GT weights were made
};

inline nlohmann::json vec(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// The poses written as posed_1.json, posed_2.json, ...
inline std::vector<std::vector<rig::RotationCommand>> synthetic_poses() {
  return {
      {{13, Eigen::Vector3d::UnitX(), -90, 'x'}},  // left elbow
      {{24, Eigen::Vector3d::UnitX(), -45, 'x'},
       {26, Eigen::Vector3d::UnitX(), 60, 'x'}},  // right leg
      {{11, Eigen::Vector3d::UnitZ(), 80, 'z'},
       {12, Eigen::Vector3d::UnitZ(), -80, 'z'},
       {rig::kNeck, Eigen::Vector3d::UnitY(), 20, 'y'}},  // arms up, shoulders turned
  };
}

// Writes the folder into dir; gaussians >= 1000.
inline Folder write_folder(const std::filesystem::path& dir, std::size_t gaussians = 6000) {
  namespace fs = std::filesystem;
  SyntheticHumanOptions so;
  so.count = gaussians;
  so.sh_degree = 1;
  const SyntheticHuman human = make_synthetic_human(so);
  Folder f;
  f.skeleton = rig::Skeleton::with_mediapipe_connections();
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
    f.skeleton.position[static_cast<std::size_t>(j)] =
        human.joints[static_cast<std::size_t>(j)].cast<double>();
  const auto rest = rig::rig_joint_positions(f.skeleton);
  Result<rig::Binding> hard = rig::bind_gaussians(
      human.cloud.pos, rig::bone_segments(rest, rig::kDefaultBoneSet), rig::kDefaultBoneSet);
  Result<rig::SkinWeights> w = rig::smooth_weights(human.cloud.pos, *hard, f.skeleton);
  f.weights = *w;
  (void)io::write_splat_file(human.cloud, (dir / "avatar.ply").string());

  const rig::JointTree& tree = rig::joint_tree();
  nlohmann::json gt;
  gt["units"] = "m";
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
    gt["joints"][std::to_string(j)] = {{"name", rig::joint_name(j)},
                                       {"position", vec(rest[static_cast<std::size_t>(j)])}};
  gt["bones"] = nlohmann::json::array();
  for (int j = 0; j < rig::kRigJointCount; ++j) {
    nlohmann::json b = {{"index", j},
                        {"name", std::string("rig_") + rig::joint_name(j)},
                        {"rest_position", vec(rest[static_cast<std::size_t>(j)])}};
    const int p = tree.parent[static_cast<std::size_t>(j)];
    b["parent_name"] =
        p < 0 ? nlohmann::json(nullptr) : nlohmann::json(std::string("rig_") + rig::joint_name(p));
    gt["bones"].push_back(b);
  }
  write_text(dir / "gt.json", gt.dump());

  // GT weights: ours summed per carrier joint (= model joint).
  const std::size_t n = human.cloud.size();
  std::vector<std::byte> bytes(24 * n);
  const auto bones = rig::bones_of(rig::kDefaultBoneSet);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<std::uint16_t, 4> joint{};
    std::array<float, 4> weight{};
    int used = 0;
    for (std::size_t s = 0; s < 4 && !f.weights.is_unbound(i); ++s) {
      if (f.weights.weight[i][s] <= 0) continue;
      const auto c = static_cast<std::uint16_t>(rig::bone_carrier(bones[f.weights.bone[i][s]]));
      int k = 0;
      while (k < used && joint[static_cast<std::size_t>(k)] != c) ++k;
      if (k == used) joint[static_cast<std::size_t>(used++)] = c;
      weight[static_cast<std::size_t>(k)] += f.weights.weight[i][s];
    }
    for (std::size_t s = 0; s < 4; ++s) {
      store_u16_le(&bytes[8 * i + 2 * s], joint[s]);
      store_f32_le(&bytes[8 * n + 16 * i + 4 * s], weight[s]);
    }
  }
  std::ofstream(dir / "weights.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));

  const auto poses = synthetic_poses();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const rig::Pose pose = *rig::pose_from_commands(poses[k]);
    const rig::PosedSkeleton posed = rig::forward_kinematics(rest, pose);
    nlohmann::json pj;
    pj["pose"] = "synthetic_" + std::to_string(k + 1);
    pj["description"] = "our forward kinematics";
    for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
      pj["joints"][std::to_string(j)] = {
          {"name", rig::joint_name(j)},
          {"position", vec(posed.position[static_cast<std::size_t>(j)])},
          {"carried_by", std::string("rig_") + rig::joint_name(j)}};
    pj["joint_rotations"] = nlohmann::json::array();
    pj["skinning_matrices_4x4"] = nlohmann::json::array();
    for (int j = 0; j < rig::kRigJointCount; ++j) {
      const rig::RigidTransform& t = posed.transform[static_cast<std::size_t>(j)];
      nlohmann::json m = nlohmann::json::array();
      for (int r = 0; r < 3; ++r)
        m.push_back({t.rotation(r, 0), t.rotation(r, 1), t.rotation(r, 2), t.translation(r)});
      m.push_back({0.0, 0.0, 0.0, 1.0});
      pj["skinning_matrices_4x4"].push_back(m);
      const Eigen::AngleAxisd aa(pose.local[static_cast<std::size_t>(j)]);
      if (std::abs(aa.angle()) > 1e-9)
        pj["joint_rotations"].push_back(
            {{"index", j}, {"world_delta_deg", aa.angle() * 180 / 3.14159265358979}});
    }
    write_text(dir / ("posed_" + std::to_string(k + 1) + ".json"), pj.dump());
  }
  return f;
}

}  // namespace splatrig::eval::synthetic_gt
