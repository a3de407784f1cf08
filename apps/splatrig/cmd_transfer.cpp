// splatrig transfer SOURCE(video|bvh|glb|gltf) --rig RIG_DIR -o motion.json [--model
// lite|full|heavy]
//   [--animation NAME|INDEX] [--fps F] [--start S] [--end E] [--every N] [--skeletons S.json]
//   [--map MAP.json]
//   [--smooth R] [--partial] [--side-by-side OUT.mp4|gif|DIR/] [--frames A:B|I/S] [--threads N]
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "frame_range.h"
#include "progress.h"
#include "rig_common.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/image.h"
#include "splatrig/io/video_reader.h"
#include "splatrig/motion/animation.h"
#include "splatrig/motion/motion.h"
#include "splatrig/motion/motion_source.h"
#include "splatrig/motion/transfer.h"
#include "splatrig/pose/pose_overlay.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::cli {

namespace {

struct TransferArgs {
  std::string source, rig, output, model = "full", skeletons, map, side_by_side, animation, frames;
  double fps = 0, start = 0, end = std::numeric_limits<double>::infinity();
  int every = 0, smooth = 0, threads = 0, height = 480;
  bool partial = false;
  bool frames_given = false;  // --frames: a shard of the side-by-side frames
};

// The frames of `span` only (a shard, `shard`: written under their numbers in the whole run);
// the frames before it are decoded and skipped.
Status write_side_by_side(const TransferArgs& a, const rig::RigData& rig,
                          const motion::TransferResult& tr,
                          const std::vector<pose::PoseResult>& poses, int every,
                          const FrameSpan& span, bool shard) {
  Result<std::unique_ptr<io::VideoReader>> reader = io::VideoReader::open(a.source);
  if (!reader) return reader.status();
  const int h = a.height;
  const int aw = (h * 3 / 4) & ~1;
  const int vw = static_cast<int>(
      std::lround(static_cast<double>((*reader)->width()) * h / (*reader)->height()));
  const io::AnimationOptions animation{vw + aw, h, tr.motion.fps};
  auto writer = shard ? open_shard_png_writer(a.side_by_side, animation, span.first)
                      : io::open_animation(a.side_by_side, animation);
  if (!writer) return writer.status();
  const auto rest = rig::rig_joint_positions(rig.skeleton);
  const render::Camera camera = motion::animation_camera(rig.avatar, aw, h);
  render::Renderer renderer;
  render::RenderOptions ro;
  ro.thread_count = a.threads;
  ro.background = {1, 1, 1};
  render::Frame frame;
  GaussianCloud posed;
  ProgressBar bar("side-by-side", span.size());
  const auto end = static_cast<std::size_t>(span.end);
  std::size_t k = 0;
  int in_range = 0;
  while (k < end) {
    Result<std::optional<io::VideoFrame>> f = (*reader)->next();
    if (!f) return f.status();
    if (!f->has_value()) break;
    if ((*f)->timestamp_s < a.start) continue;
    if ((*f)->timestamp_s >= a.end) break;
    if (in_range++ % every != 0) continue;
    if (static_cast<std::int64_t>(k) < span.first) {
      ++k;
      continue;
    }
    io::Image video = (*f)->image;
    pose::draw_pose(video, poses[k]);
    // Dual-quaternion skinning with the rig's smooth weights (hard when it has none).
    if (Status s =
            rig::pose_avatar(rig, rest, tr.poses[k], rig::Skinning::kDualQuaternion, a.threads, posed);
        !s)
      return s;
    if (Status s = renderer.render(posed, camera, ro, &frame); !s) return s;
    if (Status s = (*writer)->add_frame(side_by_side(video, render::to_image(frame), h)); !s)
      return s;
    bar.advance();
    ++k;
  }
  bar.stop();
  return (*writer)->finish();
}

int run_transfer(const TransferArgs& a) {
  if (io::lower_extension(a.output) != ".json")
    return report(usage_error("-o '" + a.output + "': the motion is written as .json"));
  if (!a.skeletons.empty() && io::lower_extension(a.skeletons) != ".json")
    return report(usage_error("--skeletons '" + a.skeletons + "': written as .json"));
  if (!(a.start >= 0) || !(a.end > a.start))
    return report(usage_error("--start/--end: need 0 <= start < end (seconds)"));
  if (a.fps < 0 || !std::isfinite(a.fps)) return report(usage_error("--fps must be > 0"));
  const motion::SourceKind source_kind = motion::source_kind(a.source);
  const bool video = source_kind == motion::SourceKind::kVideo;
  const bool gltf = source_kind == motion::SourceKind::kGltf;
  if (!video && !a.side_by_side.empty())
    return report(usage_error("--side-by-side needs a video source"));
  if (!gltf && !a.animation.empty())
    return report(usage_error("--animation is for glTF sources (.glb, .gltf)"));
  if (gltf && a.every > 0)
    return report(usage_error("--every is for BVH and video sources (glTF: --fps)"));
  if (video && !a.map.empty())
    return report(usage_error("--map is for BVH and glTF sources"));
  if (!a.side_by_side.empty())
    if (Result<io::AnimationKind> k = io::animation_kind(a.side_by_side); !k)
      return report(k.status());
  // --frames: the tracking's state (ROI, 1-euro filters), the filling of frames with nobody and
  // --smooth all reach across frames, so a shard tracks and retargets the whole clip, exactly as
  // the single run does, and writes the whole motion (the same bytes in every shard); only the
  // side-by-side frames, posed and rendered one by one, are split.
  FrameSelection selection;
  if (a.frames_given) {
    Result<FrameSelection> sel = parse_frame_selection(a.frames);
    if (!sel) return report(sel.status());
    selection = *sel;
    if (a.side_by_side.empty() ||
        *io::animation_kind(a.side_by_side) != io::AnimationKind::kPngSequence)
      return report(usage_error(
          "--frames splits only the side-by-side frames (every shard tracks the whole clip and "
          "writes the whole motion): give --side-by-side DIR/, a frame directory"));
  }
  Result<rig::RigData> rig = rig::read_rig_dir(a.rig);
  if (!rig) return report(rig.status());

  motion::RetargetOptions ro;
  ro.spine = rig::bone_set_has_spine(rig->binding.bone_set);
  if (a.smooth > 0) {
    ro.smoothing = motion::RotationSmoothing::kMovingAverage;
    ro.smoothing_radius = a.smooth;
  }
  Result<pose::ModelKind> kind = pose::ModelKind::kPoseLandmarkFull;
  if (video) kind = pose::parse_landmark_model(a.model);
  if (!kind) return report(kind.status());
  motion::SourceOptions so;
  so.start_s = a.start;
  so.end_s = a.end;
  so.fps = a.fps;
  so.every = a.every;
  so.map = a.map;
  so.animation = a.animation;
  so.landmark_model = *kind;
  so.threads = a.threads;
  so.partial = a.partial;
  std::unique_ptr<ProgressBar> bar;
  so.progress = [&](int, std::int64_t expected) {
    if (!bar && expected > 0) bar = std::make_unique<ProgressBar>("track", expected);
    if (bar) bar->advance();
  };
  std::vector<pose::PoseResult> detections;
  if (!a.side_by_side.empty())
    so.on_frame = [&](const io::Image&, const pose::PoseResult& p) { detections.push_back(p); };
  Result<motion::SourceRead> source = motion::read_motion_source(a.source, so);
  if (bar) bar->stop();
  if (!source) return report(source.status());
  if (!source->stopped.empty())
    std::fprintf(stderr, "splatrig: warning: %s: decoding stopped early (%s); kept %zu frames\n",
                 a.source.c_str(), source->stopped.c_str(), source->frames.frames.size());
  const motion::SourceFrames& frames = source->frames;
  const int every = source->every;
  const int filled = source->filled;

  Result<motion::TransferResult> tr = motion::transfer(rig->skeleton, frames, ro);
  if (!tr) return report(tr.status());
  const std::int64_t total = static_cast<std::int64_t>(tr->poses.size());
  Result<FrameSpan> span = select_frames(selection, total);
  if (!span) return report(span.status());
  OutputGuard guard;
  if (Status s = guard.add(motion::write_motion_json(tr->motion, a.output), a.output); !s)
    return report(s);
  if (!a.skeletons.empty()) {
    const std::string text = motion::skeletons_json(rig->skeleton, frames, *tr);
    if (Status s = guard.add(io::write_text_file_atomic(a.skeletons, text), a.skeletons); !s)
      return report(s);
  }
  if (!a.side_by_side.empty())
    if (Status s =
            guard.add(write_side_by_side(a, *rig, *tr, detections, every, *span, selection.given),
                      a.side_by_side);
        !s)
      return report(s);
  guard.keep();
  std::printf(
      "frames %zu at %.3g fps (%d filled: no person there), limb bones vs the source: "
      "mean %.2f deg, 95th percentile %.2f deg, max %.2f deg over %d bone-frames; torso bones "
      "(pelvis-chest, chest-neck, neck-head): mean %.2f deg, 95th percentile %.2f deg, max %.2f "
      "deg over %d\n",
      tr->motion.frames.size(), tr->motion.fps, filled, tr->limb_error.mean_deg,
      tr->limb_error.p95_deg, tr->limb_error.max_deg, tr->limb_error.bones,
      tr->torso_error.mean_deg, tr->torso_error.p95_deg, tr->torso_error.max_deg,
      tr->torso_error.bones);
  std::fprintf(
      stderr, "splatrig: wrote %s (%zu frames from %s)%s%s%s\n", a.output.c_str(),
      tr->motion.frames.size(), a.source.c_str(), a.side_by_side.empty() ? "" : " and ",
      a.side_by_side.c_str(),
      selection.given ? (" (side-by-side " + describe_span(*span, total) + ")").c_str() : "");
  return kExitOk;
}

}  // namespace

void add_transfer_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<TransferArgs>();
  CLI::App* sub = app.add_subcommand(
      "transfer",
      "Make a rigged avatar move like a person in a video or a BVH motion-capture file. Video: "
      "BlazePose in video mode (tracking + smoothing) frame by frame, streaming; frames with "
      "nobody are filled from their neighbours and marked \"filled\". BVH: any channel order, "
      "joints mapped to MediaPipe's by name (CMU, Mixamo, MakeHuman, ...; --map for others). Each "
      "frame is retargeted by bone directions only (any performer size drives any avatar): "
      "torso yaw and lean, limbs with a hinge-consistent roll. Writes motion.json "
      "(splatrig.motion/1 with per-frame times; `splatrig animate RIG motion.json -o out.mp4` "
      "renders it) and prints how far the rig's limb bones are from the source's.");
  sub->add_option("SOURCE", args->source,
                  "A video (anything FFmpeg reads), a .bvh file or a glTF animation clip (.glb, "
                  ".gltf: its skin's joints mapped by name, Mixamo, VRM humanoid, ...)")
      ->required();
  sub->add_option("--animation", args->animation,
                  "glTF: the animation to use, by name or index (default the first; `splatrig "
                  "info CLIP.glb` lists them)");
  sub->add_option("--rig", args->rig, "Rig directory (from `rig` or `bind`)")->required();
  sub->add_option("-o,--output", args->output, "motion.json to write (atomic)")->required();
  sub->add_option("--model", args->model, "Video: BlazePose landmark model, lite, full or heavy")
      ->capture_default_str();
  sub->add_option("--fps", args->fps,
                  "Sample the source at about this rate (every round(source fps / F)-th frame; "
                  "glTF: every 1/F s, default its key times)");
  sub->add_option("--every", args->every, "Use every N-th frame (overrides --fps)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--start", args->start, "Start time, seconds")->capture_default_str();
  sub->add_option("--end", args->end, "End time, seconds (default: the end)");
  sub->add_option(
      "--skeletons", args->skeletons,
      "Also write the retargeted skeleton per frame (splatrig.skeletons/2) for checking");
  sub->add_option("--map", args->map,
                  "BVH or glTF: joint map {\"format\": \"splatrig.bvh_map/1\", \"joints\": "
                  "{\"left_hip\": \"MyThigh\", ...}}");
  sub->add_option("--smooth", args->smooth,
                  "Smooth the rotations over +-R frames (centred quaternion average; 0 off)")
      ->check(CLI::Range(0, 100));
  sub->add_flag("--partial", args->partial,
                "Video: a decoding error mid-clip keeps the frames before it instead of failing");
  sub->add_option("--side-by-side", args->side_by_side,
                  "Video: also write OUT.mp4/.gif with the source frame (detected skeleton drawn) "
                  "next to the posed avatar");
  sub->add_option(
         "--frames", args->frames,
         frames_option_help("side-by-side frames (of the motion's frames)", "--side-by-side") +
             ". Every shard still tracks the whole clip and writes the whole motion (the same "
             "bytes): BlazePose's tracking and the filling of frames with nobody reach across "
             "frames")
      ->type_name("A:B|I/S");
  sub->add_option("--height", args->height, "Side-by-side height, pixels")
      ->capture_default_str()
      ->check(CLI::Range(64, 4096));
  sub->add_option("--threads", args->threads, "Threads (default 0: all cores)")
      ->check(CLI::Range(0, 1024));
  sub->footer(kExitCodeHelp);
  sub->callback([args, sub, &run] {
    args->frames_given = sub->count("--frames") > 0;
    run = [args] { return run_transfer(*args); };
  });
}

}  // namespace splatrig::cli
