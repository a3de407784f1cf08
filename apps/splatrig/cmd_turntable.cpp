// splatrig turntable AVATAR -o spin.gif|spin.mp4|frames/ [--frames 60] [--fps 30]
//   [--pitch DEG] [--width W --height H] [--background R,G,B] [--sh-degree N] [--threads N]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "progress.h"
#include "render_settings.h"
#include "splatrig/io/image.h"
#include "splatrig/render/camera.h"
#include "splatrig/render/renderer.h"

namespace splatrig::cli {

namespace {

constexpr int kDefaultSide = 512;

struct TurntableArgs {
  std::string input, output;
  int frames = 60;
  double fps = 30;
  double pitch = 0;
  RenderSettings settings;
};

const char* kind_name(io::AnimationKind kind) {
  switch (kind) {
    case io::AnimationKind::kGif:
      return "GIF";
    case io::AnimationKind::kMp4:
      return "MP4";
    case io::AnimationKind::kPngSequence:
      return "PNG frames";
  }
  return "animation";
}

int run_turntable(const TurntableArgs& a) {
  Result<io::AnimationKind> kind = io::animation_kind(a.output);
  if (!kind) return report(kind.status());
  Result<render::RenderOptions> options = render_options(a.settings);
  if (!options) return report(options.status());
  if (!std::isfinite(a.pitch) || std::abs(a.pitch) > 90)
    return report(usage_error("--pitch must be an angle in -90..90 degrees"));
  render::FramingOptions framing;
  resolve_size(a.settings, kDefaultSide, &framing.width, &framing.height);
  if (Status s = framing.validate(); !s) return report(s);

  Result<GaussianCloud> cloud = load_avatar(a.input);
  if (!cloud) return report(cloud.status());
  // Opened before rendering, so an unwritable output fails at once; an unfinished writer
  // removes its temporary output, so any failure below leaves nothing.
  auto writer = io::open_animation(a.output, {framing.width, framing.height, a.fps});
  if (!writer) return report(writer.status());

  const auto start = std::chrono::steady_clock::now();
  render::Renderer renderer;
  render::Frame frame;
  ProgressBar progress("turntable", a.frames);
  for (int i = 0; i < a.frames; ++i) {
    const double yaw = 360.0 * i / a.frames;
    const render::Camera camera = render::orbit_camera(*cloud, yaw, a.pitch, framing);
    Status s = renderer.render(*cloud, camera, *options, &frame);
    if (s) s = (*writer)->add_frame(render::to_image(frame));
    if (!s) {
      progress.stop();
      return report(s);
    }
    progress.advance();
  }
  progress.stop();
  if (Status s = (*writer)->finish(); !s) return report(s);
  print_warnings(a.output, (*writer)->warnings());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr,
               "splatrig: turntable of %zu Gaussians: %d frames at %dx%d, %g fps (%s) in %.1f s, "
               "wrote %s\n",
               cloud->size(), a.frames, framing.width, framing.height, a.fps, kind_name(*kind),
               seconds, a.output.c_str());
  return kExitOk;
}

}  // namespace

void add_turntable_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<TurntableArgs>();
  CLI::App* sub = app.add_subcommand(
      "turntable",
      "Render a full orbit around an avatar (yaw 360*i/frames about +y, framed on its robust "
      "centre and extent) to an animated GIF (one palette, loops forever), an H.264 MP4, or a "
      "directory of PNG frames. Frames are encoded as they are rendered, never all kept in "
      "memory.");
  sub->add_option("AVATAR", args->input, "Input splat file (.ply, .compressed.ply, .splat, .glb, .gltf)")
      ->required();
  sub->add_option("-o,--output", args->output,
                  "spin.gif, spin.mp4, or a directory (frames/ or a path without extension) "
                  "for frame_00000.png...; written atomically")
      ->required();
  sub->add_option("--frames", args->frames, "Frames in the orbit")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--fps", args->fps, "Frames per second (GIF: at most 100)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1000.0));
  sub->add_option("--pitch", args->pitch, "Camera elevation, degrees (-90..90)")
      ->capture_default_str();
  add_render_settings(sub, &args->settings, kDefaultSide);
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_turntable(*args); }; });
}

}  // namespace splatrig::cli
