// The animated glTF avatar (gltf_avatar.h), written with io::GltfWriter.
#include "splatrig/handoff/gltf_avatar.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "splatrig/io/gltf_splats.h"
#include "splatrig/io/gltf_writer.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::handoff {

namespace {

using nlohmann::json;
using rig::kRigJointCount;

constexpr const char* kFormat = "splatrig.gltf_avatar/1";
constexpr const char* kVisibility = "KHR_node_visibility";

template <class T>
std::vector<std::byte> bytes_of(const std::vector<T>& v) {
  std::vector<std::byte> out(v.size() * sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), v.data(), out.size());
  return out;
}

int node_count(const json& doc) {
  return doc.contains("nodes") ? static_cast<int>(doc["nodes"].size()) : 0;
}

int add_node(json& doc, json node) {
  doc["nodes"].push_back(std::move(node));
  return node_count(doc) - 1;
}

// The rig's joints as nodes named prefix + gltf_joint_name, parents first (tree order), each a
// translation from its parent, under a root node that never moves: the rest joint (the unbound
// Gaussians' joint, and the skin's common root, as glTF requires): `root` or, when null, a new
// node named prefix + "splatrig_rest".
struct JointNodes {
  std::array<int, kRigJointCount> of{};
  int root = -1;
};

JointNodes add_joint_nodes(json& doc, const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                           const std::string& prefix, json root) {
  const rig::JointTree& tree = rig::joint_tree();
  JointNodes nodes;
  if (root.is_null()) root = {{"name", prefix + "splatrig_rest"}};
  nodes.root = add_node(doc, std::move(root));
  for (int k = 0; k < kRigJointCount; ++k) {
    const auto j = static_cast<std::size_t>(tree.order[static_cast<std::size_t>(k)]);
    const int p = tree.parent[j];
    const Eigen::Vector3d t =
        p < 0 ? rest[j] : Eigen::Vector3d(rest[j] - rest[static_cast<std::size_t>(p)]);
    nodes.of[j] = add_node(doc, {{"name", prefix + gltf_joint_name(static_cast<int>(j))},
                                 {"translation", {t.x(), t.y(), t.z()}}});
    const int parent = p < 0 ? nodes.root : nodes.of[static_cast<std::size_t>(p)];
    doc["nodes"][static_cast<std::size_t>(parent)]["children"].push_back(nodes.of[j]);
  }
  return nodes;
}

// The skin over `nodes` (tree order, then the rest joint) and the splat node that uses it.
Status add_skin(io::GltfWriter& w, const rig::RigData& rig, const rig::SkinWeights& weights,
                const std::array<Eigen::Vector3d, kRigJointCount>& rest, const JointNodes& nodes) {
  json& doc = w.doc();
  const rig::JointTree& tree = rig::joint_tree();
  std::array<std::uint16_t, kRigJointCount> skin_index{};
  json joints = json::array();
  std::vector<float> ibm;
  for (int k = 0; k < kRigJointCount; ++k) {
    const auto j = static_cast<std::size_t>(tree.order[static_cast<std::size_t>(k)]);
    skin_index[j] = static_cast<std::uint16_t>(k);
    joints.push_back(nodes.of[j]);
    const Eigen::Vector3f r = rest[j].cast<float>();
    ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -r.x(), -r.y(), -r.z(), 1});
  }
  joints.push_back(nodes.root);
  ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  const int ibm_accessor =
      w.add_accessor(w.add_view(bytes_of(ibm), 0), 0, io::kGltfFloat, "MAT4", joints.size());
  doc["skins"].push_back({{"name", "rig"},
                          {"joints", std::move(joints)},
                          {"skeleton", nodes.root},
                          {"inverseBindMatrices", ibm_accessor}});

  Result<int> mesh = io::gltf_add_splats(w, rig.avatar, "splats");
  if (!mesh) return mesh.status();
  // JOINTS_0 / WEIGHTS_0 from the weights: each bone given to the joint that carries it.
  std::vector<std::uint16_t> carrier_index;
  for (const rig::JointPair& bone : rig::bones_of(weights.bone_set))
    carrier_index.push_back(skin_index[static_cast<std::size_t>(rig::bone_carrier(bone))]);
  const auto rest_index = static_cast<std::uint16_t>(kRigJointCount);
  const std::size_t n = weights.size();
  const int joint_view = w.add_view(
      n, 4 * sizeof(std::uint16_t),
      [&weights, carrier_index, rest_index](std::size_t first, std::size_t count,
                                            std::byte* dst) -> Status {
        auto* out = reinterpret_cast<std::uint16_t*>(dst);
        for (std::size_t i = first; i < first + count; ++i, out += 4) {
          const bool unbound = weights.is_unbound(i);
          for (std::size_t s = 0; s < 4;
               ++s) {  // unused slots (weight 0) name joint 0, as glTF asks
            const std::uint16_t b = weights.bone[i][s];
            if (unbound || !(weights.weight[i][s] > 0)) {
              out[s] = unbound && s == 0 ? rest_index : std::uint16_t{0};
            } else if (b >= carrier_index.size()) {
              return usage_error("export: weights: Gaussian " + std::to_string(i) + " names bone " +
                                 std::to_string(b) + " of " + std::to_string(carrier_index.size()));
            } else {
              out[s] = carrier_index[b];
            }
          }
        }
        return Status::ok();
      },
      io::kGltfArrayBuffer);
  const int weight_view = w.add_view(
      n, 4 * sizeof(float),
      [&weights](std::size_t first, std::size_t count, std::byte* dst) -> Status {
        auto* out = reinterpret_cast<float*>(dst);
        for (std::size_t i = first; i < first + count; ++i, out += 4) {
          if (weights.is_unbound(i)) {
            out[0] = 1;
            out[1] = out[2] = out[3] = 0;
            continue;
          }
          const std::array<float, 4>& wi = weights.weight[i];
          const float sum = wi[0] + wi[1] + wi[2] + wi[3];
          if (!(sum > 0 && std::isfinite(sum)) || !(std::min({wi[0], wi[1], wi[2], wi[3]}) >= 0))
            return usage_error("export: weights: Gaussian " + std::to_string(i) +
                               " has weights that are negative, not finite or all zero");
          for (std::size_t s = 0; s < 4; ++s) out[s] = wi[s] / sum;
        }
        return Status::ok();
      },
      io::kGltfArrayBuffer);
  json& attributes = doc["meshes"][static_cast<std::size_t>(*mesh)]["primitives"][0]["attributes"];
  attributes["JOINTS_0"] = w.add_accessor(joint_view, 0, io::kGltfUnsignedShort, "VEC4", n);
  attributes["WEIGHTS_0"] = w.add_accessor(weight_view, 0, io::kGltfFloat, "VEC4", n);
  add_node(
      doc,
      {{"name", "splats"}, {"mesh", *mesh}, {"skin", static_cast<int>(doc["skins"].size()) - 1}});
  return Status::ok();
}

// The Gaussians split by their bound bone's carrier joint (the hard binding), each part in its
// joint's frame (rest position subtracted); index kRigJointCount: the unbound, untouched.
std::vector<GaussianCloud> split_parts(const rig::RigData& rig,
                                       const std::array<Eigen::Vector3d, kRigJointCount>& rest) {
  const GaussianCloud& c = rig.avatar;
  const std::span<const rig::JointPair> bones = rig::bones_of(rig.binding.bone_set);
  std::vector<std::vector<std::size_t>> members(kRigJointCount + 1);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::uint16_t b = rig.binding.bone[i];
    members[b == rig::kUnbound ? kRigJointCount
                               : static_cast<std::size_t>(rig::bone_carrier(bones[b]))]
        .push_back(i);
  }
  std::vector<GaussianCloud> parts(members.size());
  const auto k = static_cast<std::size_t>(c.rest_count());
  for (std::size_t j = 0; j < members.size(); ++j) {
    GaussianCloud& p = parts[j];
    p.sh_degree = c.sh_degree;
    p.resize(members[j].size());
    const Eigen::Vector3f origin =
        j < kRigJointCount ? Eigen::Vector3f(rest[j].cast<float>()) : Eigen::Vector3f::Zero();
    for (std::size_t m = 0; m < members[j].size(); ++m) {
      const std::size_t i = members[j][m];
      for (std::size_t a = 0; a < 3; ++a) {
        p.pos[3 * m + a] = c.pos[3 * i + a] - origin[static_cast<Eigen::Index>(a)];
        p.log_scale[3 * m + a] = c.log_scale[3 * i + a];
        p.sh_dc[3 * m + a] = c.sh_dc[3 * i + a];
      }
      std::copy_n(&c.quat_wxyz[4 * i], 4, &p.quat_wxyz[4 * m]);
      p.opacity_logit[m] = c.opacity_logit[i];
      std::copy_n(c.sh_rest.begin() + static_cast<std::ptrdiff_t>(3 * k * i), 3 * k,
                  p.sh_rest.begin() + static_cast<std::ptrdiff_t>(3 * k * m));
    }
  }
  return parts;
}

// Each non-empty part as the mesh of its joint's node.
Status add_parts(io::GltfWriter& w, const std::vector<GaussianCloud>& parts,
                 const JointNodes& nodes) {
  for (std::size_t j = 0; j < parts.size(); ++j) {
    if (parts[j].empty()) continue;
    const int node = j < kRigJointCount ? nodes.of[j] : nodes.root;
    std::string name = w.doc()["nodes"][static_cast<std::size_t>(node)]["name"].get<std::string>();
    Result<int> mesh = io::gltf_add_splats(w, parts[j], name);
    if (!mesh) return mesh.status();
    w.doc()["nodes"][static_cast<std::size_t>(node)]["mesh"] = *mesh;
  }
  return Status::ok();
}

// One animation per motion over the joint trees in `trees` (the same samplers for each tree).
Status add_animations(io::GltfWriter& w, std::span<const NamedMotion> motions, double fps,
                      const std::array<Eigen::Vector3d, kRigJointCount>& rest,
                      std::span<const JointNodes> trees) {
  const rig::JointTree& tree = rig::joint_tree();
  for (const NamedMotion& nm : motions) {
    const motion::Motion& motion = nm.motion;
    if (motion.frames.empty()) return usage_error("motion " + nm.name + ": no frames");
    std::vector<rig::Pose> poses;
    std::vector<float> times;
    if (fps > 0) {
      Result<std::vector<rig::Pose>> sampled = motion::resample_motion(motion, fps);
      if (!sampled) return usage_error("motion " + nm.name + ": " + sampled.status().message());
      poses = std::move(*sampled);
      const double t0 = motion::frame_time(motion, 0);
      for (std::size_t k = 0; k < poses.size(); ++k)
        times.push_back(static_cast<float>(t0 + static_cast<double>(k) / fps));
    } else {
      for (std::size_t k = 0; k < motion.frames.size(); ++k) {
        Result<rig::Pose> p = motion::frame_pose(motion.frames[k]);
        if (!p)
          return usage_error("motion " + nm.name + " frame " + std::to_string(k) + ": " +
                             p.status().message());
        poses.push_back(*p);
        times.push_back(static_cast<float>(motion::frame_time(motion, k)));
      }
    }
    for (std::size_t k = 1; k < times.size(); ++k)
      if (!(times[k] > times[k - 1]))
        return usage_error("motion " + nm.name + " frame " + std::to_string(k) +
                           ": its time does not rise");
    json anim = {{"name", nm.name}, {"samplers", json::array()}, {"channels", json::array()}};
    const int input =
        w.add_accessor(w.add_view(bytes_of(times), 0), 0, io::kGltfFloat, "SCALAR", times.size());
    w.doc()["accessors"][static_cast<std::size_t>(input)]["min"] = {times.front()};
    w.doc()["accessors"][static_cast<std::size_t>(input)]["max"] = {times.back()};
    const auto channel = [&](int joint, const char* path, const std::vector<float>& values,
                             const char* type) {
      const int output =
          w.add_accessor(w.add_view(bytes_of(values), 0), 0, io::kGltfFloat, type, times.size());
      anim["samplers"].push_back(
          {{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
      const std::size_t sampler = anim["samplers"].size() - 1;
      for (const JointNodes& nodes : trees)
        anim["channels"].push_back(
            {{"sampler", sampler},
             {"target", {{"node", nodes.of[static_cast<std::size_t>(joint)]}, {"path", path}}}});
    };
    for (int k = 0; k < kRigJointCount; ++k) {
      const auto j = static_cast<std::size_t>(tree.order[static_cast<std::size_t>(k)]);
      bool moves = false;
      for (const rig::Pose& p : poses) {
        const Eigen::Quaterniond& q = p.local[j];
        moves = moves || !(q.w() == 1 && q.x() == 0 && q.y() == 0 && q.z() == 0);
      }
      if (!moves) continue;
      std::vector<float> q;
      Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
      for (const rig::Pose& p : poses) {
        Eigen::Quaterniond r = p.local[j].normalized();
        if (r.dot(previous) < 0) r.coeffs() = -r.coeffs();  // the short way between keys
        previous = r;
        q.insert(q.end(), {float(r.x()), float(r.y()), float(r.z()), float(r.w())});
      }
      channel(static_cast<int>(j), "rotation", q, "VEC4");
    }
    std::vector<float> t;
    bool travels = false;
    for (const rig::Pose& p : poses) {
      const Eigen::Vector3d v = rest[rig::kPelvis] + p.root_translation;
      travels = travels || !p.root_translation.isZero(0);
      t.insert(t.end(), {float(v.x()), float(v.y()), float(v.z())});
    }
    if (travels || anim["channels"].empty()) channel(rig::kPelvis, "translation", t, "VEC3");
    w.doc()["animations"].push_back(std::move(anim));
  }
  return Status::ok();
}

}  // namespace

std::string gltf_joint_name(int joint) {
  if (const char* vrm = rig::vrm_bone_name(joint)) return vrm;
  const char* ours = rig::joint_name(joint);
  return ours ? ours : "joint_" + std::to_string(joint);
}

const char* export_mode_name(ExportMode mode) {
  switch (mode) {
    case ExportMode::kSkin:
      return "skin";
    case ExportMode::kParts:
      return "parts";
    case ExportMode::kBoth:
      return "both";
  }
  return "?";
}

Result<ExportMode> parse_export_mode(std::string_view name) {
  for (ExportMode m : {ExportMode::kSkin, ExportMode::kParts, ExportMode::kBoth})
    if (name == export_mode_name(m)) return m;
  return usage_error("unknown export mode '" + std::string(name) + "' (skin, parts or both)");
}

Status write_gltf_avatar(const rig::RigData& rig, std::span<const NamedMotion> motions,
                         const ExportOptions& options, std::FILE* out, bool binary) {
  const std::size_t n = rig.avatar.size();
  if (rig.binding.size() != n)
    return usage_error("export: the binding has " + std::to_string(rig.binding.size()) +
                       " Gaussians, the avatar " + std::to_string(n));
  if (Status s = rig.binding.validate(); !s) return usage_error("export: binding: " + s.message());
  const bool skin = options.mode != ExportMode::kParts, parts = options.mode != ExportMode::kSkin;
  if (skin && !rig.weights)
    return usage_error(
        "export: the rig has no smooth weights (weights.bin), so it cannot be skinned; "
        "--mode parts exports it as rigid parts");
  // The weights' values are checked as they are written (bone indices in range, weights
  // non-negative with a positive sum; each Gaussian's are normalised): a full validate() would
  // cost a quarter of the export (read_rig_dir has run it on a rig read from disk).
  if (skin && (rig.weights->size() != n || rig.weights->weight.size() != n))
    return usage_error("export: the weights have " + std::to_string(rig.weights->size()) +
                       " Gaussians, the avatar " + std::to_string(n));
  if (!(options.fps >= 0 && options.fps <= 1000))
    return usage_error("export: --fps must be in (0, 1000]");

  io::GltfWriter w(kFormat);
  json& doc = w.doc();
  const std::array<Eigen::Vector3d, kRigJointCount> rest = rig::rig_joint_positions(rig.skeleton);
  std::vector<JointNodes> trees;
  json roots = json::array();
  std::vector<GaussianCloud> pieces;  // alive until the write
  if (skin) {
    trees.push_back(add_joint_nodes(doc, rest, "", nullptr));
    if (Status s = add_skin(w, rig, *rig.weights, rest, trees.back()); !s) return s;
    roots.push_back(node_count(doc) - 1);
    roots.push_back(trees.back().root);
  }
  if (parts) {
    pieces = split_parts(rig, rest);
    // With the skin, the parts are hidden under one root users can show (KHR_node_visibility).
    json root = nullptr;
    if (skin) {
      root = {{"name", "splatrig_parts"}, {"extensions", {{kVisibility, {{"visible", false}}}}}};
      doc["extensionsUsed"].push_back(kVisibility);
    }
    trees.push_back(add_joint_nodes(doc, rest, skin ? "parts_" : "", std::move(root)));
    if (Status s = add_parts(w, pieces, trees.back()); !s) return s;
    roots.push_back(trees.back().root);
  }
  doc["scenes"] = json::array({{{"name", "avatar"}, {"nodes", std::move(roots)}}});
  doc["scene"] = 0;
  if (Status s = add_animations(w, motions, options.fps, rest, trees); !s) return s;
  return w.write(out, binary);
}

}  // namespace splatrig::handoff
