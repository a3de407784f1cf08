#include "splatrig/autorig/triangulation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "splatrig/core/landmark_ids.h"

namespace splatrig::autorig {

namespace {

// Unit ray direction through pixel xy (pixel centres at +0.5, camera.h), world frame.
Eigen::Vector3d ray_direction(const render::Camera& cam, const Eigen::Vector2d& xy_px) {
  const Eigen::Vector3d d_cam((xy_px.x() - cam.cx) / cam.fx, (xy_px.y() - cam.cy) / cam.fy, 1.0);
  return (cam.rotation_cam_world.transpose() * d_cam).normalized();
}

// Rays that are parallel or 180 degrees apart (a front and a back view at the same height) fix no
// depth: for two unit-weight rays θ apart the eigenvalues of A = Σ w (I - d dᵀ) are 2 and
// 1 ± |cos θ|. A set counts as solvable when its smallest eigenvalue is at least
// (1 - cos min_angle) / 2 of the largest: as well conditioned as two equal rays min_angle away
// from parallel and from opposite.
bool solve_rays(std::span<const Observation> obs, const std::vector<int>& use, double min_angle_deg,
                Eigen::Vector3d* x) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const int k : use) {
    const Observation& o = obs[static_cast<std::size_t>(k)];
    const Eigen::Vector3d d = ray_direction(*o.camera, o.xy_px);
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += o.weight * p;
    b += o.weight * p * o.camera->position_world();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
  const double min_ratio =
      std::max(1e-9, 0.5 * (1.0 - std::cos(min_angle_deg * std::numbers::pi / 180.0)));
  if (eig.info() != Eigen::Success || eig.eigenvalues()[0] <= min_ratio * eig.eigenvalues()[2])
    return false;
  *x = a.ldlt().solve(b);
  return x->allFinite();
}

double reprojection_px(const Observation& o, const Eigen::Vector3d& x) {
  Eigen::Vector2d px;
  if (!o.camera->project(x, &px)) return 1e9;
  return (px - o.xy_px).norm();
}

// Limb joints and the joints their limb runs between (parent side → child side).
struct LimbAxis {
  int joint, from, to;
};
constexpr std::array<LimbAxis, 12> kLimbAxes = {{{11, 11, 13}, {12, 12, 14}, {13, 11, 15}, {14, 12, 16},
                                                {15, 13, 15}, {16, 14, 16}, {23, 23, 25}, {24, 24, 26},
                                                {25, 23, 27}, {26, 24, 28}, {27, 25, 27}, {28, 26, 28}}};

// Signed lateral evidence of a view: how far the labelled left shoulder and hip project on the
// side that left_world projects to, in units of the torso's image height. Positive: as
// expected; negative: swapped; near 0: seen from the side.
double lateral_evidence(const RenderedView& v, const Eigen::Vector3d& left_world) {
  // Near-orthographic: the image direction of the avatar's left is the camera's x, y of it;
  // its length is the foreshortening (1 seen from the front or back, 0 from the side).
  const Eigen::Vector3d l_cam = v.camera.rotation_cam_world * left_world;
  Eigen::Vector2d u(l_cam.x(), l_cam.y());
  const double fore = u.norm();
  if (fore < 1e-6) return 0;
  u /= fore;
  namespace lm = landmark;
  const Eigen::Vector2d sh = landmark_px(v, lm::kLeftShoulder) - landmark_px(v, lm::kRightShoulder);
  const Eigen::Vector2d hp = landmark_px(v, lm::kLeftHip) - landmark_px(v, lm::kRightHip);
  const Eigen::Vector2d torso =
      0.5 * (landmark_px(v, lm::kLeftShoulder) + landmark_px(v, lm::kRightShoulder) -
             landmark_px(v, lm::kLeftHip) - landmark_px(v, lm::kRightHip));
  const double h = std::max(1.0, torso.norm());
  return (sh.dot(u) + hp.dot(u)) / h * fore;
}

std::vector<Observation> gather(std::span<const RenderedView> views, const std::vector<bool>& swapped,
                                int landmark, double min_visibility) {
  std::vector<Observation> obs, all;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!views[v].pose.detected) continue;
    const int l = swapped[v] ? landmark::mirrored(landmark) : landmark;
    const float vis = views[v].pose.landmarks[static_cast<std::size_t>(l)].visibility;
    Observation o{&views[v].camera, landmark_px(views[v], l), std::max(0.05, double{vis}),
                  static_cast<int>(v)};
    all.push_back(o);
    if (vis >= min_visibility) obs.push_back(o);
  }
  return obs.size() >= 2 ? obs : all;
}

double body_reprojection(const RenderedView& v, bool swap,
                         const std::array<TriangulatedPoint, 33>& joints) {
  double sum = 0;
  for (int j = landmark::kLeftShoulder; j < landmark::kCount; ++j) {  // the body below the face
    if (!joints[static_cast<std::size_t>(j)].ok) continue;
    const int l = swap ? landmark::mirrored(j) : j;
    Observation o{&v.camera, landmark_px(v, l), 1, 0};
    sum += std::min(200.0, reprojection_px(o, joints[static_cast<std::size_t>(j)].position_world));
  }
  return sum;
}

// The views in `use` that see x within outlier_px: their indices, their total weight and the
// sum of their errors.
struct Inliers {
  std::vector<int> views;
  double weight = 0, error_sum = 0;
};

Inliers inliers(std::span<const Observation> obs, const std::vector<int>& use,
                const Eigen::Vector3d& x, double outlier_px) {
  Inliers in;
  for (const int k : use) {
    const double e = reprojection_px(obs[static_cast<std::size_t>(k)], x);
    if (e > outlier_px) continue;
    in.views.push_back(k);
    in.weight += obs[static_cast<std::size_t>(k)].weight;
    in.error_sum += e;
  }
  return in;
}

// The views that agree best: every well-conditioned pair of views gives a two-ray point; the pair
// whose point has the largest total weight of inliers wins (then the smaller sum of their
// errors, then the earlier pair), and its inliers are returned (none when no pair solves).
// Greedy dropping alone can end on two views that agree on a wrong point, outvoting five that
// agree on the right one (seen on a shared avatar: a wrist 43 cm off).
Inliers consensus_views(std::span<const Observation> obs, const std::vector<int>& use,
                        const TriangulationOptions& options) {
  Inliers best;
  best.weight = -1;
  for (std::size_t p = 0; p < use.size(); ++p)
    for (std::size_t q = p + 1; q < use.size(); ++q) {
      Eigen::Vector3d x;
      if (!solve_rays(obs, {use[p], use[q]}, options.min_ray_angle_deg, &x)) continue;
      Inliers in = inliers(obs, use, x, options.outlier_px);
      if (in.weight > best.weight || (in.weight == best.weight && in.error_sum < best.error_sum))
        best = std::move(in);
    }
  return best;
}

// Leave-one-out dropping, starting from `use` (indices into observations).
TriangulatedPoint drop_outliers(std::span<const Observation> observations, std::vector<int> use,
                                const TriangulationOptions& options) {
  TriangulatedPoint out;
  Eigen::Vector3d x;
  while (use.size() >= 2) {
    if (!solve_rays(observations, use, options.min_ray_angle_deg, &x)) return out;
    std::vector<double> err;
    for (const int k : use) err.push_back(reprojection_px(observations[static_cast<std::size_t>(k)], x));
    const auto worst = std::max_element(err.begin(), err.end());
    if (use.size() > 2) {
      // The worst view is judged against the fit of the others (leave one out): a fit that
      // includes an outlier spreads its error over every view, so with few views the outlier
      // would hide in the median.
      std::vector<int> rest = use;
      rest.erase(rest.begin() + (worst - err.begin()));
      Eigen::Vector3d y;
      if (solve_rays(observations, rest, options.min_ray_angle_deg, &y)) {
        std::vector<double> rest_err;
        for (const int k : rest) rest_err.push_back(reprojection_px(observations[static_cast<std::size_t>(k)], y));
        std::nth_element(rest_err.begin(), rest_err.begin() + static_cast<std::ptrdiff_t>(rest_err.size() / 2),
                         rest_err.end());
        const double limit = std::max(options.outlier_px,
                                      options.outlier_median_factor * rest_err[rest_err.size() / 2]);
        const int w = use[static_cast<std::size_t>(worst - err.begin())];
        if (reprojection_px(observations[static_cast<std::size_t>(w)], y) > limit) {
          use = std::move(rest);
          continue;
        }
      }
    }
    double ss = 0;
    for (const double e : err) ss += e * e;
    out.position_world = x;
    out.rms_px = std::sqrt(ss / static_cast<double>(err.size()));
    for (const int k : use) out.used.push_back(observations[static_cast<std::size_t>(k)].view);
    out.ok = true;
    return out;
  }
  return out;
}

}  // namespace

int mirror_landmark(int landmark) {
  return landmark >= 0 && landmark < landmark::kCount ? landmark::mirrored(landmark) : landmark;
}

TriangulatedPoint triangulate_point(std::span<const Observation> observations,
                                    const TriangulationOptions& options) {
  std::vector<int> use;
  for (std::size_t k = 0; k < observations.size(); ++k)
    if (observations[k].camera && observations[k].weight > 0) use.push_back(static_cast<int>(k));
  TriangulatedPoint out = drop_outliers(observations, use, options);
  if (use.size() >= 3) {
    // Fewer views agree with dropping's point than with the best consensus: start again from
    // the consensus.
    Inliers best = consensus_views(observations, use, options);
    if (best.views.size() >= 3 &&
        (!out.ok ||
         best.weight > inliers(observations, use, out.position_world, options.outlier_px).weight)) {
      TriangulatedPoint again = drop_outliers(observations, std::move(best.views), options);
      if (again.ok) out = std::move(again);
    }
  }
  return out;
}

Result<SkeletonTriangulation> triangulate_skeleton(std::span<const RenderedView> views,
                                                   const Eigen::Vector3d& left_world,
                                                   const TriangulationOptions& options) {
  SkeletonTriangulation out;
  out.swapped.assign(views.size(), false);
  out.detected.assign(views.size(), false);
  std::vector<bool> decided(views.size(), false);
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!views[v].pose.detected) continue;
    out.detected[v] = true;
    ++out.detected_views;
    const double e = lateral_evidence(views[v], left_world);
    if (std::abs(e) > 0.25) {
      out.swapped[v] = e < 0;
      decided[v] = true;
    }
  }
  if (out.detected_views < 2)
    return format_error("a person was detected in " + std::to_string(out.detected_views) +
                        " of " + std::to_string(views.size()) + " views, triangulation needs 2");

  // First pass from the views whose sides are clear (all views when fewer than two are), then
  // the side views take the labelling that reprojects better.
  int n_decided = 0;
  for (std::size_t v = 0; v < views.size(); ++v) n_decided += decided[v] ? 1 : 0;
  if (n_decided >= 2) {
    std::array<TriangulatedPoint, 33> first{};
    for (int j = landmark::kLeftShoulder; j < landmark::kCount; ++j) {
      std::vector<Observation> obs;
      for (const Observation& o : gather(views, out.swapped, j, options.min_visibility))
        if (decided[static_cast<std::size_t>(o.view)]) obs.push_back(o);
      first[static_cast<std::size_t>(j)] = triangulate_point(obs, options);
    }
    for (std::size_t v = 0; v < views.size(); ++v) {
      if (!out.detected[v] || decided[v]) continue;
      out.swapped[v] = body_reprojection(views[v], true, first) <
                       body_reprojection(views[v], false, first);
    }
  }

  for (int j = 0; j < 33; ++j) {
    const std::vector<Observation> obs = gather(views, out.swapped, j, options.min_visibility);
    out.joints[static_cast<std::size_t>(j)] = triangulate_point(obs, options);
    if (j >= landmark::kLeftShoulder && !out.joints[static_cast<std::size_t>(j)].ok)
      return format_error(std::string("joint ") + std::to_string(j) +
                          " could not be triangulated (its rays are parallel or too few)");
  }
  if (options.limb_foreshortening_weights) {
    // Second pass for limb joints: a view that sees the limb end-on cannot place the joint along
    // it (and BlazePose guesses worst there), so each view's weight is scaled by the squared sine
    // between its ray and the limb, from the first pass.
    const std::array<TriangulatedPoint, 33> first = out.joints;
    for (const auto& [j, from, to] : kLimbAxes) {
      const Eigen::Vector3d x = first[static_cast<std::size_t>(j)].position_world;
      Eigen::Vector3d d = first[static_cast<std::size_t>(to)].position_world -
                          first[static_cast<std::size_t>(from)].position_world;
      if (d.norm() <= 0) continue;
      d.normalize();
      std::vector<Observation> obs = gather(views, out.swapped, j, options.min_visibility);
      for (Observation& o : obs) {
        const Eigen::Vector3d ray = (x - o.camera->position_world()).normalized();
        o.weight *= std::max(0.02, ray.cross(d).squaredNorm());
      }
      TriangulatedPoint p = triangulate_point(obs, options);
      if (p.ok) out.joints[static_cast<std::size_t>(j)] = std::move(p);
    }
  }
  return out;
}

}  // namespace splatrig::autorig
