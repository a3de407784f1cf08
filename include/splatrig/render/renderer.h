// splatrig/render/renderer.h — the 3DGS rasterizer (Kerbl et al. 2023) behind one interface.
//
// Stages, each a plain job with its own timing, so that a CUDA backend can slot in behind the
// same Renderer later: preprocess (project means, EWA 2D covariance with the 0.3 px dilation,
// conic, footprint box, SH colour in the camera-to-Gaussian direction) → sort and bin (16×16
// tiles, in the order of INRIA's 64-bit keys: tile id high, depth bits low) → blend (front to
// back per tile). The Renderer owns its arenas and reuses them between frames: after the first
// frame of a size and Gaussian count, rendering allocates nothing but the worker threads
// (unless a later view needs more tile entries than any before).
//
// The maths is the INRIA forward pass (diff-gaussian-rasterization), with two documented
// differences: pixel (x, y) is sampled at its centre (x+0.5, y+0.5) (camera.h), and a Gaussian
// covers exactly the pixels inside its 3σ ellipse (dᵀΣ⁻¹d ≤ 9) rather than every pixel of the
// tiles its 3σ square touches, so the image does not depend on the tile size and the tiled
// renderer equals the brute-force reference below bit for bit (colour, alpha and depth; the
// tests compare the bits). That needs both paths to round every operation alike: the module is
// built with -ffp-contract=off, so no compiler fuses a multiply-add in one path and not the
// other (on x86-64 without FMA this changes no instruction).
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/io/image.h"
#include "splatrig/render/camera.h"

namespace splatrig::render {

struct RenderOptions {
  // RGB behind the splats, 0..1, in the splats' own colour space (what SH + 0.5 gives).
  std::array<float, 3> background{0, 0, 0};
  int sh_degree = -1;       // -1: the cloud's own degree; else min(this, cloud's); >= -1
  bool want_depth = false;  // also fill Frame::depth
  int thread_count = 0;     // <= 0: all cores. The image is identical whatever the count.
  // Gaussians whose centre has camera z below this (world units, > 0) are culled. INRIA uses
  // 0.2 in its scene units; metre-scale avatars framed close up need less.
  float near_z = 0.01f;

  // Says why the options are unusable (kUsage): non-finite background, sh_degree < -1,
  // near_z not a finite number > 0.
  Status validate() const;
};

// A rendered frame, float, [height, width, ...] row-major.
struct Frame {
  int width = 0, height = 0;
  std::vector<float> rgb;    // [H, W, 3], not clamped
  std::vector<float> alpha;  // [H, W], 1 − final transmittance
  // [H, W], alpha-weighted mean camera z, Σ wᵢzᵢ / Σ wᵢ (world units), 0 where nothing was
  // blended; empty unless RenderOptions::want_depth.
  std::vector<float> depth;
};

struct RenderTimings {
  double preprocess_ms = 0;      // projection, covariances, SH colours, tile rectangles
  double sort_ms = 0;            // binning into tiles and depth sorting (tile ranges included)
  double blend_ms = 0;           // front-to-back blending, writing the frame
  std::size_t fragments = 0;     // Gaussian-pixel pairs blended
  std::size_t visible = 0;       // Gaussians that touched at least one tile
  std::size_t tile_entries = 0;  // (tile, Gaussian) pairs sorted
};

class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders cloud as seen by camera into frame (required; resized as needed, its buffers
  // reused). Fails (kUsage, frame untouched) only on invalid arguments: camera.validate(),
  // cloud.validate(), options.validate(), a cloud of 2^32 Gaussians or more, or a view whose
  // footprints would need more than 2^30 (tile, Gaussian) pairs (4 GiB; only absurdly large
  // Gaussians get there). Non-finite Gaussians (NaN position, scale, opacity or colour) are
  // culled, so untrusted clouds are safe. Worker threads are started per stage and joined
  // before returning; render() is not to be called concurrently on one Renderer.
  Status render(const GaussianCloud& cloud, const Camera& camera, const RenderOptions& options,
                Frame* frame);
  const RenderTimings& last_timings() const;

 private:
  struct Arenas;
  std::unique_ptr<Arenas> arenas_;
  RenderTimings timings_;
};

// The brute-force oracle: every pixel against every Gaussian, fully depth-sorted, no tiles.
// Shares the per-Gaussian preprocess and the per-fragment blend rule with Renderer, not its
// binning, sorting or vectorised loops. Single-threaded, O(pixels × Gaussians); for tests.
// Fills frame like Renderer::render (timings are not reported).
Status render_reference(const GaussianCloud& cloud, const Camera& camera,
                        const RenderOptions& options, Frame* frame);

// Converts to 8-bit RGB (clamped to 0..1, ×255, rounded to nearest; NaN → 0), e.g. for
// write_image. An empty frame gives an empty image.
io::Image to_image(const Frame& frame);

}  // namespace splatrig::render
