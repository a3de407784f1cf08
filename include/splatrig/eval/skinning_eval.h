// splatrig/eval/skinning_eval.h — how well our binding, weights and skinning reproduce the
// ground-truth posed avatars (eval/gt_avatar.h), posed with the GT's own joint rotations.
//
// For one GT avatar: our rig is built from the GT skeleton (a bone set, the default unless told,
// default binding and smooth weights, as `splatrig bind` makes them). For each GT pose, every one
// of our 41 joints takes the world rotation of the model joint it maps to
// (GtAvatar::model_joint_of), local rotation L_j = Q_parent^-1 Q_j, the pelvis also its
// translation, and forward kinematics poses our skeleton; the avatar is posed hard (one bone per
// Gaussian), LBS and DQS (rig/skinning.h). Compared with the GT posed cloud (pose_gt_cloud):
//   position error   |ours - GT| per Gaussian: mean over all, and mean over the Gaussians within
//                    near_joint_m (rest pose) of a bent model joint ("near joints");
//   gap fraction     both clouds rendered from the same front and side cameras: of the pixels
//                    the GT covers (alpha >= 0.5), the fraction ours leaves uncovered;
//   weight distance  per Gaussian, half the L1 distance between our weights and the GT weights,
//                    both summed per rig joint whose motion they follow (bone_carrier for ours,
//                    rig_joint_of_model for the GT): 0 = the same skin, 1 = disjoint; the mean.
//   contact          Gaussians within contact_m (rest pose) of a Gaussian of a rival body region
//                    (rig/body_regions.h; regions from the GT weights), not counting limb-torso
//                    pairs within contact_junction_m of the joint where that limb meets the
//                    torso: their mean position error, and the share of the open pixels that the
//                    GT covers with them (a GT render painted by contact);
//   true weights     the GT weights moved onto our rig (gt_weights_on_rig) and posed by LBS with
//                    our skeleton: what the rig's joints allow with perfect weights, so the part
//                    of the error that no weight computation can remove.
// The tree and mediapipe sets have a one-bone torso carried by the pelvis: a GT rotation inside
// the spine (the torso twist pose) moves our shoulders, neck and head with the spine chain, but
// not the torso's own Gaussians. The humanoid set's spine bones follow it.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/eval/gt_avatar.h"
#include "splatrig/io/image.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::eval {

struct SkinningEvalOptions {
  rig::BoneSet bone_set = rig::kDefaultBoneSet;
  rig::SmoothWeightOptions weights;  // thread_count is taken from here too
  // Contact-aware binding (rig/contact_binding.h, the default of `bind` and `rig`), or plain
  // nearest-bone binding (false).
  bool contact_aware = true;
  rig::ContactBindOptions binding;
  double near_joint_m = 0.10;  // > 0
  double contact_m = 0.03;     // > 0
  // Gaussians from this index on are a prop held in a hand (relaxed.py --prop appends its ball
  // after the avatar's Gaussians): their mean error is reported apart. SIZE_MAX: no prop.
  std::size_t prop_first = static_cast<std::size_t>(-1);
  double contact_junction_m = 0.15;  // >= 0
  int render_size = 512;             // gap renders, pixels per side, 16..4096
  float covered_alpha = 0.5f;        // a pixel is covered at alpha >= this, (0, 1)
  bool pictures = false;             // also fill PoseEvaluation::picture
  // Says why the options are unusable (kUsage).
  Status validate() const;
};

// Modes in this order: hard, lbs, dqs.
inline constexpr int kModeCount = 3;
const char* mode_name(int mode);  // "hard", "lbs", "dqs"

struct ModeFigures {
  double mean_m = 0;       // mean position error, all Gaussians
  double near_mean_m = 0;  // the same near bent joints (0 when there are none)
  double max_m = 0;
  double gap_fraction = 0;       // 0..1
  double contact_mean_m = 0;     // mean position error of the contact Gaussians (0: none)
  double contact_gap_share = 0;  // share of the open pixels on contact Gaussians, 0..1
  double prop_mean_m = 0;        // mean position error of the prop's Gaussians (0: none)
};

struct PoseEvaluation {
  int k = 0;
  std::string name;
  std::size_t near_count = 0;  // Gaussians near a bent joint
  std::size_t covered_px = 0;  // GT-covered pixels, front + side
  std::array<ModeFigures, kModeCount> mode;
  ModeFigures true_weights;  // LBS with the GT weights on our rig (see above)
  // With options.pictures: GT | hard | LBS | DQS front renders side by side on grey, pixels the
  // GT covers and the pose leaves uncovered in red.
  io::Image picture;
};

struct SkinningEvaluation {
  std::string avatar;  // the folder
  std::size_t gaussians = 0, unbound = 0;
  std::size_t changed = 0;  // Gaussians that contact-aware binding gave another body part
  std::size_t contact = 0;  // contact Gaussians (see above)
  double weight_distance_hard = 0, weight_distance_smooth = 0;
  std::vector<PoseEvaluation> poses;
};

// Our pose for a GT pose (see the header comment), rest = rig_joint_positions(avatar.skeleton).
rig::Pose pose_from_gt(const GtAvatar& avatar, const GtPose& pose);

// [N] 1 for the contact Gaussians of the avatar (see above).
std::vector<std::uint8_t> contact_gaussians(const GtAvatar& avatar, double contact_m,
                                            double junction_m);

// Half the L1 distance between per-rig-joint weight sums, mean over the Gaussians (see above).
double weight_distance(const GtAvatar& avatar, const rig::SkinWeights& ours);

// The GT weights on our bones: each model joint's weight goes to the rig joint that follows it
// (rig_joint_of_model), summed there, onto the first bone of the set that joint carries
// (bone_carrier; a joint that carries none, a leaf, hands its weight to its nearest ancestor that
// does); the 4 largest, renormalised. Valid rig::SkinWeights over that bone set.
rig::SkinWeights gt_weights_on_rig(const GtAvatar& avatar, rig::BoneSet set = rig::kDefaultBoneSet);

// The whole evaluation of one avatar. usage_error on bad options; errors of the rig steps.
Result<SkinningEvaluation> evaluate_skinning(const GtAvatar& avatar,
                                             const SkinningEvalOptions& options = {});

// {"format": "splatrig.skinning_eval/1", "avatars": [{"avatar", "gaussians", "unbound",
//   "weight_distance": {"hard", "smooth"}, "poses": [{"k", "name", "near_gaussians",
//   "covered_px", "hard": {"mean_cm", "near_mean_cm", "max_cm", "gap_percent",
//   "contact_mean_cm", "contact_gap_share", "prop_mean_cm" (with a prop)}, "lbs", "dqs",
//   "true_weights_lbs"}]}],
//  "summary": {"hard"|"lbs"|"dqs"|"true_weights_lbs":
//                  {"mean_cm", "near_mean_cm", "gap_percent_max"},
//              "near_ratio_hard_over_lbs", "near_ratio_hard_over_dqs"}}
std::string skinning_evaluation_to_json(const std::vector<SkinningEvaluation>& evals);

}  // namespace splatrig::eval
