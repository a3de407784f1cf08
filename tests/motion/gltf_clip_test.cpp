// glTF animation clips: a humanoid skin with Mixamo names and a known animation made here (GLB
// written by tinygltf), read back: hierarchy, sampling (LINEAR slerp, STEP), name mapping, and
// the round trip through transfer onto a rig built from the clip's own rest skeleton (the rig's
// FK joints within 1 mm of the clip's); bad files refused with one-line errors; with ../shared,
// CesiumMan's walk through the CLI with a joint map.
#include "splatrig/motion/gltf_clip.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include "splatrig/core/byte_codec.h"
#include "splatrig/core/synthetic_human.h"
#include "splatrig/motion/transfer.h"
#include "splatrig/rig/pose.h"
#include "test_support.h"

namespace splatrig::motion {
namespace {

using splatrig::testing::run_cli;
using splatrig::testing::TempDir;

// The synthetic human's A pose as a Mixamo-named joint tree with a spine chain (identity rest
// rotations, offsets from the parents), nodes in this order.
struct JointSpec {
  const char* name;
  int parent;  // index in kJoints, -1 root
  int rig_id;  // the rig joint it stands at (landmark, pelvis, spine chain, clavicle)
};
constexpr JointSpec kJoints[] = {
    {"mixamorig:Hips", -1, rig::kPelvis},       {"mixamorig:Spine", 0, rig::kSpine},
    {"mixamorig:Spine1", 1, rig::kChest},       {"mixamorig:Spine2", 2, rig::kUpperChest},
    {"mixamorig:Neck", 3, rig::kNeck},          {"mixamorig:Head", 4, rig::kHeadJoint},
    {"mixamorig:LeftShoulder", 3, rig::kLeftClavicle},
    {"mixamorig:LeftArm", 6, 11},               {"mixamorig:LeftForeArm", 7, 13},
    {"mixamorig:LeftHand", 8, 15},              {"mixamorig:RightShoulder", 3, rig::kRightClavicle},
    {"mixamorig:RightArm", 10, 12},             {"mixamorig:RightForeArm", 11, 14},
    {"mixamorig:RightHand", 12, 16},            {"mixamorig:LeftUpLeg", 0, 23},
    {"mixamorig:LeftLeg", 14, 25},              {"mixamorig:LeftFoot", 15, 27},
    {"mixamorig:LeftToeBase", 16, 31},          {"mixamorig:RightUpLeg", 0, 24},
    {"mixamorig:RightLeg", 18, 26},             {"mixamorig:RightFoot", 19, 28},
    {"mixamorig:RightToeBase", 20, 32},
};
constexpr int kJointCount = static_cast<int>(std::size(kJoints));

// A rig joint's rest position: landmarks from the A pose; the spine chain on the hips ->
// shoulders chord, bowed back a little so that no three joints are in line; the neck above the
// shoulders, the head above it, the clavicles a quarter of the way to the shoulders.
Eigen::Vector3d rig_rest_position(int id) {
  const auto j = synthetic_human_joints(SyntheticPose::kA);
  const auto p = [&](int i) { return j[static_cast<std::size_t>(i)].cast<double>(); };
  if (id < rig::kMediaPipeJointCount) return p(id);
  const Eigen::Vector3d pelvis = 0.5 * (p(23) + p(24)), shoulders = 0.5 * (p(11) + p(12));
  const auto on_chord = [&](double f, double back) {
    return Eigen::Vector3d(pelvis + f * (shoulders - pelvis) - Eigen::Vector3d(0, 0, back));
  };
  switch (id) {
    case rig::kPelvis: return pelvis;
    case rig::kSpine: return on_chord(0.25, 0.01);
    case rig::kChest: return on_chord(0.5, 0.025);
    case rig::kUpperChest: return on_chord(0.8, 0.015);
    case rig::kNeck: return shoulders + Eigen::Vector3d(0, 0.04, 0);
    case rig::kHeadJoint: return shoulders + Eigen::Vector3d(0, 0.16, 0.02);
    case rig::kLeftClavicle: return on_chord(0.8, 0.015) + 0.25 * (p(11) - shoulders);
    default: return on_chord(0.8, 0.015) + 0.25 * (p(12) - shoulders);
  }
}
Eigen::Vector3d rest_position(int k) { return rig_rest_position(kJoints[k].rig_id); }

// Appends floats to the buffer as one accessor (SCALAR, VEC3 or VEC4).
int add_accessor(tinygltf::Model& m, const std::vector<float>& v, int type, int count) {
  tinygltf::Buffer& b = m.buffers[0];
  const std::size_t offset = b.data.size();
  b.data.resize(offset + v.size() * sizeof(float));
  std::memcpy(b.data.data() + offset, v.data(), v.size() * sizeof(float));
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = v.size() * sizeof(float);
  m.bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(m.bufferViews.size()) - 1;
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = static_cast<std::size_t>(count);
  a.type = type;
  if (type == TINYGLTF_TYPE_SCALAR) {
    a.minValues = {*std::min_element(v.begin(), v.end())};
    a.maxValues = {*std::max_element(v.begin(), v.end())};
  }
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size()) - 1;
}

// Local rotation keys (about the rig axes; the rest rotations are the identity, so a node's
// local frame is the world's) at times 0, 0.5, 1 s.
struct Keyed {
  const char* joint;
  Eigen::Vector3d axis;
  std::array<double, 3> deg;
};
const Keyed kKeys[] = {
    {"mixamorig:Spine", Eigen::Vector3d::UnitX(), {0, 15, 25}},
    {"mixamorig:Spine1", Eigen::Vector3d::UnitY(), {0, 10, 20}},
    {"mixamorig:Spine2", Eigen::Vector3d::UnitZ(), {0, -8, 5}},
    {"mixamorig:Neck", Eigen::Vector3d::UnitX(), {0, -20, 10}},
    {"mixamorig:LeftArm", Eigen::Vector3d::UnitZ(), {0, 40, 80}},
    {"mixamorig:LeftForeArm", Eigen::Vector3d::UnitX(), {0, -30, -60}},
    {"mixamorig:RightArm", Eigen::Vector3d::UnitX(), {0, -45, -20}},
    {"mixamorig:LeftUpLeg", Eigen::Vector3d::UnitX(), {0, -30, -50}},
    {"mixamorig:LeftLeg", Eigen::Vector3d::UnitX(), {0, 40, 70}},
};

Eigen::Quaterniond key_rotation(const Keyed& k, int i) {
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(k.deg[static_cast<std::size_t>(i)] * std::numbers::pi / 180, k.axis));
}

tinygltf::Model humanoid_model(const std::string& interpolation = "LINEAR") {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.buffers.emplace_back();
  for (int k = 0; k < kJointCount; ++k) {
    tinygltf::Node n;
    n.name = kJoints[k].name;
    const Eigen::Vector3d off = kJoints[k].parent < 0
                                    ? rest_position(k)
                                    : rest_position(k) - rest_position(kJoints[k].parent);
    n.translation = {off.x(), off.y(), off.z()};
    m.nodes.push_back(n);
  }
  for (int k = 0; k < kJointCount; ++k)
    if (kJoints[k].parent >= 0)
      m.nodes[static_cast<std::size_t>(kJoints[k].parent)].children.push_back(k);
  tinygltf::Skin skin;
  for (int k = 0; k < kJointCount; ++k) skin.joints.push_back(k);
  m.skins.push_back(skin);
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  tinygltf::Animation anim;
  anim.name = "wave";
  const int times = add_accessor(m, {0.0f, 0.5f, 1.0f}, TINYGLTF_TYPE_SCALAR, 3);
  for (const Keyed& k : kKeys) {
    std::vector<float> q;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Quaterniond r = key_rotation(k, i);
      q.insert(q.end(), {float(r.x()), float(r.y()), float(r.z()), float(r.w())});
    }
    tinygltf::AnimationSampler s;
    s.input = times;
    s.output = add_accessor(m, q, TINYGLTF_TYPE_VEC4, 3);
    s.interpolation = interpolation;
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(anim.samplers.size()) - 1;
    for (int j = 0; j < kJointCount; ++j)
      if (std::string(kJoints[j].name) == k.joint) c.target_node = j;
    c.target_path = "rotation";
    anim.channels.push_back(c);
  }
  // A STEP translation of the hips, 2 cm up at 0.5 s.
  {
    const Eigen::Vector3d h = rest_position(0);
    tinygltf::AnimationSampler s;
    s.input = times;
    s.output =
        add_accessor(m,
                     {float(h.x()), float(h.y()), float(h.z()), float(h.x()), float(h.y() + 0.02),
                      float(h.z()), float(h.x()), float(h.y() + 0.02), float(h.z())},
                     TINYGLTF_TYPE_VEC3, 3);
    s.interpolation = "STEP";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(anim.samplers.size()) - 1;
    c.target_node = 0;
    c.target_path = "translation";
    anim.channels.push_back(c);
  }
  m.animations.push_back(anim);
  return m;
}

std::vector<std::byte> glb_bytes(const tinygltf::Model& m) {
  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  EXPECT_TRUE(writer.WriteGltfSceneToStream(&m, out, false, true));
  const std::string s = out.str();
  std::vector<std::byte> bytes(s.size());
  std::memcpy(bytes.data(), s.data(), s.size());
  return bytes;
}

int node_named(const GltfClip& c, const std::string& name) {
  for (std::size_t i = 0; i < c.nodes.size(); ++i)
    if (c.nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

TEST(GltfClip, ReadsHierarchyAnimationAndSamples) {
  Result<GltfClip> clip = parse_gltf_clip(glb_bytes(humanoid_model()), "made.glb");
  ASSERT_TRUE(clip) << clip.status().to_string();
  ASSERT_EQ(clip->nodes.size(), static_cast<std::size_t>(kJointCount));
  EXPECT_EQ(clip->joints.size(), static_cast<std::size_t>(kJointCount));
  ASSERT_EQ(clip->animations.size(), 1u);
  EXPECT_EQ(clip->animations[0].name, "wave");
  EXPECT_EQ(clip->animations[0].key_times, (std::vector<double>{0, 0.5, 1}));
  for (std::size_t i = 0; i < clip->nodes.size(); ++i)
    EXPECT_LT(clip->nodes[i].parent, static_cast<int>(i));  // parents first
  EXPECT_EQ(*find_animation(*clip, "wave"), 0);
  EXPECT_EQ(*find_animation(*clip, "0"), 0);
  Result<int> none = find_animation(*clip, "run");
  ASSERT_FALSE(none);
  EXPECT_NE(none.status().message().find("0 \"wave\""), std::string::npos);

  // LINEAR rotation at 0.25 s: half way to the 0.5 s keys (the arm's 40 deg about z on top of
  // the spine's), the forearm turns about the shoulder; the STEP hips still at rest; at 0.75 s they are 2 cm up.
  const int arm = node_named(*clip, "mixamorig:LeftArm"),
            fore = node_named(*clip, "mixamorig:LeftForeArm");
  const int hips = node_named(*clip, "mixamorig:Hips");
  const auto w = gltf_world_transforms(*clip, 0, 0.25);
  const Eigen::Vector3d shoulder = w[static_cast<std::size_t>(arm)].block<3, 1>(0, 3);
  const Eigen::Vector3d elbow = w[static_cast<std::size_t>(fore)].block<3, 1>(0, 3);
  const Eigen::Vector3d rest_upper = rig_rest_position(13) - rig_rest_position(11);
  const auto deg = [](double d, const Eigen::Vector3d& axis) {
    return Eigen::AngleAxisd(d * std::numbers::pi / 180, axis);
  };
  // Spine, Spine1, Spine2 and the arm itself, each a quarter of the way to its 0.5 s key.
  const Eigen::Vector3d want = deg(7.5, Eigen::Vector3d::UnitX()) * deg(5, Eigen::Vector3d::UnitY()) *
                               deg(-4, Eigen::Vector3d::UnitZ()) * deg(20, Eigen::Vector3d::UnitZ()) *
                               rest_upper;
  EXPECT_LT((elbow - shoulder - want).norm(), 1e-6);
  EXPECT_LT((w[static_cast<std::size_t>(hips)].block<3, 1>(0, 3) - rest_position(0)).norm(), 1e-6);
  const auto w2 = gltf_world_transforms(*clip, 0, 0.75);
  EXPECT_NEAR(w2[static_cast<std::size_t>(hips)](1, 3) - rest_position(0).y(), 0.02, 1e-6);
  // Clamped past the ends.
  const auto late = gltf_world_transforms(*clip, 0, 5.0),
             end = gltf_world_transforms(*clip, 0, 1.0);
  EXPECT_LT((late[static_cast<std::size_t>(fore)] - end[static_cast<std::size_t>(fore)]).norm(),
            1e-12);
  EXPECT_NE(describe_gltf_clip(*clip).find("animation 0 \"wave\": 10 channels, 3 key times"),
            std::string::npos);
}

TEST(GltfClip, MixamoNamesMapAndTransferRoundTrips) {
  Result<GltfClip> clip = parse_gltf_clip(glb_bytes(humanoid_model()), "made.glb");
  ASSERT_TRUE(clip) << clip.status().to_string();
  Result<BvhMapping> map = map_gltf_joints(*clip);
  ASSERT_TRUE(map) << map.status().to_string();
  for (int k = 0; k < kJointCount; ++k) {
    const int id = kJoints[k].rig_id;
    const bool mapped = id != rig::kPelvis && id != rig::kLeftClavicle && id != rig::kRightClavicle;
    EXPECT_EQ(map->joint[static_cast<std::size_t>(id)], mapped ? node_named(*clip, kJoints[k].name) : -1)
        << kJoints[k].name;
  }
  // A rig whose rest skeleton is the clip's own (its spine chain, neck, head and clavicles
  // placed at the clip's joints): the retargeted FK joints are the clip's, about the pelvis
  // (transfer keeps no root travel but what puts the feet on the floor, off here).
  rig::Skeleton rest = rig::Skeleton::with_mediapipe_connections();
  for (int id = 0; id < rig::kMediaPipeJointCount; ++id) rest.position[static_cast<std::size_t>(id)] = rig_rest_position(id);
  for (int id = rig::kFirstPlacedJoint; id < rig::kRigJointCount; ++id)
    rest.placed[static_cast<std::size_t>(id - rig::kFirstPlacedJoint)] = rig_rest_position(id);
  Result<SourceFrames> f = frames_from_gltf(*clip, 0, *map, 0, 1e9, 20);
  ASSERT_TRUE(f) << f.status().to_string();
  ASSERT_EQ(f->frames.size(), 21u);  // 0, 0.05, ..., 1 s
  Result<TransferResult> r = transfer(rest, *f, RetargetOptions{}, false);
  ASSERT_TRUE(r) << r.status().to_string();
  const auto rest_joints = rig::rig_joint_positions(rest);
  double worst = 0, chain_travel = 0;
  for (std::size_t k = 0; k < f->frames.size(); ++k) {
    const rig::PosedSkeleton posed = rig::forward_kinematics(rest_joints, r->poses[k]);
    const auto w = gltf_world_transforms(*clip, 0, f->t_s[k]);
    const auto clip_at = [&](int id) -> Eigen::Vector3d {
      for (int n = 0; n < kJointCount; ++n)
        if (kJoints[n].rig_id == id) return w[static_cast<std::size_t>(node_named(*clip, kJoints[n].name))].block<3, 1>(0, 3);
      return Eigen::Vector3d::Zero();
    };
    const Eigen::Vector3d our_root = posed.position[rig::kPelvis];
    const Eigen::Vector3d clip_root = clip_at(rig::kPelvis);
    for (const int id : {11, 12, 13, 14, 15, 16, 23, 24, 25, 26, 27, 28, rig::kSpine, rig::kChest,
                         rig::kUpperChest, rig::kNeck, rig::kHeadJoint, rig::kLeftClavicle,
                         rig::kRightClavicle}) {
      const Eigen::Vector3d ours = posed.position[static_cast<std::size_t>(id)] - our_root;
      worst = std::max(worst, (ours - (clip_at(id) - clip_root)).norm());
    }
    chain_travel = std::max(chain_travel, ((clip_at(rig::kHeadJoint) - clip_root) -
                                           (rig_rest_position(rig::kHeadJoint) - rig_rest_position(rig::kPelvis))).norm());
  }
  std::printf("  glTF round trip: worst joint %.3g mm over %zu frames (the head travels %.0f mm); torso bones mean %.3g deg\n", worst * 1e3,
              f->frames.size(), chain_travel * 1e3, r->torso_error.mean_deg);
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(chain_travel, 0.1);  // the spine's bend and twist move the head by > 10 cm
  // Key times when no --fps.
  Result<SourceFrames> keys = frames_from_gltf(*clip, 0, *map, 0, 1e9, 0);
  ASSERT_TRUE(keys);
  EXPECT_EQ(keys->t_s, (std::vector<double>{0, 0.5, 1}));
}

TEST(GltfClip, BadFilesAreRefusedWithOneLine) {
  const auto message = [](const std::vector<std::byte>& b) {
    Result<GltfClip> c = parse_gltf_clip(b, "bad.glb");
    EXPECT_FALSE(c);
    const std::string m = c ? "" : c.status().to_string();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find("bad.glb"), std::string::npos) << m;
    return m;
  };
  const std::vector<std::byte> good = glb_bytes(humanoid_model());
  // Every tenth prefix of the file.
  for (std::size_t n = 0; n < good.size(); n += std::max<std::size_t>(1, good.size() / 40))
    message(std::vector<std::byte>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
  {
    // A BIN chunk claiming more bytes than the file has (tinygltf 2.7 would read past the end;
    // found by fuzz_gltf_clip): refused before tinygltf sees it.
    std::vector<std::byte> b = good;
    const std::uint32_t json = load_u32_le(b.data() + 12);
    b[20 + json] = static_cast<std::byte>(std::to_integer<int>(b[20 + json]) + 16);
    EXPECT_NE(message(b).find("BIN chunk"), std::string::npos);
  }
  {
    tinygltf::Model m = humanoid_model();
    m.animations.clear();
    EXPECT_NE(message(glb_bytes(m)).find("no animations"), std::string::npos);
  }
  EXPECT_NE(message(glb_bytes(humanoid_model("CUBICSPLINE"))).find("CUBICSPLINE"),
            std::string::npos);
  {
    tinygltf::Model m = humanoid_model();
    m.accessors[1].count = 1000;  // past its buffer view
    EXPECT_NE(message(glb_bytes(m)).find("past the end"), std::string::npos);
  }
  {
    tinygltf::Model m = humanoid_model();
    m.accessors[1].componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    EXPECT_NE(message(glb_bytes(m)).find("float"), std::string::npos);
  }
  {
    tinygltf::Model m = humanoid_model();
    m.nodes[3].children.push_back(1);  // a second parent for the spine
    EXPECT_NE(message(glb_bytes(m)).find("more than one parent"), std::string::npos);
  }
  {
    tinygltf::Model m = humanoid_model();
    m.nodes[0].name = "root";  // no hips: the mapping names what is missing
    for (tinygltf::Node& n : m.nodes)
      if (n.name == "mixamorig:LeftUpLeg") n.name = "thigh_l_custom";
    Result<GltfClip> c = parse_gltf_clip(glb_bytes(m), "odd.glb");
    ASSERT_TRUE(c);
    Result<BvhMapping> map = map_gltf_joints(*c);
    ASSERT_FALSE(map);
    EXPECT_NE(map.status().to_string().find("no joint found for left_hip"), std::string::npos);
    EXPECT_NE(map.status().to_string().find("thigh_l_custom"), std::string::npos);
  }
  // glTF JSON whose buffer is an external file: refused outside its directory.
  {
    tinygltf::Model m = humanoid_model();
    m.buffers[0].uri = "../../etc/passwd";
    m.buffers[0].data.clear();
    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    writer.WriteGltfSceneToStream(&m, out, false, false);
    std::string text = out.str();
    std::vector<std::byte> bytes(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    Result<GltfClip> c = parse_gltf_clip(bytes, "ext.gltf", "/tmp");
    EXPECT_FALSE(c);
  }
}

TEST(GltfClip, TransferCli) {
  TempDir dir;
  const std::string glb = dir.file("made.glb");
  {
    const std::vector<std::byte> b = glb_bytes(humanoid_model());
    std::ofstream(glb, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  ASSERT_EQ(run_cli({"synth", "-o", dir.file("h.ply"), "--gaussians", "3000", "--skeleton",
                     dir.file("s.json")})
                .exit_code,
            0);
  ASSERT_EQ(run_cli({"bind", dir.file("h.ply"), dir.file("s.json"), "-o", dir.file("rig"),
                     "--no-align", "--seg-size", "16"})
                .exit_code,
            0);
  const auto ok = run_cli({"transfer", glb, "--rig", dir.file("rig"), "-o", dir.file("m.json"),
                           "--animation", "wave", "--fps", "10"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("frames 11 at 10 fps"), std::string::npos) << ok.out;
  EXPECT_EQ(run_cli({"animate", dir.file("rig"), dir.file("m.json"), "-o", dir.file("f"), "--width",
                     "32", "--height", "32"})
                .exit_code,
            0);
  const auto none = run_cli(
      {"transfer", glb, "--rig", dir.file("rig"), "-o", dir.file("n.json"), "--animation", "run"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(splatrig::testing::count_lines(none.err), 1) << none.err;
  EXPECT_NE(none.err.find("\"wave\""), std::string::npos) << none.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("n.json")));
  const auto info = run_cli({"info", glb, "--json"});
  EXPECT_EQ(info.exit_code, 0);
  EXPECT_NE(info.out.find("\"name\": \"wave\""), std::string::npos) << info.out;
}

TEST(GltfClip, CesiumManWalkThroughTheCli) {
  SPLATRIG_REQUIRE_SHARED(shared);
  const std::string glb = (shared / "data" / "models" / "cesiumman" / "CesiumMan.glb").string();
  Result<GltfClip> clip = read_gltf_clip(glb);
  ASSERT_TRUE(clip) << clip.status().to_string();
  EXPECT_EQ(clip->animations.size(), 1u);
  EXPECT_EQ(clip->joints.size(), 19u);
  TempDir dir;
  const auto info = run_cli({"info", glb});
  EXPECT_EQ(info.exit_code, 0);
  EXPECT_NE(info.out.find("animation 0"), std::string::npos) << info.out;
  // Its joints are not named for any standard skeleton: the CLI says so and takes a map.
  const std::string map = dir.file("map.json");
  std::ofstream(map) << R"({"format": "splatrig.bvh_map/1", "joints": {
    "left_shoulder": "Skeleton_arm_joint_L__4_", "left_elbow": "Skeleton_arm_joint_L__3_",
    "left_wrist": "Skeleton_arm_joint_L__2_", "right_shoulder": "Skeleton_arm_joint_R",
    "right_elbow": "Skeleton_arm_joint_R__2_", "right_wrist": "Skeleton_arm_joint_R__3_",
    "left_hip": "leg_joint_L_1", "left_knee": "leg_joint_L_2", "left_ankle": "leg_joint_L_3",
    "right_hip": "leg_joint_R_1", "right_knee": "leg_joint_R_2", "right_ankle": "leg_joint_R_3",
    "left_foot_index": "leg_joint_L_5", "right_foot_index": "leg_joint_R_5",
    "chest": "Skeleton_torso_joint_2", "upper_chest": "torso_joint_3",
    "neck": "Skeleton_neck_joint_1", "head": "Skeleton_neck_joint_2"}})";
  Result<BvhMapping> plain = map_gltf_joints(*clip);
  ASSERT_FALSE(plain);
  EXPECT_NE(plain.status().to_string().find("--map"), std::string::npos);
  Result<BvhMapping> m = map_gltf_joints(*clip, map);
  ASSERT_TRUE(m) << m.status().to_string();
  Result<SourceFrames> f = frames_from_gltf(*clip, 0, *m, 0, 1e9, 0);
  ASSERT_TRUE(f) << f.status().to_string();
  EXPECT_EQ(f->frames.size(), clip->animations[0].key_times.size());
  // Upright in rig axes: shoulders above hips in every frame, and the walk moves the knees.
  double knee_travel = 0;
  for (const ObservedJoints& o : f->frames) {
    ASSERT_TRUE(o[11] && o[23]);
    EXPECT_GT((*o[11] - *o[23]).y(), 0.0);
    knee_travel = std::max(knee_travel, (*o[25] - *f->frames[0][25]).norm());
  }
  EXPECT_GT(knee_travel, 0.05);
  // Onto a humanoid rig (the synthetic human's proportions), against the clip's own joints after
  // its FK: limbs and the torso's bones (pelvis -> chest -> neck -> head) within 3 deg on average.
  rig::Skeleton rest = rig::Skeleton::with_mediapipe_connections();
  const auto j = synthetic_human_joints(SyntheticPose::kA);
  for (std::size_t k = 0; k < 33; ++k) rest.position[k] = j[k].cast<double>();
  Result<TransferResult> r = transfer(rest, *f, RetargetOptions{});
  ASSERT_TRUE(r) << r.status().to_string();
  std::printf("  CesiumMan walk %zu frames: limb bones mean %.3f deg (max %.3f), torso bones mean "
              "%.3f deg, p95 %.3f, max %.3f (%d)\n",
              f->frames.size(), r->limb_error.mean_deg, r->limb_error.max_deg,
              r->torso_error.mean_deg, r->torso_error.p95_deg, r->torso_error.max_deg,
              r->torso_error.bones);
  EXPECT_LE(r->limb_error.mean_deg, 3.0);
  EXPECT_EQ(r->torso_error.bones, 3 * static_cast<int>(f->frames.size()));
  EXPECT_LE(r->torso_error.mean_deg, 3.0);
}

}  // namespace
}  // namespace splatrig::motion
