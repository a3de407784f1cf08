// --frames for the multi-frame commands (animate, turntable, transfer's side-by-side): one shard
// of a run, written as the run's own frame files under their own numbers, so that the shards'
// frame directories put together are the single run's, byte for byte (README "Batch runs").
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "splatrig/core/status.h"
#include "splatrig/io/image.h"
#include "splatrig/io/splat_sequence.h"

namespace splatrig::cli {

// What --frames asked for, before the run's frame count is known.
struct FrameSelection {
  bool given = false;  // false: every frame
  // "A:B": the half-open range [A, B) of the run's output frames; A defaults to 0, B to the end.
  std::int64_t first = 0;
  std::optional<std::int64_t> end;
  // "I/S": shard I of S (0 <= I < S), frames [floor(I·N/S), floor((I+1)·N/S)) of a run of N.
  std::optional<std::int64_t> shard, shards;
  std::string text;  // as given, for messages
};

// Parses "A:B", "A:", ":B", ":" or "I/S" (decimal, no signs or spaces). kUsage naming --frames
// and the text otherwise, or for A >= B, I >= S, S = 0.
Result<FrameSelection> parse_frame_selection(const std::string& text);

// The frames [first, end) of a run of `count` frames that `selection` picks (all of them when
// not given). kUsage naming --frames when the range reaches past the run (B > count) or picks
// nothing (A >= count; a shard of a run with fewer frames than shards).
struct FrameSpan {
  std::int64_t first = 0, end = 0;
  std::int64_t size() const { return end - first; }
};
Result<FrameSpan> select_frames(const FrameSelection& selection, std::int64_t count);

// "frames 10..19 of 40" for summaries ("40 frames" when the span is the whole run).
std::string describe_span(const FrameSpan& span, std::int64_t count);

// The --help text of --frames: `what` ("frames of the orbit", ...), written by the option
// `output` ("-o").
std::string frames_option_help(const std::string& what, const std::string& output = "-o");

// Writers for a shard's frame directory: frame_<n>.png (or .ply, .spz, .sog) numbered from
// `first` (the span's first frame in the whole run), written into a hidden temporary directory
// beside `dir` and moved into `dir` by finish(), one atomic rename each. `dir` is created when
// missing and may hold other shards' frames, which are left as they are (so shards can write one
// directory at the same time); an unfinished writer removes its temporary directory: a failed
// shard leaves nothing. Frame names are io::SplatSequenceWriter::frame_name's, the names the
// single run's writers give. Errors: kWriteFailed naming `dir` (or the frame).
Result<std::unique_ptr<io::AnimationWriter>> open_shard_png_writer(
    const std::string& dir, const io::AnimationOptions& options, std::int64_t first);
Result<std::unique_ptr<io::SplatSequenceWriter>> open_shard_splat_writer(
    const std::string& dir, const std::string& extension, std::int64_t first);

}  // namespace splatrig::cli
