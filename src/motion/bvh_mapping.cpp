// BVH joint names -> MediaPipe's 33 landmarks and the rig's spine chain: built-in tables for the common skeletons, a user
// map file to override them.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "splatrig/core/landmark_ids.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/motion/bvh.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::motion {

namespace {

constexpr const char* kMapFormat = "splatrig.bvh_map/1";

// Lower case, any "prefix:" dropped, '_', '-', '.', ' ' removed: "mixamorig:LeftUpLeg" ->
// "leftupleg", "upperleg01.L" -> "upperleg01l", "L_Hip" -> "lhip".
std::string normalise(std::string_view name) {
  if (const std::size_t colon = name.rfind(':'); colon != std::string_view::npos)
    name.remove_prefix(colon + 1);
  std::string out;
  out.reserve(name.size());
  for (char c : name) {
    if (c == '_' || c == '-' || c == '.' || c == ' ' || c == '\t' || c == '\r') continue;
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    out += c;
  }
  return out;
}

struct Candidates {
  int id;
  std::string_view names[6];  // normalised, most specific first; "" pads
};

// Order matters where one skeleton's name means another joint in another skeleton: in CMU and
// Mixamo "LeftShoulder" is the clavicle and "LeftArm" the shoulder joint, in the CMU variant
// (LeftCollar, LeftShoulder, LeftElbow) "LeftShoulder" is the shoulder; so LeftArm is tried first.
// Likewise a wrist beats a hand and an ankle beats a foot. The index knuckles: CMU's LeftFingerBase
// has a zero OFFSET (it sits on the wrist), so its child LFingers, at the knuckles, is tried first.
const Candidates kTable[] = {
    {landmark::kNose, {"head"}},
    {landmark::kLeftEye, {"lefteye", "eyel", "leye"}},
    {landmark::kRightEye, {"righteye", "eyer", "reye"}},
    {landmark::kLeftShoulder,
     {"leftarm", "leftupperarm", "leftshoulder", "upperarm01l", "lshoulder"}},
    {landmark::kRightShoulder,
     {"rightarm", "rightupperarm", "rightshoulder", "upperarm01r", "rshoulder"}},
    {landmark::kLeftElbow, {"leftforearm", "leftelbow", "leftlowerarm", "lowerarm01l", "lelbow"}},
    {landmark::kRightElbow,
     {"rightforearm", "rightelbow", "rightlowerarm", "lowerarm01r", "relbow"}},
    {landmark::kLeftWrist, {"leftwrist", "lefthand", "wristl", "lwrist"}},
    {landmark::kRightWrist, {"rightwrist", "righthand", "wristr", "rwrist"}},
    {landmark::kLeftPinky, {"lefthandpinky1", "finger51l"}},
    {landmark::kRightPinky, {"righthandpinky1", "finger51r"}},
    {landmark::kLeftIndex, {"lefthandindex1", "lfingers", "leftfingerbase", "finger21l"}},
    {landmark::kRightIndex, {"righthandindex1", "rfingers", "rightfingerbase", "finger21r"}},
    {landmark::kLeftThumb, {"lefthandthumb2", "finger12l"}},
    {landmark::kRightThumb, {"righthandthumb2", "finger12r"}},
    {landmark::kLeftHip,
     {"leftupleg", "leftupperleg", "leftthigh", "lefthip", "upperleg01l", "lhip"}},
    {landmark::kRightHip,
     {"rightupleg", "rightupperleg", "rightthigh", "righthip", "upperleg01r", "rhip"}},
    {landmark::kLeftKnee,
     {"leftleg", "leftknee", "leftlowerleg", "leftshin", "lowerleg01l", "lknee"}},
    {landmark::kRightKnee,
     {"rightleg", "rightknee", "rightlowerleg", "rightshin", "lowerleg01r", "rknee"}},
    {landmark::kLeftAnkle, {"leftankle", "leftfoot", "footl", "lankle"}},
    {landmark::kRightAnkle, {"rightankle", "rightfoot", "footr", "rankle"}},
    {landmark::kLeftFootIndex, {"lefttoebase", "lefttoe", "lefttoes", "toe11l", "lfoot", "ltoe"}},
    {landmark::kRightFootIndex,
     {"righttoebase", "righttoe", "righttoes", "toe11r", "rfoot", "rtoe"}},
};

// A skeleton convention's spine chain (normalised names, "" for none), told by a name only it
// has (tried in this order: SMPL's spine1..3 would read as Mixamo's spine1..2, CMU's Neck1 or
// Chest2 mark its exports). The rig's spine joint is a child of the pelvis, so it is mapped only
// where the skeleton's lowest spine joint moves rigidly with its hips (Mixamo, VRM, SMPL): CMU's
// LowerBack sits on the hips and bends the whole trunk there, so its next joints are the chest
// and the upper chest (the clavicles' parent, as in the rig), and likewise MakeHuman's.
struct ChainConvention {
  std::string_view signature;
  std::string_view spine, chest, upper_chest, neck, head;
};
constexpr ChainConvention kChainConventions[] = {
    {"thorax", "", "upperback", "thorax", "lowerneck", "head"},  // CMU ASF names
    {"chest2", "", "chest", "chest2", "neck", "head"},           // CMU BVH (lowerback, Chest...)
    {"neck1", "", "spine", "spine1", "neck1", "head"},           // CMU BVH (LowerBack, Spine...)
    {"spine3", "spine1", "spine2", "spine3", "neck", "head"},    // SMPL
    {"spine2", "spine", "spine1", "spine2", "neck", "head"},     // Mixamo
    {"upperchest", "spine", "chest", "upperchest", "neck", "head"},  // VRM humanoid
    {"spine01", "", "spine02", "spine01", "neck01", "head"},         // MakeHuman
    {"spine", "spine", "chest", "", "neck", "head"},                 // anything else
};

// The rig joints a map may name besides the landmarks.
bool mappable_rig_joint(int id) {
  return id == rig::kSpine || id == rig::kChest || id == rig::kUpperChest || id == rig::kNeck ||
         id == rig::kHeadJoint;
}

constexpr int kCoreJoints[] = {
    landmark::kLeftShoulder, landmark::kRightShoulder, landmark::kLeftElbow, landmark::kRightElbow,
    landmark::kLeftWrist,    landmark::kRightWrist,    landmark::kLeftHip,   landmark::kRightHip,
    landmark::kLeftKnee,     landmark::kRightKnee,     landmark::kLeftAnkle, landmark::kRightAnkle};

// A skeleton's joint names and which of them may stand for a landmark (not a BVH End Site).
struct NamedJoints {
  std::span<const std::string> names;
  std::span<const std::uint8_t> eligible;
  std::string_view kind;  // "BVH", "glTF": in messages
};

// Normalised name -> first eligible joint with it.
std::unordered_map<std::string, int> name_index(const NamedJoints& joints) {
  std::unordered_map<std::string, int> index;
  for (std::size_t i = 0; i < joints.names.size(); ++i)
    if (joints.eligible[i]) index.emplace(normalise(joints.names[i]), static_cast<int>(i));
  return index;
}

Status map_error(const std::string& file, const std::string& message) {
  return format_error(message).with_file(file);
}

Status apply_user_map(const NamedJoints& skeleton, const std::string& path, BvhMapping& mapping) {
  Result<io::FileBytes> bytes = io::FileBytes::open(path);
  if (!bytes) return bytes.status();
  const auto span = bytes->bytes();
  const std::string_view text(reinterpret_cast<const char*>(span.data()), span.size());
  const nlohmann::json root = nlohmann::json::parse(text, nullptr, false);
  if (root.is_discarded()) return map_error(path, "not valid JSON");
  if (!root.is_object()) return map_error(path, "not a BVH joint map (expected a JSON object)");
  const auto format = root.find("format");
  if (format == root.end() || !format->is_string() || format->get<std::string>() != kMapFormat)
    return map_error(path, std::string("format: expected \"") + kMapFormat + "\"");
  const auto joints = root.find("joints");
  if (joints == root.end() || !joints->is_object())
    return map_error(path, "joints: expected an object of MediaPipe joint name -> BVH joint name");
  const std::unordered_map<std::string, int> normalised = name_index(skeleton);
  for (const auto& [key, value] : joints->items()) {
    const std::optional<int> id = rig::joint_from_name(key);
    if (!id || *id < 0 || (*id >= rig::kMediaPipeJointCount && !mappable_rig_joint(*id)))
      return map_error(path, "joints." + key +
                                 ": not a MediaPipe joint name (e.g. left_hip) nor one of the "
                                 "spine chain's (spine, chest, upper_chest, neck, head)");
    if (value.is_null()) {
      mapping.joint[static_cast<std::size_t>(*id)] = -1;
      continue;
    }
    if (!value.is_string())
      return map_error(path, "joints." + key + ": expected a " + std::string(skeleton.kind) +
                                 " joint name or null");
    const std::string want = value.get<std::string>();
    int found = -1;
    for (std::size_t i = 0; i < skeleton.names.size() && found < 0; ++i)
      if (skeleton.eligible[i] && skeleton.names[i] == want) found = static_cast<int>(i);
    if (found < 0)
      if (auto it = normalised.find(normalise(want)); it != normalised.end()) found = it->second;
    if (found < 0)
      return map_error(path, "joints." + key + ": the " + std::string(skeleton.kind) +
                                 " file has no joint named \"" + want + "\"");
    mapping.joint[static_cast<std::size_t>(*id)] = found;
  }
  return Status::ok();
}

}  // namespace

Result<BvhMapping> map_named_joints(std::span<const std::string> names,
                                    std::span<const std::uint8_t> eligible, std::string_view kind,
                                    const std::string& source_name,
                                    const std::string& user_map_json_path) {
  const NamedJoints joints{names, eligible, kind};
  BvhMapping mapping;
  mapping.joint.fill(-1);
  const std::unordered_map<std::string, int> index = name_index(joints);
  for (const Candidates& c : kTable) {
    for (std::string_view name : c.names) {
      if (name.empty()) break;
      if (auto it = index.find(std::string(name)); it != index.end()) {
        mapping.joint[static_cast<std::size_t>(c.id)] = it->second;
        break;
      }
    }
  }
  for (const ChainConvention& c : kChainConventions) {
    if (!index.contains(std::string(c.signature))) continue;
    const std::pair<int, std::string_view> chain[] = {{rig::kSpine, c.spine},
                                                      {rig::kChest, c.chest},
                                                      {rig::kUpperChest, c.upper_chest},
                                                      {rig::kNeck, c.neck},
                                                      {rig::kHeadJoint, c.head}};
    for (const auto& [id, name] : chain)
      if (auto it = index.find(std::string(name)); !name.empty() && it != index.end())
        mapping.joint[static_cast<std::size_t>(id)] = it->second;
    break;
  }
  if (!user_map_json_path.empty())
    if (Status s = apply_user_map(joints, user_map_json_path, mapping); !s) return s;

  std::string missing;
  for (int id : kCoreJoints) {
    if (mapping.joint[static_cast<std::size_t>(id)] >= 0) continue;
    missing += (missing.empty() ? "" : ", ") + std::string(rig::joint_name(id));
  }
  if (missing.empty()) return mapping;

  std::vector<bool> used(names.size(), false);
  for (int j : mapping.joint)
    if (j >= 0) used[static_cast<std::size_t>(j)] = true;
  std::string unknown;
  int listed = 0, more = 0;
  constexpr int kMaxListed = 24;  // MakeHuman rigs have ~160 joints: keep the line readable
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!eligible[i] || used[i]) continue;
    if (listed == kMaxListed) {
      ++more;
      continue;
    }
    std::string name = names[i].substr(0, 40);  // one short line whatever the file
    for (char& ch : name)
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
    unknown += (unknown.empty() ? "" : ", ") + name;
    ++listed;
  }
  if (more > 0) unknown += " and " + std::to_string(more) + " more";
  Status s = format_error(
      "cannot map the " + std::string(kind) +
      " skeleton onto MediaPipe joints: no joint found for " + missing + "; " + std::string(kind) +
      " joints not recognised: " + (unknown.empty() ? "none" : unknown) +
      "; give a joint map with --map map.json ({\"format\": \"" + kMapFormat +
      "\", \"joints\": {\"left_hip\": \"<" + std::string(kind) + " joint name>\", ...}})");
  if (!source_name.empty()) s.with_file(source_name);
  return s;
}

Result<BvhMapping> map_bvh_joints(const BvhClip& clip, const std::string& user_map_json_path) {
  std::vector<std::string> names;
  std::vector<std::uint8_t> eligible;
  for (const BvhJoint& j : clip.joints) {
    names.push_back(j.name);
    eligible.push_back(j.end_site ? 0 : 1);
  }
  return map_named_joints(names, eligible, "BVH", clip.source_name, user_map_json_path);
}

}  // namespace splatrig::motion
