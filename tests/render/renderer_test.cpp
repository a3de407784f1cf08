// The tiled renderer against the brute-force reference on random scenes (bit for bit),
// thread-count determinism, and analytic checks: one isotropic Gaussian's footprint and peak, SH
// colour against eval_sh in the view direction, and invariance under rotating cloud and camera
// together.
#include "splatrig/render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "splatrig/core/sh.h"
#include "splatrig/core/synthetic_cloud.h"
#include "splatrig/core/transform.h"
#include "test_support.h"

namespace splatrig::render {
namespace {

using testing::TestRng;

// Where the geometry itself changes (rotating cloud and camera together): one 8-bit step.
constexpr float kTolerance = 1.0f / 255.0f;

// A camera at the origin looking down +z (identity rotation, 90° horizontal field of view).
Camera axis_camera(int width = 64, int height = 64) {
  return look_at({0, 0, 0}, {0, 0, 1}, {0, -1, 0}, width, height, 0.5 * width);
}

// Up to 200 Gaussians in front of the axis camera, from sub-pixel to wider than a tile, some
// straddling or behind the camera plane (z in [−0.6, 4]), random opacity and SH.
GaussianCloud random_scene(std::size_t n, int degree, std::uint64_t seed) {
  TestRng rng{seed};
  GaussianCloud c;
  c.sh_degree = degree;
  c.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float z = rng.f(-0.6, 4.0);
    const float spread = std::max(std::abs(z), 0.3f) * 1.2f;
    c.pos[i * 3 + 0] = rng.f(-spread, spread);
    c.pos[i * 3 + 1] = rng.f(-spread, spread);
    c.pos[i * 3 + 2] = z;
    for (int a = 0; a < 3; ++a) c.log_scale[i * 3 + a] = rng.f(-5.5, -1.8);
    for (int a = 0; a < 4; ++a) c.quat_wxyz[i * 4 + a] = rng.f(-1, 1);
    c.opacity_logit[i] = rng.f(-4, 6);
    for (int a = 0; a < 3; ++a) c.sh_dc[i * 3 + a] = rng.f(-1.8, 1.8);
  }
  for (float& v : c.sh_rest) v = rng.f(-0.5, 0.5);
  return c;
}

float max_difference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  float worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

// Values whose bits differ (the tiled renderer and the reference must agree exactly).
std::size_t differing_bits(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    n += std::bit_cast<std::uint32_t>(a[i]) != std::bit_cast<std::uint32_t>(b[i]) ? 1 : 0;
  return n;
}

double covered_fraction(const Frame& f) {
  return static_cast<double>(
             std::count_if(f.alpha.begin(), f.alpha.end(), [](float a) { return a > 0.5f; })) /
         static_cast<double>(f.alpha.size());
}

Frame render_or_die(Renderer& renderer, const GaussianCloud& cloud, const Camera& camera,
                    const RenderOptions& options = {}) {
  Frame frame;
  const Status s = renderer.render(cloud, camera, options, &frame);
  EXPECT_TRUE(s) << s.to_string();
  return frame;
}

TEST(RendererTest, TiledMatchesBruteForceReference) {
  Renderer renderer;
  for (int degree = 0; degree <= 3; ++degree)
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE("degree " + std::to_string(degree) + " seed " + std::to_string(seed));
      const GaussianCloud cloud = random_scene(200, degree, seed * 7 + degree);
      RenderOptions options;
      options.want_depth = true;
      options.background = {0.2f, 0.4f, 0.9f};
      const Camera camera = axis_camera(64, 64);
      Frame tiled = render_or_die(renderer, cloud, camera, options);
      Frame reference;
      ASSERT_TRUE(render_reference(cloud, camera, options, &reference));
      EXPECT_EQ(differing_bits(tiled.rgb, reference.rgb), 0u)
          << "max difference " << max_difference(tiled.rgb, reference.rgb);
      EXPECT_EQ(differing_bits(tiled.alpha, reference.alpha), 0u)
          << "max difference " << max_difference(tiled.alpha, reference.alpha);
      EXPECT_EQ(differing_bits(tiled.depth, reference.depth), 0u)
          << "max difference " << max_difference(tiled.depth, reference.depth);
      EXPECT_GT(covered_fraction(tiled), 0.05) << "the scene should not be empty";
      EXPECT_GT(renderer.last_timings().fragments, 0u);
    }
}

TEST(RendererTest, OddSizesMatchReference) {
  // Partial tiles at the right and bottom edges, an off-centre principal point.
  Renderer renderer;
  const GaussianCloud cloud = random_scene(150, 2, 99);
  Camera camera = axis_camera(53, 37);
  camera.cx = 20.25;
  camera.cy = 22.5;
  const Frame tiled = render_or_die(renderer, cloud, camera);
  Frame reference;
  ASSERT_TRUE(render_reference(cloud, camera, {}, &reference));
  EXPECT_EQ(differing_bits(tiled.rgb, reference.rgb), 0u)
      << "max difference " << max_difference(tiled.rgb, reference.rgb);
  EXPECT_EQ(differing_bits(tiled.alpha, reference.alpha), 0u)
      << "max difference " << max_difference(tiled.alpha, reference.alpha);
}

TEST(RendererTest, ThreadCountDoesNotChangeABit) {
  const GaussianCloud cloud = make_synthetic_cloud({.count = 20000, .sh_degree = 3, .seed = 5});
  const Camera camera = view_camera(cloud, View::kFront, {.width = 250, .height = 190});
  std::vector<Frame> frames;
  for (int threads : {1, 2, 7}) {
    Renderer renderer;
    RenderOptions options;
    options.thread_count = threads;
    options.want_depth = true;
    frames.push_back(render_or_die(renderer, cloud, camera, options));
  }
  EXPECT_GT(covered_fraction(frames[0]), 0.05);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].rgb, frames[0].rgb);
    EXPECT_EQ(frames[i].alpha, frames[0].alpha);
    EXPECT_EQ(frames[i].depth, frames[0].depth);
  }
}

// One isotropic Gaussian on the optical axis: J = diag(f/z, f/z), so Σ_2D = ((f·s/z)² + 0.3)·I.
TEST(RendererTest, IsotropicGaussianFootprintAndPeak) {
  const double f = 40, z = 2, s = 0.1;
  GaussianCloud cloud;
  cloud.resize(1);
  cloud.pos = {0, 0, static_cast<float>(z)};
  for (float& v : cloud.log_scale) v = static_cast<float>(std::log(s));
  cloud.quat_wxyz = {1, 0, 0, 0};
  cloud.opacity_logit = {1.5f};
  cloud.sh_dc = {1, 0, -1};
  Camera camera = axis_camera(64, 64);
  camera.fx = camera.fy = f;
  camera.cx = camera.cy = 32.5;  // the mean lands on the centre of pixel (32, 32)

  Renderer renderer;
  const Frame frame = render_or_die(renderer, cloud, camera);
  const double opacity = 1.0 / (1.0 + std::exp(-1.5));
  const double sigma2 = std::pow(f * s / z, 2) + 0.3;
  const double colour[3] = {1 * kShC0 + 0.5, 0.5, std::max(0.0, -1 * kShC0 + 0.5)};
  int covered = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double r2 = (x - 32) * (x - 32) + (y - 32) * (y - 32);
      const double alpha = opacity * std::exp(-0.5 * r2 / sigma2);
      const bool inside = r2 <= 9 * sigma2 && alpha >= 1.0 / 255;
      const double expected = inside ? alpha : 0.0;
      const std::size_t p = static_cast<std::size_t>(y) * 64 + x;
      ASSERT_NEAR(frame.alpha[p], expected, 2e-6) << "pixel " << x << "," << y;
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(frame.rgb[p * 3 + c], expected * colour[c], 2e-6);
      covered += inside;
    }
  EXPECT_FLOAT_EQ(frame.alpha[32 * 64 + 32], static_cast<float>(opacity));
  // The footprint is the 3σ disc: about π·9σ² pixels.
  EXPECT_NEAR(covered, 3.14159 * 9 * sigma2, 0.05 * 3.14159 * 9 * sigma2);
  EXPECT_EQ(renderer.last_timings().fragments, static_cast<std::size_t>(covered));
}

TEST(RendererTest, ShColourFollowsTheViewDirection) {
  for (int degree = 1; degree <= 3; ++degree) {
    GaussianCloud cloud = random_scene(1, degree, 40 + degree);
    cloud.pos = {0.3f, -0.2f, 0.1f};
    for (float& v : cloud.log_scale) v = -3.0f;
    cloud.opacity_logit = {8.0f};  // alpha clamps at 0.99 at the centre
    const Eigen::Vector3d mean(0.3, -0.2, 0.1);
    std::vector<std::array<float, 3>> seen;
    for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.3, -0.2, 3.1), Eigen::Vector3d(2.5, 1, -1),
                                       Eigen::Vector3d(-2, 2, 0.5), Eigen::Vector3d(0.1, -3, 0)}) {
      // Odd size: the principal point (16.5, 16.5) is a pixel centre, where the mean projects.
      const Camera camera = look_at(eye, mean, Eigen::Vector3d(0, 1, 0.1), 33, 33, 30);
      Renderer renderer;
      const Frame frame = render_or_die(renderer, cloud, camera);
      const Eigen::Vector3d dir = (mean - eye).normalized();
      const std::array<float, 3> expected = eval_sh_color(
          degree, cloud.sh_dc.data(), cloud.sh_rest.data(),
          {static_cast<float>(dir.x()), static_cast<float>(dir.y()), static_cast<float>(dir.z())});
      const std::size_t p = 16 * 33 + 16;
      ASSERT_FLOAT_EQ(frame.alpha[p], 0.99f);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(frame.rgb[p * 3 + c], 0.99f * expected[c], 1e-5f);
      seen.push_back({frame.rgb[p * 3], frame.rgb[p * 3 + 1], frame.rgb[p * 3 + 2]});
    }
    float spread = 0;
    for (const auto& c : seen)
      for (int k = 0; k < 3; ++k) spread = std::max(spread, std::abs(c[k] - seen[0][k]));
    EXPECT_GT(spread, 0.02f) << "degree " << degree << ": the colour should depend on the view";
  }
}

TEST(RendererTest, RotatingCloudAndCameraTogetherChangesNothing) {
  GaussianCloud cloud = random_scene(200, 3, 11);
  const Camera camera = axis_camera(96, 80);
  Renderer renderer;
  const Frame before = render_or_die(renderer, cloud, camera);

  const Similarity xf = rotation_about(Eigen::Vector3d(0.4, -1, 0.3), 71).value();
  ASSERT_TRUE(apply_similarity(cloud, xf));
  Camera rotated = camera;
  rotated.rotation_cam_world = camera.rotation_cam_world * xf.rotation.transpose();
  const Frame after = render_or_die(renderer, cloud, rotated);
  EXPECT_GT(covered_fraction(before), 0.05);
  EXPECT_LE(max_difference(before.rgb, after.rgb), kTolerance);
  EXPECT_LE(max_difference(before.alpha, after.alpha), kTolerance);
}

TEST(RendererTest, LowerShDegreeOptionDropsTheHigherBands) {
  const GaussianCloud cloud = random_scene(120, 3, 3);
  GaussianCloud dc_only = cloud;
  dc_only.sh_degree = 0;
  dc_only.sh_rest.clear();
  Renderer renderer;
  RenderOptions options;
  options.sh_degree = 0;
  const Frame limited = render_or_die(renderer, cloud, axis_camera(), options);
  const Frame plain = render_or_die(renderer, dc_only, axis_camera());
  EXPECT_EQ(limited.rgb, plain.rgb);
}

TEST(RendererTest, CullsGaussiansBehindTheCameraAndNonFiniteOnes) {
  GaussianCloud cloud = random_scene(3, 1, 8);
  cloud.pos = {0,
               0,
               -1,  // behind
               std::numeric_limits<float>::quiet_NaN(),
               0,
               2,  // NaN position
               0,
               0,
               2};
  cloud.log_scale[6] = std::numeric_limits<float>::infinity();  // infinite scale
  Renderer renderer;
  RenderOptions options;
  options.background = {0.25f, 0.5f, 0.75f};
  const Frame frame = render_or_die(renderer, cloud, axis_camera(), options);
  for (std::size_t p = 0; p < frame.alpha.size(); ++p) {
    ASSERT_EQ(frame.alpha[p], 0.0f);
    ASSERT_EQ(frame.rgb[p * 3 + 1], 0.5f);
  }
  EXPECT_EQ(renderer.last_timings().visible, 0u);
}

TEST(RendererTest, EmptyCloudGivesTheBackground) {
  Renderer renderer;
  RenderOptions options;
  options.background = {1, 0, 0.5f};
  options.want_depth = true;
  const Frame frame = render_or_die(renderer, GaussianCloud{}, axis_camera(20, 10), options);
  ASSERT_EQ(frame.width, 20);
  ASSERT_EQ(frame.height, 10);
  ASSERT_EQ(frame.rgb.size(), 600u);
  for (std::size_t p = 0; p < 200; ++p) {
    EXPECT_EQ(frame.rgb[p * 3], 1.0f);
    EXPECT_EQ(frame.rgb[p * 3 + 2], 0.5f);
    EXPECT_EQ(frame.alpha[p], 0.0f);
    EXPECT_EQ(frame.depth[p], 0.0f);
  }
}

TEST(RendererTest, DepthIsTheWeightedMeanCameraZ) {
  GaussianCloud cloud = random_scene(1, 0, 2);
  cloud.pos = {0, 0, 2.5f};
  for (float& v : cloud.log_scale) v = -2.0f;
  Renderer renderer;
  RenderOptions options;
  options.want_depth = true;
  const Frame frame = render_or_die(renderer, cloud, axis_camera(), options);
  EXPECT_NEAR(frame.depth[32 * 64 + 32], 2.5f, 1e-5f);
  EXPECT_EQ(frame.depth[0], 0.0f);
  options.want_depth = false;
  Frame again = frame;
  ASSERT_TRUE(renderer.render(cloud, axis_camera(), options, &again));
  EXPECT_TRUE(again.depth.empty());
}

TEST(RendererTest, FrameBuffersAreReusedBetweenFrames) {
  const GaussianCloud cloud = random_scene(100, 1, 4);
  Renderer renderer;
  Frame frame;
  ASSERT_TRUE(renderer.render(cloud, axis_camera(), {}, &frame));
  const float* rgb = frame.rgb.data();
  ASSERT_TRUE(renderer.render(cloud, axis_camera(), {}, &frame));
  EXPECT_EQ(frame.rgb.data(), rgb);
}

TEST(RendererTest, RejectsInvalidArguments) {
  Renderer renderer;
  Frame frame;
  Camera bad = axis_camera();
  bad.fx = 0;
  EXPECT_EQ(renderer.render(GaussianCloud{}, bad, {}, &frame).code(), ErrorCode::kUsage);
  EXPECT_EQ(render_reference(GaussianCloud{}, bad, {}, &frame).code(), ErrorCode::kUsage);
  RenderOptions options;
  options.near_z = 0;
  EXPECT_EQ(renderer.render(GaussianCloud{}, axis_camera(), options, &frame).code(),
            ErrorCode::kUsage);
  options = {};
  options.sh_degree = -2;
  EXPECT_EQ(renderer.render(GaussianCloud{}, axis_camera(), options, &frame).code(),
            ErrorCode::kUsage);
  options = {};
  options.background[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(renderer.render(GaussianCloud{}, axis_camera(), options, &frame).code(),
            ErrorCode::kUsage);
  GaussianCloud broken = random_scene(4, 1, 1);
  broken.sh_rest.pop_back();
  EXPECT_EQ(renderer.render(broken, axis_camera(), {}, &frame).code(), ErrorCode::kUsage);
  EXPECT_TRUE(frame.rgb.empty()) << "a failed render leaves the frame untouched";
}

TEST(RendererTest, ToImageClampsAndRounds) {
  Frame frame;
  frame.width = 2;
  frame.height = 1;
  frame.rgb = {-0.5f, 0.0f, 0.5f, 1.0f, 7.0f, std::numeric_limits<float>::quiet_NaN()};
  frame.alpha = {1, 1};
  const io::Image image = to_image(frame);
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.channels, 3);
  EXPECT_EQ(image.pixels, (std::vector<std::uint8_t>{0, 0, 128, 255, 255, 0}));
}

}  // namespace
}  // namespace splatrig::render
