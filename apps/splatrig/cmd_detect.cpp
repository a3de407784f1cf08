// splatrig detect IMAGE... | --video CLIP [--model lite|full|heavy] [-o OUT.json]
//   [--overlay DIR] [--model-dir DIR] [--threads N] [--fps F] [--frames N]
//   [--compare OFFICIAL.json]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "exit_codes.h"
#include "progress.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/image.h"
#include "splatrig/io/video_reader.h"
#include "splatrig/pose/landmark_json.h"
#include "splatrig/pose/pose_compare.h"
#include "splatrig/pose/pose_estimator.h"
#include "splatrig/pose/pose_overlay.h"

namespace splatrig::cli {

namespace {

using nlohmann::ordered_json;

struct DetectArgs {
  std::vector<std::string> images;
  std::string video, model = "full", output, overlay_dir, model_dir, compare;
  int threads = 0;
  std::int64_t max_frames = 0;  // 0: all
  double fps = 0;
};

// Compares each result with the reference run for the model; prints a table on stdout.
// Returns false when a row is outside the bounds or differs in detection, or when no input had a
// reference. Inputs the reference does not cover are listed and left out of the verdict.
class Comparison {
 public:
  Comparison(std::vector<pose::ReferenceRun> runs, int complexity) {
    for (auto& r : runs)
      if (r.model_complexity == complexity) run_ = std::move(r);
    std::printf("%-28s %10s %10s %12s  %s\n", "input", "mean |d|", "max |d|", "world mean", "");
  }
  bool has_run() const { return run_.has_value(); }

  void add(const std::string& image_name, int frame, const pose::PoseResult& p) {
    const pose::ReferencePose* ref = nullptr;
    for (const auto& r : run_->results)
      if ((frame >= 0 && r.frame == frame) ||
          (frame < 0 && !r.image.empty() &&
           std::filesystem::path(r.image).filename() ==
               std::filesystem::path(image_name).filename()))
        ref = &r;
    const std::string name = frame >= 0 ? "frame " + std::to_string(frame)
                                         : std::filesystem::path(image_name).filename().string();
    if (!ref) {
      std::printf("%-28s no reference (not compared)\n", name.c_str());
      ++unreferenced_;
      return;
    }
    if (ref->detected != p.detected) {
      std::printf("%-28s detected %s, reference %s  FAIL\n", name.c_str(),
                  p.detected ? "yes" : "no", ref->detected ? "yes" : "no");
      ok_ = false;
      return;
    }
    if (!p.detected) {
      std::printf("%-28s no person in either\n", name.c_str());
      ++agreed_empty_;
      return;
    }
    const pose::PoseDelta d = pose::compare_poses(p.landmarks, p.world, *ref);
    const bool pass = pose::within(d);
    ok_ = ok_ && pass;
    ++rows_;
    mean_ += d.mean_xy;
    max_ = std::max(max_, d.max_xy);
    world_ += d.world_mean;
    std::printf("%-28s %10.6f %10.6f %10.5f m  %s\n", name.c_str(), d.mean_xy, d.max_xy,
                d.world_mean, pass ? "ok" : "FAIL");
  }
  bool finish() {
    if (rows_ + agreed_empty_ == 0) ok_ = false;
    if (unreferenced_ > 0)
      std::printf("%d input(s) without a reference were not compared\n", unreferenced_);
    if (rows_ > 0)
      std::printf("%-28s %10.6f %10.6f %10.5f m  (mean, max, mean over %d)\n", "all",
                  mean_ / rows_, max_, world_ / rows_, rows_);
    std::printf("bounds: mean <= 0.01, max <= 0.03 of image size, world mean <= 0.03 m: %s\n",
                ok_ ? "PASS" : "FAIL");
    return ok_;
  }

 private:
  std::optional<pose::ReferenceRun> run_;
  bool ok_ = true;
  int rows_ = 0;
  int unreferenced_ = 0;   // inputs the reference does not cover
  int agreed_empty_ = 0;   // no person in ours nor in the reference
  double mean_ = 0, max_ = 0, world_ = 0;
};

// Overlay PNGs written so far; removed again when the run fails, so a failed run leaves no
// partial output.
class Overlays {
 public:
  ~Overlays() {
    if (!keep_)
      for (const auto& f : files_) std::filesystem::remove(f, ec_);
  }
  Status write(io::Image image, const pose::PoseResult& p, const std::string& dir,
               const std::string& name) {
    pose::draw_pose(image, p);
    std::string path = (std::filesystem::path(dir) / name).string();
    if (Status s = io::write_image(image, path); !s) return s;
    files_.push_back(std::move(path));
    return Status::ok();
  }
  void keep() { keep_ = true; }

 private:
  std::vector<std::string> files_;
  bool keep_ = false;
  std::error_code ec_;
};

int run_detect(const DetectArgs& a) {
  if (a.images.empty() == a.video.empty())
    return report(usage_error("give IMAGE... or --video CLIP (one of them)"));
  if (!a.output.empty() && io::lower_extension(a.output) != ".json")
    return report(usage_error("-o '" + a.output + "': results are written as .json"));
  if (a.fps < 0 || !std::isfinite(a.fps)) return report(usage_error("--fps must be positive"));
  if (!a.overlay_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.overlay_dir, ec);
    if (ec || !std::filesystem::is_directory(a.overlay_dir))
      return report(write_error("cannot create the overlay directory").with_file(a.overlay_dir));
  }
  std::optional<Comparison> comparison;
  const Result<pose::ModelKind> parsed_kind = pose::parse_landmark_model(a.model);
  if (!parsed_kind) return report(parsed_kind.status());
  const pose::ModelKind kind = *parsed_kind;
  if (!a.compare.empty()) {
    auto runs = pose::read_reference_poses(a.compare);
    if (!runs) return report(runs.status());
    comparison.emplace(std::move(*runs), pose::model_complexity(kind));
    if (!comparison->has_run())
      return report(format_error("no results for --model " + a.model + " (modelComplexity " +
                                 std::to_string(pose::model_complexity(kind)) + ")")
                        .with_file(a.compare));
  }

  pose::PoseEstimatorOptions options;
  options.landmark_model = kind;
  options.model_dir = a.model_dir;
  options.network.threads = a.threads;
  auto est = pose::PoseEstimator::create(options);
  if (!est) return report(est.status());

  ordered_json out;
  out["format"] = pose::kLandmarksFormat;
  out["model"] = a.model;
  out["modelComplexity"] = pose::model_complexity(kind);
  out["backend"] = pose::backend_name((*est)->backend());
  int missing = 0;
  Overlays overlays;
  if (a.video.empty()) {
    ordered_json results = ordered_json::array();
    ProgressBar progress("detect", static_cast<std::int64_t>(a.images.size()));
    for (const std::string& path : a.images) {
      auto image = io::read_image(path);
      if (!image) {
        progress.stop();
        return report(image.status());
      }
      auto p = (*est)->detect(*image);
      if (!p) {
        progress.stop();
        return report(Status(p.status()).with_file(path));
      }
      missing += p->detected ? 0 : 1;
      ordered_json j;
      j["image"] = path;
      j["width"] = image->width;
      j["height"] = image->height;
      j.update(pose::pose_result_json(*p));
      results.push_back(std::move(j));
      if (comparison) comparison->add(path, -1, *p);
      if (!a.overlay_dir.empty()) {
        const std::string name = std::filesystem::path(path).stem().string() + ".png";
        if (Status s = overlays.write(std::move(*image), *p, a.overlay_dir, name); !s) {
          progress.stop();
          return report(s);
        }
      }
      progress.advance();
    }
    out["images"] = std::move(results);
  } else {
    auto video = io::VideoReader::open(a.video);
    if (!video) return report(video.status());
    const double fps = a.fps > 0 ? a.fps : (*video)->fps();
    out["video"] = a.video;
    out["width"] = (*video)->width();
    out["height"] = (*video)->height();
    if (a.fps > 0) out["fps"] = a.fps;
    ordered_json frames = ordered_json::array();
    std::int64_t total = (*video)->frame_count_hint();
    if (a.max_frames > 0 && (total == 0 || total > a.max_frames)) total = a.max_frames;
    ProgressBar progress("detect", std::max<std::int64_t>(1, total));
    std::int64_t last_us = -1;
    for (;;) {
      auto frame = (*video)->next();
      if (!frame) {
        progress.stop();
        return report(frame.status());
      }
      if (!*frame || (a.max_frames > 0 && (**frame).index >= a.max_frames)) break;
      io::VideoFrame& f = **frame;
      // --fps: frame i at i/fps (what MediaPipe's own tools do); else the stream's timestamps,
      // forced to rise so the smoothing never sees time stand still.
      std::int64_t us = a.fps > 0 ? static_cast<std::int64_t>(std::llround(
                                        static_cast<double>(f.index) * 1e6 / fps))
                                  : static_cast<std::int64_t>(std::llround(f.timestamp_s * 1e6));
      if (us <= last_us) us = last_us + 1;
      last_us = us;
      auto p = (*est)->track(f.image, us);
      if (!p) {
        progress.stop();
        return report(Status(p.status()).with_file(a.video));
      }
      missing += p->detected ? 0 : 1;
      ordered_json j;
      j["frame"] = f.index;
      j["timestamp_ms"] = static_cast<double>(us) / 1000.0;
      j.update(pose::pose_result_json(*p));
      frames.push_back(std::move(j));
      if (comparison) comparison->add({}, static_cast<int>(f.index), *p);
      if (!a.overlay_dir.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05lld.png", static_cast<long long>(f.index));
        if (Status s = overlays.write(std::move(f.image), *p, a.overlay_dir, name); !s) {
          progress.stop();
          return report(s);
        }
      }
      progress.advance();
    }
    out["frames"] = std::move(frames);
  }

  const std::string text = out.dump(1) + "\n";
  if (!a.output.empty()) {
    if (Status s = io::write_text_file_atomic(a.output, text); !s) return report(s);
  } else if (!comparison) {
    std::fwrite(text.data(), 1, text.size(), stdout);
  }
  overlays.keep();
  if (comparison && !comparison->finish()) return kExitMismatch;
  if (missing > 0) {
    std::fprintf(stderr, "splatrig: no person detected in %d of the inputs\n", missing);
    return kExitNoPerson;
  }
  return kExitOk;
}

}  // namespace

void add_detect_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<DetectArgs>();
  CLI::App* sub = app.add_subcommand(
      "detect",
      "Detect a person's pose (MediaPipe BlazePose: 33 landmarks in the image and in metres) in "
      "images or a video. Writes splatrig.landmarks/1 JSON with poseLandmarks / poseWorldLandmarks in "
      "MediaPipe's conventions (x, y in [0,1] of the image, y down; world: metres, hip-centred, "
      "+x image right, +y down, +z away from the camera). Models: scripts/fetch_models.sh. "
      "--compare checks the results against official MediaPipe output (the JSON written by "
      "../shared/tools/mediapipe-ref, or another splatrig.landmarks/1 file) and prints a table of "
      "mean / max landmark error and world error.");
  sub->add_option("IMAGE", args->images, "Input images (PNG or JPEG); each runs the detector");
  sub->add_option("--video", args->video,
                  "Video mode: track through the frames of CLIP (any FFmpeg format), re-detecting "
                  "only when the person is lost, with MediaPipe's landmark smoothing");
  sub->add_option("--model", args->model, "Landmark model: lite, full (default) or heavy")
      ->check(CLI::IsMember({"lite", "full", "heavy"}));
  sub->add_option("-o,--output", args->output, "Output JSON (default: stdout)");
  sub->add_option("--overlay", args->overlay_dir,
                  "Also draw the skeleton on each input, as DIR/<image>.png or DIR/frame_N.png");
  sub->add_option("--model-dir", args->model_dir,
                  "Model directory (default $SPLATRIG_MODEL_DIR or ~/.cache/splatrig/models)");
  sub->add_option("--threads", args->threads, "Inference threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  sub->add_option("--fps", args->fps,
                  "Video mode: time frame i at i/FPS instead of the stream's timestamps (the "
                  "official reference runs at 30)");
  sub->add_option("--frames", args->max_frames, "Video mode: only the first N frames")
      ->check(CLI::PositiveNumber);
  sub->add_option("--compare", args->compare,
                  "Compare with reference results (OFFICIAL.json) for the same --model and print "
                  "the table on stdout (the JSON then goes only to -o); exit 7 when outside the "
                  "accuracy bounds");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_detect(*args); }; });
}

}  // namespace splatrig::cli
