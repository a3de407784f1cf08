// The shared ground-truth avatars: reading a folder, and its GT posed clouds.
#include "splatrig/eval/gt_avatar.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include "splatrig/eval/rig_eval.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/core/landmark_ids.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/json_fields.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/rig/skinning.h"

namespace splatrig::eval {

namespace {

using io::json_fields::field_error;
using io::json_fields::Json;
namespace fields = io::json_fields;
namespace fs = std::filesystem;

Status in_file(Status s, const std::string& path) {
  return s ? s : s.with_file(path);
}

// gt.json "bones": name, parent (by name, resolved after), rest_position.
Result<std::vector<ModelJoint>> read_model_joints(const Json& gt) {
  Result<const Json*> bones = fields::member(gt, "", "bones");
  if (!bones) return bones.status();
  if (!(*bones)->is_array() || (*bones)->empty())
    return field_error("bones", "must be a non-empty array");
  std::vector<ModelJoint> out;
  std::vector<std::string> parent_name;
  std::map<std::string, int> index_of;
  for (std::size_t i = 0; i < (*bones)->size(); ++i) {
    const Json& b = (**bones)[i];
    const std::string path = fields::index_path("bones", i);
    Result<const Json*> name = fields::member(b, path, "name");
    if (!name) return name.status();
    if (!(*name)->is_string())
      return field_error(fields::child_path(path, "name"), "must be a string");
    Result<const Json*> rest = fields::member(b, path, "rest_position");
    if (!rest) return rest.status();
    Result<Eigen::Vector3d> p = fields::vector3(**rest, fields::child_path(path, "rest_position"));
    if (!p) return p.status();
    ModelJoint j;
    j.name = (*name)->get<std::string>();
    j.rest_position = *p;
    if (!index_of.emplace(j.name, static_cast<int>(i)).second)
      return field_error(fields::child_path(path, "name"),
                         "duplicate joint name \"" + j.name + "\"");
    const auto pn = b.find("parent_name");
    parent_name.push_back(pn != b.end() && pn->is_string() ? pn->get<std::string>()
                                                           : std::string());
    out.push_back(std::move(j));
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (parent_name[i].empty()) continue;
    const auto it = index_of.find(parent_name[i]);
    if (it == index_of.end())
      return field_error(fields::index_path("bones", i) + ".parent_name",
                         "unknown joint \"" + parent_name[i] + "\"");
    out[i].parent = it->second;
  }
  // A parent chain must end at a root (no cycles).
  for (std::size_t i = 0; i < out.size(); ++i) {
    int j = static_cast<int>(i);
    for (std::size_t steps = 0; j >= 0; ++steps) {
      if (steps > out.size()) return field_error(fields::index_path("bones", i), "parent cycle");
      j = out[static_cast<std::size_t>(j)].parent;
    }
  }
  return out;
}

// A model joint named like a head or neck ("Head", "Skeleton_neck_joint_2"), any case.
bool names_head(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name.find("neck") != std::string::npos || name.find("head") != std::string::npos;
}

// Our 33 joints from gt.json's "joints" (any subset), the missing ones placed as documented.
Result<rig::Skeleton> read_skeleton(const std::string& gt_path,
                                    const std::vector<ModelJoint>& model) {
  Result<eval::GroundTruthJoints> gt = eval::read_ground_truth_joints(gt_path);
  if (!gt) return gt.status();
  rig::Skeleton s = rig::Skeleton::with_mediapipe_connections();
  for (int j : {landmark::kLeftShoulder, landmark::kRightShoulder, landmark::kLeftElbow,
                landmark::kRightElbow, landmark::kLeftWrist, landmark::kRightWrist,
                landmark::kLeftHip, landmark::kRightHip, landmark::kLeftKnee, landmark::kRightKnee,
                landmark::kLeftAnkle, landmark::kRightAnkle})
    if (!gt->position[j])
      return format_error(
          gt_path + ": joint " + std::to_string(j) + " (" + rig::joint_name(j) +
          ") is missing; shoulders, elbows, wrists, hips, knees and ankles are needed");
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j)
    if (gt->position[j]) s.position[j] = *gt->position[j];
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d e = s.position[landmark::kLeftElbow + side],
                          w = s.position[landmark::kLeftWrist + side];
    for (int f : {landmark::kLeftPinky, landmark::kLeftIndex, landmark::kLeftThumb})
      if (!gt->position[f + side]) s.position[f + side] = w + 0.08 * (w - e).normalized();
    const Eigen::Vector3d k = s.position[landmark::kLeftKnee + side],
                          a = s.position[landmark::kLeftAnkle + side];
    const int heel = landmark::kLeftHeel + side, toe = landmark::kLeftFootIndex + side;
    if (!gt->position[heel]) s.position[heel] = a + Eigen::Vector3d(0, -0.03, -0.05);
    if (!gt->position[toe])
      s.position[toe] = a + 0.03 * (a - k).normalized() + Eigen::Vector3d(0, 0, 0.15);
  }
  if (!gt->position[landmark::kNose]) {
    Eigen::Vector3d top =
        0.5 * (s.position[landmark::kLeftShoulder] + s.position[landmark::kRightShoulder]);
    for (const ModelJoint& m : model)
      if (names_head(m.name) && m.rest_position.y() > top.y()) top = m.rest_position;
    // A schematic face around a nose 12 cm above that: eyes 3 cm up and 3 cm to each side
    // (inner 1.5, outer 4.5), ears 7 cm to the sides and 2 cm back, the mouth 3 cm down.
    const Eigen::Vector3d nose = top + Eigen::Vector3d(0, 0.12, 0);
    const std::array<Eigen::Vector3d, 11> offset = {Eigen::Vector3d(0, 0, 0),
                                                    Eigen::Vector3d(0.015, 0.03, 0),
                                                    Eigen::Vector3d(0.03, 0.03, 0),
                                                    Eigen::Vector3d(0.045, 0.03, 0),
                                                    Eigen::Vector3d(-0.015, 0.03, 0),
                                                    Eigen::Vector3d(-0.03, 0.03, 0),
                                                    Eigen::Vector3d(-0.045, 0.03, 0),
                                                    Eigen::Vector3d(0.07, 0.01, -0.02),
                                                    Eigen::Vector3d(-0.07, 0.01, -0.02),
                                                    Eigen::Vector3d(0.02, -0.03, 0),
                                                    Eigen::Vector3d(-0.02, -0.03, 0)};
    for (int f = landmark::kNose; f <= landmark::kMouthRight; ++f)
      if (!gt->position[f]) s.position[f] = nose + offset[static_cast<std::size_t>(f)];
  }
  return s;
}

// weights.bin: uint16 joint[N][4], then float32 weight[N][4] at byte 8 N.
Status read_weights(const std::string& path, std::size_t n, std::size_t joint_count, GtAvatar& a) {
  Result<io::FileBytes> file = io::FileBytes::open(path);
  if (!file) return file.status();
  const auto bytes = file->bytes();
  if (bytes.size() != 24 * n)
    return format_error(path + ": " + std::to_string(bytes.size()) + " bytes, expected 24 x " +
                        std::to_string(n) + " Gaussians = " + std::to_string(24 * n));
  const std::byte* p = bytes.data();
  rig::SkinWeights& out = a.weights;
  out.bone_count = static_cast<std::uint32_t>(joint_count);
  out.bone.resize(n);
  out.weight.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<std::uint16_t, 4> joint{};
    std::array<float, 4> weight{};
    double sum = 0;
    for (int s = 0; s < 4; ++s) {
      const std::uint16_t j = load_u16_le(p + 8 * i + 2 * s);
      const float w = load_f32_le(p + 8 * n + 16 * i + 4 * s);
      if (!std::isfinite(w) || w < 0 || w > 1.0001f)
        return format_error(path + ": Gaussian " + std::to_string(i) + " slot " +
                            std::to_string(s) + ": weight " + std::to_string(w) +
                            " outside [0, 1]");
      if (w > 0 && j >= joint_count)
        return format_error(path + ": Gaussian " + std::to_string(i) + " slot " +
                            std::to_string(s) + ": joint " + std::to_string(j) +
                            " out of range 0.." + std::to_string(joint_count - 1));
      joint[static_cast<std::size_t>(s)] = j;
      weight[static_cast<std::size_t>(s)] = w;
      sum += w;
    }
    // Sorted by falling weight (skinning reads slot 1 == 0 as one bone); unused slots repeat
    // slot 0's joint.
    std::array<std::size_t, 4> order{0, 1, 2, 3};
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return weight[x] > weight[y]; });
    for (std::size_t s = 0; s < 4; ++s) {
      out.weight[i][s] = weight[order[s]];
      out.bone[i][s] = weight[order[s]] > 0 ? joint[order[s]] : out.bone[i][0];
    }
    if (std::abs(sum - 1.0) > 1e-3)
      return format_error(path + ": Gaussian " + std::to_string(i) + ": weights sum to " +
                          std::to_string(sum) + ", not 1");
  }
  return Status::ok();
}

// posed_<k>.json: skinning_matrices_4x4 [model joints], joint_rotations (bent joints),
// joints.<id>.carried_by (model joint names, returned in carried_by when asked).
Result<GtPose> read_pose(const std::string& path, int k, const std::vector<ModelJoint>& model,
                         std::array<std::string, rig::kMediaPipeJointCount>* carried_by) {
  Result<Json> j = fields::read_json_file(path);
  if (!j) return j.status();
  GtPose pose;
  pose.k = k;
  if (const auto it = j->find("pose"); it != j->end() && it->is_string())
    pose.name = it->get<std::string>();
  if (const auto it = j->find("description"); it != j->end() && it->is_string())
    pose.description = it->get<std::string>();
  Result<const Json*> mats = fields::member(*j, "", "skinning_matrices_4x4");
  if (!mats) return in_file(mats.status(), path);
  if (!(*mats)->is_array() || (*mats)->size() != model.size())
    return in_file(
        field_error("skinning_matrices_4x4", "must hold one 4x4 matrix per model joint (" +
                                                 std::to_string(model.size()) + ")"),
        path);
  for (std::size_t m = 0; m < model.size(); ++m) {
    const Json& rows = (**mats)[m];
    const std::string mp = fields::index_path("skinning_matrices_4x4", m);
    if (!rows.is_array() || rows.size() != 4)
      return in_file(field_error(mp, "must be 4 rows"), path);
    Eigen::Matrix4d s;
    for (int r = 0; r < 4; ++r) {
      const Json& row = rows[static_cast<std::size_t>(r)];
      if (!row.is_array() || row.size() != 4)
        return in_file(
            field_error(fields::index_path(mp, static_cast<std::size_t>(r)), "must be 4 numbers"),
            path);
      for (int c = 0; c < 4; ++c) {
        Result<double> v = fields::finite_number(
            row[static_cast<std::size_t>(c)],
            fields::index_path(fields::index_path(mp, static_cast<std::size_t>(r)),
                               static_cast<std::size_t>(c)));
        if (!v) return in_file(v.status(), path);
        s(r, c) = *v;
      }
    }
    const Eigen::Matrix3d rot = s.topLeftCorner<3, 3>();
    if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 ||
        rot.determinant() < 0)
      return in_file(field_error(mp, "is not a rigid transform"), path);
    pose.skinning.push_back(s);
  }
  if (const auto it = j->find("joint_rotations"); it != j->end() && it->is_array()) {
    for (const Json& r : *it) {
      const auto idx = r.find("index");
      const auto deg = r.find("world_delta_deg");
      if (idx == r.end() || deg == r.end() || !idx->is_number_integer() || !deg->is_number())
        continue;
      const int m = idx->get<int>();
      if (m >= 0 && static_cast<std::size_t>(m) < model.size() &&
          std::abs(deg->get<double>()) > 0.5)
        pose.bent.push_back(m);
    }
  }
  if (carried_by) {
    Result<const Json*> joints = fields::member(*j, "", "joints");
    if (!joints) return in_file(joints.status(), path);
    if (!(*joints)->is_object()) return in_file(field_error("joints", "must be an object"), path);
    for (auto it = (*joints)->begin(); it != (*joints)->end(); ++it) {
      const std::string& key = it.key();
      if (key.empty() || key.size() > 2 || key.find_first_not_of("0123456789") != std::string::npos)
        continue;
      const int id = std::stoi(key);
      if (id >= rig::kMediaPipeJointCount) continue;
      const auto cb = it.value().find("carried_by");
      if (cb != it.value().end() && cb->is_string())
        (*carried_by)[static_cast<std::size_t>(id)] = cb->get<std::string>();
    }
  }
  return pose;
}

int lowest_common_ancestor(const std::vector<ModelJoint>& model, int a, int b) {
  std::vector<int> chain;
  for (int j = a; j >= 0; j = model[static_cast<std::size_t>(j)].parent) chain.push_back(j);
  for (int j = b; j >= 0; j = model[static_cast<std::size_t>(j)].parent)
    if (std::find(chain.begin(), chain.end(), j) != chain.end()) return j;
  return -1;
}

// model_joint_of and rig_joint_of_model (see the header).
Status map_joints(const std::array<std::string, rig::kMediaPipeJointCount>& carried_by, GtAvatar& a,
                  const std::string& pose_path) {
  std::map<std::string, int> index_of;
  for (std::size_t m = 0; m < a.model_joints.size(); ++m)
    index_of[a.model_joints[m].name] = static_cast<int>(m);
  a.model_joint_of.fill(-1);
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) {
    const std::string& name = carried_by[static_cast<std::size_t>(j)];
    if (name.empty()) continue;
    const auto it = index_of.find(name);
    if (it == index_of.end())
      return format_error(pose_path + ": joints." + std::to_string(j) +
                          ".carried_by names unknown joint \"" + name + "\"");
    a.model_joint_of[static_cast<std::size_t>(j)] = it->second;
  }
  for (int j :
       {landmark::kLeftShoulder, landmark::kRightShoulder, landmark::kLeftHip, landmark::kRightHip})
    if (a.model_joint_of[static_cast<std::size_t>(j)] < 0)
      return format_error(pose_path + ": no carried_by for joint " + std::to_string(j) + " (" +
                          rig::joint_name(j) + ")");
  a.model_joint_of[rig::kPelvis] = lowest_common_ancestor(
      a.model_joints, a.model_joint_of[landmark::kLeftHip], a.model_joint_of[landmark::kRightHip]);
  const int branch =
      lowest_common_ancestor(a.model_joints, a.model_joint_of[landmark::kLeftShoulder],
                             a.model_joint_of[landmark::kRightShoulder]);
  a.model_joint_of[rig::kUpperChest] = branch;
  if (a.model_joint_of[rig::kPelvis] < 0 || branch < 0)
    return format_error(a.folder + "/gt.json: the hips' or shoulders' joints share no ancestor");
  // The model joints from `from` (exclusive) down to `to` (inclusive), top first; empty when `to`
  // is not below `from`.
  const auto path_down = [&](int from, int to) {
    std::vector<int> path;
    for (int q = to; q >= 0 && q != from; q = a.model_joints[static_cast<std::size_t>(q)].parent)
      path.insert(path.begin(), q);
    if (!path.empty() && a.model_joints[static_cast<std::size_t>(path.front())].parent != from)
      path.clear();
    return path;
  };
  // The spine chain: the model joints between the pelvis's and the shoulders' branch, taken from
  // the top (the upper chest is the branch; chest and spine the two below it; lower ones, such as
  // a hips joint under a root that carries the legs, follow the pelvis).
  {
    const std::vector<int> spine = path_down(a.model_joint_of[rig::kPelvis], branch);
    const int n = static_cast<int>(spine.size());
    if (n >= 2) a.model_joint_of[rig::kChest] = spine[static_cast<std::size_t>(n - 2)];
    if (n >= 3) a.model_joint_of[rig::kSpine] = spine[static_cast<std::size_t>(n - 3)];
  }
  // The clavicles: the branch's child on the way to the upper arm, when it is not the arm itself.
  for (int side = 0; side < 2; ++side) {
    const std::vector<int> arm =
        path_down(branch, a.model_joint_of[landmark::kLeftShoulder + side]);
    if (arm.size() >= 2)
      a.model_joint_of[static_cast<std::size_t>(rig::kLeftClavicle + side)] = arm.front();
  }
  // No face landmarks (CesiumMan): the head follows the highest "head" or "neck" model joint
  // below the shoulders' carrier, where the face points were placed (read_skeleton).
  if (a.model_joint_of[0] < 0) {
    double best_y = -1e300;
    for (std::size_t m = 0; m < a.model_joints.size(); ++m) {
      if (!names_head(a.model_joints[m].name)) continue;
      bool below_neck = false;
      for (int q = static_cast<int>(m); q >= 0;
           q = a.model_joints[static_cast<std::size_t>(q)].parent)
        below_neck |= q == branch;
      if (below_neck && a.model_joints[m].rest_position.y() > best_y) {
        best_y = a.model_joints[m].rest_position.y();
        a.model_joint_of[0] = static_cast<int>(m);
      }
    }
  }
  // Neck and head: the model joints from the branch down to the face's carrier, the neck first
  // (when there are two or more), the head second (when there are three, the last being the
  // nose's own joint) or else the carrier itself.
  if (a.model_joint_of[0] >= 0) {
    const std::vector<int> up = path_down(branch, a.model_joint_of[0]);
    if (up.size() >= 2) a.model_joint_of[rig::kNeck] = up[0];
    a.model_joint_of[rig::kHeadJoint] = up.size() >= 3 ? up[1] : a.model_joint_of[0];
  }
  // Missing landmarks follow their parent in our tree (parents come before children in id order
  // only partly, so walk up explicitly).
  const rig::JointTree& tree = rig::joint_tree();
  for (int j = 0; j < rig::kRigJointCount; ++j) {
    int p = j;
    while (a.model_joint_of[static_cast<std::size_t>(p)] < 0)
      p = tree.parent[static_cast<std::size_t>(p)];
    a.model_joint_of[static_cast<std::size_t>(j)] = a.model_joint_of[static_cast<std::size_t>(p)];
  }
  // The humanoid joints that have a model joint of their own sit where it does.
  for (int j = rig::kFirstPlacedJoint; j < rig::kRigJointCount; ++j) {
    const int m = a.model_joint_of[static_cast<std::size_t>(j)];
    const int p =
        a.model_joint_of[static_cast<std::size_t>(tree.parent[static_cast<std::size_t>(j)])];
    if (m != p)
      a.skeleton.placed[static_cast<std::size_t>(j - rig::kFirstPlacedJoint)] =
          a.model_joints[static_cast<std::size_t>(m)].rest_position;
  }
  // Model joint -> rig joint: the first rig joint of this list mapped to it or to an ancestor.
  static constexpr int kOrder[] = {rig::kPelvis,
                                   rig::kSpine,
                                   rig::kChest,
                                   rig::kUpperChest,
                                   rig::kLeftClavicle,
                                   rig::kRightClavicle,
                                   rig::kNeck,
                                   rig::kHeadJoint,
                                   landmark::kLeftShoulder,
                                   landmark::kRightShoulder,
                                   landmark::kLeftElbow,
                                   landmark::kRightElbow,
                                   landmark::kLeftWrist,
                                   landmark::kRightWrist,
                                   landmark::kLeftHip,
                                   landmark::kRightHip,
                                   landmark::kLeftKnee,
                                   landmark::kRightKnee,
                                   landmark::kLeftAnkle,
                                   landmark::kRightAnkle,
                                   landmark::kNose};
  a.rig_joint_of_model.assign(a.model_joints.size(), rig::kPelvis);
  for (std::size_t m = 0; m < a.model_joints.size(); ++m) {
    for (int q = static_cast<int>(m); q >= 0;
         q = a.model_joints[static_cast<std::size_t>(q)].parent) {
      const int* hit = std::find_if(std::begin(kOrder), std::end(kOrder), [&](int j) {
        return a.model_joint_of[static_cast<std::size_t>(j)] == q;
      });
      if (hit != std::end(kOrder)) {
        a.rig_joint_of_model[m] = *hit;
        break;
      }
    }
  }
  return Status::ok();
}

}  // namespace

Result<GtAvatar> read_gt_avatar(const std::string& folder) {
  GtAvatar a;
  a.folder = folder;
  const std::string gt_path = (fs::path(folder) / "gt.json").string();
  Result<Json> gt = fields::read_json_file(gt_path);
  if (!gt) return gt.status();
  Result<std::vector<ModelJoint>> model = read_model_joints(*gt);
  if (!model) return in_file(model.status(), gt_path);
  a.model_joints = std::move(*model);
  Result<rig::Skeleton> skeleton = read_skeleton(gt_path, a.model_joints);
  if (!skeleton) return skeleton.status();
  a.skeleton = std::move(*skeleton);
  Result<io::LoadedSplats> splats = io::read_splat_file((fs::path(folder) / "avatar.ply").string());
  if (!splats) return splats.status();
  a.cloud = std::move(splats->cloud);
  if (Status s = read_weights((fs::path(folder) / "weights.bin").string(), a.cloud.size(),
                              a.model_joints.size(), a);
      !s)
    return s;
  std::vector<int> ks;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 11 && n.rfind("posed_", 0) == 0 && n.substr(n.size() - 5) == ".json") {
      const std::string mid = n.substr(6, n.size() - 11);
      if (!mid.empty() && mid.size() < 4 &&
          mid.find_first_not_of("0123456789") == std::string::npos)
        ks.push_back(std::stoi(mid));
    }
  }
  std::sort(ks.begin(), ks.end());
  if (ks.empty()) return format_error(folder + ": no posed_<k>.json (nothing to compare against)");
  std::array<std::string, rig::kMediaPipeJointCount> carried_by;
  for (int k : ks) {
    const std::string path = (fs::path(folder) / ("posed_" + std::to_string(k) + ".json")).string();
    Result<GtPose> pose =
        read_pose(path, k, a.model_joints, a.poses.empty() ? &carried_by : nullptr);
    if (!pose) return pose.status();
    if (a.poses.empty())
      if (Status s = map_joints(carried_by, a, path); !s) return s;
    a.poses.push_back(std::move(*pose));
  }
  return a;
}

Result<GaussianCloud> pose_gt_cloud(const GtAvatar& avatar, const GtPose& pose, int thread_count) {
  std::vector<rig::RigidTransform> xf(pose.skinning.size());
  for (std::size_t m = 0; m < xf.size(); ++m) {
    const Eigen::Matrix4d& s = pose.skinning[m];
    xf[m].rotation = s.topLeftCorner<3, 3>();
    xf[m].quat = Eigen::Quaterniond(xf[m].rotation).normalized();
    xf[m].translation = s.topRightCorner<3, 1>();
    xf[m].identity = s == Eigen::Matrix4d::Identity();
  }
  GaussianCloud out = avatar.cloud;
  if (Status s = rig::apply_skinning(out, avatar.weights, xf, rig::Skinning::kLinear, thread_count);
      !s)
    return s;
  return out;
}

}  // namespace splatrig::eval
