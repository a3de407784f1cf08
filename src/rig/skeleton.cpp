// The MediaPipe skeleton, the joint tree and the bone sets; skeleton JSON.
#include "splatrig/rig/skeleton.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "json_fields.h"
#include "splatrig/core/landmark_ids.h"
#include "splatrig/io/file_bytes.h"

namespace splatrig::rig {

namespace {

constexpr std::array<const char*, kRigJointCount> kJointNames = {
    "nose",          "left_eye_inner",  "left_eye",         "left_eye_outer", "right_eye_inner",
    "right_eye",     "right_eye_outer", "left_ear",         "right_ear",      "mouth_left",
    "mouth_right",   "left_shoulder",   "right_shoulder",   "left_elbow",     "right_elbow",
    "left_wrist",    "right_wrist",     "left_pinky",       "right_pinky",    "left_index",
    "right_index",   "left_thumb",      "right_thumb",      "left_hip",       "right_hip",
    "left_knee",     "right_knee",      "left_ankle",       "right_ankle",    "left_heel",
    "right_heel",    "left_foot_index", "right_foot_index", "pelvis",         "neck",
    "spine",         "chest",           "upper_chest",      "head",           "left_clavicle",
    "right_clavicle"};

// Standard names of the joints a humanoid rig shares with ours: the VRM humanoid bone (VRM 1.0,
// vrm-specification humanoid.md) and Mixamo's ("mixamorig:" dropped) of the bone that starts at
// the joint; nullptr where there is none (face points, heels). MediaPipe's shoulder is the upper
// arm's start (VRM leftUpperArm, Mixamo LeftArm: their "shoulder" is the clavicle).
struct StandardNames {
  int joint;
  const char* vrm;
  const char* mixamo;
};
constexpr StandardNames kStandardNames[] = {
    {landmark::kLeftEye, "leftEye", "LeftEye"},
    {landmark::kRightEye, "rightEye", "RightEye"},
    {landmark::kLeftShoulder, "leftUpperArm", "LeftArm"},
    {landmark::kRightShoulder, "rightUpperArm", "RightArm"},
    {landmark::kLeftElbow, "leftLowerArm", "LeftForeArm"},
    {landmark::kRightElbow, "rightLowerArm", "RightForeArm"},
    {landmark::kLeftWrist, "leftHand", "LeftHand"},
    {landmark::kRightWrist, "rightHand", "RightHand"},
    {landmark::kLeftPinky, "leftLittleProximal", "LeftHandPinky1"},
    {landmark::kRightPinky, "rightLittleProximal", "RightHandPinky1"},
    {landmark::kLeftIndex, "leftIndexProximal", "LeftHandIndex1"},
    {landmark::kRightIndex, "rightIndexProximal", "RightHandIndex1"},
    {landmark::kLeftThumb, "leftThumbProximal", "LeftHandThumb2"},
    {landmark::kRightThumb, "rightThumbProximal", "RightHandThumb2"},
    {landmark::kLeftHip, "leftUpperLeg", "LeftUpLeg"},
    {landmark::kRightHip, "rightUpperLeg", "RightUpLeg"},
    {landmark::kLeftKnee, "leftLowerLeg", "LeftLeg"},
    {landmark::kRightKnee, "rightLowerLeg", "RightLeg"},
    {landmark::kLeftAnkle, "leftFoot", "LeftFoot"},
    {landmark::kRightAnkle, "rightFoot", "RightFoot"},
    {landmark::kLeftFootIndex, "leftToes", "LeftToeBase"},
    {landmark::kRightFootIndex, "rightToes", "RightToeBase"},
    {kPelvis, "hips", "Hips"},
    {kNeck, "neck", "Neck"},
    {kSpine, "spine", "Spine"},
    {kChest, "chest", "Spine1"},
    {kUpperChest, "upperChest", "Spine2"},
    {kHeadJoint, "head", "Head"},
    {kLeftClavicle, "leftShoulder", "LeftShoulder"},
    {kRightClavicle, "rightShoulder", "RightShoulder"},
};

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) {
      return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
    };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

// MediaPipe POSE_CONNECTIONS (mediapipe/python/solutions/pose_connections.py), each sorted.
constexpr std::array<JointPair, 35> kMediaPipeConnections = {{
    {0, 1},   {1, 2},   {2, 3},   {3, 7},   {0, 4},   {4, 5},   {5, 6},   {6, 8},   {9, 10},
    {11, 12}, {11, 13}, {13, 15}, {15, 17}, {15, 19}, {15, 21}, {17, 19}, {12, 14}, {14, 16},
    {16, 18}, {16, 20}, {16, 22}, {18, 20}, {11, 23}, {12, 24}, {23, 24}, {23, 25}, {24, 26},
    {25, 27}, {26, 28}, {27, 29}, {28, 30}, {29, 31}, {30, 32}, {27, 31}, {28, 32},
}};

// The tree set's bones, in the order binding.bin has always stored them (depth-first by child
// joint in the 35-joint tree: pelvis -> neck, 23, 24; neck -> 0, 11, 12).
constexpr std::array<JointPair, 34> kTreeBones = {{
    {33, 34}, {0, 34},  {0, 1},   {0, 2},   {0, 3},   {0, 4},   {0, 5},   {0, 6},   {0, 7},
    {0, 8},   {0, 9},   {0, 10},  {11, 34}, {11, 13}, {13, 15}, {15, 17}, {15, 19}, {15, 21},
    {12, 34}, {12, 14}, {14, 16}, {16, 18}, {16, 20}, {16, 22}, {23, 33}, {23, 25}, {25, 27},
    {27, 29}, {27, 31}, {24, 33}, {24, 26}, {26, 28}, {28, 30}, {28, 32},
}};

// Children of each joint, in the order the depth-first traversal visits them.
std::vector<int> children_of(int joint) {
  switch (joint) {
    case kPelvis:
      return {kSpine, landmark::kLeftHip, landmark::kRightHip};
    case kSpine:
      return {kChest};
    case kChest:
      return {kUpperChest};
    case kUpperChest:
      return {kNeck, kLeftClavicle, kRightClavicle};
    case kNeck:
      return {kHeadJoint};
    case kHeadJoint:
      return {landmark::kNose};
    case kLeftClavicle:
      return {landmark::kLeftShoulder};
    case kRightClavicle:
      return {landmark::kRightShoulder};
    case landmark::kNose:
      return {landmark::kLeftEyeInner,  landmark::kLeftEye,  landmark::kLeftEyeOuter,
              landmark::kRightEyeInner, landmark::kRightEye, landmark::kRightEyeOuter,
              landmark::kLeftEar,       landmark::kRightEar, landmark::kMouthLeft,
              landmark::kMouthRight};
    case landmark::kLeftShoulder:
      return {landmark::kLeftElbow};
    case landmark::kLeftElbow:
      return {landmark::kLeftWrist};
    case landmark::kLeftWrist:
      return {landmark::kLeftPinky, landmark::kLeftIndex, landmark::kLeftThumb};
    case landmark::kRightShoulder:
      return {landmark::kRightElbow};
    case landmark::kRightElbow:
      return {landmark::kRightWrist};
    case landmark::kRightWrist:
      return {landmark::kRightPinky, landmark::kRightIndex, landmark::kRightThumb};
    case landmark::kLeftHip:
      return {landmark::kLeftKnee};
    case landmark::kLeftKnee:
      return {landmark::kLeftAnkle};
    case landmark::kLeftAnkle:
      return {landmark::kLeftHeel, landmark::kLeftFootIndex};
    case landmark::kRightHip:
      return {landmark::kRightKnee};
    case landmark::kRightKnee:
      return {landmark::kRightAnkle};
    case landmark::kRightAnkle:
      return {landmark::kRightHeel, landmark::kRightFootIndex};
    default:
      return {};
  }
}

JointTree build_tree() {
  JointTree t;
  t.parent.fill(-1);
  int next = 0;
  // Recursive depth-first numbering; the tree is 9 levels deep.
  auto visit = [&](auto&& self, int joint, int depth) -> void {
    t.order[next] = joint;
    t.position_in_order[joint] = next;
    t.depth[joint] = depth;
    ++next;
    for (int c : children_of(joint)) {
      t.parent[c] = joint;
      self(self, c, depth + 1);
    }
    t.subtree_end[joint] = next;
  };
  visit(visit, kPelvis, 0);
  assert(next == kRigJointCount);
  return t;
}

// The joint tree's edges in depth-first order of their child, without the face points 1..10.
std::vector<JointPair> build_humanoid_bones() {
  const JointTree& t = joint_tree();
  std::vector<JointPair> bones;
  for (int k = 1; k < kRigJointCount; ++k) {
    const int child = t.order[k];
    if (child >= 1 && child <= 10) continue;
    const int parent = t.parent[child];
    bones.push_back({std::min(parent, child), std::max(parent, child)});
  }
  return bones;
}

}  // namespace

const char* joint_name(int joint) {
  if (joint < 0 || joint >= kRigJointCount) return nullptr;
  return kJointNames[joint];
}

std::optional<int> joint_from_name(std::string_view name) {
  for (int j = 0; j < kRigJointCount; ++j)
    if (name == kJointNames[j]) return j;
  for (const StandardNames& n : kStandardNames)
    if (equal_ignoring_case(name, n.vrm)) return n.joint;
  if (const std::size_t colon = name.rfind(':'); colon != std::string_view::npos)
    name.remove_prefix(colon + 1);  // "mixamorig:LeftArm"
  for (const StandardNames& n : kStandardNames)
    if (equal_ignoring_case(name, n.mixamo)) return n.joint;
  return std::nullopt;
}

const char* vrm_bone_name(int joint) {
  for (const StandardNames& n : kStandardNames)
    if (n.joint == joint) return n.vrm;
  return nullptr;
}

const char* mixamo_bone_name(int joint) {
  for (const StandardNames& n : kStandardNames)
    if (n.joint == joint) return n.mixamo;
  return nullptr;
}

std::span<const JointPair> mediapipe_connections() {
  return kMediaPipeConnections;
}

bool JointTree::in_subtree(int joint, int root) const {
  assert(joint >= 0 && joint < kRigJointCount && root >= 0 && root < kRigJointCount);
  const int k = position_in_order[joint];
  return k >= position_in_order[root] && k < subtree_end[root];
}

int JointTree::common_ancestor(int a, int b) const {
  while (depth[a] > depth[b]) a = parent[a];
  while (depth[b] > depth[a]) b = parent[b];
  while (a != b) {
    a = parent[a];
    b = parent[b];
  }
  return a;
}

const JointTree& joint_tree() {
  static const JointTree tree = build_tree();
  return tree;
}

const char* bone_set_name(BoneSet set) {
  switch (set) {
    case BoneSet::kMediaPipe:
      return "mediapipe";
    case BoneSet::kTree:
      return "tree";
    case BoneSet::kHumanoid:
      return "humanoid";
  }
  return "unknown";
}

Result<BoneSet> parse_bone_set(std::string_view name) {
  if (name == "mediapipe") return BoneSet::kMediaPipe;
  if (name == "tree") return BoneSet::kTree;
  if (name == "humanoid") return BoneSet::kHumanoid;
  return usage_error("unknown bone set \"" + std::string(name) +
                     "\" (expected \"tree\", \"humanoid\" or \"mediapipe\")");
}

int bone_index(std::span<const JointPair> bones, int a, int b) {
  const JointPair key{std::min(a, b), std::max(a, b)};
  for (std::size_t k = 0; k < bones.size(); ++k)
    if (bones[k] == key) return static_cast<int>(k);
  return -1;
}

std::span<const JointPair> bones_of(BoneSet set) {
  static const std::vector<JointPair> humanoid_bones = build_humanoid_bones();
  switch (set) {
    case BoneSet::kMediaPipe:
      return kMediaPipeConnections;
    case BoneSet::kHumanoid:
      return humanoid_bones;
    case BoneSet::kTree:
      break;
  }
  return kTreeBones;
}

bool is_bone_set(std::uint32_t value) {
  return value <= static_cast<std::uint32_t>(BoneSet::kHumanoid);
}

bool bone_set_has_spine(BoneSet set) {
  return set == BoneSet::kHumanoid;
}

int bone_carrier(const JointPair& bone) {
  return joint_tree().common_ancestor(bone.a, bone.b);
}

Skeleton Skeleton::with_mediapipe_connections() {
  Skeleton s;
  for (auto& p : s.position) p.setZero();
  s.connections.assign(kMediaPipeConnections.begin(), kMediaPipeConnections.end());
  return s;
}

Status Skeleton::validate() const {
  for (int j = 0; j < kMediaPipeJointCount; ++j) {
    if (!position[j].allFinite())
      return format_error(std::string("joint ") + std::to_string(j) + " (" + kJointNames[j] +
                          "): position is not finite");
  }
  for (int j = kFirstPlacedJoint; j < kRigJointCount; ++j) {
    const std::optional<Eigen::Vector3d>& p = placed[j - kFirstPlacedJoint];
    if (p && !p->allFinite())
      return format_error(std::string("joint ") + std::to_string(j) + " (" + kJointNames[j] +
                          "): placed position is not finite");
  }
  for (std::size_t i = 0; i < connections.size(); ++i) {
    const JointPair& c = connections[i];
    if (c.a < 0 || c.a >= kMediaPipeJointCount || c.b < 0 || c.b >= kMediaPipeJointCount)
      return format_error("connection " + std::to_string(i) + ": joint id outside 0..32");
    if (c.a == c.b) return format_error("connection " + std::to_string(i) + ": joint to itself");
  }
  if (!up.allFinite() || up.norm() == 0) return format_error("up: not a finite non-zero vector");
  return {};
}

Eigen::Vector3d default_joint_position(const Skeleton& skeleton, int joint) {
  const auto& s = skeleton.position;
  const Eigen::Vector3d pelvis = 0.5 * s[landmark::kLeftHip] + 0.5 * s[landmark::kRightHip];
  const Eigen::Vector3d shoulders =
      0.5 * s[landmark::kLeftShoulder] + 0.5 * s[landmark::kRightShoulder];
  const auto along_spine = [&](double f) { return (1.0 - f) * pelvis + f * shoulders; };
  switch (joint) {
    case kPelvis:
      return pelvis;
    case kNeck:
      return shoulders;
    case kSpine:
      return along_spine(0.2);
    case kChest:
      return along_spine(0.5);
    case kUpperChest:
      return along_spine(0.8);
    case kHeadJoint:
      return 0.75 * (0.5 * s[landmark::kLeftEar] + 0.5 * s[landmark::kRightEar]) +
             0.25 * s[landmark::kNose];
    case kLeftClavicle:
      return 0.75 * shoulders + 0.25 * s[landmark::kLeftShoulder];
    case kRightClavicle:
      return 0.75 * shoulders + 0.25 * s[landmark::kRightShoulder];
    default:
      break;
  }
  assert(joint >= 0 && joint < kMediaPipeJointCount);
  return s[static_cast<std::size_t>(joint)];
}

std::array<Eigen::Vector3d, kRigJointCount> rig_joint_positions(const Skeleton& skeleton) {
  std::array<Eigen::Vector3d, kRigJointCount> p;
  for (int j = 0; j < kMediaPipeJointCount; ++j) p[j] = skeleton.position[j];
  p[kPelvis] = default_joint_position(skeleton, kPelvis);
  for (int j = kFirstPlacedJoint; j < kRigJointCount; ++j) {
    const std::optional<Eigen::Vector3d>& placed = skeleton.placed[j - kFirstPlacedJoint];
    p[j] = placed ? *placed : default_joint_position(skeleton, j);
  }
  return p;
}

// ---- JSON ----

namespace {

using detail::field_error;
using detail::Json;

constexpr const char* kSkeletonFormat = "splatrig.skeleton/1";

// One joint entry (array element or object member) into the skeleton: 0..32, or a placed
// humanoid joint 34..40.
Status read_joint(const Json& entry, const std::string& path, std::optional<int> keyed_id,
                  Skeleton& s, std::array<bool, kRigJointCount>& seen) {
  if (!entry.is_object()) return field_error(path, "must be an object");
  constexpr int kMaxId = kRigJointCount - 1;
  int id = -1;
  if (keyed_id) {
    id = *keyed_id;
    if (const auto it = entry.find("id"); it != entry.end()) {
      Result<int> inner = detail::joint_ref(*it, detail::child_path(path, "id"), kMaxId);
      if (!inner) return inner.status();
      if (*inner != id) return field_error(detail::child_path(path, "id"), "contradicts the key");
    }
  } else {
    Result<const Json*> v = detail::member(entry, path, "id");
    if (!v) {
      // The name alone identifies the joint.
      Result<const Json*> n = detail::member(entry, path, "name");
      if (!n) return v.status();
      Result<int> by_name = detail::joint_ref(**n, detail::child_path(path, "name"), kMaxId);
      if (!by_name) return by_name.status();
      id = *by_name;
    } else {
      Result<int> r = detail::joint_ref(**v, detail::child_path(path, "id"), kMaxId);
      if (!r) return r.status();
      id = *r;
    }
  }
  if (id == kPelvis)
    return field_error(path, "the pelvis (33) is the hips' midpoint and cannot be placed");
  if (const auto it = entry.find("name"); it != entry.end()) {
    if (!it->is_string() || it->get<std::string>() != kJointNames[id])
      return field_error(
          detail::child_path(path, "name"),
          std::string("must be \"") + kJointNames[id] + "\" for joint " + std::to_string(id));
  }
  if (seen[id]) return field_error(path, "duplicate joint id " + std::to_string(id));
  seen[id] = true;
  Result<const Json*> pos = detail::member(entry, path, "position");
  if (!pos) return pos.status();
  Result<Eigen::Vector3d> p = detail::vector3(**pos, detail::child_path(path, "position"));
  if (!p) return p.status();
  if (id < kMediaPipeJointCount)
    s.position[id] = *p;
  else
    s.placed[id - kFirstPlacedJoint] = *p;
  return {};
}

Result<Skeleton> parse_document(const Json& root) {
  if (!root.is_object()) return format_error("not a skeleton (expected a JSON object)");
  if (Status st = detail::check_format(root, kSkeletonFormat, false); !st) return st;
  Skeleton s = Skeleton::with_mediapipe_connections();
  std::array<bool, kRigJointCount> seen{};
  Result<const Json*> joints = detail::member(root, "", "joints");
  if (!joints) return joints.status();
  const Json& js = **joints;
  if (js.is_array()) {
    for (std::size_t i = 0; i < js.size(); ++i)
      if (Status st = read_joint(js[i], detail::index_path("joints", i), std::nullopt, s, seen);
          !st)
        return st;
  } else if (js.is_object()) {
    for (auto it = js.begin(); it != js.end(); ++it) {
      const std::string path = "joints." + it.key();
      Result<int> id = detail::joint_ref(Json(it.key()), path, kRigJointCount - 1);
      if (!id) {  // a numeric key ("11")
        char* end = nullptr;
        const long v = std::strtol(it.key().c_str(), &end, 10);
        if (it.key().empty() || *end != '\0' || v < 0 || v >= kRigJointCount)
          return field_error(path, "key must be a joint id 0..40 or a joint name");
        id = static_cast<int>(v);
      }
      if (Status st = read_joint(it.value(), path, *id, s, seen); !st) return st;
    }
  } else {
    return field_error("joints", "must be an array or an object");
  }
  for (int j = 0; j < kMediaPipeJointCount; ++j)
    if (!seen[j])
      return field_error("joints", "missing joint " + std::to_string(j) + " (" + kJointNames[j] +
                                       "); all 33 are required");

  if (const auto it = root.find("connections"); it != root.end()) {
    if (!it->is_array()) return field_error("connections", "must be an array of [a, b] pairs");
    s.connections.clear();
    for (std::size_t i = 0; i < it->size(); ++i) {
      const std::string path = detail::index_path("connections", i);
      const Json& c = (*it)[i];
      if (!c.is_array() || c.size() != 2) return field_error(path, "must be a pair [a, b]");
      JointPair pair;
      for (std::size_t e = 0; e < 2; ++e) {
        Result<int> id =
            detail::joint_ref(c[e], detail::index_path(path, e), kMediaPipeJointCount - 1);
        if (!id) return id.status();
        (e == 0 ? pair.a : pair.b) = *id;
      }
      if (pair.a == pair.b) return field_error(path, "connects a joint to itself");
      s.connections.push_back(pair);
    }
  }
  if (const auto it = root.find("up"); it != root.end() && it->is_string()) {
    // The shared avatars' gt.json form: "+y", "-z", ...
    const std::string u = it->get<std::string>();
    if (u.size() != 2 || (u[0] != '+' && u[0] != '-') || u[1] < 'x' || u[1] > 'z')
      return field_error("up", "must be [x, y, z] or one of \"+x\" ... \"-z\"");
    s.up = Eigen::Vector3d::Zero();
    s.up[u[1] - 'x'] = u[0] == '+' ? 1.0 : -1.0;
  } else if (it != root.end()) {
    Result<Eigen::Vector3d> up = detail::vector3(*it, "up");
    if (!up) return up.status();
    if (up->norm() == 0) return field_error("up", "must not be zero");
    s.up = *up;
  }
  if (const auto it = root.find("units"); it != root.end()) {
    if (!it->is_string() || it->get<std::string>() != "m")
      return field_error("units", "unsupported, expected \"m\" (metres)");
  }
  return s;
}

}  // namespace

Result<Skeleton> parse_skeleton_json(std::string_view text, const std::string& source_name) {
  Result<Json> root = detail::parse_json_text(text, source_name);
  if (!root) return root.status();
  Result<Skeleton> s = parse_document(*root);
  if (!s) return s.status().with_file(source_name);
  return s;
}

Result<Skeleton> read_skeleton_json(const std::string& path) {
  Result<Json> root = detail::read_json_file(path);
  if (!root) return root.status();
  Result<Skeleton> s = parse_document(*root);
  if (!s) return s.status().with_file(path);
  return s;
}

std::string skeleton_to_json(const Skeleton& skeleton) {
  nlohmann::ordered_json j;
  j["format"] = kSkeletonFormat;
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  const auto entry = [](int id, const Eigen::Vector3d& p) {
    nlohmann::ordered_json e;
    e["id"] = id;
    e["name"] = kJointNames[id];
    if (const char* vrm = vrm_bone_name(id)) e["vrm"] = vrm;
    if (const char* mixamo = mixamo_bone_name(id)) e["mixamo"] = std::string("mixamorig:") + mixamo;
    e["position"] = {p.x(), p.y(), p.z()};
    return e;
  };
  for (int id = 0; id < kMediaPipeJointCount; ++id)
    joints.push_back(entry(id, skeleton.position[id]));
  for (int id = kFirstPlacedJoint; id < kRigJointCount; ++id) {
    const std::optional<Eigen::Vector3d>& p = skeleton.placed[id - kFirstPlacedJoint];
    if (!p) continue;
    nlohmann::ordered_json e = entry(id, *p);
    e["placed"] = true;
    joints.push_back(e);
  }
  j["joints"] = joints;
  nlohmann::ordered_json connections = nlohmann::ordered_json::array();
  for (const JointPair& c : skeleton.connections) connections.push_back({c.a, c.b});
  j["connections"] = connections;
  j["up"] = {skeleton.up.x(), skeleton.up.y(), skeleton.up.z()};
  j["units"] = "m";
  return j.dump(2) + "\n";
}

Status write_skeleton_json(const Skeleton& skeleton, const std::string& path) {
  if (Status s = skeleton.validate(); !s) return usage_error(s.message());
  return io::write_text_file_atomic(path, skeleton_to_json(skeleton), "skeleton JSON");
}

}  // namespace splatrig::rig
