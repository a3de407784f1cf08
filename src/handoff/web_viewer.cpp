#include "splatrig/handoff/web_viewer.h"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <array>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string_view>
#include <system_error>
#include <utility>

#include "splatrig/io/file_bytes.h"
#include "splatrig/io/spz.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/render/camera.h"
#include "splatrig/motion/motion.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::handoff {

namespace detail {
// The page's files, relative to web/viewer/ (generated: cmake/embed_files.cmake).
const std::vector<std::pair<std::string_view, std::string_view>>& embedded_files();
}  // namespace detail

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// The npm files the page imports: (cache path under node_modules, folder path).
constexpr std::array<std::pair<const char*, const char*>, 5> kVendorFiles = {{
    {"three/build/three.module.js", "vendor/three/three.module.js"},
    {"three/build/three.core.js", "vendor/three/three.core.js"},
    {"three/examples/jsm/controls/OrbitControls.js", "vendor/three/addons/controls/OrbitControls.js"},
    {"three/examples/jsm/postprocessing/Pass.js", "vendor/three/addons/postprocessing/Pass.js"},
    {"@sparkjsdev/spark/dist/spark.module.js", "vendor/spark/spark.module.js"},
}};

Status make_dirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return write_error("cannot create the folder: " + ec.message()).with_file(dir.string());
  return Status::ok();
}

}  // namespace

std::string viewer_npm_dir(const ViewerOptions& options) {
  if (!options.npm_dir.empty()) return options.npm_dir;
  if (const char* env = std::getenv("SPLATRIG_NPM_DIR"); env && *env) return env;
  const char* home = std::getenv("HOME");
  return (fs::path(home && *home ? home : "/root") / ".cache" / "splatrig" / "npm").string();
}

Result<std::vector<std::uint16_t>> viewer_skin(const rig::RigData& rig) {
  const std::size_t n = rig.avatar.size();
  const std::uint32_t bones = rig.binding.bone_count;
  if (bones > 255)
    return usage_error("the viewer takes at most 255 bones; this rig has " + std::to_string(bones));
  const auto identity = static_cast<std::uint16_t>(bones << 8);  // the extra identity bone
  std::vector<std::uint16_t> out(n * 4, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint16_t* s = &out[i * 4];
    if (!rig.weights) {
      const std::uint16_t b = rig.binding.bone[i];
      s[0] = b == rig::kUnbound ? static_cast<std::uint16_t>(identity | 255u)
                                : static_cast<std::uint16_t>((b << 8) | 255u);
      continue;
    }
    const auto& bone = rig.weights->bone[i];
    const auto& weight = rig.weights->weight[i];
    if (rig.weights->is_unbound(i)) {
      s[0] = static_cast<std::uint16_t>(identity | 255u);
      continue;
    }
    // Quantise to 1/255 with the largest remainders rounded up, so the four sum to 255.
    std::array<int, 4> q{};
    std::array<double, 4> rem{};
    int total = 0;
    for (int k = 0; k < 4; ++k) {
      const double x = std::clamp(static_cast<double>(weight[k]), 0.0, 1.0) * 255.0;
      q[k] = static_cast<int>(x);
      rem[k] = x - q[k];
      total += q[k];
    }
    std::array<int, 4> by_rem{0, 1, 2, 3};
    std::stable_sort(by_rem.begin(), by_rem.end(), [&](int a, int b) { return rem[a] > rem[b]; });
    for (int r = 0; total < 255 && r < 4; ++r, ++total) ++q[by_rem[r]];
    for (int k = 0; k < 4; ++k)
      s[k] = static_cast<std::uint16_t>((q[k] > 0 ? bone[k] : bone[0]) << 8 | q[k]);
  }
  return out;
}

std::string viewer_json(const rig::RigData& rig, const std::vector<NamedMotion>& motions,
                        const ViewerOptions& options) {
  Json j;
  j["format"] = "splatrig.view/1";
  j["count"] = rig.avatar.size();
  j["sh_degree"] = rig.avatar.sh_degree;
  j["avatar"] = "avatar.spz";
  j["skin"] = "skin.bin";
  j["skinning"] = rig.weights ? "dqs" : "hard";
  j["bone_set"] = rig::bone_set_name(rig.binding.bone_set);
  const auto rest = rig::rig_joint_positions(rig.skeleton);
  const rig::JointTree& tree = rig::joint_tree();
  Json joints = Json::array();
  for (int id = 0; id < rig::kRigJointCount; ++id) {
    Json o;
    o["id"] = id;
    o["name"] = rig::joint_name(id);
    if (const char* v = rig::vrm_bone_name(id)) o["vrm"] = v;
    if (const char* m = rig::mixamo_bone_name(id)) o["mixamo"] = m;
    o["parent"] = tree.parent[id];
    o["rest"] = {rest[id].x(), rest[id].y(), rest[id].z()};
    joints.push_back(o);
  }
  j["joints"] = joints;
  j["order"] = tree.order;
  Json bones = Json::array();
  for (const rig::JointPair& b : rig::bones_of(rig.binding.bone_set))
    bones.push_back({{"a", b.a}, {"b", b.b}, {"carrier", rig::bone_carrier(b)}});
  j["bones"] = bones;
  render::FramingOptions framing;
  framing.width = options.camera_width;
  framing.height = options.camera_height;
  framing.margin = 0.14;  // as `pose` and `animate` frame the rest avatar
  j["camera"] = render::camera_to_json(render::orbit_camera(rig.avatar, 0, 0, framing));
  const Eigen::Vector3d target = render::framing_center(rig.avatar);
  j["target"] = {target.x(), target.y(), target.z()};
  Json list = Json::array();
  for (std::size_t k = 0; k < motions.size(); ++k)
    list.push_back({{"name", motions[k].name}, {"file", "motion_" + std::to_string(k) + ".json"}});
  j["motions"] = list;
  return j.dump(1) + "\n";
}

Result<std::vector<ViewerFile>> viewer_files(const rig::RigData& rig,
                                             const std::vector<NamedMotion>& motions,
                                             const ViewerOptions& options) {
  static_assert(std::endian::native == std::endian::little, "skin.bin is little-endian uint16");
  const fs::path modules = fs::path(viewer_npm_dir(options)) / "node_modules";
  std::vector<ViewerFile> files;
  for (const auto& [name, text] : detail::embedded_files())
    files.push_back({std::string(name), std::string(text)});
  for (const auto& [from, to] : kVendorFiles) {
    std::error_code ec;
    if (!fs::is_regular_file(modules / from, ec))
      return usage_error(std::string("the viewer needs npm's three and @sparkjsdev/spark (") +
                         (modules / from).string() + " is missing): run scripts/fetch_npm_tools.sh");
    Result<io::FileBytes> bytes = io::FileBytes::open((modules / from).string());
    if (!bytes) return bytes.status();
    const auto b = bytes->bytes();
    files.push_back({to, std::string(reinterpret_cast<const char*>(b.data()), b.size())});
  }
  Result<std::vector<std::uint16_t>> skin = viewer_skin(rig);
  if (!skin) return skin.status();
  files.push_back({"rig/view.json", viewer_json(rig, motions, options), true});
  // The avatar as .spz (version 3: gzip, which every Spark reads), through a memory stream:
  // about a quarter of the ply's bytes at SH degree 3.
  char* buf = nullptr;
  std::size_t len = 0;
  std::FILE* mem = open_memstream(&buf, &len);
  if (!mem) return write_error("cannot open a memory stream for the avatar");
  Status s = io::write_spz(rig.avatar, mem, {.version = 3});
  std::fclose(mem);
  std::string avatar(buf ? buf : "", buf ? len : 0);
  std::free(buf);
  if (!s) return s;
  files.push_back({"rig/avatar.spz", std::move(avatar), true});
  files.push_back({"rig/skin.bin",
                   std::string(reinterpret_cast<const char*>(skin->data()),
                               skin->size() * sizeof(std::uint16_t)),
                   true});
  for (std::size_t k = 0; k < motions.size(); ++k)
    files.push_back({"rig/motion_" + std::to_string(k) + ".json",
                     motion::motion_to_json(motions[k].motion), true});
  return files;
}

Result<std::uint64_t> write_viewer(const rig::RigData& rig, const std::vector<NamedMotion>& motions,
                                   const std::string& dir, const ViewerOptions& options) {
  Result<std::vector<ViewerFile>> files = viewer_files(rig, motions, options);
  if (!files) return files.status();
  std::uint64_t rig_bytes = 0;
  for (const ViewerFile& f : *files) {
    const fs::path path = fs::path(dir) / f.path;
    if (Status s = make_dirs(path.parent_path()); !s) return s;
    if (Status s = io::write_text_file_atomic(path.string(), f.bytes); !s) return s;
    if (f.rig_data) rig_bytes += f.bytes.size();
  }
  return rig_bytes;
}

}  // namespace splatrig::handoff
