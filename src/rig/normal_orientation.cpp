// Outward normals: open air on a voxel grid, then sign propagation over the surface graph
// (normal_orientation.h).
#include "normal_orientation.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numeric>
#include <utility>

#include "splatrig/core/parallel_for.h"

namespace splatrig::rig::detail {

namespace {

constexpr double kHintWeight = 0.1;     // a hint's vote, against 1 for a Gaussian that saw the air
constexpr std::size_t kDiscPoints = 8;  // marked around each flat Gaussian's centre
constexpr float kS = 0.707106781f;      // cos and sin of 45 degrees
constexpr float kCircle[kDiscPoints][2] = {{1, 0},  {kS, kS},   {0, 1},  {-kS, kS},
                                           {-1, 0}, {-kS, -kS}, {0, -1}, {kS, -kS}};
constexpr std::size_t kMaxCells = std::size_t{1} << 28;
constexpr std::size_t kMinPerThread = 4096;

// Root of i and i's sign parity relative to it; points the path at the root.
std::pair<std::uint32_t, std::uint8_t> find(std::vector<std::uint32_t>& parent,
                                            std::vector<std::uint8_t>& parity, std::uint32_t i) {
  std::uint32_t root = i;
  std::uint8_t p = 0;
  while (parent[root] != root) {
    p ^= parity[root];
    root = parent[root];
  }
  std::uint8_t q = p;  // parity of i to the root, then of each next node on the path
  while (parent[i] != root && parent[i] != i) {
    const std::uint32_t next = parent[i];
    const std::uint8_t own = parity[i];
    parent[i] = root;
    parity[i] = q;
    q ^= own;
    i = next;
  }
  return {root, p};
}

inline float dot3(const float* a, const float* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

std::vector<std::int8_t> open_side(std::span<const float> pos, std::span<const float> normal,
                                   std::span<const std::uint8_t> flat,
                                   std::span<const float> disc_radius, float voxel_m,
                                   int thread_count) {
  const std::size_t n = flat.size();
  std::vector<std::int8_t> out(n, 0);
  if (n == 0 || !(voxel_m > 0)) return out;
  std::array<float, 3> lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], pos[3 * i + a]);
      hi[a] = std::max(hi[a], pos[3 * i + a]);
    }
  // Free cells all around the cloud (past the discs and the probes), so that the border is air.
  std::array<long, 3> dim{};
  double cells = 1;
  for (std::size_t a = 0; a < 3; ++a) {
    lo[a] -= 4.0f * voxel_m;
    dim[a] = static_cast<long>(std::ceil((hi[a] - lo[a]) / voxel_m)) + 5;
    cells *= static_cast<double>(dim[a]);
  }
  if (!(cells <= static_cast<double>(kMaxCells))) return out;  // a cloud too big: untold
  const auto cell_of = [&](const float* p, long* c) {
    for (std::size_t a = 0; a < 3; ++a) {
      // floor(f) in [0, dim) exactly where f is; truncation is floor there.
      const float f = (p[a] - lo[a]) / voxel_m;
      if (!(f >= 0.0f && f < static_cast<float>(dim[a]))) return false;
      c[a] = static_cast<long>(f);
    }
    return true;
  };
  const auto index = [&](const long* c) {
    return static_cast<std::size_t>((c[0] * dim[1] + c[1]) * dim[2] + c[2]);
  };
  // 0 empty, 1 occupied, 2 air (empty and reachable from the border, 6-connected).
  std::vector<std::uint8_t> grid(static_cast<std::size_t>(cells), 0);
  // Threads mark cells concurrently: every mark is the same value, so the grid is the same.
  const auto mark = [&](const float* p) {
    long c[3];
    if (cell_of(p, c))
      std::atomic_ref<std::uint8_t>(grid[index(c)]).store(1, std::memory_order_relaxed);
  };
  splatrig::detail::parallel_for(
      n, thread_count, kMinPerThread, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          const float* p = &pos[3 * i];
          mark(p);
          if (!flat[i] || !(disc_radius[i] > 0.0f)) continue;
          // A flat Gaussian covers a disc: points on a circle around its centre, in its plane.
          const float* nn = &normal[3 * i];
          const std::size_t m = std::fabs(nn[0]) < 0.6f ? 0 : 1;  // an axis away from the normal
          float t1[3] = {-nn[m] * nn[0], -nn[m] * nn[1], -nn[m] * nn[2]};
          t1[m] += 1.0f;
          const float l = std::sqrt(dot3(t1, t1));
          for (float& v : t1) v /= l;
          const float t2[3] = {nn[1] * t1[2] - nn[2] * t1[1], nn[2] * t1[0] - nn[0] * t1[2],
                               nn[0] * t1[1] - nn[1] * t1[0]};
          for (std::size_t q = 0; q < kDiscPoints; ++q) {
            const float ca = kCircle[q][0] * disc_radius[i], sa = kCircle[q][1] * disc_radius[i];
            const float d[3] = {p[0] + ca * t1[0] + sa * t2[0], p[1] + ca * t1[1] + sa * t2[1],
                                p[2] + ca * t1[2] + sa * t2[2]};
            mark(d);
          }
        }
      });
  // The air: every empty cell joined to the grid's border layer, which the margin leaves empty
  // and so all air and joined. A flood fill from the empty cells next to the border layer then
  // never leaves the grid (no bounds checks); a border cell a disc reached (a huge disc) has the
  // fill start at a corner with bounds checks instead.
  const std::size_t d0 = static_cast<std::size_t>(dim[0]), d1 = static_cast<std::size_t>(dim[1]),
                    d2 = static_cast<std::size_t>(dim[2]);
  const std::size_t plane = d1 * d2;
  bool border_empty = d0 >= 3 && d1 >= 3 && d2 >= 3;
  std::vector<std::size_t> queue;
  // Calls f(cell) for every cell with a coordinate `at` or dim - 1 - at on some axis and all
  // within [at, dim - 1 - at].
  const auto shell = [&](std::size_t at, const auto& f) {
    for (std::size_t x = at; x + at < d0; ++x)
      for (std::size_t y = at; y + at < d1; ++y) {
        const bool side = x == at || x + at + 1 == d0 || y == at || y + at + 1 == d1;
        const std::size_t z_last = d2 - 1 - at,
                          step = side ? 1 : std::max<std::size_t>(z_last - at, 1);
        for (std::size_t z = at; z <= z_last; z += step) f((x * d1 + y) * d2 + z);
      }
  };
  if (border_empty) shell(0, [&](std::size_t v) { border_empty = border_empty && grid[v] == 0; });
  if (border_empty) {
    shell(0, [&](std::size_t v) { grid[v] = 2; });
    shell(1, [&](std::size_t v) {
      if (grid[v] != 0) return;
      grid[v] = 2;
      queue.push_back(v);
    });
    const std::size_t step[3] = {1, d2, plane};
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t v = queue[q];
      for (std::size_t a = 0; a < 3; ++a)
        for (const std::size_t w : {v - step[a], v + step[a]}) {
          if (grid[w] != 0) continue;
          grid[w] = 2;
          queue.push_back(w);
        }
    }
  } else {
    queue.push_back(0);  // a corner cell
    grid[0] = 2;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t v = queue[q];
      const long c[3] = {static_cast<long>(v / plane), static_cast<long>(v / d2 % d1),
                         static_cast<long>(v % d2)};
      for (std::size_t a = 0; a < 3; ++a)
        for (long s = -1; s <= 1; s += 2) {
          long d[3] = {c[0], c[1], c[2]};
          d[a] += s;
          if (d[a] < 0 || d[a] >= dim[a]) continue;
          const std::size_t w = index(d);
          if (grid[w] != 0) continue;
          grid[w] = 2;
          queue.push_back(w);
        }
    }
  }
  splatrig::detail::parallel_for(
      n, thread_count, kMinPerThread, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          if (!flat[i]) continue;
          bool air[2] = {false, false};
          for (std::size_t side = 0; side < 2; ++side)
            for (const float step : {1.0f, 2.0f}) {
              const float s = (side == 0 ? step : -step) * voxel_m;
              const float p[3] = {pos[3 * i] + s * normal[3 * i],
                                  pos[3 * i + 1] + s * normal[3 * i + 1],
                                  pos[3 * i + 2] + s * normal[3 * i + 2]};
              long c[3];
              if (!cell_of(p, c) || grid[index(c)] == 2) {
                air[side] = true;
                break;
              }
            }
          out[i] = air[0] == air[1] ? 0 : air[0] ? 1 : -1;
        }
      });
  return out;
}

std::size_t orient_normals(const SurfaceGraph& g, std::span<float> normal,
                           std::span<const std::uint8_t> flat, std::span<const std::int8_t> open,
                           std::span<const float> hint, std::vector<std::uint8_t>& sure) {
  const std::size_t n = flat.size(), k = static_cast<std::size_t>(g.k);
  sure.assign(n, 0);
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<std::uint8_t> parity(n, 0);
  for (std::size_t i = 0; i < n && g.size() == n; ++i)
    for (std::size_t b = 0; b < k; ++b) {
      const std::uint32_t j = g.join[i * k + b];
      if (j == kNoJoin) break;
      const std::uint8_t flip = dot3(&normal[3 * i], &normal[3 * j]) < 0.0f ? 1 : 0;
      const auto [ri, pi] = find(parent, parity, static_cast<std::uint32_t>(i));
      const auto [rj, pj] = find(parent, parity, j);
      if (ri == rj) continue;
      const std::uint32_t lo = std::min(ri, rj), hi = std::max(ri, rj);
      parent[hi] = lo;
      parity[hi] = static_cast<std::uint8_t>(pi ^ pj ^ flip);
    }
  // Per patch (root): the vote for its root's sign, and the votes of the members that saw air.
  std::vector<double> vote(n, 0.0), air_vote(n, 0.0), air_count(n, 0.0);
  std::vector<std::uint8_t> rel(n, 0);
  std::vector<std::uint32_t> root(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!flat[i]) continue;
    const auto [r, p] = find(parent, parity, static_cast<std::uint32_t>(i));
    root[i] = r;
    rel[i] = p;
    const double v = open[i] != 0 ? static_cast<double>(open[i]) : kHintWeight * hint[i];
    vote[r] += p ? -v : v;
    if (open[i] != 0) {
      air_vote[r] += p ? -open[i] : open[i];
      air_count[r] += 1.0;
    }
  }
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!flat[i]) continue;
    bool flip = open[i] < 0;
    if (open[i] == 0) {
      const std::uint32_t r = root[i];
      flip = (rel[i] != 0) != (vote[r] < 0.0);
      sure[i] =
          air_count[r] >= kSureVotes && std::fabs(air_vote[r]) >= kSureAgreement * air_count[r];
    } else {
      sure[i] = 1;
    }
    if (flip) {
      for (std::size_t a = 0; a < 3; ++a) normal[3 * i + a] = -normal[3 * i + a];
      ++flipped;
    }
  }
  return flipped;
}

}  // namespace splatrig::rig::detail
