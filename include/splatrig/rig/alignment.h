// splatrig/rig/alignment.h — aligning an avatar to a skeleton (paper §III-C).
//
// Four landmarks are found on the avatar heuristically — the left and right hands (the extremes
// along the lateral axis x, left = +x) and the left and right feet (the lowest Gaussians on each
// side of the median x) — paired with the skeleton joints 19 / 20 (index knuckles) and 31 / 32
// (foot index), and the similarity avatar -> skeleton (scale, rotation, translation) is solved in
// the least-squares sense (Umeyama, Eigen::umeyama). The CLI then applies it to the avatar with
// core/transform.h apply_similarity.
//
// Robust to floaters: each landmark is the per-axis median of a cluster of the most extreme
// opaque Gaussians (a fraction of the cloud), not the single farthest one, so a few stray
// Gaussians cannot move it.
//
// Four points for a 7-dof similarity: the solve is determined when the landmarks span at least a
// plane (hands and feet of a standing person do). Coincident or collinear landmarks (on either
// side), a cloud too small to find them, and a left/right inversion are reported as errors.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/core/transform.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig {

inline constexpr int kLandmarkCount = 4;
// Skeleton joints paired with the landmarks, in landmark order: left hand, right hand, left foot,
// right foot (for the feet see FootTarget).
inline constexpr std::array<int, kLandmarkCount> kLandmarkJoints = {
    landmark::kLeftIndex, landmark::kRightIndex, landmark::kLeftFootIndex,
    landmark::kRightFootIndex};
const char* landmark_name(int landmark);  // "left_hand", "right_hand", "left_foot", "right_foot"

// What the foot landmarks (the median of each side's lowest Gaussians, i.e. the middle of the
// sole) are paired with on the skeleton.
enum class FootTarget {
  kHeelToeMidpoint,  // midpoint of heel 29/30 and foot index 31/32: where a sole's middle is
                     // (the default; pairing the sole with the toe tip tilts the fit about x)
  kFootIndex,        // the paper's pairing, joints 31/32
};

struct LandmarkOptions {
  // Cluster sizes as fractions of the candidate Gaussians (at least min_cluster). The hand cluster
  // is about a whole hand, so its median sits near the knuckles (joints 19/20) rather than at the
  // fingertips; the foot cluster is the bottom of the sole.
  double hand_cluster_fraction = 0.015;
  double foot_cluster_fraction = 0.002;
  int min_cluster = 16;
  // Gaussians below this opacity (after the sigmoid) are not candidates, unless fewer than
  // min_cluster * 4 remain, in which case every Gaussian is.
  double min_opacity = 0.2;
  FootTarget foot_target = FootTarget::kHeelToeMidpoint;  // used by align_avatar()
};

struct AvatarLandmarks {
  std::array<Eigen::Vector3d, kLandmarkCount> position{};  // avatar frame
  std::array<int, kLandmarkCount> cluster_size{};          // Gaussians each was taken from
};

// Finds the four landmarks. usage_error for an invalid cloud or options; format_error when the
// cloud has fewer than 4 * min_cluster Gaussians, or no Gaussian on one side of the median x.
Result<AvatarLandmarks> find_avatar_landmarks(const GaussianCloud& cloud,
                                              const LandmarkOptions& options = {});

struct SimilarityFit {
  Similarity transform;                           // src -> dst
  std::array<double, kLandmarkCount> residual{};  // |xf(src_i) - dst_i|, dst units
  double rms = 0;
};

// Least-squares similarity (Umeyama with scaling) taking src[i] onto dst[i], for exactly 4 pairs.
// format_error when either point set is degenerate (its second singular value below 1e-6 of the
// first: coincident or collinear points) or the fit is not a finite proper similarity.
Result<SimilarityFit> solve_similarity(std::span<const Eigen::Vector3d, kLandmarkCount> src,
                                       std::span<const Eigen::Vector3d, kLandmarkCount> dst);

struct Alignment {
  AvatarLandmarks landmarks;                              // on the unaligned avatar
  std::array<Eigen::Vector3d, kLandmarkCount> targets{};  // on the skeleton (FootTarget)
  SimilarityFit fit;                                      // avatar -> skeleton frame
};

// find_avatar_landmarks + solve_similarity against the skeleton. Also a format_error when the fit
// mirrors left and right (the aligned left hand lands nearer the skeleton's right hand than its
// left), which means the avatar or the skeleton has its sides swapped.
Result<Alignment> align_avatar(const GaussianCloud& avatar, const Skeleton& skeleton,
                               const LandmarkOptions& options = {});

}  // namespace splatrig::rig
