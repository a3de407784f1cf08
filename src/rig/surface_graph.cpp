// Surface patches by a neighbour graph on a uniform grid, joined with union-find (surface_graph.h).
#include "surface_graph.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "splatrig/core/parallel_for.h"

namespace splatrig::rig::detail {

namespace {

constexpr std::size_t kMinPerThread = 4096;
constexpr std::uint32_t kNone = 0xFFFFFFFFu;
constexpr int kMaxNeighbours = 16;

inline std::uint64_t cell_key(std::int32_t x, std::int32_t y, std::int32_t z) {
  // 21 bits per axis, offset so that negative coordinates stay distinct.
  const auto f = [](std::int32_t v) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v + (1 << 20)) & 0x1FFFFFu);
  };
  return (f(x) << 42) | (f(y) << 21) | f(z);
}

bool crosses(const CutDisk& d, const float* p, const float* q) {
  float sp = 0, sq = 0;
  for (int c = 0; c < 3; ++c) {
    sp += (p[c] - d.centre[static_cast<std::size_t>(c)]) * d.normal[static_cast<std::size_t>(c)];
    sq += (q[c] - d.centre[static_cast<std::size_t>(c)]) * d.normal[static_cast<std::size_t>(c)];
  }
  if (sp * sq > 0.0f || sp == sq) return false;
  const float t = sp / (sp - sq);
  float r2 = 0;
  float along = 0;
  std::array<float, 3> x{};
  for (int c = 0; c < 3; ++c) {
    x[static_cast<std::size_t>(c)] =
        p[c] + t * (q[c] - p[c]) - d.centre[static_cast<std::size_t>(c)];
    along += x[static_cast<std::size_t>(c)] * d.normal[static_cast<std::size_t>(c)];
  }
  for (int c = 0; c < 3; ++c) {
    const float e = x[static_cast<std::size_t>(c)] - along * d.normal[static_cast<std::size_t>(c)];
    r2 += e * e;
  }
  return r2 < d.radius * d.radius;
}

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

std::vector<std::uint32_t> surface_components(std::span<const float> pos,
                                              std::span<const float> normal,
                                              std::span<const std::uint8_t> flat,
                                              std::span<const CutDisk> cuts,
                                              const SurfaceGraphOptions& o) {
  const std::size_t n = pos.size() / 3;
  const float cell = o.radius_m;
  const int k_max = std::clamp(o.neighbours, 1, kMaxNeighbours);
  // Grid: Gaussians sorted by cell key; each cell a range.
  std::vector<std::uint64_t> key(n);
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = [&](int a) {
      return static_cast<std::int32_t>(std::floor(pos[3 * i + static_cast<std::size_t>(a)] / cell));
    };
    key[i] = cell_key(c(0), c(1), c(2));
  }
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return key[a] != key[b] ? key[a] < key[b] : a < b;
  });
  std::vector<std::uint64_t> sorted_key(n);
  for (std::size_t q = 0; q < n; ++q) sorted_key[q] = key[order[q]];
  const auto range_of = [&](std::uint64_t k) {
    const auto lo = std::lower_bound(sorted_key.begin(), sorted_key.end(), k);
    const auto hi = std::upper_bound(lo, sorted_key.end(), k);
    return std::pair<std::size_t, std::size_t>(static_cast<std::size_t>(lo - sorted_key.begin()),
                                               static_cast<std::size_t>(hi - sorted_key.begin()));
  };
  // Per Gaussian its k nearest flat neighbours within the radius, then the joins among them.
  std::vector<std::uint32_t> join(n * static_cast<std::size_t>(k_max), kNone);
  const float r2 = o.radius_m * o.radius_m;
  splatrig::detail::parallel_for(
      n, o.thread_count, kMinPerThread, [&](std::size_t begin, std::size_t end) {
        std::array<std::pair<float, std::uint32_t>, kMaxNeighbours> best{};
        for (std::size_t i = begin; i < end; ++i) {
          if (!flat[i]) continue;
          const float* p = &pos[3 * i];
          const auto ci = [&](int a) { return static_cast<std::int32_t>(std::floor(p[a] / cell)); };
          const std::int32_t cx = ci(0), cy = ci(1), cz = ci(2);
          int found = 0;
          for (std::int32_t dx = -1; dx <= 1; ++dx)
            for (std::int32_t dy = -1; dy <= 1; ++dy)
              for (std::int32_t dz = -1; dz <= 1; ++dz) {
                const auto [lo, hi] = range_of(cell_key(cx + dx, cy + dy, cz + dz));
                for (std::size_t s = lo; s < hi; ++s) {
                  const std::uint32_t j = order[s];
                  if (j == i || !flat[j]) continue;
                  const float* q = &pos[3 * static_cast<std::size_t>(j)];
                  const float ex = q[0] - p[0], ey = q[1] - p[1], ez = q[2] - p[2];
                  const float d2 = ex * ex + ey * ey + ez * ez;
                  if (d2 >= r2) continue;
                  const std::pair<float, std::uint32_t> cand(d2, j);
                  if (found < k_max) {
                    best[static_cast<std::size_t>(found++)] = cand;
                    std::push_heap(best.begin(), best.begin() + found);
                  } else if (cand < best[0]) {
                    std::pop_heap(best.begin(), best.begin() + found);
                    best[static_cast<std::size_t>(found - 1)] = cand;
                    std::push_heap(best.begin(), best.begin() + found);
                  }
                }
              }
          const float* np = &normal[3 * i];
          int kept = 0;
          for (int b = 0; b < found; ++b) {
            const std::uint32_t j = best[static_cast<std::size_t>(b)].second;
            const float* q = &pos[3 * static_cast<std::size_t>(j)];
            const float* nq = &normal[3 * static_cast<std::size_t>(j)];
            const float vx = q[0] - p[0], vy = q[1] - p[1], vz = q[2] - p[2];
            if (std::fabs(np[0] * vx + np[1] * vy + np[2] * vz) >= o.plane_tolerance_m) continue;
            if (std::fabs(nq[0] * vx + nq[1] * vy + nq[2] * vz) >= o.plane_tolerance_m) continue;
            if (std::fabs(np[0] * nq[0] + np[1] * nq[1] + np[2] * nq[2]) < o.normal_cos) continue;
            bool cut = false;
            for (const CutDisk& d : cuts) cut = cut || crosses(d, p, q);
            if (cut) continue;
            join[i * static_cast<std::size_t>(k_max) + static_cast<std::size_t>(kept++)] = j;
          }
        }
      });
  // Union by the smaller index: every root is its component's smallest Gaussian.
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::size_t i = 0; i < n; ++i)
    for (int b = 0; b < k_max; ++b) {
      const std::uint32_t j =
          join[i * static_cast<std::size_t>(k_max) + static_cast<std::size_t>(b)];
      if (j == kNone) break;
      const std::uint32_t ri = find(parent, static_cast<std::uint32_t>(i)), rj = find(parent, j);
      if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
    }
  for (std::size_t i = 0; i < n; ++i) parent[i] = find(parent, static_cast<std::uint32_t>(i));
  return parent;
}

}  // namespace splatrig::rig::detail
