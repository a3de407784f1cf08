// splatrig encode FRAMES_DIR -o anim.gif|anim.mp4 [--fps 30] [--count N]
//   A frame directory (frame_00000.png, ...: the shards of a batch run put together) as one GIF or
//   MP4, the same bytes as the single run writes at the same size and fps: PNG is lossless, so the
//   encoder is given the very frames the single run rendered.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "progress.h"
#include "splatrig/io/image.h"
#include "splatrig/io/splat_sequence.h"

namespace splatrig::cli {

namespace {

namespace fs = std::filesystem;

struct EncodeArgs {
  std::string input, output;
  double fps = 30;
  std::int64_t count = 0;  // 0: every frame from frame_00000.png on, without a gap
};

std::string frame_file(const std::string& dir, std::int64_t index) {
  return (fs::path(dir) / io::SplatSequenceWriter::frame_name(index, ".png")).string();
}

// The numbers of the frame files in `dir`, sorted: the names the frame writers give
// (frame_00012.png), nothing else.
Result<std::vector<std::int64_t>> frame_numbers(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return unreadable_error("not a directory of frames (frame_00000.png, ...)").with_file(dir);
  std::vector<std::int64_t> numbers;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with("frame_") || !name.ends_with(".png")) continue;
    const std::string digits = name.substr(6, name.size() - 10);
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const std::int64_t n = std::stoll(digits);
    if (io::SplatSequenceWriter::frame_name(n, ".png") == name) numbers.push_back(n);
  }
  if (ec) return unreadable_error("cannot list the directory: " + ec.message()).with_file(dir);
  std::sort(numbers.begin(), numbers.end());
  return numbers;
}

int run_encode(const EncodeArgs& a) {
  Result<io::AnimationKind> kind = io::animation_kind(a.output);
  if (!kind) return report(kind.status());
  if (*kind == io::AnimationKind::kPngSequence)
    return report(usage_error("-o: encode writes one .gif or .mp4 file").with_file(a.output));
  Result<std::vector<std::int64_t>> numbers = frame_numbers(a.input);
  if (!numbers) return report(numbers.status());
  // Frames 0..n-1, every one of them: a gap is a shard that did not run or failed.
  std::int64_t n = 0;
  while (n < static_cast<std::int64_t>(numbers->size()) &&
         (*numbers)[static_cast<std::size_t>(n)] == n && (a.count == 0 || n < a.count))
    ++n;
  const std::int64_t found = static_cast<std::int64_t>(numbers->size());
  if (found == 0)
    return report(unreadable_error("no frames (frame_00000.png, ...) here").with_file(a.input));
  const std::int64_t wanted = a.count > 0 ? a.count : numbers->back() + 1;
  if (n < wanted)
    return report(unreadable_error("missing: frames 0 to " + std::to_string(wanted - 1) +
                                   " are wanted, " + std::to_string(found) + " frame file" +
                                   (found == 1 ? " is" : "s are") + " there")
                      .with_file(frame_file(a.input, n)));
  if (n < found)
    std::fprintf(stderr,
                 "splatrig: warning: %s: %lld frame file(s) from %s on are past --count and not "
                 "encoded\n",
                 a.input.c_str(), static_cast<long long>(found - n),
                 io::SplatSequenceWriter::frame_name(n, ".png").c_str());

  std::unique_ptr<io::AnimationWriter> writer;
  ProgressBar progress("encode", n);
  int width = 0, height = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    const std::string path = frame_file(a.input, i);
    Result<io::Image> image = io::read_image(path);
    if (!image) {
      progress.stop();
      return report(image.status());
    }
    if (!writer) {
      // Opened at the first frame, whose size is the animation's; an unfinished writer removes
      // its temporary output, so a failure below leaves nothing.
      width = image->width;
      height = image->height;
      auto w = io::open_animation(a.output, {width, height, a.fps});
      if (!w) {
        progress.stop();
        return report(w.status());
      }
      writer = std::move(*w);
    }
    if (image->width != width || image->height != height) {
      progress.stop();
      return report(format_error("the frame is " + std::to_string(image->width) + "x" +
                                 std::to_string(image->height) + ", frame_00000.png is " +
                                 std::to_string(width) + "x" + std::to_string(height))
                        .with_file(path));
    }
    if (Status s = writer->add_frame(*image); !s) {
      progress.stop();
      return report(s);
    }
    progress.advance();
  }
  progress.stop();
  if (Status s = writer->finish(); !s) return report(s);
  print_warnings(a.output, writer->warnings());
  std::fprintf(stderr, "splatrig: encoded %lld frames (%dx%d, %g fps) from %s into %s\n",
               static_cast<long long>(n), width, height, a.fps, a.input.c_str(), a.output.c_str());
  return kExitOk;
}

}  // namespace

void add_encode_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<EncodeArgs>();
  CLI::App* sub = app.add_subcommand(
      "encode",
      "Encode a directory of PNG frames (frame_00000.png, frame_00001.png, ...: what animate, "
      "turntable and transfer --side-by-side write into a directory, e.g. the shards of a batch "
      "run with --frames put together) into one GIF or MP4. Given the same frames, size and fps, "
      "the file is the single run's, byte for byte. Every frame from frame_00000.png on must be "
      "there: a gap (a shard missing) is an error, naming the first missing frame.");
  sub->add_option("FRAMES_DIR", args->input, "The frame directory")->required();
  sub->add_option("-o,--output", args->output, "anim.gif or anim.mp4 (written atomically)")
      ->required();
  sub->add_option("--fps", args->fps,
                  "Frames per second: the single run's (animate and turntable print it; GIF: at "
                  "most 100)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1000.0));
  sub->add_option("--count", args->count,
                  "The run's frame count: frames 0..N-1 must all be there (a missing last shard "
                  "is caught too); later frame files are left out with a warning")
      ->check(CLI::Range(1, 999999999));
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_encode(*args); }; });
}

}  // namespace splatrig::cli
