// The surface graph's neighbour search (private to rig, included from src/rig): its joins are the
// k nearest within the radius by (distance, index), as a brute-force search finds them, on clouds
// with duplicate points (ties), points on cell borders, sparse parts (fewer than k near) and
// negative coordinates; cut disks drop exactly the joins through them; and the same for every
// thread count.
#include "../../src/rig/surface_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

namespace splatrig::rig::detail {
namespace {

struct Cloud {
  std::vector<float> pos, normal;
  std::vector<std::uint8_t> flat;
  std::size_t size() const { return flat.size(); }
};

void add(Cloud& c, float x, float y, float z, bool flat = true) {
  c.pos.insert(c.pos.end(), {x, y, z});
  c.normal.insert(c.normal.end(), {0.0f, 0.0f, 1.0f});
  c.flat.push_back(flat ? 1 : 0);
}

// A bumpy sheet sampled at random (dense), a strip, duplicates, lines of points with few or no
// neighbours in reach, a grid of points exactly on cell borders (cells of radius / 2), some not
// flat.
Cloud test_cloud(float radius) {
  Cloud c;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  for (int i = 0; i < 6000; ++i) {
    const float x = u(rng), y = u(rng);
    add(c, x, y, 0.01f * std::sin(40.0f * x) * std::cos(30.0f * y), i % 17 != 0);
  }
  for (int i = 0; i < 300; ++i) add(c, 0.3f + u(rng), -0.3f + 0.02f * u(rng), 0.0f);
  for (int i = 0; i < 200; i += 2) {
    const float* p = &c.pos[3 * static_cast<std::size_t>(i)];
    add(c, p[0], p[1], p[2]);
  }
  for (int i = 0; i < 40; ++i) add(c, 0.6f, 0.006f * static_cast<float>(i), -0.2f);  // 2-3 near
  for (int i = 0; i < 40; ++i) add(c, -0.6f, 0.02f * static_cast<float>(i), 0.2f);   // none near
  const float cell = 0.5f * radius;
  for (int ix = -6; ix <= 6; ++ix)
    for (int iy = -6; iy <= 6; ++iy)
      add(c, -0.5f + static_cast<float>(ix) * cell, static_cast<float>(iy) * cell,
          static_cast<float>((ix + iy) % 3) * cell);
  return c;
}

// Every flat Gaussian's k nearest flat Gaussians within the radius, by (distance, index).
std::vector<std::uint32_t> brute_force(const Cloud& c, float radius, int k) {
  const std::size_t n = c.size();
  std::vector<std::uint32_t> join(n * static_cast<std::size_t>(k), kNoJoin);
  for (std::size_t i = 0; i < n; ++i) {
    if (!c.flat[i]) continue;
    std::vector<std::pair<float, std::uint32_t>> near;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || !c.flat[j]) continue;
      float d2 = 0;
      for (std::size_t a = 0; a < 3; ++a) {
        const float e = c.pos[3 * j + a] - c.pos[3 * i + a];
        d2 += e * e;
      }
      if (d2 < radius * radius) near.emplace_back(d2, static_cast<std::uint32_t>(j));
    }
    std::sort(near.begin(), near.end());
    for (std::size_t b = 0; b < near.size() && b < static_cast<std::size_t>(k); ++b)
      join[i * static_cast<std::size_t>(k) + b] = near[b].second;
  }
  return join;
}

TEST(SurfaceGraph, NeighboursAreTheKNearestWithinTheRadius) {
  constexpr float kRadius = 0.01f;
  const Cloud c = test_cloud(kRadius);
  SurfaceGraphOptions o;
  o.radius_m = kRadius;
  o.plane_tolerance_m = 1.0f;  // every join test passes: the joins are the neighbours
  o.normal_cos = -1.0f;
  for (const int k : {1, 4, 10, 16}) {
    o.neighbours = k;
    const SurfaceGraph g = surface_graph(c.pos, c.normal, c.flat, {}, {}, o);
    ASSERT_EQ(g.k, k);
    const std::vector<std::uint32_t> want = brute_force(c, kRadius, k);
    std::size_t differ = 0, full = 0, partial = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      bool same = true;
      for (std::size_t b = 0; b < static_cast<std::size_t>(k); ++b)
        same = same && g.join[i * static_cast<std::size_t>(k) + b] ==
                           want[i * static_cast<std::size_t>(k) + b];
      differ += !same;
      if (c.flat[i]) {
        const bool filled =
            want[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(k - 1)] != kNoJoin;
        full += filled;
        partial += !filled;
      }
    }
    EXPECT_EQ(differ, 0u) << "k = " << k;
    // The cloud has both: Gaussians with k neighbours in reach and Gaussians with fewer.
    EXPECT_GT(full, 1000u) << "k = " << k;
    EXPECT_GE(partial, 40u) << "k = " << k;
  }
}

// Where the segment p q meets the plane x = x0, its distance from (x0, y0, z0) (in the plane);
// -1 where it does not meet it.
double crossing_radius(const float* p, const float* q, double x0, double y0, double z0) {
  const double sp = p[0] - x0, sq = q[0] - x0;
  if (sp * sq > 0 || sp == sq) return -1;
  const double t = sp / (sp - sq);
  const double y = p[1] + t * (q[1] - p[1]) - y0, z = p[2] + t * (q[2] - p[2]) - z0;
  return std::sqrt(y * y + z * z);
}

TEST(SurfaceGraph, AStrayGaussianFarAwayChangesNoNeighbours) {
  // 10 km off: more cells away than the cell keys span, so the cells are ordered by key.
  constexpr float kRadius = 0.01f;
  Cloud c = test_cloud(kRadius);
  add(c, 1.0e4f, 0.0f, 0.0f);
  SurfaceGraphOptions o;
  o.radius_m = kRadius;
  o.plane_tolerance_m = 1.0f;
  o.normal_cos = -1.0f;
  const SurfaceGraph g = surface_graph(c.pos, c.normal, c.flat, {}, {}, o);
  EXPECT_EQ(g.join, brute_force(c, kRadius, g.k));
}

TEST(SurfaceGraph, CutDisksDropTheJoinsThroughThem) {
  constexpr float kRadius = 0.01f;
  const Cloud c = test_cloud(kRadius);
  SurfaceGraphOptions o;
  o.radius_m = kRadius;
  o.plane_tolerance_m = 1.0f;
  o.normal_cos = -1.0f;
  const SurfaceGraph all = surface_graph(c.pos, c.normal, c.flat, {}, {}, o);
  // Two disks across the sheet (x = 0.01 and x = -0.03, normals +-x), one far away.
  std::vector<CutDisk> cuts(3);
  cuts[0] = {{0.01f, 0.02f, 0.0f}, {1.0f, 0.0f, 0.0f}, 0.05f};
  cuts[1] = {{-0.03f, 0.0f, 0.0f}, {-1.0f, 0.0f, 0.0f}, 0.04f};
  cuts[2] = {{5.0f, 5.0f, 5.0f}, {0.0f, 1.0f, 0.0f}, 0.1f};
  const SurfaceGraph cut = surface_graph(c.pos, c.normal, c.flat, {}, cuts, o);
  const std::size_t k = static_cast<std::size_t>(all.k);
  std::size_t dropped = 0, kept = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::size_t b = 0;
    for (std::size_t a = 0; a < k && all.join[i * k + a] != kNoJoin; ++a) {
      const std::uint32_t j = all.join[i * k + a];
      const float* p = &c.pos[3 * i];
      const float* q = &c.pos[3 * static_cast<std::size_t>(j)];
      const double r0 = crossing_radius(p, q, 0.01, 0.02, 0.0);
      const double r1 = crossing_radius(p, q, -0.03, 0.0, 0.0);
      const bool through = (r0 >= 0 && r0 < 0.05) || (r1 >= 0 && r1 < 0.04);
      const bool near_rim = std::fabs(r0 - 0.05) < 1e-5 || std::fabs(r1 - 0.04) < 1e-5;
      const bool joined = b < k && cut.join[i * k + b] == j;
      if (joined) ++b;
      if (near_rim) continue;  // float and double may disagree
      EXPECT_EQ(joined, !through) << i << " -> " << j;
      dropped += through;
      kept += !through;
    }
    // The rest of the cut graph's row is empty: it keeps a subset of the joins, in order.
    EXPECT_TRUE(b == k || cut.join[i * k + b] == kNoJoin) << i;
  }
  EXPECT_GT(dropped, 500u);
  EXPECT_GT(kept, 10000u);
}

TEST(SurfaceGraph, SameJoinsForEveryThreadCount) {
  const Cloud c = test_cloud(0.01f);
  SurfaceGraphOptions o;
  o.radius_m = 0.01f;
  o.thread_count = 1;
  const SurfaceGraph one = surface_graph(c.pos, c.normal, c.flat, {}, {}, o);
  for (const int threads : {2, 3, 0}) {
    o.thread_count = threads;
    EXPECT_EQ(surface_graph(c.pos, c.normal, c.flat, {}, {}, o).join, one.join) << threads;
  }
}

}  // namespace
}  // namespace splatrig::rig::detail
