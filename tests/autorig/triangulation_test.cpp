// Triangulation: exact recovery of a point from synthetic cameras, outlier rejection, parallel
// rays, nearly opposite rays, the consensus of views, weights, the left/right mirror table, and whole skeletons from synthetic views (exact
// projections of the synthetic human's joints), including views with their labels swapped.
#include "splatrig/autorig/triangulation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "splatrig/autorig/view_set.h"
#include "splatrig/core/synthetic_human.h"
#include "splatrig/render/camera.h"
#include "test_support.h"

namespace splatrig {
namespace {

using autorig::mirror_landmark;
using autorig::Observation;
using autorig::RenderedView;
using autorig::TriangulatedPoint;

constexpr int kSide = 512;
constexpr double kFocal = 600;

// A camera on a sphere of `distance` around target, at yaw (about +y, from +z) and pitch.
render::Camera orbit(const Eigen::Vector3d& target, double yaw_deg, double pitch_deg,
                     double distance) {
  const double yaw = yaw_deg * std::numbers::pi / 180, pitch = pitch_deg * std::numbers::pi / 180;
  const Eigen::Vector3d dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                            std::cos(yaw) * std::cos(pitch));
  return render::look_at(target + distance * dir, target, Eigen::Vector3d::UnitY(), kSide, kSide,
                         kFocal);
}

Eigen::Vector2d project(const render::Camera& cam, const Eigen::Vector3d& x) {
  Eigen::Vector2d px;
  EXPECT_TRUE(cam.project(x, &px));
  return px;
}

// Distance of x from the ray through pixel xy of cam (computed here, independently).
double distance_from_ray(const render::Camera& cam, const Eigen::Vector2d& xy,
                         const Eigen::Vector3d& x) {
  const Eigen::Vector3d d_cam((xy.x() - cam.cx) / cam.fx, (xy.y() - cam.cy) / cam.fy, 1);
  const Eigen::Vector3d d = (cam.rotation_cam_world.transpose() * d_cam).normalized();
  const Eigen::Vector3d q = x - cam.position_world();
  return (q - q.dot(d) * d).norm();
}

const Eigen::Vector3d kPoint(0.3, 1.1, -0.2);

std::vector<render::Camera> ring_cameras(int n) {
  std::vector<render::Camera> cams;
  for (int k = 0; k < n; ++k)
    cams.push_back(orbit(Eigen::Vector3d(0, 1, 0), 360.0 * k / n + 10, k % 2 ? 25 : -5, 3.5));
  return cams;
}

std::vector<Observation> observe(const std::vector<render::Camera>& cams,
                                 const Eigen::Vector3d& x) {
  std::vector<Observation> obs;
  for (std::size_t k = 0; k < cams.size(); ++k)
    obs.push_back({&cams[k], project(cams[k], x), 1.0, static_cast<int>(k)});
  return obs;
}

TEST(TriangulatePoint, ExactCamerasRecoverThePoint) {
  for (int n = 3; n <= 8; ++n) {
    const std::vector<render::Camera> cams = ring_cameras(n);
    const std::vector<Observation> obs = observe(cams, kPoint);
    const TriangulatedPoint p = autorig::triangulate_point(obs);
    ASSERT_TRUE(p.ok) << n << " views";
    EXPECT_LT((p.position_world - kPoint).norm(), 1e-9 * kPoint.norm()) << n << " views";
    EXPECT_LT(p.rms_px, 1e-6);
    EXPECT_EQ(p.used.size(), static_cast<std::size_t>(n));
  }
}

TEST(TriangulatePoint, ReportsTheCallersViewIndices) {
  const std::vector<render::Camera> cams = ring_cameras(3);
  std::vector<Observation> obs = observe(cams, kPoint);
  obs[0].view = 7;
  obs[1].view = 3;
  obs[2].view = 11;
  const TriangulatedPoint p = autorig::triangulate_point(obs);
  ASSERT_TRUE(p.ok);
  std::vector<int> used = p.used;
  std::sort(used.begin(), used.end());
  EXPECT_EQ(used, (std::vector<int>{3, 7, 11}));
}

// Moves one view's observation 100 px and checks it is dropped and the point recovered.
void expect_outlier_dropped(int n) {
  const std::vector<render::Camera> cams = ring_cameras(n);
  for (int bad = 0; bad < n; ++bad) {
    std::vector<Observation> obs = observe(cams, kPoint);
    obs[static_cast<std::size_t>(bad)].xy_px += Eigen::Vector2d(60, -80);  // 100 px
    const TriangulatedPoint p = autorig::triangulate_point(obs);
    ASSERT_TRUE(p.ok);
    EXPECT_EQ(std::count(p.used.begin(), p.used.end(), bad), 0)
        << n << " views: view " << bad << " kept";
    EXPECT_EQ(p.used.size(), static_cast<std::size_t>(n - 1)) << n << " views, bad " << bad;
    EXPECT_LT((p.position_world - kPoint).norm(), 1e-6) << n << " views, bad " << bad;
    EXPECT_LT(p.rms_px, 1e-3);
  }
}

TEST(TriangulatePoint, DropsAViewOneHundredPixelsOff) {
  for (int n = 6; n <= 8; ++n) expect_outlier_dropped(n);
}

// With few views an outlier drags a fit that includes it so that every residual grows alike and
// it would hide in the median; the rejection judges it against the fit of the others (leave one
// out). Found as a bug: with one view 100 px off, 3 and 4 views never dropped it (the point
// 19-35 cm off).
TEST(TriangulatePoint, DropsAViewOneHundredPixelsOffAmongThreeToFive) {
  for (int n = 3; n <= 5; ++n) expect_outlier_dropped(n);
}

TEST(TriangulatePoint, KeepsEveryViewWithinTheThreshold) {
  // 3 px of error in one view is below outlier_px (12): nothing is dropped, the point moves a
  // little.
  const std::vector<render::Camera> cams = ring_cameras(6);
  std::vector<Observation> obs = observe(cams, kPoint);
  obs[2].xy_px += Eigen::Vector2d(3, 0);
  const TriangulatedPoint p = autorig::triangulate_point(obs);
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.used.size(), 6u);
  EXPECT_GT((p.position_world - kPoint).norm(), 1e-6);
  EXPECT_LT((p.position_world - kPoint).norm(), 0.01);
}

TEST(TriangulatePoint, ParallelRaysAreRejected) {
  const std::vector<render::Camera> cams = ring_cameras(1);
  const Eigen::Vector2d px = project(cams[0], kPoint);
  const std::vector<Observation> same{{&cams[0], px, 1.0, 0}, {&cams[0], px, 1.0, 1}};
  EXPECT_FALSE(autorig::triangulate_point(same).ok);
  const std::vector<Observation> one{{&cams[0], px, 1.0, 0}};
  EXPECT_FALSE(autorig::triangulate_point(one).ok);
  EXPECT_FALSE(autorig::triangulate_point(std::vector<Observation>{}).ok);
  // A camera with a zero weight does not count as a ray.
  const std::vector<render::Camera> two = ring_cameras(2);
  std::vector<Observation> obs = observe(two, kPoint);
  obs[1].weight = 0;
  EXPECT_FALSE(autorig::triangulate_point(obs).ok);
}

// Two views that agree on a wrong point (both moved by the same 3D offset, as when BlazePose
// takes one hand for the other in both) against five that agree on the true one: the consensus
// keeps the five. Found on a shared avatar (quaternius_women_casual, views at 5 degrees pitch):
// leave-one-out dropping alone ended on two such views and put the wrist 43 cm off.
TEST(TriangulatePoint, TwoViewsAgreeingOnAWrongPointAreOutvoted) {
  for (int n = 5; n <= 8; ++n) {
    const std::vector<render::Camera> cams = ring_cameras(n);
    for (const Eigen::Vector3d& offset :
         {Eigen::Vector3d(0.35, -0.2, 0.1), Eigen::Vector3d(-0.1, 0.3, 0.25)}) {
      std::vector<Observation> obs = observe(cams, kPoint);
      for (const std::size_t k : {1u, 2u}) obs[k].xy_px = project(cams[k], kPoint + offset);
      const TriangulatedPoint p = autorig::triangulate_point(obs);
      ASSERT_TRUE(p.ok);
      EXPECT_EQ(p.used.size(), static_cast<std::size_t>(n - 2)) << n << " views";
      EXPECT_LT((p.position_world - kPoint).norm(), 1e-6) << n << " views";
    }
  }
}

// A front and a back view at the same height see a point along nearly opposite rays and fix no
// depth: 10 degrees from opposite is below min_ray_angle_deg (20) and is refused; 30 is fitted.
TEST(TriangulatePoint, NearlyOppositeRaysAreRejected) {
  for (const auto& [apart_deg, ok] :
       {std::pair{170.0, false}, {150.0, true}, {10.0, false}, {30.0, true}}) {
    const std::vector<render::Camera> cams{orbit(kPoint, 0, 0, 3), orbit(kPoint, apart_deg, 0, 3)};
    const TriangulatedPoint p = autorig::triangulate_point(observe(cams, kPoint));
    EXPECT_EQ(p.ok, ok) << apart_deg << " degrees apart";
    if (ok) {
      EXPECT_LT((p.position_world - kPoint).norm(), 1e-9);
    }
  }
  // The outlier step never drops down to such a pair: with a front, a back and an oblique view
  // 30 px off, the oblique one is the worst, but without it no depth is left, so all three stay.
  const std::vector<render::Camera> cams{orbit(kPoint, 0, 0, 3), orbit(kPoint, 175, 0, 3),
                                         orbit(kPoint, 60, 0, 3)};
  std::vector<Observation> obs = observe(cams, kPoint);
  obs[2].xy_px += Eigen::Vector2d(0, 30);
  const TriangulatedPoint p = autorig::triangulate_point(obs);
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.used.size(), 3u);
}

TEST(TriangulatePoint, WeightsPullTowardsTheHeavierRay) {
  // Two views that disagree (B's observation 10 px low): with two views nothing is dropped,
  // and the least-squares point lies on the rays' common perpendicular with
  // distance_a / distance_b = weight_b / weight_a.
  const std::vector<render::Camera> cams{orbit(kPoint, 0, 0, 3), orbit(kPoint, 90, 0, 3)};
  const Eigen::Vector2d a = project(cams[0], kPoint);
  const Eigen::Vector2d b = project(cams[1], kPoint) + Eigen::Vector2d(0, 10);
  for (const auto& [wa, wb] : {std::array<double, 2>{1, 1}, {4, 1}, {1, 4}, {10, 1}}) {
    const std::vector<Observation> obs{{&cams[0], a, wa, 0}, {&cams[1], b, wb, 1}};
    const TriangulatedPoint p = autorig::triangulate_point(obs);
    ASSERT_TRUE(p.ok);
    EXPECT_EQ(p.used.size(), 2u);
    const double da = distance_from_ray(cams[0], a, p.position_world);
    const double db = distance_from_ray(cams[1], b, p.position_world);
    ASSERT_GT(da + db, 1e-3) << "the rays should be skew";
    EXPECT_NEAR(da / (da + db), wb / (wa + wb), 1e-6) << "weights " << wa << ", " << wb;
  }
}

TEST(MirrorLandmark, IsTheMediaPipeLeftRightTable) {
  // MediaPipe's names: 1-3 left eye (inner, centre, outer), 4-6 right eye, 7/8 ears, 9/10 mouth
  // (left, right), then left/right pairs with odd ids on the left from 11 to 32.
  std::array<int, 33> expected{};
  expected[0] = 0;
  for (int k = 1; k <= 3; ++k) {
    expected[static_cast<std::size_t>(k)] = k + 3;
    expected[static_cast<std::size_t>(k + 3)] = k;
  }
  for (int k = 7; k < 33; k += 2) {
    expected[static_cast<std::size_t>(k)] = k + 1;
    expected[static_cast<std::size_t>(k + 1)] = k;
  }
  for (int j = 0; j < 33; ++j) {
    EXPECT_EQ(mirror_landmark(j), expected[static_cast<std::size_t>(j)]) << "landmark " << j;
    EXPECT_EQ(mirror_landmark(mirror_landmark(j)), j) << "landmark " << j;
  }
  EXPECT_EQ(mirror_landmark(11), 12);
  EXPECT_EQ(mirror_landmark(24), 23);
  EXPECT_EQ(mirror_landmark(1), 4);
  EXPECT_EQ(mirror_landmark(8), 7);
  // Out of range ids come back unchanged (no table read outside its bounds).
  EXPECT_EQ(mirror_landmark(-1), -1);
  EXPECT_EQ(mirror_landmark(33), 33);
}

// ---- whole skeletons ----

struct Scene {
  std::array<Eigen::Vector3d, 33> joints;
  std::vector<RenderedView> views;
};

// The A-pose synthetic human (rig frame: +y up, facing +z, left +x) seen by n cameras on a ring
// (yaw 0 = front), detections exact: landmarks are the projections, visibility 1.
Scene synthetic_scene(int n) {
  Scene s;
  const auto joints = synthetic_human_joints(SyntheticPose::kA);
  for (int j = 0; j < 33; ++j)
    s.joints[static_cast<std::size_t>(j)] = joints[static_cast<std::size_t>(j)].cast<double>();
  for (int k = 0; k < n; ++k) {
    RenderedView v;
    v.yaw_deg = 360.0 * k / n;
    v.pitch_deg = 10;
    v.camera = orbit(Eigen::Vector3d(0, 0.9, 0), v.yaw_deg, v.pitch_deg, 4.0);
    v.pose.detected = true;
    v.pose.detection_score = 0.9f;
    for (int j = 0; j < 33; ++j) {
      const Eigen::Vector2d px = project(v.camera, s.joints[static_cast<std::size_t>(j)]);
      pose::Landmark& l = v.pose.landmarks[static_cast<std::size_t>(j)];
      l.x = static_cast<float>(px.x() / kSide);
      l.y = static_cast<float>(px.y() / kSide);
      l.visibility = l.presence = 1;
    }
    s.views.push_back(v);
  }
  return s;
}

// What BlazePose does when it takes a back for a front: every left/right pair exchanged.
void swap_labels(RenderedView& v) {
  for (int j = 1; j < 33; ++j)
    if (mirror_landmark(j) > j)
      std::swap(v.pose.landmarks[static_cast<std::size_t>(j)],
                v.pose.landmarks[static_cast<std::size_t>(mirror_landmark(j))]);
}

const Eigen::Vector3d kLeft = Eigen::Vector3d::UnitX();  // up × facing = y × z

// landmarks are stored as float normalised coordinates: ~1e-4 px, well under 0.1 mm at 4 m.
constexpr double kJointTolerance = 1e-4;

void expect_joints_recovered(const autorig::SkeletonTriangulation& t, const Scene& s) {
  for (int j = 0; j < 33; ++j) {
    const TriangulatedPoint& p = t.joints[static_cast<std::size_t>(j)];
    ASSERT_TRUE(p.ok) << "joint " << j;
    EXPECT_LT((p.position_world - s.joints[static_cast<std::size_t>(j)]).norm(), kJointTolerance)
        << "joint " << j;
  }
}

TEST(TriangulateSkeleton, RecoversEveryJoint) {
  const Scene s = synthetic_scene(8);
  const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_TRUE(t.is_ok()) << t.status().to_string();
  EXPECT_EQ(t->detected_views, 8);
  ASSERT_EQ(t->swapped.size(), 8u);
  ASSERT_EQ(t->detected.size(), 8u);
  for (std::size_t v = 0; v < 8; ++v) {
    EXPECT_FALSE(t->swapped[v]) << "view " << v;
    EXPECT_TRUE(t->detected[v]) << "view " << v;
  }
  expect_joints_recovered(*t, s);
  for (int j = 0; j < 33; ++j) EXPECT_EQ(t->joints[static_cast<std::size_t>(j)].used.size(), 8u);
}

TEST(TriangulateSkeleton, RelabelsAViewWithSwappedSides) {
  // Any one view of eight: front, back and the diagonals by their projection, the two side
  // views (yaw 90, 270) by reprojection.
  for (std::size_t bad = 0; bad < 8; ++bad) {
    Scene s = synthetic_scene(8);
    swap_labels(s.views[bad]);
    const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, kLeft);
    ASSERT_TRUE(t.is_ok()) << t.status().to_string();
    for (std::size_t v = 0; v < 8; ++v)
      EXPECT_EQ(t->swapped[v], v == bad) << "view " << v << " (view " << bad << " swapped)";
    expect_joints_recovered(*t, s);
    // Relabelled, the view agrees again and is used.
    EXPECT_EQ(t->joints[11].used.size(), 8u);
  }
}

TEST(TriangulateSkeleton, RelabelsASideViewByReprojection) {
  // Seen from the side (yaw 90: the camera on the avatar's left) the projection cannot tell
  // the sides apart; the swapped labels reproject better against the other views.
  Scene s = synthetic_scene(8);
  swap_labels(s.views[2]);
  const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_TRUE(t.is_ok()) << t.status().to_string();
  for (std::size_t v = 0; v < 8; ++v) EXPECT_EQ(t->swapped[v], v == 2) << "view " << v;
  expect_joints_recovered(*t, s);
}

TEST(TriangulateSkeleton, WrongLeftDirectionSwapsEveryView) {
  // Given the opposite left, every front/back-ish view looks swapped, and the side views follow
  // them by reprojection; relabelled consistently, the skeleton still triangulates, but with
  // left and right joints exchanged.
  const Scene s = synthetic_scene(8);
  const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, -kLeft);
  ASSERT_TRUE(t.is_ok()) << t.status().to_string();
  for (std::size_t v = 0; v < 8; ++v) EXPECT_TRUE(t->swapped[v]) << "view " << v;
  for (int j = 11; j < 33; ++j)
    EXPECT_LT((t->joints[static_cast<std::size_t>(j)].position_world -
               s.joints[static_cast<std::size_t>(mirror_landmark(j))])
                  .norm(),
              kJointTolerance)
        << "joint " << j;
}

TEST(TriangulateSkeleton, NoisyLandmarksStayWithinMillimetres) {
  // ±2 px of uniform noise on every landmark of 8 views: at 4 m with a 600 px focal a pixel is
  // ~7 mm, and eight rays average the noise down.
  Scene s = synthetic_scene(8);
  testing::TestRng rng{5};
  for (RenderedView& v : s.views)
    for (pose::Landmark& l : v.pose.landmarks) {
      l.x += static_cast<float>(rng.uniform(-2, 2) / kSide);
      l.y += static_cast<float>(rng.uniform(-2, 2) / kSide);
    }
  const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_TRUE(t.is_ok()) << t.status().to_string();
  for (std::size_t v = 0; v < 8; ++v) EXPECT_FALSE(t->swapped[v]) << "view " << v;
  double sum = 0, worst = 0;
  for (std::size_t j = 0; j < 33; ++j) {
    const double e = (t->joints[j].position_world - s.joints[j]).norm();
    sum += e;
    worst = std::max(worst, e);
    EXPECT_LT(t->joints[j].rms_px, 3.0) << "joint " << j;
  }
  // Measured: mean 5.7 mm (about 1.15 px · 7 mm/px · √3 / √8 expected), worst 11 mm.
  EXPECT_LT(sum / 33, 0.008) << "mean error (m)";
  EXPECT_LT(worst, 0.02) << "worst error (m)";
}

TEST(TriangulateSkeleton, IgnoresLowVisibilityLandmarks) {
  Scene s = synthetic_scene(8);
  pose::Landmark& elbow = s.views[3].pose.landmarks[13];
  elbow.x += 0.1f;  // 51 px off
  elbow.visibility = 0.1f;
  const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_TRUE(t.is_ok()) << t.status().to_string();
  const TriangulatedPoint& p = t->joints[13];
  EXPECT_EQ(std::count(p.used.begin(), p.used.end(), 3), 0);
  EXPECT_EQ(p.used.size(), 7u);
  EXPECT_LT((p.position_world - s.joints[13]).norm(), kJointTolerance);
}

TEST(TriangulateSkeleton, SkipsUndetectedViews) {
  Scene s = synthetic_scene(8);
  s.views[1].pose.detected = false;
  s.views[5].pose.detected = false;
  // Garbage in an undetected view must not matter.
  for (pose::Landmark& l : s.views[5].pose.landmarks) l.x = l.y = 0.5f;
  const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_TRUE(t.is_ok()) << t.status().to_string();
  EXPECT_EQ(t->detected_views, 6);
  EXPECT_FALSE(t->detected[1]);
  EXPECT_FALSE(t->detected[5]);
  expect_joints_recovered(*t, s);
  for (int j = 0; j < 33; ++j) {
    const std::vector<int>& used = t->joints[static_cast<std::size_t>(j)].used;
    EXPECT_EQ(std::count(used.begin(), used.end(), 1) + std::count(used.begin(), used.end(), 5), 0);
  }
}

TEST(TriangulateSkeleton, FewerThanTwoDetectedViewsIsBadFormat) {
  Scene s = synthetic_scene(4);
  for (std::size_t v = 1; v < 4; ++v) s.views[v].pose.detected = false;
  const Result<autorig::SkeletonTriangulation> one = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_FALSE(one.is_ok());
  EXPECT_EQ(one.status().code(), ErrorCode::kBadFormat);
  EXPECT_NE(one.status().message().find("1 of 4"), std::string::npos) << one.status().message();

  s.views[0].pose.detected = false;
  const Result<autorig::SkeletonTriangulation> none = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_FALSE(none.is_ok());
  EXPECT_EQ(none.status().code(), ErrorCode::kBadFormat);

  const Result<autorig::SkeletonTriangulation> empty =
      autorig::triangulate_skeleton(std::span<const RenderedView>{}, kLeft);
  ASSERT_FALSE(empty.is_ok());
  EXPECT_EQ(empty.status().code(), ErrorCode::kBadFormat);
}

TEST(TriangulateSkeleton, TwoIdenticalViewsCannotTriangulate) {
  // Two detections from the same camera: every ray pair is parallel → kBadFormat, not a
  // made-up point.
  Scene s = synthetic_scene(1);
  s.views.push_back(s.views[0]);
  const Result<autorig::SkeletonTriangulation> t = autorig::triangulate_skeleton(s.views, kLeft);
  ASSERT_FALSE(t.is_ok());
  EXPECT_EQ(t.status().code(), ErrorCode::kBadFormat);
}

}  // namespace
}  // namespace splatrig
