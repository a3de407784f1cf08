// The rig directory and segmentation colours.
#include "splatrig/rig/rig_dir.h"

#include <cmath>
#include <filesystem>
#include <system_error>

#include "json_fields.h"
#include "splatrig/core/sh.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/splat_file.h"

namespace splatrig::rig {

namespace {

using detail::field_error;
using detail::Json;

constexpr const char* kRigFormat = "splatrig.rig/1";
constexpr const char* kAvatarFile = "avatar.ply";
constexpr const char* kSkeletonFile = "skeleton.json";
constexpr const char* kBindingFile = "binding.bin";
constexpr const char* kWeightsFile = "weights.bin";
constexpr const char* kRigFile = "rig.json";

std::string join(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

// A plain file name inside the rig directory (no directories, no "..").
Result<std::string> file_name(const Json& root, const char* key) {
  Result<const Json*> v = detail::member(root, "", key);
  if (!v) return v.status();
  if (!(*v)->is_string()) return field_error(key, "must be a file name");
  const std::string name = (*v)->get<std::string>();
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
      name.find('\\') != std::string::npos)
    return field_error(key, "must be a plain file name inside the rig directory");
  return name;
}

Result<std::uint64_t> count_field(const Json& root, const char* key) {
  Result<const Json*> v = detail::member(root, "", key);
  if (!v) return v.status();
  if (!(*v)->is_number_unsigned() && !((*v)->is_number_integer() && (*v)->get<std::int64_t>() >= 0))
    return field_error(key, "must be a non-negative integer");
  return (*v)->get<std::uint64_t>();
}

Result<Similarity> read_alignment(const Json& root) {
  Result<const Json*> a = detail::member(root, "", "alignment");
  if (!a) return a.status();
  Similarity xf;
  Result<const Json*> scale = detail::member(**a, "alignment", "scale");
  if (!scale) return scale.status();
  Result<double> s = detail::finite_number(**scale, "alignment.scale");
  if (!s) return s.status();
  xf.scale = *s;
  Result<const Json*> rot = detail::member(**a, "alignment", "rotation");
  if (!rot) return rot.status();
  if (!(*rot)->is_array() || (*rot)->size() != 3)
    return field_error("alignment.rotation", "must be 3 rows of 3 numbers");
  for (std::size_t r = 0; r < 3; ++r) {
    Result<Eigen::Vector3d> row =
        detail::vector3((**rot)[r], detail::index_path("alignment.rotation", r));
    if (!row) return row.status();
    xf.rotation.row(static_cast<Eigen::Index>(r)) = row->transpose();
  }
  Result<const Json*> t = detail::member(**a, "alignment", "translation");
  if (!t) return t.status();
  Result<Eigen::Vector3d> tv = detail::vector3(**t, "alignment.translation");
  if (!tv) return tv.status();
  xf.translation = *tv;
  if (Status st = xf.validate(); !st) return field_error("alignment", st.message());
  return xf;
}

}  // namespace

Status write_rig_dir(const RigData& rig, const std::string& dir) {
  if (Status s = rig.avatar.validate(); !s) return usage_error(s.message());
  if (Status s = rig.binding.validate(); !s) return usage_error(s.message());
  if (rig.binding.size() != rig.avatar.size())
    return usage_error("rig: the binding has " + std::to_string(rig.binding.size()) +
                       " Gaussians, the avatar " + std::to_string(rig.avatar.size()));
  if (Status s = rig.alignment.validate(); !s) return s;
  if (Status s = rig.skeleton.validate(); !s) return usage_error(s.message());
  if (rig.weights) {
    if (Status s = rig.weights->validate(); !s) return usage_error(s.message());
    if (rig.weights->size() != rig.avatar.size() || rig.weights->bone_set != rig.binding.bone_set ||
        rig.weights->bone_count != rig.binding.bone_count)
      return usage_error("rig: the skin weights do not match the binding (size or bone set)");
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return write_error("cannot create the rig directory: " + ec.message()).with_file(dir);
  if (Status s = io::write_splat_file(rig.avatar, join(dir, kAvatarFile)); !s) return s;
  if (Status s = write_skeleton_json(rig.skeleton, join(dir, kSkeletonFile)); !s) return s;
  if (Status s = write_binding_bin(rig.binding, join(dir, kBindingFile)); !s) return s;
  if (rig.weights)
    if (Status s = write_weights_bin(*rig.weights, join(dir, kWeightsFile)); !s) return s;

  nlohmann::ordered_json j;
  j["format"] = kRigFormat;
  j["avatar"] = kAvatarFile;
  j["skeleton"] = kSkeletonFile;
  j["binding"] = kBindingFile;
  if (rig.weights) j["weights"] = kWeightsFile;
  nlohmann::ordered_json a;
  a["scale"] = rig.alignment.scale;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    rows.push_back(
        {rig.alignment.rotation(r, 0), rig.alignment.rotation(r, 1), rig.alignment.rotation(r, 2)});
  a["rotation"] = rows;
  a["translation"] = {rig.alignment.translation.x(), rig.alignment.translation.y(),
                      rig.alignment.translation.z()};
  a["note"] = "x_rig = scale * rotation * x_original + translation";
  j["alignment"] = a;
  j["bone_set"] = bone_set_name(rig.binding.bone_set);
  j["bones"] = rig.binding.bone_count;
  j["gaussians"] = rig.avatar.size();
  j["unbound"] = rig.binding.unbound_count();
  if (!rig.attachments.empty()) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const Attachment& at : rig.attachments) {
      nlohmann::ordered_json e;
      static constexpr const char* kKinds[] = {"sphere", "box", "indices", "detected"};
      e["kind"] = kKinds[static_cast<int>(at.kind)];
      e["joint"] = at.joint;
      e["joint_name"] = joint_name(at.joint);
      e["gaussians"] = at.gaussians;
      if (at.kind == Attachment::Kind::kSphere || at.kind == Attachment::Kind::kBox) {
        e["attach"] = attachment_spec(at);  // as `--attach` takes it
      } else {
        if (!at.source.empty()) e["source"] = at.source;
        e["indices"] = at.indices;
      }
      list.push_back(std::move(e));
    }
    j["attachments"] = std::move(list);
  }
  return io::write_text_file_atomic(join(dir, kRigFile), j.dump(2) + "\n", "rig.json");
}

Result<RigData> read_rig_dir(const std::string& dir) {
  const std::string rig_path = join(dir, kRigFile);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return unreadable_error("not a rig directory (missing or not a directory)").with_file(dir);
  if (!std::filesystem::exists(rig_path, ec))
    return unreadable_error("rig.json missing (not a rig directory, or an incomplete one)")
        .with_file(rig_path);
  Result<Json> root = detail::read_json_file(rig_path);
  if (!root) return root.status();
  auto fail = [&](Status s) { return std::move(s).with_file(rig_path); };
  if (!root->is_object()) return fail(format_error("not a rig (expected a JSON object)"));
  if (Status s = detail::check_format(*root, kRigFormat, true); !s) return fail(s);
  Result<std::string> avatar_name = file_name(*root, "avatar");
  if (!avatar_name) return fail(avatar_name.status());
  Result<std::string> skeleton_name = file_name(*root, "skeleton");
  if (!skeleton_name) return fail(skeleton_name.status());
  Result<std::string> binding_name = file_name(*root, "binding");
  if (!binding_name) return fail(binding_name.status());
  Result<Similarity> alignment = read_alignment(*root);
  if (!alignment) return fail(alignment.status());
  Result<const Json*> set_json = detail::member(*root, "", "bone_set");
  if (!set_json) return fail(set_json.status());
  if (!(*set_json)->is_string()) return fail(field_error("bone_set", "must be a string"));
  Result<BoneSet> set = parse_bone_set((*set_json)->get<std::string>());
  if (!set) return fail(field_error("bone_set", set.status().message()));
  Result<std::uint64_t> bones = count_field(*root, "bones");
  if (!bones) return fail(bones.status());
  Result<std::uint64_t> gaussians = count_field(*root, "gaussians");
  if (!gaussians) return fail(gaussians.status());

  RigData rig;
  rig.alignment = *alignment;
  const std::string binding_path = join(dir, *binding_name);
  Result<Binding> binding = read_binding_bin(binding_path);
  if (!binding) return binding.status();
  if (binding->bone_set != *set || binding->bone_count != *bones)
    return format_error(std::string("bone set ") + bone_set_name(binding->bone_set) + " with " +
                        std::to_string(binding->bone_count) + " bones, rig.json says " +
                        bone_set_name(*set) + " with " + std::to_string(*bones))
        .with_file(binding_path);
  if (binding->size() != *gaussians)
    return format_error("holds " + std::to_string(binding->size()) + " Gaussians, rig.json says " +
                        std::to_string(*gaussians))
        .with_file(binding_path);
  const std::string skeleton_path = join(dir, *skeleton_name);
  Result<Skeleton> skeleton = read_skeleton_json(skeleton_path);
  if (!skeleton) return skeleton.status();
  const std::string avatar_path = join(dir, *avatar_name);
  Result<io::LoadedSplats> avatar = io::read_splat_file(avatar_path);
  if (!avatar) return avatar.status();
  if (avatar->cloud.size() != binding->size())
    return format_error("holds " + std::to_string(avatar->cloud.size()) +
                        " Gaussians, the binding " + std::to_string(binding->size()))
        .with_file(avatar_path);
  if (root->contains("weights")) {
    Result<std::string> weights_name = file_name(*root, "weights");
    if (!weights_name) return fail(weights_name.status());
    const std::string weights_path = join(dir, *weights_name);
    Result<SkinWeights> w = read_weights_bin(weights_path);
    if (!w) return w.status();
    if (w->size() != binding->size() || w->bone_set != binding->bone_set ||
        w->bone_count != binding->bone_count)
      return format_error("does not match the binding (Gaussian count or bone set)")
          .with_file(weights_path);
    rig.weights = std::move(*w);
  }
  rig.binding = std::move(*binding);
  rig.skeleton = std::move(*skeleton);
  rig.avatar = std::move(avatar->cloud);
  return rig;
}

std::array<float, 3> bone_colour(std::uint32_t bone) {
  // Hues by the golden angle, alternating two lightness levels: neighbours in the bone order
  // (which follows the tree) stay far apart.
  const double h = std::fmod(static_cast<double>(bone) * 0.6180339887498949, 1.0) * 6.0;
  const double v = bone % 2 == 0 ? 0.95 : 0.75;
  const double s = 0.85;
  const int sector = static_cast<int>(h) % 6;
  const double f = h - std::floor(h);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 0:
      r = v;
      g = t;
      b = p;
      break;
    case 1:
      r = q;
      g = v;
      b = p;
      break;
    case 2:
      r = p;
      g = v;
      b = t;
      break;
    case 3:
      r = p;
      g = q;
      b = v;
      break;
    case 4:
      r = t;
      g = p;
      b = v;
      break;
    default:
      r = v;
      g = p;
      b = q;
      break;
  }
  return {static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)};
}

std::array<float, 3> unbound_colour() {
  return {0.5f, 0.5f, 0.5f};
}

void paint_flat_colour(GaussianCloud& cloud, std::size_t i, const std::array<float, 3>& rgb) {
  for (std::size_t c = 0; c < 3; ++c)
    cloud.sh_dc[i * 3 + c] = static_cast<float>((rgb[c] - 0.5) / kShC0);
}

GaussianCloud paint_copy(const GaussianCloud& cloud) {
  GaussianCloud out;
  out.sh_degree = 0;
  out.pos = cloud.pos;
  out.log_scale = cloud.log_scale;
  out.quat_wxyz = cloud.quat_wxyz;
  out.opacity_logit = cloud.opacity_logit;
  out.sh_dc = cloud.sh_dc;
  out.normal = cloud.normal;
  return out;
}

Status paint_segmentation(GaussianCloud& cloud, const Binding& binding) {
  if (Status s = cloud.validate(); !s) return usage_error(s.message());
  if (binding.size() != cloud.size())
    return usage_error("segmentation: the binding has " + std::to_string(binding.size()) +
                       " Gaussians, the cloud " + std::to_string(cloud.size()));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    paint_flat_colour(
        cloud, i, binding.bone[i] == kUnbound ? unbound_colour() : bone_colour(binding.bone[i]));
  }
  std::fill(cloud.sh_rest.begin(), cloud.sh_rest.end(), 0.0f);
  return {};
}

}  // namespace splatrig::rig
