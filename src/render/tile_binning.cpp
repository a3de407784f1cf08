// Depth sort (LSD radix on the float bits) and binning (counting sort on the tile).
#include "tile_binning.h"

#include <algorithm>
#include <array>
#include <bit>
#include <utility>

#include "splatrig/core/parallel_for.h"
#include "splatrig/core/radix_sort.h"
#include "workers.h"

namespace splatrig::render::cpu {

namespace {

constexpr std::size_t kMinSplatsPerChunk = 8192;

template <class Fn>
void for_each_tile(const TileRect& r, int tiles_x, const Fn& fn) {
  for (std::size_t ty = r.y0; ty < r.y1; ++ty)
    for (std::size_t tx = r.x0; tx < r.x1; ++tx) fn(ty * static_cast<std::size_t>(tiles_x) + tx);
}

}  // namespace

bool bin_and_sort(std::span<const TileRect> rects, std::span<const Splat2D> splats, int tiles_x,
                  int tiles_y, int workers, std::size_t max_entries, TileBins* bins) {
  const std::size_t tiles = static_cast<std::size_t>(tiles_x) * static_cast<std::size_t>(tiles_y);

  // Visible splats in Gaussian order with the bits of their (positive) depth: the keys' low half.
  bins->keys.clear();
  bins->order.clear();
  for (std::size_t i = 0; i < rects.size(); ++i)
    if (rects[i].count() > 0) {
      bins->keys.push_back(std::bit_cast<std::uint32_t>(splats[i].depth_cam));
      bins->order.push_back(static_cast<std::uint32_t>(i));
    }
  splatrig::detail::radix_sort(bins->keys, bins->order, bins->keys_tmp, bins->order_tmp);

  const std::size_t visible = bins->order.size();
  bins->sorted_splats.resize(visible);
  bins->sorted_rects.resize(visible);
  splatrig::detail::parallel_for(visible, workers, kMinSplatsPerChunk,
                                 [&](std::size_t begin, std::size_t end) {
                                   for (std::size_t j = begin; j < end; ++j) {
                                     bins->sorted_splats[j] = splats[bins->order[j]];
                                     bins->sorted_rects[j] = rects[bins->order[j]];
                                   }
                                 });

  // Counting sort by tile, stable: contiguous chunks of the depth order, one per worker, with
  // cursors laid out tile-major over chunks, so each tile lists its splats in depth order.
  const int chunks = static_cast<int>(
      std::clamp<std::size_t>(visible / kMinSplatsPerChunk, 1, static_cast<std::size_t>(workers)));
  auto chunk_begin = [&](int c) {
    return visible * static_cast<std::size_t>(c) / static_cast<std::size_t>(chunks);
  };
  bins->cursor.assign(static_cast<std::size_t>(chunks) * tiles, 0);
  run_workers(chunks, [&](int c) {
    std::size_t* count = bins->cursor.data() + static_cast<std::size_t>(c) * tiles;
    for (std::size_t j = chunk_begin(c), end = chunk_begin(c + 1); j < end; ++j)
      for_each_tile(bins->sorted_rects[j], tiles_x, [&](std::size_t t) { ++count[t]; });
  });
  bins->tile_begin.resize(tiles + 1);
  std::size_t total = 0;
  for (std::size_t t = 0; t < tiles; ++t) {
    bins->tile_begin[t] = total;
    for (int c = 0; c < chunks; ++c) total += std::exchange(bins->cursor[c * tiles + t], total);
  }
  bins->tile_begin[tiles] = total;
  if (total > max_entries) return false;

  bins->tile_lists.resize(total);
  run_workers(chunks, [&](int c) {
    std::size_t* cursor = bins->cursor.data() + static_cast<std::size_t>(c) * tiles;
    for (std::size_t j = chunk_begin(c), end = chunk_begin(c + 1); j < end; ++j)
      for_each_tile(bins->sorted_rects[j], tiles_x, [&](std::size_t t) {
        bins->tile_lists[cursor[t]++] = static_cast<std::uint32_t>(j);
      });
  });
  return true;
}

}  // namespace splatrig::render::cpu
