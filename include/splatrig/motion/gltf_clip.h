// splatrig/motion/gltf_clip.h — glTF 2.0 animation clips (.glb, .gltf) as a motion source: the
// node hierarchy, its animations (translation / rotation / scale channels, LINEAR or STEP),
// forward kinematics at any time in the file's frame, and the mapping of the skin's joints onto
// MediaPipe's 33 landmarks by name (the BVH tables: Mixamo, VRM humanoid, CMU, MakeHuman, ...).
//
// Read with tinygltf (Debian's libtinygltf-dev); images are never decoded, and a .gltf's external
// buffers are read only from beside the file (no absolute paths, no "..").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/io/gltf_document.h"
#include "splatrig/motion/bvh.h"

namespace splatrig::motion {

struct GltfNode {
  std::string name;
  int parent = -1;  // index into GltfClip::nodes, -1 for a root
  // The node's own (rest) transform: T * R * S, or `matrix` where the file gives one (such a
  // node cannot be animated).
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  std::optional<Eigen::Matrix4d> matrix;
};

enum class GltfPath : unsigned char { kTranslation, kRotation, kScale };
enum class GltfInterpolation : unsigned char { kLinear, kStep };

struct GltfChannel {
  int node = 0;
  GltfPath path = GltfPath::kTranslation;
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  std::vector<double> times;   // seconds, strictly increasing, >= 1 key
  std::vector<double> values;  // [keys, 3] or [keys, 4] (rotation, xyzw as stored)
};

struct GltfAnimation {
  std::string name;  // as in the file ("" when unnamed)
  std::vector<GltfChannel> channels;
  double start_s = 0, end_s = 0;  // first and last key over all channels
  std::vector<double> key_times;  // every key time of every channel, sorted, distinct
};

struct GltfClip {
  std::vector<GltfNode> nodes;  // every parent precedes its children (reordered from the file)
  std::vector<int> file_index;  // per node, its index in the file
  std::vector<int> joints;      // the skin's joints (the largest skin), or every named node
  std::vector<GltfAnimation> animations;  // at least one
  std::string source_name;
};

// Limits on untrusted input: files above kGltfMaxBytes, more nodes or keys than these are
// refused before anything large is built.
inline constexpr std::size_t kGltfMaxBytes = io::kGltfMaxBytes;
inline constexpr std::size_t kGltfMaxNodes = 65536;
inline constexpr std::size_t kGltfMaxKeys = std::size_t{1} << 24;

// Parses a glTF clip from memory: GLB when it starts with "glTF", else glTF JSON (whose buffers
// must then be data: URIs; base_dir, when not empty, is where external buffers may be read from).
// Errors are kBadFormat naming source_name and what is wrong: not glTF, no animations, an
// accessor out of its buffer, a CUBICSPLINE or sparse sampler, a non-float key, a node cycle.
Result<GltfClip> parse_gltf_clip(std::span<const std::byte> bytes, const std::string& source_name,
                                 const std::string& base_dir = "");
// Reads and parses a file (.glb or .gltf): kUnreadable when it cannot be read, else as above.
Result<GltfClip> read_gltf_clip(const std::string& path);

// The animation named `which`, or with that index ("0", "1", ...; "" is the first).
// kUsage listing the file's animations when there is none such.
Result<int> find_animation(const GltfClip& clip, std::string_view which);

// Every node's world transform at time t_s of animation `animation` (-1: the rest, no
// animation); times outside the keys hold the first or last key. [nodes.size()], file frame.
std::vector<Eigen::Matrix4d> gltf_world_transforms(const GltfClip& clip, int animation, double t_s);

// Maps the clip's joints onto MediaPipe ids, as map_bvh_joints does (the same name tables and
// --map file; BvhMapping::joint holds node indices).
Result<BvhMapping> map_gltf_joints(const GltfClip& clip,
                                   const std::string& user_map_json_path = "");

// The mapped joints' world positions; nullopt where unmapped.
MappedPositions gltf_landmarks(
    const GltfClip& clip, const BvhMapping& mapping, std::span<const Eigen::Matrix4d> world);

// One line per animation for `info`: name, channels, keys, duration.
std::string describe_gltf_clip(const GltfClip& clip);

}  // namespace splatrig::motion
