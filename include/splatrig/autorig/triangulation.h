// splatrig/autorig/triangulation.h — 3D joints from 2D landmarks in several exact views.
//
// Each landmark seen in a view is a ray from that camera's centre. A joint is the point nearest
// to its rays in the weighted least-squares sense (the linear "midpoint" triangulation: minimise
// Σ wᵥ |(I − dᵥdᵥᵀ)(X − Cᵥ)|²), with outlier rejection: the view with the largest reprojection
// error is dropped while more than two views remain and its error against the fit of the OTHER
// views (leave one out) is above the threshold — judged against a fit that includes it, an
// outlier spreads its error over every view and hides in the median when there are few. That
// can still end on two views that agree on a wrong point, so a consensus checks it: every pair
// of views gives a two-ray point, and when the views within outlier_px of the best-supported
// one (three or more) outweigh those within outlier_px of dropping's point, dropping starts
// again from them. A set of rays worse conditioned than two rays min_ray_angle_deg from
// parallel or opposite is never fitted (a front and a back view at one height fix no depth).
//
// Left and right: BlazePose labels the person's sides anatomically in front and back views alike,
// but now and then it takes a back for a front and swaps every pair. Given the body's facing,
// each view whose shoulders and hips project the wrong way round is relabelled (left ↔ right)
// before triangulating; views seen from the side, where the projection cannot tell, are
// relabelled when the swapped labels reproject better against the first pass.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "splatrig/autorig/view_set.h"
#include "splatrig/core/status.h"
#include "splatrig/render/camera.h"

namespace splatrig::autorig {

struct Observation {
  const render::Camera* camera = nullptr;  // required, valid
  Eigen::Vector2d xy_px = Eigen::Vector2d::Zero();
  double weight = 1;  // > 0
  int view = 0;       // the caller's index, reported back in TriangulatedPoint::used
};

struct TriangulationOptions {
  // A view is an outlier above max(outlier_px, outlier_median_factor · median error of the
  // other views), both against the fit without it; px are those of each view's own image.
  double outlier_px = 12;
  double outlier_median_factor = 3;
  double min_visibility = 0.5;  // landmark visibility a view needs to count (see below)
  // A set of rays must be as well conditioned as two rays this far from parallel and from
  // opposite (degrees); an outlier is only dropped when the views left still are.
  double min_ray_angle_deg = 20;
  // triangulate_skeleton: limb joints (11–16, 23–28) are triangulated again with each view's
  // weight times sin² of the angle between its ray and the limb (from the first pass).
  bool limb_foreshortening_weights = true;
};

struct TriangulatedPoint {
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  std::vector<int> used;  // view indices kept
  double rms_px = 0;      // reprojection error over the kept views
  bool ok = false;        // false: fewer than two usable rays, or too close to parallel
};

// One point from its observations (at least two with non-parallel rays, else ok = false).
TriangulatedPoint triangulate_point(std::span<const Observation> observations,
                                    const TriangulationOptions& options = {});

// The MediaPipe landmark that is the other side's twin (11 ↔ 12, 1 ↔ 4, ...; 0 is itself).
int mirror_landmark(int landmark);

struct SkeletonTriangulation {
  std::array<TriangulatedPoint, 33> joints{};  // file frame
  std::vector<bool> swapped;                   // per view: labels exchanged left ↔ right
  std::vector<bool> detected;                  // per view
  int detected_views = 0;
};

// All 33 landmarks from the detected views. left_world: the avatar's left (unit, from the
// facing: up × facing); it decides the relabelling described above. A landmark uses the views
// where its visibility is at least min_visibility, weighted by visibility; with fewer than two
// such views it uses every detected view. kBadFormat when fewer than two views detected a person
// or a body joint (11–32) could not be triangulated.
Result<SkeletonTriangulation> triangulate_skeleton(std::span<const RenderedView> views,
                                                   const Eigen::Vector3d& left_world,
                                                   const TriangulationOptions& options = {});

}  // namespace splatrig::autorig
