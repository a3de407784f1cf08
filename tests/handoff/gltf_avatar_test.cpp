// The animated glTF avatar: read back as a glTF player would (our clip reader's node sampling,
// the file's skin, inverse bind matrices, JOINTS_0 / WEIGHTS_0), every joint's world transform at
// every frame is the rig's FK, and the player's linear blend skinning of the splats is our LBS;
// the joints carry VRM humanoid names, so `transfer` takes the file back onto the rig; the CLI
// writes it atomically and refuses bad output names.
#include "splatrig/handoff/gltf_avatar.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "splatrig/io/gltf_splats.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/motion/gltf_clip.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skinning.h"
#include "test_support.h"

namespace splatrig::handoff {
namespace {

using splatrig::testing::run_cli;
using splatrig::testing::TempDir;

// A bound synthetic human (smooth weights) and a 3-frame motion: arm, spine, knee, root travel.
struct Fixture {
  TempDir dir;
  rig::RigData rig;
  motion::Motion motion;
  Fixture() {
    EXPECT_EQ(run_cli({"synth", "-o", dir.file("h.ply"), "--gaussians", "4000", "--skeleton",
                       dir.file("s.json")})
                  .exit_code,
              0);
    EXPECT_EQ(run_cli({"bind", dir.file("h.ply"), dir.file("s.json"), "-o", dir.file("rig"),
                       "--no-align"})
                  .exit_code,
              0);
    Result<rig::RigData> r = rig::read_rig_dir(dir.file("rig"));
    EXPECT_TRUE(r) << r.status().to_string();
    rig = std::move(*r);
    std::ofstream(dir.file("m.json")) << R"({"format": "splatrig.motion/1", "fps": 4, "frames": [
      {"commands": []},
      {"commands": [{"joint": 11, "axis": "z", "angle": 80}, {"joint": "spine", "axis": "x", "angle": 25},
                    {"joint": "left_knee", "axis": "x", "angle": 50}], "root": [0, -0.05, 0.02]},
      {"commands": [{"joint": 11, "axis": [0, 1, 1], "angle": 150}, {"joint": "chest", "axis": "y", "angle": -30},
                    {"joint": "neck", "axis": "x", "angle": 20}]}]})";
    Result<motion::Motion> m = motion::read_motion_json(dir.file("m.json"));
    EXPECT_TRUE(m) << m.status().to_string();
    motion = *m;
  }
};

std::vector<std::byte> encode(const rig::RigData& rig, const motion::Motion& motion,
                              ExportOptions options = {}) {
  const NamedMotion nm{"wave", motion};
  return splatrig::testing::capture([&](std::FILE* f) {
    return write_gltf_avatar(rig, std::span<const NamedMotion>(&nm, 1), options, f, true);
  });
}

// The file node of each rig joint by its name (prefix + gltf_joint_name), and of the rest joint
// (the root: rest_name).
std::vector<int> joint_nodes(const tinygltf::Model& m, const std::string& prefix,
                             const std::string& rest_name = "splatrig_rest") {
  std::vector<int> out(rig::kRigJointCount + 1, -1);
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    for (int j = 0; j <= rig::kRigJointCount; ++j)
      if (m.nodes[n].name == (j < rig::kRigJointCount ? prefix + gltf_joint_name(j) : rest_name))
        out[static_cast<std::size_t>(j)] = static_cast<int>(n);
  return out;
}

// Raw accessor data of the file (the test reads the skin as a player would, not through ours).
template <class T>
std::vector<T> raw(const tinygltf::Model& m, int accessor, std::size_t per_element) {
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  std::vector<T> out(a.count * per_element);
  std::memcpy(out.data(), m.buffers[0].data.data() + v.byteOffset + a.byteOffset,
              out.size() * sizeof(T));
  return out;
}

TEST(GltfAvatar, PlayerSkinningIsOurs) {
  Fixture fx;
  const std::vector<std::byte> glb = encode(fx.rig, fx.motion);
  Result<tinygltf::Model> model = io::load_gltf(glb, "avatar.glb", "");
  ASSERT_TRUE(model) << model.status().to_string();
  const tinygltf::Model& m = *model;
  ASSERT_EQ(m.skins.size(), 1u);
  const tinygltf::Skin& skin = m.skins[0];
  ASSERT_EQ(skin.joints.size(), static_cast<std::size_t>(rig::kRigJointCount + 1));
  EXPECT_EQ(m.nodes[static_cast<std::size_t>(skin.joints[0])].name, "hips");
  // The skeleton root: the rest joint, the common root of every joint (as glTF requires).
  ASSERT_GE(skin.skeleton, 0);
  EXPECT_EQ(m.nodes[static_cast<std::size_t>(skin.skeleton)].name, "splatrig_rest");
  EXPECT_EQ(skin.joints.back(), skin.skeleton);
  const tinygltf::Primitive& prim = m.meshes[0].primitives[0];
  const auto joints = raw<std::uint16_t>(m, prim.attributes.at("JOINTS_0"), 4);
  const auto weights = raw<float>(m, prim.attributes.at("WEIGHTS_0"), 4);
  const auto ibm = raw<float>(m, skin.inverseBindMatrices, 16);
  // The clip reader samples the animation as a player does (LINEAR, at each key time).
  Result<motion::GltfClip> clip = motion::parse_gltf_clip(glb, "avatar.glb");
  ASSERT_TRUE(clip) << clip.status().to_string();
  ASSERT_EQ(clip->animations.size(), 1u);
  EXPECT_EQ(clip->animations[0].name, "wave");
  std::vector<int> ours_of_file(m.nodes.size(), -1);  // file node -> clip node
  for (std::size_t k = 0; k < clip->file_index.size(); ++k)
    ours_of_file[static_cast<std::size_t>(clip->file_index[k])] = static_cast<int>(k);
  const auto rest = rig::rig_joint_positions(fx.rig.skeleton);
  const rig::JointTree& tree = rig::joint_tree();
  double worst_joint = 0, worst_splat = 0;
  for (std::size_t f = 0; f < fx.motion.frames.size(); ++f) {
    const double t = motion::frame_time(fx.motion, f);
    const auto world = motion::gltf_world_transforms(*clip, 0, t);
    Result<rig::Pose> pose = motion::frame_pose(fx.motion.frames[f]);
    ASSERT_TRUE(pose);
    const rig::PosedSkeleton posed = rig::forward_kinematics(rest, *pose);
    std::vector<Eigen::Matrix4d> skinning(skin.joints.size());
    for (std::size_t s = 0; s < skin.joints.size(); ++s) {
      const Eigen::Matrix4d w =
          world[static_cast<std::size_t>(ours_of_file[static_cast<std::size_t>(skin.joints[s])])];
      Eigen::Matrix4d inv;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) inv(r, c) = ibm[s * 16 + static_cast<std::size_t>(c * 4 + r)];
      skinning[s] = w * inv;
      if (s < static_cast<std::size_t>(rig::kRigJointCount)) {
        const int j = tree.order[s];
        worst_joint =
            std::max(worst_joint,
                     (w.block<3, 1>(0, 3) - posed.position[static_cast<std::size_t>(j)]).norm());
        worst_joint = std::max(
            worst_joint,
            (w.block<3, 3>(0, 0) - posed.transform[static_cast<std::size_t>(j)].rotation).norm());
      }
    }
    // The player's LBS of every splat centre vs ours.
    GaussianCloud ours = fx.rig.avatar;
    ASSERT_TRUE(rig::apply_skinning(ours, *fx.rig.weights,
                                    rig::bone_transforms(posed, fx.rig.weights->bone_set),
                                    rig::Skinning::kLinear, 1));
    for (std::size_t i = 0; i < ours.size(); ++i) {
      const Eigen::Vector4d x(fx.rig.avatar.pos[3 * i], fx.rig.avatar.pos[3 * i + 1],
                              fx.rig.avatar.pos[3 * i + 2], 1);
      Eigen::Matrix4d blend = Eigen::Matrix4d::Zero();
      for (std::size_t s = 0; s < 4; ++s) blend += weights[4 * i + s] * skinning[joints[4 * i + s]];
      const Eigen::Vector3d p = (blend * x).head<3>();
      worst_splat = std::max(
          worst_splat,
          (p - Eigen::Vector3d(ours.pos[3 * i], ours.pos[3 * i + 1], ours.pos[3 * i + 2])).norm());
    }
  }
  std::printf(
      "  glTF avatar: joints within %.2g (m / rotation entries), splat centres within %.2g m\n",
      worst_joint, worst_splat);
  EXPECT_LT(worst_joint, 1e-5);
  EXPECT_LT(worst_splat, 1e-5);
  // The splats read back as the avatar in its rest pose.
  Result<GaussianCloud> back = io::read_gltf_splats(glb, "avatar.glb", "");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->pos, fx.rig.avatar.pos);
}

// Parts: each joint node holds the Gaussians of the bones it carries, in its frame; a player's
// node transforms at every frame put them where our hard skinning (apply_pose) does.
TEST(GltfAvatar, PartsFollowTheirJointsAsHardSkinning) {
  Fixture fx;
  const std::vector<std::byte> glb = encode(fx.rig, fx.motion, {.mode = ExportMode::kParts});
  Result<tinygltf::Model> model = io::load_gltf(glb, "parts.glb", "");
  ASSERT_TRUE(model) << model.status().to_string();
  const tinygltf::Model& m = *model;
  EXPECT_TRUE(m.skins.empty());
  Result<motion::GltfClip> clip = motion::parse_gltf_clip(glb, "parts.glb");
  ASSERT_TRUE(clip) << clip.status().to_string();
  std::vector<int> clip_node(m.nodes.size(), -1);
  for (std::size_t k = 0; k < clip->file_index.size(); ++k)
    clip_node[static_cast<std::size_t>(clip->file_index[k])] = static_cast<int>(k);
  const std::vector<int> nodes = joint_nodes(m, "");
  // The members of each part as the writer groups them (carrier joint of the bound bone).
  const auto bones = rig::bones_of(fx.rig.binding.bone_set);
  std::vector<std::vector<std::size_t>> members(rig::kRigJointCount + 1);
  for (std::size_t i = 0; i < fx.rig.avatar.size(); ++i) {
    const std::uint16_t b = fx.rig.binding.bone[i];
    members[b == rig::kUnbound ? rig::kRigJointCount
                               : static_cast<std::size_t>(rig::bone_carrier(bones[b]))]
        .push_back(i);
  }
  const auto rest = rig::rig_joint_positions(fx.rig.skeleton);
  double worst = 0;
  std::size_t parts = 0, splats = 0;
  for (std::size_t f = 0; f < fx.motion.frames.size(); ++f) {
    const auto world = motion::gltf_world_transforms(*clip, 0, motion::frame_time(fx.motion, f));
    GaussianCloud ours = fx.rig.avatar;
    ASSERT_TRUE(
        rig::apply_pose(ours, fx.rig.binding, rest, *motion::frame_pose(fx.motion.frames[f]), 1));
    parts = splats = 0;
    for (std::size_t j = 0; j <= static_cast<std::size_t>(rig::kRigJointCount); ++j) {
      ASSERT_GE(nodes[j], 0) << j;
      const tinygltf::Node& node = m.nodes[static_cast<std::size_t>(nodes[j])];
      if (members[j].empty()) {
        EXPECT_LT(node.mesh, 0) << node.name;
        continue;
      }
      ASSERT_GE(node.mesh, 0) << node.name;
      const tinygltf::Primitive& prim = m.meshes[static_cast<std::size_t>(node.mesh)].primitives[0];
      const auto local = raw<float>(m, prim.attributes.at("POSITION"), 3);
      ASSERT_EQ(local.size(), 3 * members[j].size()) << node.name;
      const Eigen::Matrix4d& w =
          world[static_cast<std::size_t>(clip_node[static_cast<std::size_t>(nodes[j])])];
      for (std::size_t k = 0; k < members[j].size(); ++k) {
        const Eigen::Vector3d p =
            (w * Eigen::Vector4d(local[3 * k], local[3 * k + 1], local[3 * k + 2], 1)).head<3>();
        const std::size_t i = members[j][k];
        worst = std::max(
            worst, (p - Eigen::Vector3d(ours.pos[3 * i], ours.pos[3 * i + 1], ours.pos[3 * i + 2]))
                       .norm());
      }
      ++parts;
      splats += members[j].size();
    }
  }
  std::printf("  glTF parts: %zu parts, %zu splats, centres within %.2g m of hard skinning\n",
              parts, splats, worst);
  EXPECT_EQ(splats, fx.rig.avatar.size());
  EXPECT_GT(parts, 10u);
  EXPECT_LT(worst, 1e-5);
  // Read back (through the node transforms at rest): the avatar, part by part.
  Result<GaussianCloud> back = io::read_gltf_splats(glb, "parts.glb", "");
  ASSERT_TRUE(back) << back.status().to_string();
  ASSERT_EQ(back->size(), fx.rig.avatar.size());
  const auto sorted = [](const GaussianCloud& c) {
    std::vector<std::array<float, 3>> p(c.size());
    for (std::size_t i = 0; i < c.size(); ++i)
      p[i] = {c.pos[3 * i], c.pos[3 * i + 1], c.pos[3 * i + 2]};
    std::sort(p.begin(), p.end());
    return p;
  };
  const auto a = sorted(fx.rig.avatar), b = sorted(*back);
  double rest_worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t c = 0; c < 3; ++c)
      rest_worst = std::max<double>(rest_worst, std::abs(a[i][c] - b[i][c]));
  EXPECT_LT(rest_worst, 1e-6);
}

// Both: the skin as in skin mode, the parts under "splatrig_parts" hidden (KHR_node_visibility),
// every sampler driving the joint in both trees; readers that honour the visibility see the skin.
TEST(GltfAvatar, BothHidesThePartsAndDrivesBothTrees) {
  Fixture fx;
  const std::vector<std::byte> glb = encode(fx.rig, fx.motion, {.mode = ExportMode::kBoth});
  Result<tinygltf::Model> model = io::load_gltf(glb, "both.glb", "");
  ASSERT_TRUE(model) << model.status().to_string();
  const tinygltf::Model& m = *model;
  ASSERT_EQ(m.skins.size(), 1u);
  EXPECT_NE(std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), "KHR_node_visibility"),
            m.extensionsUsed.end());
  const std::vector<int> skin_nodes = joint_nodes(m, ""),
                         part_nodes = joint_nodes(m, "parts_", "splatrig_parts");
  int group = -1;
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    if (m.nodes[n].name == "splatrig_parts") group = static_cast<int>(n);
  ASSERT_GE(group, 0);
  const tinygltf::Node& g = m.nodes[static_cast<std::size_t>(group)];
  ASSERT_TRUE(g.extensions.count("KHR_node_visibility"));
  EXPECT_FALSE(g.extensions.at("KHR_node_visibility").Get("visible").Get<bool>());
  EXPECT_NE(std::find(g.children.begin(), g.children.end(), part_nodes[rig::kPelvis]),
            g.children.end());
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::Animation& anim = m.animations[0];
  EXPECT_EQ(anim.channels.size(), 2 * anim.samplers.size());
  for (const tinygltf::AnimationChannel& c : anim.channels) {
    const auto in = [&](const std::vector<int>& v) {
      return std::find(v.begin(), v.end(), c.target_node) != v.end();
    };
    EXPECT_TRUE(in(skin_nodes) || in(part_nodes)) << c.target_node;
  }
  Result<GaussianCloud> back = io::read_gltf_splats(glb, "both.glb", "");
  ASSERT_TRUE(back) << back.status().to_string();
  EXPECT_EQ(back->pos, fx.rig.avatar.pos);
  // Resampled at --fps: keys at 0, 0.1, ... up to the motion's 0.5 s.
  const std::vector<std::byte> resampled =
      encode(fx.rig, fx.motion, {.mode = ExportMode::kSkin, .fps = 10});
  Result<motion::GltfClip> clip = motion::parse_gltf_clip(resampled, "fps.glb");
  ASSERT_TRUE(clip) << clip.status().to_string();
  Result<tinygltf::Model> rm = io::load_gltf(resampled, "fps.glb", "");
  ASSERT_TRUE(rm);
  EXPECT_EQ(rm->accessors[static_cast<std::size_t>(rm->animations[0].samplers[0].input)].count, 6u);
}

TEST(GltfAvatar, TransferTakesTheExportBackOntoTheRig) {
  Fixture fx;
  const std::vector<std::byte> glb = encode(fx.rig, fx.motion);
  const std::string path = fx.dir.file("avatar.glb");
  splatrig::testing::write_bytes(path, glb);
  const auto run =
      run_cli({"transfer", path, "--rig", fx.dir.file("rig"), "-o", fx.dir.file("back.json")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  Result<motion::Motion> back = motion::read_motion_json(fx.dir.file("back.json"));
  ASSERT_TRUE(back) << back.status().to_string();
  ASSERT_EQ(back->frames.size(), fx.motion.frames.size());
  const auto rest = rig::rig_joint_positions(fx.rig.skeleton);
  double worst = 0;
  for (std::size_t f = 0; f < back->frames.size(); ++f) {
    const rig::PosedSkeleton a =
        rig::forward_kinematics(rest, *motion::frame_pose(fx.motion.frames[f]));
    const rig::PosedSkeleton b =
        rig::forward_kinematics(rest, *motion::frame_pose(back->frames[f]));
    for (const int j : {11, 13, 15, 12, 14, 16, 23, 25, 27, 24, 26, 28, rig::kChest, rig::kNeck,
                        rig::kHeadJoint}) {
      const auto rel = [&](const rig::PosedSkeleton& p) -> Eigen::Vector3d {
        return p.position[static_cast<std::size_t>(j)] - p.position[rig::kPelvis];
      };
      worst = std::max(worst, (rel(a) - rel(b)).norm());
    }
  }
  std::printf("  export -> transfer: joints within %.3g mm of the exported motion\n", worst * 1e3);
  EXPECT_LT(worst, 1e-3);
}

TEST(GltfAvatar, CliWritesAtomicallyAndRefusesBadNames) {
  Fixture fx;
  // A motion and a pose (pose --save-commands: one frame) become two animations.
  ASSERT_EQ(run_cli({"pose", fx.dir.file("rig"), "--rotate", "left_shoulder:z:70",
                     "--save-commands", fx.dir.file("wave.json"), "-o", fx.dir.file("posed.ply")})
                .exit_code,
            0);
  auto run = run_cli({"export", fx.dir.file("rig"), "-o", fx.dir.file("a.glb"), "--motion",
                      fx.dir.file("m.json"), "--motion", fx.dir.file("wave.json")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto info = run_cli({"info", fx.dir.file("a.glb")});
  EXPECT_NE(info.out.find("animation 0 \"m\""), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("animation 1 \"wave\": 1 channels, 1 key times"), std::string::npos)
      << info.out;
  run = run_cli({"export", fx.dir.file("rig"), "-o", fx.dir.file("a.ply")});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(splatrig::testing::count_lines(run.err), 1) << run.err;
  std::ofstream(fx.dir.file("bad.json"))
      << R"({"format": "splatrig.motion/1", "fps": 2, "frames": [{"commands": [{"joint": "tail", "axis": "x", "angle": 3}]}]})";
  run = run_cli({"export", fx.dir.file("rig"), "-o", fx.dir.file("b.glb"), "--motion",
                 fx.dir.file("bad.json")});
  EXPECT_NE(run.exit_code, 0);
  EXPECT_EQ(splatrig::testing::count_lines(run.err), 1) << run.err;
  EXPECT_FALSE(std::filesystem::exists(fx.dir.file("b.glb")));
  // A rig without smooth weights: parts only, and the skin refused saying so.
  std::filesystem::copy(fx.dir.file("rig"), fx.dir.file("hard"));
  nlohmann::json rig_json;
  std::ifstream(fx.dir.file("hard/rig.json")) >> rig_json;
  rig_json.erase("weights");
  std::ofstream(fx.dir.file("hard/rig.json")) << rig_json.dump(1);
  run = run_cli({"export", fx.dir.file("hard"), "-o", fx.dir.file("h.glb")});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(splatrig::testing::count_lines(run.err), 1) << run.err;
  EXPECT_NE(run.err.find("--mode parts"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(fx.dir.file("h.glb")));
  run = run_cli({"export", fx.dir.file("hard"), "-o", fx.dir.file("h.glb"), "--mode", "parts",
                 "--motion", fx.dir.file("m.json"), "--fps", "30"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  run = run_cli({"export", fx.dir.file("rig"), "-o", fx.dir.file("x.glb"), "--mode", "rigid"});
  EXPECT_EQ(run.exit_code, 2);
}

}  // namespace
}  // namespace splatrig::handoff
