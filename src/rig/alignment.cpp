// Avatar-to-skeleton alignment: four robust landmarks and an Umeyama similarity.
#include "splatrig/rig/alignment.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "splatrig/core/landmark_ids.h"

namespace splatrig::rig {

namespace {

constexpr std::array<const char*, kLandmarkCount> kLandmarkNames = {"left_hand", "right_hand",
                                                                    "left_foot", "right_foot"};
constexpr double kDegenerateRatio = 1e-6;

// Per-axis median of the given Gaussians' positions (exact order statistics).
Eigen::Vector3d median_position(const GaussianCloud& c, const std::vector<std::uint32_t>& idx) {
  Eigen::Vector3d out;
  std::vector<float> v(idx.size());
  for (int a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < idx.size(); ++i) v[i] = c.pos[idx[i] * 3 + a];
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    double m = *mid;
    if (v.size() % 2 == 0) {
      const float below = *std::max_element(v.begin(), mid);
      m = 0.5 * (static_cast<double>(below) + m);
    }
    out[a] = m;
  }
  return out;
}

// The k candidates with the largest key, ties broken by index (deterministic).
std::vector<std::uint32_t> top_k(const std::vector<std::uint32_t>& candidates,
                                 const std::vector<float>& key, std::size_t k) {
  std::vector<std::uint32_t> idx = candidates;
  k = std::min(k, idx.size());
  auto greater = [&](std::uint32_t a, std::uint32_t b) {
    return key[a] > key[b] || (key[a] == key[b] && a < b);
  };
  std::nth_element(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx.end(), greater);
  idx.resize(k);
  return idx;
}

// Second over first singular value of the centred point set (0 for coincident points).
double planarity(std::span<const Eigen::Vector3d, kLandmarkCount> p) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : p) mean += x;
  mean /= kLandmarkCount;
  Eigen::Matrix<double, 3, kLandmarkCount> m;
  for (int i = 0; i < kLandmarkCount; ++i) m.col(i) = p[i] - mean;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, kLandmarkCount>> svd(m);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s[0] > 0)) return 0;
  return s[1] / s[0];
}

}  // namespace

const char* landmark_name(int landmark) {
  if (landmark < 0 || landmark >= kLandmarkCount) return "unknown";
  return kLandmarkNames[landmark];
}

Result<AvatarLandmarks> find_avatar_landmarks(const GaussianCloud& cloud,
                                              const LandmarkOptions& options) {
  if (Status s = cloud.validate(); !s) return usage_error(s.message());
  auto fraction_ok = [](double f) { return f > 0 && f <= 0.5; };
  if (!fraction_ok(options.hand_cluster_fraction) || !fraction_ok(options.foot_cluster_fraction) ||
      options.min_cluster < 1 || !(options.min_opacity >= 0 && options.min_opacity < 1))
    return usage_error(
        "landmarks: cluster fractions must be in (0, 0.5], min_cluster >= 1, "
        "min_opacity in [0, 1)");
  const std::size_t n = cloud.size();
  const auto min_cluster = static_cast<std::size_t>(options.min_cluster);
  if (n < 4 * min_cluster)
    return format_error("landmarks: the avatar has " + std::to_string(n) +
                        " Gaussians, too few to find hands and feet (need " +
                        std::to_string(4 * min_cluster) + ")");
  for (std::size_t i = 0; i < n * 3; ++i)
    if (!std::isfinite(cloud.pos[i]))
      return format_error("landmarks: Gaussian " + std::to_string(i / 3) +
                          " has a non-finite position");

  std::vector<std::uint32_t> candidates;
  for (std::size_t i = 0; i < n; ++i)
    if (opacity_of(cloud, i) >= options.min_opacity)
      candidates.push_back(static_cast<std::uint32_t>(i));
  if (candidates.size() < 4 * min_cluster) {
    candidates.resize(n);
    std::iota(candidates.begin(), candidates.end(), 0u);
  }
  const std::size_t k =
      std::max(min_cluster, static_cast<std::size_t>(options.hand_cluster_fraction *
                                                     static_cast<double>(candidates.size())));

  AvatarLandmarks out;
  std::vector<float> key(n);
  // Hands: the extremes along x (+x is the avatar's left).
  for (int side = 0; side < 2; ++side) {
    const float sign = side == 0 ? 1.0f : -1.0f;
    for (std::size_t i = 0; i < n; ++i) key[i] = sign * cloud.pos[i * 3];
    const std::vector<std::uint32_t> idx = top_k(candidates, key, k);
    out.position[side] = median_position(cloud, idx);
    out.cluster_size[side] = static_cast<int>(idx.size());
  }
  // Feet: the lowest Gaussians on each side of the median x.
  std::vector<float> xs(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) xs[i] = cloud.pos[candidates[i] * 3];
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(xs.size() / 2), xs.end());
  const float mid_x = xs[xs.size() / 2];
  for (int side = 0; side < 2; ++side) {
    std::vector<std::uint32_t> half;
    for (std::uint32_t i : candidates) {
      const float x = cloud.pos[i * 3];
      if (side == 0 ? x > mid_x : x < mid_x) half.push_back(i);
    }
    if (half.size() < min_cluster)
      return format_error(std::string("landmarks: too few Gaussians on the ") +
                          (side == 0 ? "left (+x)" : "right (-x)") + " side to find a foot");
    for (std::uint32_t i : half) key[i] = -cloud.pos[i * 3 + 1];
    const std::size_t kf = std::max(
        min_cluster,
        static_cast<std::size_t>(options.foot_cluster_fraction * static_cast<double>(half.size())));
    const std::vector<std::uint32_t> idx = top_k(half, key, kf);
    out.position[2 + side] = median_position(cloud, idx);
    out.cluster_size[2 + side] = static_cast<int>(idx.size());
  }
  return out;
}

Result<SimilarityFit> solve_similarity(std::span<const Eigen::Vector3d, kLandmarkCount> src,
                                       std::span<const Eigen::Vector3d, kLandmarkCount> dst) {
  for (int i = 0; i < kLandmarkCount; ++i)
    if (!src[i].allFinite() || !dst[i].allFinite())
      return format_error("similarity: landmark " + std::to_string(i) + " is not finite");
  if (planarity(src) < kDegenerateRatio)
    return format_error(
        "similarity: the avatar landmarks are degenerate (coincident or "
        "collinear), the rotation is undetermined");
  if (planarity(dst) < kDegenerateRatio)
    return format_error(
        "similarity: the skeleton landmarks are degenerate (coincident or "
        "collinear), the rotation is undetermined");
  Eigen::Matrix<double, 3, kLandmarkCount> s, d;
  for (int i = 0; i < kLandmarkCount; ++i) {
    s.col(i) = src[i];
    d.col(i) = dst[i];
  }
  const Eigen::Matrix4d m = Eigen::umeyama(s, d, true);
  SimilarityFit fit;
  const Eigen::Matrix3d sr = m.topLeftCorner<3, 3>();
  fit.transform.scale = std::cbrt(sr.determinant());
  if (!(fit.transform.scale > 0) || !std::isfinite(fit.transform.scale))
    return format_error("similarity: the fitted scale is not a finite positive number");
  fit.transform.rotation = sr / fit.transform.scale;
  fit.transform.translation = m.topRightCorner<3, 1>();
  if (Status st = fit.transform.validate(); !st)
    return format_error("similarity: the fit is not a proper similarity: " + st.message());
  double sum = 0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    fit.residual[i] = (transform_point(fit.transform, src[i]) - dst[i]).norm();
    sum += fit.residual[i] * fit.residual[i];
  }
  fit.rms = std::sqrt(sum / kLandmarkCount);
  return fit;
}

Result<Alignment> align_avatar(const GaussianCloud& avatar, const Skeleton& skeleton,
                               const LandmarkOptions& options) {
  if (Status s = skeleton.validate(); !s) return s;
  Result<AvatarLandmarks> lm = find_avatar_landmarks(avatar, options);
  if (!lm) return lm.status();
  Alignment a;
  a.landmarks = *lm;
  for (int i = 0; i < kLandmarkCount; ++i) a.targets[i] = skeleton.position[kLandmarkJoints[i]];
  if (options.foot_target == FootTarget::kHeelToeMidpoint) {
    for (int side = 0; side < 2; ++side)
      a.targets[2 + side] = 0.5 * skeleton.position[landmark::kLeftHeel + side] +
                            0.5 * skeleton.position[landmark::kLeftFootIndex + side];
  }
  Result<SimilarityFit> fit = solve_similarity(a.landmarks.position, a.targets);
  if (!fit) return fit.status();
  a.fit = *fit;
  // Left/right check: each aligned hand must land nearer its own skeleton hand.
  const Eigen::Vector3d l = transform_point(a.fit.transform, a.landmarks.position[0]);
  const Eigen::Vector3d r = transform_point(a.fit.transform, a.landmarks.position[1]);
  if ((l - a.targets[0]).norm() > (l - a.targets[1]).norm() ||
      (r - a.targets[1]).norm() > (r - a.targets[0]).norm())
    return format_error(
        "alignment: left and right are swapped between the avatar (+x is its "
        "left) and the skeleton (odd ids are the left)");
  return a;
}

}  // namespace splatrig::rig
