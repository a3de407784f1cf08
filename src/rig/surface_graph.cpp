// Surface patches by a neighbour graph on a uniform grid, joined with union-find (surface_graph.h).
#include "surface_graph.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "splatrig/core/parallel_for.h"
#include "splatrig/core/sh.h"

namespace splatrig::rig::detail {

namespace {

constexpr std::size_t kMinPerThread = 4096;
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

// A neighbour candidate: its squared distance, Gaussian index and slot in the sorted arrays;
// ordered by (distance, index).
struct Candidate {
  float d2;
  std::uint32_t index, slot;
  bool operator<(const Candidate& o) const { return d2 != o.d2 ? d2 < o.d2 : index < o.index; }
};

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

SurfaceGraph surface_graph(std::span<const float> pos, std::span<const float> normal,
                           std::span<const std::uint8_t> flat, std::span<const float> sh_dc,
                           std::span<const CutDisk> cuts, const SurfaceGraphOptions& o) {
  const std::size_t n = pos.size() / 3;
  // Colours compared in band-0 coefficients: a step of max_colour_step in sRGB is this much.
  const float max_dc_step = o.max_colour_step / static_cast<float>(kShC0);
  const bool colours = !sh_dc.empty();
  const int k_max = std::clamp(o.neighbours, 1, kMaxNeighbours);
  // Grid of the flat Gaussians (the others join nothing), cells of half the radius, sorted by
  // cell key: each cell a range of the sorted arrays, positions copied in that order so that a
  // neighbourhood is scanned from contiguous memory. Keys of cells next along z are consecutive,
  // so the kReach * 2 + 1 cells of one (x, y) row are one range.
  const float cell = 0.5f * o.radius_m;
  constexpr std::int32_t kReach = 2;  // cells each side: 2 half-radius cells cover the radius
  const auto cell_of = [&](const float* p, int a) {
    return static_cast<std::int32_t>(std::floor(p[a] / cell));
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;  // (cell key, Gaussian)
  for (std::size_t i = 0; i < n; ++i) {
    if (!flat[i]) continue;
    const float* p = &pos[3 * i];
    keyed.emplace_back(cell_key(cell_of(p, 0), cell_of(p, 1), cell_of(p, 2)),
                       static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  const std::size_t m = keyed.size();
  std::vector<std::uint32_t> order(m);
  std::vector<float> sorted_pos(3 * m), sorted_normal(3 * m);
  std::vector<std::uint64_t> cell_keys;   // unique, ascending
  std::vector<std::uint32_t> cell_start;  // into the sorted arrays; one past the end last
  for (std::size_t q = 0; q < m; ++q) {
    order[q] = keyed[q].second;
    for (std::size_t a = 0; a < 3; ++a) {
      sorted_pos[3 * q + a] = pos[3 * order[q] + a];
      sorted_normal[3 * q + a] = normal[3 * order[q] + a];
    }
    if (q == 0 || keyed[q].first != keyed[q - 1].first) {
      cell_keys.push_back(keyed[q].first);
      cell_start.push_back(static_cast<std::uint32_t>(q));
    }
  }
  cell_start.push_back(static_cast<std::uint32_t>(m));
  keyed = {};
  // Per Gaussian its k nearest flat neighbours within the radius (ties to the lower index), then
  // the joins among them; cell by cell. Cells come in key order, and so does each row of their
  // neighbourhoods (a translation keeps the order of the keys), so every row's range is found by
  // moving a cursor forwards: a walk over the cells per row, no search per cell. Rows nearest
  // the cell first, so that the k nearest fill early and later candidates are mostly refused.
  std::vector<std::uint32_t> join(n * static_cast<std::size_t>(k_max), kNoJoin);
  const float r2 = o.radius_m * o.radius_m;
  constexpr std::size_t kRows = (2 * kReach + 1) * (2 * kReach + 1);
  std::array<std::array<std::int32_t, 2>, kRows> row_offset{};
  {
    std::size_t r = 0;
    for (std::int32_t dx = -kReach; dx <= kReach; ++dx)
      for (std::int32_t dy = -kReach; dy <= kReach; ++dy) row_offset[r++] = {dx, dy};
    std::stable_sort(row_offset.begin(), row_offset.end(), [](const auto& a, const auto& b) {
      return a[0] * a[0] + a[1] * a[1] < b[0] * b[0] + b[1] * b[1];
    });
  }
  const std::size_t cells = cell_keys.size();
  splatrig::detail::parallel_for(
      cells, o.thread_count, kMinPerThread / 8, [&](std::size_t cell_begin, std::size_t cell_end) {
        std::array<Candidate, kMaxNeighbours> best{};
        std::array<std::pair<std::uint32_t, std::uint32_t>, kRows> rows{};
        std::array<std::size_t, kRows> lo_cursor{}, hi_cursor{};
        for (std::size_t c = cell_begin; c < cell_end; ++c) {
          const float* p0 = &sorted_pos[3 * static_cast<std::size_t>(cell_start[c])];
          const std::int32_t cx = cell_of(p0, 0), cy = cell_of(p0, 1), cz = cell_of(p0, 2);
          for (std::size_t r = 0; r < kRows; ++r) {
            const std::uint64_t lo =
                cell_key(cx + row_offset[r][0], cy + row_offset[r][1], cz - kReach);
            const std::uint64_t hi =
                cell_key(cx + row_offset[r][0], cy + row_offset[r][1], cz + kReach);
            std::size_t& a = lo_cursor[r];
            std::size_t& b = hi_cursor[r];
            if (c == cell_begin) {
              a = static_cast<std::size_t>(
                  std::lower_bound(cell_keys.begin(), cell_keys.end(), lo) - cell_keys.begin());
              b = a;
            }
            while (a < cells && cell_keys[a] < lo) ++a;
            b = std::max(a, b);
            while (b < cells && cell_keys[b] <= hi) ++b;
            rows[r] = {cell_start[a], cell_start[b]};
          }
          for (std::uint32_t s_i = cell_start[c]; s_i < cell_start[c + 1]; ++s_i) {
            const std::uint32_t i = order[s_i];
            const float* p = &sorted_pos[3 * static_cast<std::size_t>(s_i)];
            // The k nearest within the radius by (distance, index), kept sorted by insertion:
            // the rows come nearest first, so the k-th distance soon shrinks and most later
            // candidates are refused by one comparison.
            int found = 0;
            for (const auto& [lo, hi] : rows)
              for (std::uint32_t s = lo; s < hi; ++s) {
                const float* q = &sorted_pos[3 * static_cast<std::size_t>(s)];
                const float ex = q[0] - p[0], ey = q[1] - p[1], ez = q[2] - p[2];
                const Candidate cand{ex * ex + ey * ey + ez * ez, order[s], s};
                if (found == k_max ? !(cand < best[static_cast<std::size_t>(k_max - 1)])
                                   : !(cand.d2 < r2))
                  continue;
                if (s == s_i) continue;
                int at = found == k_max ? k_max - 1 : found++;
                for (; at > 0 && cand < best[static_cast<std::size_t>(at - 1)]; --at)
                  best[static_cast<std::size_t>(at)] = best[static_cast<std::size_t>(at - 1)];
                best[static_cast<std::size_t>(at)] = cand;
              }
            const float* np = &sorted_normal[3 * static_cast<std::size_t>(s_i)];
            int kept = 0;
            for (int b = 0; b < found; ++b) {
              const Candidate& cand = best[static_cast<std::size_t>(b)];
              const std::uint32_t j = cand.index;
              const float* q = &sorted_pos[3 * static_cast<std::size_t>(cand.slot)];
              const float* nq = &sorted_normal[3 * static_cast<std::size_t>(cand.slot)];
              const float vx = q[0] - p[0], vy = q[1] - p[1], vz = q[2] - p[2];
              if (std::fabs(np[0] * vx + np[1] * vy + np[2] * vz) >= o.plane_tolerance_m) continue;
              if (std::fabs(nq[0] * vx + nq[1] * vy + nq[2] * vz) >= o.plane_tolerance_m) continue;
              if (std::fabs(np[0] * nq[0] + np[1] * nq[1] + np[2] * nq[2]) < o.normal_cos) continue;
              if (colours) {
                const float* ci = &sh_dc[3 * static_cast<std::size_t>(i)];
                const float* cj = &sh_dc[3 * static_cast<std::size_t>(j)];
                if (std::fabs(ci[0] - cj[0]) > max_dc_step ||
                    std::fabs(ci[1] - cj[1]) > max_dc_step ||
                    std::fabs(ci[2] - cj[2]) > max_dc_step)
                  continue;
              }
              bool cut = false;
              for (const CutDisk& d : cuts) cut = cut || crosses(d, p, q);
              if (cut) continue;
              join[static_cast<std::size_t>(i) * static_cast<std::size_t>(k_max) +
                   static_cast<std::size_t>(kept++)] = j;
            }
          }
        }
      });
  SurfaceGraph g;
  g.k = k_max;
  g.join = std::move(join);
  return g;
}

std::vector<std::uint32_t> surface_components(const SurfaceGraph& g) {
  const std::size_t n = g.size(), k = static_cast<std::size_t>(g.k);
  // Union by the smaller index: every root is its component's smallest Gaussian.
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t b = 0; b < k; ++b) {
      const std::uint32_t j = g.join[i * k + b];
      if (j == kNoJoin) break;
      const std::uint32_t ri = find(parent, static_cast<std::uint32_t>(i)), rj = find(parent, j);
      if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
    }
  for (std::size_t i = 0; i < n; ++i) parent[i] = find(parent, static_cast<std::uint32_t>(i));
  return parent;
}

}  // namespace splatrig::rig::detail
