// splatrig turntable AVATAR -o spin.gif|spin.mp4|frames/ [--count 60] [--frames A:B|I/S] [--fps 30]
//   [--pitch DEG] [--width W --height H] [--background R,G,B] [--sh-degree N] [--threads N]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "frame_range.h"
#include "progress.h"
#include "render_settings.h"
#include "splatrig/io/image.h"
#include "splatrig/render/camera.h"
#include "splatrig/render/renderer.h"

namespace splatrig::cli {

namespace {

constexpr int kDefaultSide = 512;
constexpr int kMaxFrames = 100000;  // frames in an orbit

struct TurntableArgs {
  std::string input, output;
  int count = 60;      // frames in the orbit
  std::string frames;  // --frames: a range of the orbit (A:B, I/S), or its length (N, as before)
  bool frames_given = false, count_given = false;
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

// --frames N (a plain number) is the orbit's length, as it was before ranges: the same as
// --count N. Anything else is a range of the orbit's frames.
Status parse_frames(const TurntableArgs& a, int* count, FrameSelection* selection) {
  *count = a.count;
  if (!a.frames_given) return Status::ok();
  if (!a.frames.empty() && a.frames.find_first_not_of("0123456789") == std::string::npos) {
    if (a.count_given)
      return usage_error("--frames " + a.frames + " and --count: give the orbit's length once");
    if (a.frames.size() > 6 || std::stoi(a.frames) < 1 || std::stoi(a.frames) > kMaxFrames)
      return usage_error("--frames " + a.frames + ": the orbit needs 1 to " +
                         std::to_string(kMaxFrames) + " frames (a range of them is A:B)");
    *count = std::stoi(a.frames);
    return Status::ok();
  }
  Result<FrameSelection> sel = parse_frame_selection(a.frames);
  if (!sel) return sel.status();
  *selection = *sel;
  return Status::ok();
}

int run_turntable(const TurntableArgs& a) {
  Result<io::AnimationKind> kind = io::animation_kind(a.output);
  if (!kind) return report(kind.status());
  int count = 0;
  FrameSelection selection;
  if (Status s = parse_frames(a, &count, &selection); !s) return report(s);
  if (selection.given && *kind != io::AnimationKind::kPngSequence)
    return report(usage_error("--frames renders part of the orbit: -o must be a frame directory "
                              "(frames/), which `splatrig encode frames/ -o spin.mp4 --fps F` "
                              "turns into one file")
                      .with_file(a.output));
  Result<FrameSpan> span = select_frames(selection, count);
  if (!span) return report(span.status());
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
  // A shard (--frames) writes its frames under their numbers in the whole orbit.
  const io::AnimationOptions animation{framing.width, framing.height, a.fps};
  auto writer = selection.given ? open_shard_png_writer(a.output, animation, span->first)
                                : io::open_animation(a.output, animation);
  if (!writer) return report(writer.status());

  const auto start = std::chrono::steady_clock::now();
  render::Renderer renderer;
  render::Frame frame;
  ProgressBar progress("turntable", span->size());
  for (std::int64_t i = span->first; i < span->end; ++i) {
    const double yaw = 360.0 * static_cast<double>(i) / count;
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
               "splatrig: turntable of %zu Gaussians: %s at %dx%d, %g fps (%s) in %.1f s, "
               "wrote %s\n",
               cloud->size(), describe_span(*span, count).c_str(), framing.width, framing.height,
               a.fps, kind_name(*kind), seconds, a.output.c_str());
  return kExitOk;
}

}  // namespace

void add_turntable_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<TurntableArgs>();
  CLI::App* sub = app.add_subcommand(
      "turntable",
      "Render a full orbit around an avatar (yaw 360*i/count about +y, framed on its robust "
      "centre and extent) to an animated GIF (one palette, loops forever), an H.264 MP4, or a "
      "directory of PNG frames. Frames are encoded as they are rendered, never all kept in "
      "memory.");
  sub->add_option("AVATAR", args->input, "Input splat file (.ply, .compressed.ply, .splat, .glb, .gltf)")
      ->required();
  sub->add_option("-o,--output", args->output,
                  "spin.gif, spin.mp4, or a directory (frames/ or a path without extension) "
                  "for frame_00000.png...; written atomically")
      ->required();
  sub->add_option("--count", args->count, "Frames in the orbit")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxFrames));
  sub->add_option("--frames", args->frames,
                  frames_option_help("frames of the orbit of --count") +
                      ". A plain number N is the orbit's length, as before: --count N")
      ->type_name("A:B|I/S|N");
  sub->add_option("--fps", args->fps, "Frames per second (GIF: at most 100)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1000.0));
  sub->add_option("--pitch", args->pitch, "Camera elevation, degrees (-90..90)")
      ->capture_default_str();
  add_render_settings(sub, &args->settings, kDefaultSide);
  sub->footer(kExitCodeHelp);
  sub->callback([args, sub, &run] {
    args->frames_given = sub->count("--frames") > 0;
    args->count_given = sub->count("--count") > 0;
    run = [args] { return run_turntable(*args); };
  });
}

}  // namespace splatrig::cli
