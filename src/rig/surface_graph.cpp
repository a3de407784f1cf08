// Surface patches by a neighbour graph on a uniform grid, joined with union-find (surface_graph.h).
#include "surface_graph.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>
#include <utility>

#include "splatrig/core/parallel_for.h"
#include "splatrig/core/radix_sort.h"
#include "splatrig/core/sh.h"

namespace splatrig::rig::detail {

namespace {

constexpr std::size_t kMinPerThread = 4096;
constexpr int kMaxNeighbours = 16;
// The k nearest are first looked for within this share of the radius (on a surface sampled
// evenly, k = 10 lie within about half of a 3.5-spacing radius).
constexpr float kTight = 0.6f;
// A row of cells is skipped by its distance from the point less this much of a cell, so that
// rounding in the cell of a point never skips a row that holds a candidate.
constexpr float kGapSlack = 1e-3f;
// An offset from a cut disk's plane this large (metres) is clearly on its side: the product of
// two of them is far from float's underflow.
constexpr float kClearSide = 1e-15f;

constexpr std::int32_t kKeyHalfRange = 1 << 20;  // cell_key orders cells within +-this

inline std::uint64_t cell_key(std::int32_t x, std::int32_t y, std::int32_t z) {
  // 21 bits per axis, offset so that negative coordinates stay distinct.
  const auto f = [](std::int32_t v) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v + (1 << 20)) & 0x1FFFFFu);
  };
  return (f(x) << 42) | (f(y) << 21) | f(z);
}

// p's signed distance from d's plane.
float plane_offset(const CutDisk& d, const float* p) {
  float s = 0;
  for (int c = 0; c < 3; ++c)
    s += (p[c] - d.centre[static_cast<std::size_t>(c)]) * d.normal[static_cast<std::size_t>(c)];
  return s;
}

// Whether the segment p q passes through the disk.
bool crosses(const CutDisk& d, const float* p, const float* q) {
  const float sp = plane_offset(d, p), sq = plane_offset(d, q);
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
  // The flat Gaussians' cells, and their order by (cell key, index): a stable radix sort on the
  // cells' rank in the cloud's box of cells (x, then y, then z, as the keys order them).
  std::vector<std::uint32_t> order;
  std::vector<std::array<std::int32_t, 3>> cell_xyz;  // per entry of `order`, then sorted
  std::array<std::int32_t, 3> c_lo{INT32_MAX, INT32_MAX, INT32_MAX};
  std::array<std::int32_t, 3> c_hi{INT32_MIN, INT32_MIN, INT32_MIN};
  for (std::size_t i = 0; i < n; ++i) {
    if (!flat[i]) continue;
    const float* p = &pos[3 * i];
    const std::array<std::int32_t, 3> c = {cell_of(p, 0), cell_of(p, 1), cell_of(p, 2)};
    for (std::size_t a = 0; a < 3; ++a) {
      c_lo[a] = std::min(c_lo[a], c[a]);
      c_hi[a] = std::max(c_hi[a], c[a]);
    }
    order.push_back(static_cast<std::uint32_t>(i));
    cell_xyz.push_back(c);
  }
  const std::size_t m = order.size();
  {
    // The rank: the cell's place in the box of cells where every cell lies within the keys'
    // range (then the keys order the cells the same), else its key itself.
    bool boxed = m > 0;
    for (std::size_t a = 0; a < 3; ++a)
      boxed = boxed && c_lo[a] >= -kKeyHalfRange && c_hi[a] < kKeyHalfRange;
    const auto e1 = boxed ? static_cast<std::uint64_t>(c_hi[1] - c_lo[1] + 1) : 0,
               e2 = boxed ? static_cast<std::uint64_t>(c_hi[2] - c_lo[2] + 1) : 0;
    std::vector<std::uint64_t> rank(m), rank_tmp;
    std::vector<std::uint32_t> perm(m), perm_tmp;
    for (std::size_t q = 0; q < m; ++q) {
      const auto& c = cell_xyz[q];
      rank[q] = boxed ? (static_cast<std::uint64_t>(c[0] - c_lo[0]) * e1 +
                         static_cast<std::uint64_t>(c[1] - c_lo[1])) *
                                e2 +
                            static_cast<std::uint64_t>(c[2] - c_lo[2])
                      : cell_key(c[0], c[1], c[2]);
      perm[q] = static_cast<std::uint32_t>(q);
    }
    splatrig::detail::radix_sort(rank, perm, rank_tmp, perm_tmp);
    std::vector<std::uint32_t> sorted_order(m);
    std::vector<std::array<std::int32_t, 3>> sorted_cells(m);
    for (std::size_t q = 0; q < m; ++q) {
      sorted_order[q] = order[perm[q]];
      sorted_cells[q] = cell_xyz[perm[q]];
    }
    order.swap(sorted_order);
    cell_xyz.swap(sorted_cells);
  }
  std::vector<float> sorted_pos(3 * m), sorted_normal(3 * m), sorted_dc(colours ? 3 * m : 0);
  // The positions again, by axis (vectorised).
  std::array<std::vector<float>, 3> sorted_xyz{std::vector<float>(m), std::vector<float>(m),
                                               std::vector<float>(m)};
  splatrig::detail::parallel_for(m, o.thread_count, kMinPerThread,
                                 [&](std::size_t begin, std::size_t end) {
                                   for (std::size_t q = begin; q < end; ++q)
                                     for (std::size_t a = 0; a < 3; ++a) {
                                       sorted_pos[3 * q + a] = pos[3 * order[q] + a];
                                       sorted_xyz[a][q] = sorted_pos[3 * q + a];
                                       sorted_normal[3 * q + a] = normal[3 * order[q] + a];
                                       if (colours) sorted_dc[3 * q + a] = sh_dc[3 * order[q] + a];
                                     }
                                 });
  std::vector<std::uint64_t> cell_keys;   // unique, ascending
  std::vector<std::uint32_t> cell_start;  // into the sorted arrays; one past the end last
  for (std::size_t q = 0; q < m; ++q)
    if (q == 0 || cell_xyz[q] != cell_xyz[q - 1]) {
      cell_keys.push_back(cell_key(cell_xyz[q][0], cell_xyz[q][1], cell_xyz[q][2]));
      cell_start.push_back(static_cast<std::uint32_t>(q));
    }
  cell_start.push_back(static_cast<std::uint32_t>(m));
  cell_xyz = {};
  // The cut disks each Gaussian lies clearly on one side of (bit 2d above disk d's plane, 2d + 1
  // below; |offset| >= kClearSide, so that no product of two such offsets rounds to 0): a join
  // between two Gaussians on the same side of every disk crosses none (up to 32 disks).
  const std::size_t disks = cuts.size();
  std::vector<std::uint64_t> side(m, 0);
  std::uint64_t every_disk = 0;
  for (std::size_t d = 0; d < disks && disks <= 32; ++d) every_disk |= std::uint64_t{1} << (2 * d);
  splatrig::detail::parallel_for(
      m, o.thread_count, kMinPerThread, [&](std::size_t begin, std::size_t end) {
        for (std::size_t d = 0; d < disks; ++d)
          for (std::size_t q = begin; q < end; ++q) {
            const float v = plane_offset(cuts[d], &sorted_pos[3 * q]);
            if (d < 32 && std::fabs(v) >= kClearSide)
              side[q] |= std::uint64_t{1} << (2 * d + (v < 0.0f ? 1 : 0));
          }
      });
  // Per Gaussian its k nearest flat neighbours within the radius (ties to the lower index), then
  // the joins among them; cell by cell. Cells come in key order, and so does each row of their
  // neighbourhoods (a translation keeps the order of the keys), so every row's range is found by
  // moving a cursor forwards: a walk over the cells per row, no search per cell.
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
        std::vector<std::pair<float, std::uint32_t>> within(256);  // (squared distance, slot)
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
            // The k nearest within the radius by (distance, index). First only those within
            // kTight of the radius: rows that lie farther are skipped whole, and when at least
            // k are that near, they hold the k nearest; otherwise again within the radius.
            const float fx = p[0] - static_cast<float>(cx) * cell;  // in the cell, 0..cell
            const float fy = p[1] - static_cast<float>(cy) * cell;
            // Each row's squared distance from the point (its columns' gaps along x and y).
            std::array<float, 2 * kReach + 1> gap_x{}, gap_y{};
            for (std::int32_t d = -kReach; d <= kReach; ++d) {
              const auto gap = [&](float f) {
                const float g = d > 0   ? static_cast<float>(d) * cell - f
                                : d < 0 ? f - static_cast<float>(d + 1) * cell
                                        : 0.0f;
                return std::max(0.0f, g - kGapSlack * cell);
              };
              gap_x[static_cast<std::size_t>(d + kReach)] = gap(fx);
              gap_y[static_cast<std::size_t>(d + kReach)] = gap(fy);
            }
            std::array<float, kRows> row_gap2;
            for (std::size_t r = 0; r < kRows; ++r) {
              const float gx = gap_x[static_cast<std::size_t>(row_offset[r][0] + kReach)];
              const float gy = gap_y[static_cast<std::size_t>(row_offset[r][1] + kReach)];
              row_gap2[r] = gx * gx + gy * gy;
            }
            int found = 0;
            for (const float limit2 : {kTight * kTight * r2, r2}) {
              std::size_t count = 0;
              for (std::size_t r = 0; r < kRows; ++r) {
                if (row_gap2[r] >= limit2) continue;
                const std::uint32_t lo = rows[r].first, hi = rows[r].second;
                const std::size_t len = hi - lo;
                if (within.size() < count + len) within.resize(2 * (count + len));
                const float* x = sorted_xyz[0].data();
                const float* y = sorted_xyz[1].data();
                const float* z = sorted_xyz[2].data();
                for (std::uint32_t s = lo; s < hi; ++s) {
                  const float ex = x[s] - p[0], ey = y[s] - p[1], ez = z[s] - p[2];
                  const float d2 = ex * ex + ey * ey + ez * ez;
                  within[count] = {d2, s};
                  count += static_cast<std::size_t>((d2 < limit2) & (s != s_i));
                }
              }
              if (count < static_cast<std::size_t>(k_max) && limit2 < r2) continue;
              for (std::size_t u = 0; u < count; ++u) {
                const Candidate cand{within[u].first, order[within[u].second], within[u].second};
                if (found == k_max && !(cand < best[static_cast<std::size_t>(k_max - 1)])) continue;
                int at = found == k_max ? k_max - 1 : found++;
                for (; at > 0 && cand < best[static_cast<std::size_t>(at - 1)]; --at)
                  best[static_cast<std::size_t>(at)] = best[static_cast<std::size_t>(at - 1)];
                best[static_cast<std::size_t>(at)] = cand;
              }
              break;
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
                const float* ci = &sorted_dc[3 * static_cast<std::size_t>(s_i)];
                const float* cj = &sorted_dc[3 * static_cast<std::size_t>(cand.slot)];
                if (std::fabs(ci[0] - cj[0]) > max_dc_step ||
                    std::fabs(ci[1] - cj[1]) > max_dc_step ||
                    std::fabs(ci[2] - cj[2]) > max_dc_step)
                  continue;
              }
              const std::uint64_t same = side[s_i] & side[cand.slot];
              bool cut = false;
              if (disks > 32 || ((same | (same >> 1)) & every_disk) != every_disk)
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
