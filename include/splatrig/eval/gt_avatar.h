// splatrig/eval/gt_avatar.h — the shared ground-truth avatars (../shared/data/avatars/*/, see
// its README): a Gaussian avatar sampled from a skinned mesh, its true joints, true skin weights
// and posed versions made by the mesh's own linear blend skinning.
//
// A folder holds avatar.ply, gt.json (MediaPipe joints by id; "bones": every model joint with
// its parent and rest position), weights.bin (uint16 joint[N][4] then float32 weight[N][4],
// indexing gt.json "bones") and posed_<k>.json (per model joint the rest -> posed skinning
// matrix S_j, and for each MediaPipe landmark the model joint that carries it). All in the
// canonical rig frame (+y up, facing +z, +x the person's left), metres.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/skeleton.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::eval {

// One joint of the source model's skeleton (gt.json "bones", in weights.bin index order).
struct ModelJoint {
  std::string name;
  int parent = -1;  // index, -1 for a root
  Eigen::Vector3d rest_position = Eigen::Vector3d::Zero();
};

// One posed version: the model's rest -> posed map per model joint.
struct GtPose {
  int k = 0;  // posed_<k>.json
  std::string name, description;
  std::vector<Eigen::Matrix4d> skinning;  // [model joints], rigid
  // Model joints whose own rotation (world delta) is more than 0.5 degrees: the bent joints.
  std::vector<int> bent;
};

struct GtAvatar {
  std::string folder;
  GaussianCloud cloud;  // avatar.ply
  // Our skeleton from gt.json's joints. Joints the file lacks (CesiumMan: the face 0-10 and the
  // fingers 17-22) are placed schematically: fingers 8 cm past the wrist along the forearm, the
  // nose 12 cm above the highest "neck"/"head" model joint (or the shoulders' middle) with eyes,
  // ears and mouth a few cm around it; heels and foot index (if missing) near the ankle.
  rig::Skeleton skeleton;
  std::vector<ModelJoint> model_joints;
  // The true weights (weights.bin) in our skinning's form: "bones" are model joint indices
  // (bone_count = model joints), slots sorted by falling weight, unused slots weight 0 on slot 0's
  // joint; bone_set is unused.
  rig::SkinWeights weights;
  // For each of our 41 rig joints, the model joint whose motion it takes (its carrier in the
  // model): the joint carrying the MediaPipe landmark (posed_<k>.json "carried_by"); the pelvis
  // 33 and the upper chest 37 the lowest common ancestor of the hips' and the shoulders'
  // carriers; chest 36 and spine 35 the two model joints below the upper chest on the way to the
  // pelvis; the clavicles the upper chest's child on the way to an upper arm, the head 38 the
  // face's carrier, the neck 34 the upper chest's child on the way to it (each where the model has
  // such a joint); a joint the model lacks takes its parent's. The skeleton's humanoid joints
  // with a model joint of their own are placed at its rest position (Skeleton::placed).
  std::array<int, rig::kRigJointCount> model_joint_of{};
  // For each model joint, the rig joint whose motion a Gaussian weighted to it should follow:
  // the first rig joint (pelvis, spine chain, clavicles, neck, head, arms, legs, nose) that maps
  // to it or to its nearest mapped ancestor; the pelvis when none does (a root above the hips).
  std::vector<int> rig_joint_of_model;
  std::vector<GtPose> poses;  // posed_<k>.json, k ascending
};

// Reads a ground-truth folder. Errors name the file and the problem: kUnreadable (missing
// file), kBadFormat (invalid JSON, missing fields, sizes that disagree with avatar.ply, joint
// indices out of range, non-finite numbers, no posed_<k>.json).
Result<GtAvatar> read_gt_avatar(const std::string& folder);

// The GT posed cloud, as the README defines it (repose.py): with A = sum_i w_i S_i,
// position A x; rotation polar(A) R_rest; scales the covariance A Sigma A^T read along the new
// axes; SH bands 1..3 and normals rotated by polar(A); opacity and DC unchanged. That is exactly
// rig::apply_skinning's kLinear mode, which this runs with the GT weights over the model joints.
Result<GaussianCloud> pose_gt_cloud(const GtAvatar& avatar, const GtPose& pose,
                                    int thread_count = 0);

}  // namespace splatrig::eval
