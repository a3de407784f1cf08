// glTF animation clips through tinygltf (gltf_clip.h): every accessor checked against its buffer
// before it is read, nodes reordered parents first, channels sampled LINEAR (slerp for rotations)
// or STEP as the glTF 2.0 specification says (section 3.11, "Animations").
#include "splatrig/motion/gltf_clip.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "splatrig/io/file_bytes.h"
#include "splatrig/io/gltf_document.h"

namespace splatrig::motion {

namespace {

Status bad(const std::string& source, const std::string& message) {
  return format_error(message).with_file(source);
}

// An accessor of float (or normalised integer) components as doubles (io::gltf_accessor_floats'
// checks).
Result<std::vector<double>> read_doubles(const tinygltf::Model& m, int index, int want,
                                         const std::string& what, const std::string& source) {
  Result<std::vector<float>> f = io::gltf_accessor_floats(m, index, want, kGltfMaxKeys, what, source);
  if (!f) return f.status();
  return std::vector<double>(f->begin(), f->end());
}

Result<GltfClip> convert(const tinygltf::Model& m, const std::string& source) {
  GltfClip clip;
  clip.source_name = source;
  const std::size_t n = m.nodes.size();
  if (n == 0) return bad(source, "the glTF file has no nodes");
  if (n > kGltfMaxNodes)
    return bad(source,
               std::to_string(n) + " nodes (at most " + std::to_string(kGltfMaxNodes) + ")");
  if (m.animations.empty())
    return bad(source, "the glTF file has no animations (a motion clip needs one)");
  // Parents from the children lists; every node at most one parent, no cycles.
  std::vector<int> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    for (const int c : m.nodes[i].children) {
      if (c < 0 || static_cast<std::size_t>(c) >= n)
        return bad(source, "node " + std::to_string(i) + " has a child " + std::to_string(c) +
                               " that does not exist");
      if (parent[static_cast<std::size_t>(c)] >= 0 || static_cast<std::size_t>(c) == i)
        return bad(source, "node " + std::to_string(c) + " has more than one parent");
      parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
    }
  std::vector<int> order;  // file indices, parents first
  std::vector<int> ours(n, -1);
  std::deque<int> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (parent[i] < 0) queue.push_back(static_cast<int>(i));
  while (!queue.empty()) {
    const int f = queue.front();
    queue.pop_front();
    ours[static_cast<std::size_t>(f)] = static_cast<int>(order.size());
    order.push_back(f);
    for (const int c : m.nodes[static_cast<std::size_t>(f)].children) queue.push_back(c);
  }
  if (order.size() != n) return bad(source, "the node hierarchy has a cycle");
  clip.file_index = order;
  for (const int f : order) {
    const tinygltf::Node& src = m.nodes[static_cast<std::size_t>(f)];
    GltfNode node;
    node.name = src.name;
    node.parent = parent[static_cast<std::size_t>(f)] < 0
                      ? -1
                      : ours[static_cast<std::size_t>(parent[static_cast<std::size_t>(f)])];
    const auto finite = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    const std::string where = "node " + std::to_string(f);
    if (!finite(src.translation) || !finite(src.rotation) || !finite(src.scale) ||
        !finite(src.matrix))
      return bad(source, where + ": a transform value is not finite");
    if (src.matrix.size() == 16) {
      Eigen::Matrix4d mat;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) mat(r, c) = src.matrix[static_cast<std::size_t>(c * 4 + r)];
      node.matrix = mat;
    } else if (!src.matrix.empty()) {
      return bad(source, where + ": matrix must have 16 numbers");
    }
    if (src.translation.size() == 3)
      node.translation = {src.translation[0], src.translation[1], src.translation[2]};
    else if (!src.translation.empty())
      return bad(source, where + ": translation must have 3 numbers");
    if (src.rotation.size() == 4) {
      node.rotation =
          Eigen::Quaterniond(src.rotation[3], src.rotation[0], src.rotation[1], src.rotation[2]);
      if (!(node.rotation.norm() > 1e-12))
        return bad(source, where + ": rotation is the zero quaternion");
      node.rotation.normalize();
    } else if (!src.rotation.empty()) {
      return bad(source, where + ": rotation must have 4 numbers");
    }
    if (src.scale.size() == 3)
      node.scale = {src.scale[0], src.scale[1], src.scale[2]};
    else if (!src.scale.empty())
      return bad(source, where + ": scale must have 3 numbers");
    clip.nodes.push_back(std::move(node));
  }
  // The joints: the largest skin's, else every named node.
  const tinygltf::Skin* skin = nullptr;
  for (const tinygltf::Skin& s : m.skins)
    if (!skin || s.joints.size() > skin->joints.size()) skin = &s;
  if (skin && !skin->joints.empty()) {
    for (const int j : skin->joints) {
      if (j < 0 || static_cast<std::size_t>(j) >= n)
        return bad(source, "a skin names node " + std::to_string(j) + ", which does not exist");
      clip.joints.push_back(ours[static_cast<std::size_t>(j)]);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i)
      if (!clip.nodes[i].name.empty()) clip.joints.push_back(static_cast<int>(i));
  }
  // Animations.
  for (std::size_t ai = 0; ai < m.animations.size(); ++ai) {
    const tinygltf::Animation& src = m.animations[ai];
    GltfAnimation anim;
    anim.name = src.name;
    const std::string where = "animation " + std::to_string(ai);
    for (std::size_t ci = 0; ci < src.channels.size(); ++ci) {
      const tinygltf::AnimationChannel& ch = src.channels[ci];
      const std::string cw = where + " channel " + std::to_string(ci);
      if (ch.target_path == "weights") continue;  // morph targets: not a skeleton's motion
      GltfChannel out;
      if (ch.target_path == "translation")
        out.path = GltfPath::kTranslation;
      else if (ch.target_path == "rotation")
        out.path = GltfPath::kRotation;
      else if (ch.target_path == "scale")
        out.path = GltfPath::kScale;
      else
        return bad(source, cw + ": unknown target path \"" + ch.target_path.substr(0, 32) + "\"");
      if (ch.target_node < 0 || static_cast<std::size_t>(ch.target_node) >= n)
        return bad(source, cw + ": targets no node");
      out.node = ours[static_cast<std::size_t>(ch.target_node)];
      if (clip.nodes[static_cast<std::size_t>(out.node)].matrix)
        return bad(source, cw + ": animates a node given by a matrix (glTF forbids it)");
      if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= src.samplers.size())
        return bad(source, cw + ": its sampler does not exist");
      const tinygltf::AnimationSampler& sm = src.samplers[static_cast<std::size_t>(ch.sampler)];
      if (sm.interpolation == "CUBICSPLINE")
        return bad(source, cw + ": CUBICSPLINE samplers are not supported (LINEAR or STEP)");
      if (sm.interpolation == "STEP")
        out.interpolation = GltfInterpolation::kStep;
      else if (sm.interpolation.empty() || sm.interpolation == "LINEAR")
        out.interpolation = GltfInterpolation::kLinear;
      else
        return bad(source,
                   cw + ": unknown interpolation \"" + sm.interpolation.substr(0, 32) + "\"");
      Result<std::vector<double>> times = read_doubles(m, sm.input, 1, cw + " times", source);
      if (!times) return times.status();
      const int width = out.path == GltfPath::kRotation ? 4 : 3;
      Result<std::vector<double>> values = read_doubles(m, sm.output, width, cw + " values", source);
      if (!values) return values.status();
      if (values->size() != times->size() * static_cast<std::size_t>(width))
        return bad(source, cw + ": " + std::to_string(times->size()) + " key times but " +
                               std::to_string(values->size() / static_cast<std::size_t>(width)) +
                               " values");
      for (std::size_t k = 1; k < times->size(); ++k)
        if (!((*times)[k] > (*times)[k - 1])) return bad(source, cw + ": key times must increase");
      if ((*times)[0] < 0) return bad(source, cw + ": negative key time");
      if (out.path == GltfPath::kRotation)
        for (std::size_t k = 0; k < times->size(); ++k) {
          const double* q = values->data() + 4 * k;
          if (!(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] > 1e-12))
            return bad(source, cw + ": a rotation key is the zero quaternion");
        }
      out.times = std::move(*times);
      out.values = std::move(*values);
      if (anim.key_times.size() + out.times.size() > kGltfMaxKeys)
        return bad(source, where + ": more than " + std::to_string(kGltfMaxKeys) + " keys");
      anim.key_times.insert(anim.key_times.end(), out.times.begin(), out.times.end());
      anim.channels.push_back(std::move(out));
    }
    if (anim.channels.empty()) return bad(source, where + ": no node channels");
    std::sort(anim.key_times.begin(), anim.key_times.end());
    anim.key_times.erase(std::unique(anim.key_times.begin(), anim.key_times.end()),
                         anim.key_times.end());
    anim.start_s = anim.key_times.front();
    anim.end_s = anim.key_times.back();
    clip.animations.push_back(std::move(anim));
  }
  return clip;
}

// A channel's value at t (clamped to its keys): LINEAR lerps (slerp for rotations), STEP holds.
void sample(const GltfChannel& ch, double t, GltfNode& node) {
  const std::size_t keys = ch.times.size();
  std::size_t k = 0;
  double u = 0;
  if (t >= ch.times.back()) {
    k = keys - 1;
  } else if (t > ch.times.front()) {
    k = static_cast<std::size_t>(std::upper_bound(ch.times.begin(), ch.times.end(), t) -
                                 ch.times.begin()) -
        1;
    if (ch.interpolation == GltfInterpolation::kLinear)
      u = (t - ch.times[k]) / (ch.times[k + 1] - ch.times[k]);
  }
  const std::size_t next = u > 0 ? k + 1 : k;
  if (ch.path == GltfPath::kRotation) {
    const double* a = ch.values.data() + 4 * k;
    const double* b = ch.values.data() + 4 * next;
    const Eigen::Quaterniond qa = Eigen::Quaterniond(a[3], a[0], a[1], a[2]).normalized();
    const Eigen::Quaterniond qb = Eigen::Quaterniond(b[3], b[0], b[1], b[2]).normalized();
    node.rotation = u > 0 ? qa.slerp(u, qb).normalized() : qa;
    return;
  }
  const double* a = ch.values.data() + 3 * k;
  const double* b = ch.values.data() + 3 * next;
  const Eigen::Vector3d v =
      Eigen::Vector3d(a[0], a[1], a[2]) * (1 - u) + Eigen::Vector3d(b[0], b[1], b[2]) * u;
  (ch.path == GltfPath::kTranslation ? node.translation : node.scale) = v;
}

Eigen::Matrix4d local_matrix(const GltfNode& n) {
  if (n.matrix) return *n.matrix;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = n.rotation.toRotationMatrix() * n.scale.asDiagonal();
  m.block<3, 1>(0, 3) = n.translation;
  return m;
}

}  // namespace

Result<GltfClip> parse_gltf_clip(std::span<const std::byte> bytes, const std::string& source_name,
                                 const std::string& base_dir) {
  Result<tinygltf::Model> model = io::load_gltf(bytes, source_name, base_dir);
  if (!model) return model.status();
  return convert(*model, source_name);
}

Result<GltfClip> read_gltf_clip(const std::string& path) {
  Result<io::FileBytes> bytes = io::FileBytes::open(path);
  if (!bytes) return bytes.status();
  std::error_code ec;
  std::string dir = std::filesystem::absolute(path, ec).parent_path().string();
  if (ec) dir.clear();
  return parse_gltf_clip(bytes->bytes(), path, dir);
}

Result<int> find_animation(const GltfClip& clip, std::string_view which) {
  if (which.empty()) return 0;
  for (std::size_t i = 0; i < clip.animations.size(); ++i)
    if (clip.animations[i].name == which) return static_cast<int>(i);
  if (std::all_of(which.begin(), which.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
      which.size() < 9) {
    const int i = std::stoi(std::string(which));
    if (static_cast<std::size_t>(i) < clip.animations.size()) return i;
  }
  std::string names;
  for (std::size_t i = 0; i < clip.animations.size(); ++i)
    names += (i ? ", " : "") + std::to_string(i) + " \"" + clip.animations[i].name + "\"";
  return usage_error("--animation '" + std::string(which) + "': " + clip.source_name +
                     " has no such animation (it has " + names + ")");
}

std::vector<Eigen::Matrix4d> gltf_world_transforms(const GltfClip& clip, int animation,
                                                   double t_s) {
  std::vector<GltfNode> nodes = clip.nodes;
  if (animation >= 0 && static_cast<std::size_t>(animation) < clip.animations.size())
    for (const GltfChannel& ch : clip.animations[static_cast<std::size_t>(animation)].channels)
      sample(ch, t_s, nodes[static_cast<std::size_t>(ch.node)]);
  std::vector<Eigen::Matrix4d> world(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Eigen::Matrix4d local = local_matrix(nodes[i]);
    world[i] =
        nodes[i].parent < 0 ? local : world[static_cast<std::size_t>(nodes[i].parent)] * local;
  }
  return world;
}

Result<BvhMapping> map_gltf_joints(const GltfClip& clip, const std::string& user_map_json_path) {
  std::vector<std::string> names;
  for (const int j : clip.joints) names.push_back(clip.nodes[static_cast<std::size_t>(j)].name);
  const std::vector<std::uint8_t> eligible(names.size(), 1);
  Result<BvhMapping> m =
      map_named_joints(names, eligible, "glTF", clip.source_name, user_map_json_path);
  if (!m) return m;
  for (int& j : m->joint)
    if (j >= 0) j = clip.joints[static_cast<std::size_t>(j)];
  return m;
}

MappedPositions gltf_landmarks(const GltfClip& clip, const BvhMapping& mapping,
                               std::span<const Eigen::Matrix4d> world) {
  MappedPositions out;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const int j = mapping.joint[k];
    if (j >= 0 && static_cast<std::size_t>(j) < world.size() &&
        j < static_cast<int>(clip.nodes.size()))
      out[k] = world[static_cast<std::size_t>(j)].block<3, 1>(0, 3);
  }
  return out;
}

std::string describe_gltf_clip(const GltfClip& clip) {
  std::ostringstream s;
  s << "glTF clip: " << clip.nodes.size() << " nodes, " << clip.joints.size() << " joints, "
    << clip.animations.size() << " animation" << (clip.animations.size() == 1 ? "" : "s") << "\n";
  for (std::size_t i = 0; i < clip.animations.size(); ++i) {
    const GltfAnimation& a = clip.animations[i];
    std::string name = a.name.substr(0, 60);
    for (char& c : name)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    char line[200];
    std::snprintf(line, sizeof line,
                  "  animation %zu \"%s\": %zu channels, %zu key times, %.3f-%.3f s\n", i,
                  name.c_str(), a.channels.size(), a.key_times.size(), a.start_s, a.end_s);
    s << line;
  }
  return s.str();
}

}  // namespace splatrig::motion
