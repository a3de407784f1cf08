// splatrig animate RIG_DIR MOTION.json -o anim.gif|anim.mp4|frames/ [--ply|--spz|--sog] [--steps N]
//   [--interp slerp|angle] [--fps F] [--frames-dir DIR] [--width W --height H]
//   [--background R,G,B] [--sh-degree N] [--threads N] [--frames A:B|I/S]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "frame_range.h"
#include "progress.h"
#include "render_settings.h"
#include "rig_common.h"
#include "splatrig/io/image.h"
#include "splatrig/io/splat_sequence.h"
#include "splatrig/motion/animation.h"
#include "splatrig/motion/motion.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/pose.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::cli {

namespace {

constexpr int kDefaultSide = 512;

struct AnimateArgs {
  std::string rig, motion, output, interp = "slerp", frames_dir, skinning = "dqs", frames;
  int steps = 0;   // 0: 10 for key-frame motions; timed motions (frames with "t") are resampled
  double fps = 0;  // 0: the motion's fps × steps (timed motions: the motion's fps)
  double yaw = 0;
  bool ply = false, spz = false, sog = false;  // a splat sequence instead of pictures
  bool frames_given = false;                   // --frames (a shard), even if empty
  bool sequence() const { return ply || spz || sog; }
  RenderSettings settings;
};

Result<motion::Interpolation> parse_interp(const std::string& text) {
  if (text == "angle") return motion::Interpolation::kAngular;
  Result<motion::Interpolation> m = motion::parse_interpolation(text);
  if (!m) return usage_error("--interp '" + text + "': use slerp or angle");
  return m;
}

// motion::pose_frames with a progress bar.
Status pose_each(const rig::RigData& r, const std::vector<rig::Pose>& poses, rig::Skinning skin,
                 int threads, const std::function<Status(const GaussianCloud&)>& sink) {
  ProgressBar progress("animate", static_cast<std::int64_t>(poses.size()));
  const Status s =
      motion::pose_frames(r, poses, skin, threads, [&](std::size_t, const GaussianCloud& posed) {
        Status done = sink(posed);
        if (done) progress.advance();
        return done;
      });
  progress.stop();
  return s;
}

// --ply / --spz / --sog: every pose written as a splat file into the -o directory, nothing
// rendered. A shard (--frames) writes its span's frames under their numbers in the whole run.
int write_splat_sequence(const AnimateArgs& a, const rig::RigData& r,
                         const std::vector<rig::Pose>& poses, rig::Skinning skin, double fps,
                         bool shard, const FrameSpan& span, std::int64_t total) {
  const std::string extension = a.spz ? ".spz" : a.sog ? ".sog" : ".ply";
  Result<std::unique_ptr<io::SplatSequenceWriter>> seq =
      shard ? open_shard_splat_writer(a.output, extension, span.first)
            : io::SplatSequenceWriter::open(a.output, extension);
  if (!seq) return report(seq.status());
  if (Status s = pose_each(r, poses, skin, a.settings.threads,
                           [&](const GaussianCloud& posed) { return (*seq)->add_frame(posed); });
      !s)
    return report(s);
  if (Status s = (*seq)->finish(); !s) return report(s);
  print_warnings(a.output, (*seq)->warnings());
  std::fprintf(stderr,
               "splatrig: posed %s, wrote them as %s files (%g fps, %zu Gaussians each) to %s\n",
               describe_span(span, total).c_str(), extension.c_str() + 1, fps, r.avatar.size(),
               a.output.c_str());
  return kExitOk;
}

int run_animate(const AnimateArgs& a) {
  if (int{a.ply} + int{a.spz} + int{a.sog} > 1)
    return report(usage_error("give one of --ply, --spz and --sog"));
  if (a.sequence() && !a.frames_dir.empty())
    return report(usage_error(
        "--frames-dir renders pictures; with --ply, --spz or --sog nothing is rendered"));
  Result<io::AnimationKind> kind = io::animation_kind(a.output);
  if (!kind) return report(kind.status());
  if (a.sequence() && *kind != io::AnimationKind::kPngSequence)
    return report(usage_error("with --ply, --spz or --sog, -o is a directory (frames/), not a file")
                      .with_file(a.output));
  FrameSelection selection;
  if (a.frames_given) {
    Result<FrameSelection> sel = parse_frame_selection(a.frames);
    if (!sel) return report(sel.status());
    selection = *sel;
    if (*kind != io::AnimationKind::kPngSequence)
      return report(usage_error("--frames writes part of a run: -o must be a frame directory "
                                "(frames/), which `splatrig encode frames/ -o anim.mp4 --fps F` "
                                "turns into one file")
                        .with_file(a.output));
  }
  std::string frames_dir = a.frames_dir;
  if (!frames_dir.empty() && frames_dir.back() != '/') frames_dir += '/';
  Result<motion::Interpolation> mode = parse_interp(a.interp);
  if (!mode) return report(mode.status());
  Result<render::RenderOptions> options = render_options(a.settings);
  if (!options) return report(options.status());
  if (!std::isfinite(a.yaw)) return report(usage_error("--yaw must be a finite angle in degrees"));
  int width = 0, height = 0;
  resolve_size(a.settings, kDefaultSide, &width, &height);

  Result<rig::Skinning> skin = rig::parse_skinning(a.skinning);
  if (!skin) return report(skin.status());
  Result<rig::RigData> r = rig::read_rig_dir(a.rig);
  if (!r) return report(r.status());
  Result<motion::Motion> motion = motion::read_motion_json(a.motion);
  if (!motion) return report(motion.status());
  // A timed motion (motion transfer: every frame has "t") is resampled on quaternions at the
  // output rate; key frames get --steps interpolated poses between them.
  Result<motion::AnimationFrames> played = motion::animation_frames(*motion, a.steps, *mode, a.fps);
  if (!played) return report(played.status());
  std::vector<rig::Pose>& poses = played->poses;
  const double fps = played->fps;
  const bool resample = played->resampled;
  const int steps = played->steps;
  // --frames: this shard poses and writes only its span of the run's frames; every frame is a
  // pose from rest, so nothing before the span needs computing.
  const std::int64_t total = static_cast<std::int64_t>(poses.size());
  Result<FrameSpan> span = select_frames(selection, total);
  if (!span) return report(span.status());
  if (selection.given)
    poses = std::vector<rig::Pose>(poses.begin() + span->first, poses.begin() + span->end);

  if (a.sequence())
    return write_splat_sequence(a, *r, poses, *skin, fps, selection.given, *span, total);

  // Writers first, so an unwritable output fails before any rendering; an unfinished writer
  // removes its temporary output, so a failure leaves nothing.
  const io::AnimationOptions animation{width, height, fps};
  auto open = [&](const std::string& path) {
    return selection.given ? open_shard_png_writer(path, animation, span->first)
                           : io::open_animation(path, animation);
  };
  auto writer = open(a.output);
  if (!writer) return report(writer.status());
  std::unique_ptr<io::AnimationWriter> frames;
  if (!frames_dir.empty()) {
    auto f = open(frames_dir);
    if (!f) return report(f.status());
    frames = std::move(*f);
  }

  // Every frame poses the whole cloud: sorted by bone, each bone's Gaussians move as one batch
  // (about twice as fast). Only the order changes, and the renderer's output does not depend on it
  // beyond ties in depth, which it breaks by index: the order is deterministic.
  const bool hard = *skin == rig::Skinning::kHard || !r->weights;
  if (hard)
    if (Result<std::vector<std::uint32_t>> order = rig::sort_by_bone(r->avatar, r->binding); !order)
      return report(order.status());
  const render::Camera camera = motion::animation_camera(r->avatar, width, height, a.yaw);
  const auto start = std::chrono::steady_clock::now();
  ProgressBar progress("animate", static_cast<std::int64_t>(poses.size()));
  const Status posed_all = motion::render_frames(
      *r, poses, hard ? rig::Skinning::kHard : *skin, camera, *options,
      [&](std::size_t, const io::Image& image) {
        Status s = (*writer)->add_frame(image);
        if (s && frames) s = frames->add_frame(image);
        if (s) progress.advance();
        return s;
      });
  progress.stop();
  if (!posed_all) return report(posed_all);
  if (Status s = (*writer)->finish(); !s) return report(s);
  if (frames)
    if (Status s = frames->finish(); !s) {
      if (*kind != io::AnimationKind::kPngSequence)
        std::remove(a.output.c_str());  // all or nothing
      return report(s);
    }
  print_warnings(a.output, (*writer)->warnings());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr,
               "splatrig: animated %zu Gaussians: %zu key frames, %s at %dx%d, %g fps "
               "(%s) in %.1f s, wrote %s%s%s\n",
               r->avatar.size(), motion->frames.size(), describe_span(*span, total).c_str(), width,
               height, fps,
               resample ? "resampled on quaternions at the output rate"
                        : (std::string(motion::interpolation_name(*mode)) + " interpolation, " +
                           std::to_string(steps) + " steps")
                              .c_str(),
               seconds, a.output.c_str(), frames_dir.empty() ? "" : " and frames in ",
               frames_dir.c_str());
  return kExitOk;
}

}  // namespace

void add_animate_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<AnimateArgs>();
  CLI::App* sub = app.add_subcommand(
      "animate",
      "Animate a rig with a motion (splatrig.motion/1: key frames of rotation commands, each "
      "applied to the rest pose): --steps poses are interpolated between consecutive key frames "
      "(slerp per joint, or the paper's linear angles with --interp angle), each posed and "
      "rendered from one fixed front camera framed on the rest avatar, and written as a GIF, an "
      "MP4 or PNG frames, encoded as they are rendered; or, with --ply, --spz or --sog, every posed "
      "frame written as a splat file (a splat sequence).");
  sub->add_option("RIG_DIR", args->rig, "Rig directory written by `bind`")->required();
  sub->add_option("MOTION", args->motion, "Motion JSON (splatrig.motion/1)")->required();
  sub->add_option("-o,--output", args->output,
                  "anim.gif, anim.mp4, or a directory (frames/) for frame_00000.png...; atomic")
      ->required();
  sub->add_option("--steps", args->steps,
                  "Interpolated steps from one key frame to the next (default 10; a timed motion "
                  "from `transfer`, whose frames carry \"t\", is instead resampled at --fps, "
                  "default its own fps, unless --steps is given)")
      ->check(CLI::Range(1, 10000));
  sub->add_option("--interp", args->interp, "Interpolation: slerp (default) or angle")
      ->capture_default_str();
  sub->add_option("--fps", args->fps,
                  "Output frames per second (default: the motion's fps times --steps; timed "
                  "motions: the motion's fps)")
      ->check(CLI::Range(0.01, 1000.0));
  sub->add_option("--skinning", args->skinning,
                  "hard, lbs or dqs (default): how Gaussians follow the bones (smooth weights from "
                  "the rig's weights.bin; without it, hard)")
      ->capture_default_str();
  sub->add_option("--frames-dir", args->frames_dir, "Also write every frame as PNG into DIR");
  sub->add_flag("--ply", args->ply,
                "Write every posed frame as an INRIA ply into the -o directory (frame_00000.ply, "
                "...: a splat sequence SuperSplat and PlayCanvas play), instead of rendering");
  sub->add_flag("--spz", args->spz, "The same as --ply, as .spz files (about 8x smaller)");
  sub->add_flag("--sog", args->sog,
                "The same as --ply, as PlayCanvas .sog bundles (version 3; about 15x smaller, "
                "slower to write: each frame's SH palette is clustered)");
  sub->add_option("--frames", args->frames, frames_option_help("frames of the animation"))
      ->type_name("A:B|I/S");
  sub->add_option("--yaw", args->yaw,
                  "Turn the camera about +y towards the avatar's left, degrees (default 0: front)");
  add_render_settings(sub, &args->settings, kDefaultSide);
  sub->footer(kExitCodeHelp);
  sub->callback([args, sub, &run] {
    args->frames_given = sub->count("--frames") > 0;
    run = [args] { return run_animate(*args); };
  });
}

}  // namespace splatrig::cli
