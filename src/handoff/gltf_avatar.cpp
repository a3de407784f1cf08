// The animated glTF avatar (gltf_avatar.h).
#include "splatrig/handoff/gltf_avatar.h"

#include <Eigen/Core>
#include <array>
#include <vector>

#include "splatrig/io/gltf_splats.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::handoff {

namespace {

using rig::kRigJointCount;

std::vector<double> vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string gltf_joint_name(int joint) {
  if (const char* vrm = rig::vrm_bone_name(joint)) return vrm;
  const char* ours = rig::joint_name(joint);
  return ours ? ours : "joint_" + std::to_string(joint);
}

Status write_gltf_avatar(const rig::RigData& rig, std::span<const NamedMotion> motions,
                         std::FILE* out, bool binary) {
  const GaussianCloud& cloud = rig.avatar;
  const std::size_t n = cloud.size();
  if (rig.binding.size() != n)
    return usage_error("export: the binding has " + std::to_string(rig.binding.size()) +
                       " Gaussians, the avatar " + std::to_string(n));
  const rig::SkinWeights weights =
      rig.weights ? *rig.weights : rig::SkinWeights::from_hard(rig.binding);
  if (weights.size() != n)
    return usage_error("export: the weights have " + std::to_string(weights.size()) +
                       " Gaussians, the avatar " + std::to_string(n));
  if (Status s = weights.validate(); !s) return usage_error("export: weights: " + s.message());
  Result<tinygltf::Model> built = io::gltf_splat_model(cloud);
  if (!built) return built.status();
  tinygltf::Model& m = *built;

  // Joint nodes, parents first; skin index k for node 1 + k.
  const rig::JointTree& tree = rig::joint_tree();
  const std::array<Eigen::Vector3d, kRigJointCount> rest = rig::rig_joint_positions(rig.skeleton);
  std::array<int, kRigJointCount> node_of{}, skin_index{};
  for (int k = 0; k < kRigJointCount; ++k) {
    const int j = tree.order[static_cast<std::size_t>(k)];
    node_of[static_cast<std::size_t>(j)] = static_cast<int>(m.nodes.size());
    skin_index[static_cast<std::size_t>(j)] = k;
    const int p = tree.parent[static_cast<std::size_t>(j)];
    tinygltf::Node node;
    node.name = gltf_joint_name(j);
    node.translation = vec(p < 0 ? rest[static_cast<std::size_t>(j)]
                                 : Eigen::Vector3d(rest[static_cast<std::size_t>(j)] -
                                                   rest[static_cast<std::size_t>(p)]));
    m.nodes.push_back(node);
    if (p >= 0) m.nodes[static_cast<std::size_t>(node_of[static_cast<std::size_t>(p)])].children.push_back(node_of[static_cast<std::size_t>(j)]);
  }
  const int rest_node = static_cast<int>(m.nodes.size());
  {
    tinygltf::Node node;
    node.name = "splatrig_rest";
    m.nodes.push_back(node);
  }
  const int pelvis_node = node_of[rig::kPelvis];
  m.scenes[0].nodes = {0, pelvis_node, rest_node};

  // Skin: joints in tree order, then the rest joint; inverse bind matrices (column-major).
  tinygltf::Skin skin;
  skin.name = "rig";
  std::vector<float> ibm;
  for (int k = 0; k < kRigJointCount; ++k) {
    const int j = tree.order[static_cast<std::size_t>(k)];
    skin.joints.push_back(node_of[static_cast<std::size_t>(j)]);
    const Eigen::Vector3d& r = rest[static_cast<std::size_t>(j)];
    const float t[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(-r.x()), float(-r.y()), float(-r.z()), 1};
    ibm.insert(ibm.end(), t, t + 16);
  }
  skin.joints.push_back(rest_node);
  const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  ibm.insert(ibm.end(), identity, identity + 16);
  skin.skeleton = pelvis_node;
  skin.inverseBindMatrices = io::gltf_add_accessor(m, ibm.data(), ibm.size() * sizeof(float),
                                                   TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                   TINYGLTF_TYPE_MAT4, skin.joints.size(), false);
  m.skins.push_back(skin);
  m.nodes[0].skin = 0;

  // JOINTS_0 / WEIGHTS_0 from the weights: each bone's carrier joint.
  const std::span<const rig::JointPair> bones = rig::bones_of(weights.bone_set);
  const auto rest_index = static_cast<std::uint16_t>(kRigJointCount);
  std::vector<std::uint16_t> joints(4 * n);
  std::vector<float> w(4 * n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    if (weights.is_unbound(i)) {
      for (std::size_t s = 0; s < 4; ++s) joints[4 * i + s] = rest_index;
      w[4 * i] = 1;
      continue;
    }
    float sum = 0;
    for (std::size_t s = 0; s < 4; ++s) sum += weights.weight[i][s];
    for (std::size_t s = 0; s < 4; ++s) {
      const int carrier = rig::bone_carrier(bones[weights.bone[i][s]]);
      joints[4 * i + s] = static_cast<std::uint16_t>(skin_index[static_cast<std::size_t>(carrier)]);
      w[4 * i + s] = weights.weight[i][s] / sum;
    }
  }
  tinygltf::Primitive& prim = m.meshes[0].primitives[0];
  prim.attributes["JOINTS_0"] = io::gltf_add_accessor(
      m, joints.data(), joints.size() * sizeof(std::uint16_t),
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, n, false);
  prim.attributes["WEIGHTS_0"] = io::gltf_add_accessor(
      m, w.data(), w.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, n,
      false);
  for (const char* a : {"JOINTS_0", "WEIGHTS_0"})
    m.bufferViews[static_cast<std::size_t>(m.accessors[static_cast<std::size_t>(prim.attributes[a])].bufferView)].target =
        TINYGLTF_TARGET_ARRAY_BUFFER;

  // Animations.
  for (const NamedMotion& nm : motions) {
    const rig::Motion& motion = nm.motion;
    if (motion.frames.empty()) return usage_error("motion " + nm.name + ": no frames");
    std::vector<rig::Pose> poses;
    std::vector<float> times;
    for (std::size_t k = 0; k < motion.frames.size(); ++k) {
      Result<rig::Pose> p = rig::frame_pose(motion.frames[k]);
      if (!p) return usage_error("motion " + nm.name + " frame " + std::to_string(k) + ": " + p.status().message());
      poses.push_back(*p);
      const auto t = static_cast<float>(rig::frame_time(motion, k));
      if (!times.empty() && !(t > times.back()))
        return usage_error("motion " + nm.name + " frame " + std::to_string(k) + ": its time does not rise");
      times.push_back(t);
    }
    tinygltf::Animation anim;
    anim.name = nm.name;
    const int input = io::gltf_add_accessor(m, times.data(), times.size() * sizeof(float),
                                            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR,
                                            times.size(), false);
    m.accessors[static_cast<std::size_t>(input)].minValues = {times.front()};
    m.accessors[static_cast<std::size_t>(input)].maxValues = {times.back()};
    const auto channel = [&](int node, const char* path, const std::vector<float>& values, int type) {
      tinygltf::AnimationSampler s;
      s.input = input;
      s.output = io::gltf_add_accessor(m, values.data(), values.size() * sizeof(float),
                                       TINYGLTF_COMPONENT_TYPE_FLOAT, type, times.size(), false);
      s.interpolation = "LINEAR";
      anim.samplers.push_back(s);
      tinygltf::AnimationChannel c;
      c.sampler = static_cast<int>(anim.samplers.size()) - 1;
      c.target_node = node;
      c.target_path = path;
      anim.channels.push_back(c);
    };
    for (int k = 0; k < kRigJointCount; ++k) {
      const int j = tree.order[static_cast<std::size_t>(k)];
      bool moves = false;
      for (const rig::Pose& p : poses) {
        const Eigen::Quaterniond& q = p.local[static_cast<std::size_t>(j)];
        moves = moves || !(q.w() == 1 && q.x() == 0 && q.y() == 0 && q.z() == 0);
      }
      if (!moves) continue;
      std::vector<float> q;
      Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
      for (const rig::Pose& p : poses) {
        Eigen::Quaterniond r = p.local[static_cast<std::size_t>(j)].normalized();
        if (r.dot(previous) < 0) r.coeffs() = -r.coeffs();  // the short way between keys
        previous = r;
        q.insert(q.end(), {float(r.x()), float(r.y()), float(r.z()), float(r.w())});
      }
      channel(node_of[static_cast<std::size_t>(j)], "rotation", q, TINYGLTF_TYPE_VEC4);
    }
    std::vector<float> t;
    bool travels = false;
    for (const rig::Pose& p : poses) {
      const Eigen::Vector3d v = rest[rig::kPelvis] + p.root_translation;
      travels = travels || !p.root_translation.isZero(0);
      t.insert(t.end(), {float(v.x()), float(v.y()), float(v.z())});
    }
    if (travels) channel(pelvis_node, "translation", t, TINYGLTF_TYPE_VEC3);
    if (anim.channels.empty()) channel(pelvis_node, "translation", t, TINYGLTF_TYPE_VEC3);
    m.animations.push_back(anim);
  }
  return io::write_gltf(m, out, binary);
}

}  // namespace splatrig::handoff
