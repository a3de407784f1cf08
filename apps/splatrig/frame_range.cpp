#include "frame_range.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>
#include <vector>

#include "splatrig/io/file_bytes.h"
#include "splatrig/io/splat_file.h"

namespace splatrig::cli {

namespace {

namespace fs = std::filesystem;

// Frame numbers, shard indices and counts: at most 9 digits, so I·N fits in 64 bits.
constexpr std::size_t kMaxDigits = 9;

// A decimal number of 1..kMaxDigits digits, or nullopt.
std::optional<std::int64_t> parse_number(const std::string& text) {
  if (text.empty() || text.size() > kMaxDigits ||
      text.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::stoll(text);
}

Status bad_frames(const std::string& text, const std::string& why) {
  return usage_error("--frames '" + text + "': " + why);
}

// The frame directory of one shard (see open_shard_png_writer).
class ShardDirectory {
 public:
  ShardDirectory(std::string dir, std::string extension, std::int64_t first)
      : target_(std::move(dir)),
        temporary_(io::temporary_path_next_to(target_)),
        extension_(std::move(extension)),
        first_(first) {}
  ~ShardDirectory() {
    std::error_code ec;
    if (!committed_) fs::remove_all(temporary_, ec);  // best effort: nothing useful to report
  }
  ShardDirectory(const ShardDirectory&) = delete;
  ShardDirectory& operator=(const ShardDirectory&) = delete;

  Status create() {
    std::error_code ec;
    if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
      return write_error("exists and is not a directory").with_file(target_);
    if (!fs::create_directory(temporary_, ec))
      return write_error("cannot create the frame directory: " + ec.message()).with_file(target_);
    return Status::ok();
  }

  // The next frame's name, where it is written now and where it goes at the end.
  std::string next_name() const {
    return io::SplatSequenceWriter::frame_name(first_ + written_, extension_);
  }
  std::string next_temporary() const { return (fs::path(temporary_) / next_name()).string(); }
  std::string next_target() const { return (fs::path(target_) / next_name()).string(); }
  void frame_written() { ++written_; }
  std::int64_t frames() const { return written_; }
  bool finished() const { return committed_; }

  // Creates the target when missing (another shard may do so at the same moment: fine) and
  // moves every frame in.
  Status commit() {
    if (written_ == 0) return usage_error("no frames to write").with_file(target_);
    std::error_code ec;
    fs::create_directory(target_, ec);
    if (!fs::is_directory(target_, ec))
      return write_error("cannot create the frame directory").with_file(target_);
    for (std::int64_t i = 0; i < written_; ++i) {
      const std::string name = io::SplatSequenceWriter::frame_name(first_ + i, extension_);
      const fs::path from = fs::path(temporary_) / name, to = fs::path(target_) / name;
      if (std::rename(from.c_str(), to.c_str()) != 0)
        return write_error(std::string("cannot move frame into place: ") + std::strerror(errno))
            .with_file(to.string());
    }
    fs::remove_all(temporary_, ec);
    committed_ = true;
    return Status::ok();
  }

 private:
  std::string target_, temporary_, extension_;
  std::int64_t first_ = 0, written_ = 0;
  bool committed_ = false;
};

class ShardPngWriter final : public io::AnimationWriter {
 public:
  ShardPngWriter(const std::string& dir, const io::AnimationOptions& options, std::int64_t first)
      : dir_(dir, ".png", first), options_(options) {}
  Status create() { return dir_.create(); }

  Status add_frame(const io::Image& frame) override {
    if (dir_.finished())
      return usage_error("add_frame() after finish()").with_file(dir_.next_target());
    if (Status s = frame.validate(); !s) return s.with_file(dir_.next_target());
    if (frame.width != options_.width || frame.height != options_.height)
      return usage_error("the frame is " + std::to_string(frame.width) + "x" +
                         std::to_string(frame.height) + ", the animation is " +
                         std::to_string(options_.width) + "x" + std::to_string(options_.height))
          .with_file(dir_.next_target());
    // What the single run's PNG sequence writer does with the frame: the same bytes.
    if (Status s = io::write_image(frame, dir_.next_temporary()); !s)
      return write_error(s.message()).with_file(dir_.next_target());
    dir_.frame_written();
    return Status::ok();
  }
  Status finish() override { return dir_.commit(); }

 private:
  ShardDirectory dir_;
  io::AnimationOptions options_;
};

class ShardSplatWriter final : public io::SplatSequenceWriter {
 public:
  ShardSplatWriter(const std::string& dir, const std::string& extension, std::int64_t first)
      : dir_(dir, extension, first) {}
  Status create() { return dir_.create(); }

  Status add_frame(const GaussianCloud& cloud) override {
    if (dir_.finished())
      return usage_error("the sequence is finished").with_file(dir_.next_target());
    if (Status s = io::write_splat_file(cloud, dir_.next_temporary()); !s)
      return write_error(s.message()).with_file(dir_.next_target());
    dir_.frame_written();
    return Status::ok();
  }
  Status finish() override { return dir_.commit(); }
  std::int64_t frames() const override { return dir_.frames(); }
  const std::vector<std::string>& warnings() const override { return warnings_; }

 private:
  ShardDirectory dir_;
  std::vector<std::string> warnings_;  // none: other shards' frames are expected
};

std::string without_trailing_slashes(std::string dir) {
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return dir;
}

}  // namespace

Result<FrameSelection> parse_frame_selection(const std::string& text) {
  FrameSelection sel;
  sel.given = true;
  sel.text = text;
  if (const std::size_t slash = text.find('/'); slash != std::string::npos) {
    sel.shard = parse_number(text.substr(0, slash));
    sel.shards = parse_number(text.substr(slash + 1));
    if (!sel.shard || !sel.shards)
      return bad_frames(text, "use A:B (frames A to B-1) or I/S (shard I of S, from 0)");
    if (*sel.shards == 0 || *sel.shard >= *sel.shards)
      return bad_frames(text, "shard I of S needs 0 <= I < S");
    return sel;
  }
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos)
    return bad_frames(text, "use A:B (frames A to B-1) or I/S (shard I of S, from 0)");
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  const std::optional<std::int64_t> first =
      a.empty() ? std::optional<std::int64_t>(0) : parse_number(a);
  const std::optional<std::int64_t> end = b.empty() ? std::nullopt : parse_number(b);
  if (!first || (!b.empty() && !end))
    return bad_frames(text, "use A:B (frames A to B-1, either end may be left out) or I/S");
  if (end && *end <= *first) return bad_frames(text, "the range is empty (need A < B)");
  sel.first = *first;
  sel.end = end;
  return sel;
}

Result<FrameSpan> select_frames(const FrameSelection& selection, std::int64_t count) {
  if (!selection.given) return FrameSpan{0, count};
  const std::string frames = std::to_string(count) + " frame" + (count == 1 ? "" : "s") +
                             " (0:" + std::to_string(count) + ")";
  if (selection.shard) {
    const std::int64_t s = *selection.shards, i = *selection.shard;
    const FrameSpan span{i * count / s, (i + 1) * count / s};
    if (span.size() == 0)
      return bad_frames(selection.text, "the run's " + frames + " are too few for " +
                                            std::to_string(s) + " shards");
    return span;
  }
  const FrameSpan span{selection.first, selection.end.value_or(count)};
  if (span.end > count || span.first >= count)
    return bad_frames(selection.text, "outside the run's " + frames);
  return span;
}

std::string describe_span(const FrameSpan& span, std::int64_t count) {
  if (span.first == 0 && span.end == count) return std::to_string(count) + " frames";
  return "frames " + std::to_string(span.first) + ".." + std::to_string(span.end - 1) + " of " +
         std::to_string(count);
}

std::string frames_option_help(const std::string& what, const std::string& output) {
  return "Only some " + what +
         ", for a shard of a batch run: A:B is frames A to B-1 (half open, from 0; A: and :B "
         "leave an end open), I/S is shard I of S (0 <= I < S; frames floor(I*N/S) to "
         "floor((I+1)*N/S)-1 of the N). Frame files keep their numbers in the whole run, so " +
         output +
         " must be a frame directory (shards may share it); `splatrig encode DIR -o OUT.mp4` "
         "makes the single file";
}

Result<std::unique_ptr<io::AnimationWriter>> open_shard_png_writer(
    const std::string& dir, const io::AnimationOptions& options, std::int64_t first) {
  auto w = std::make_unique<ShardPngWriter>(without_trailing_slashes(dir), options, first);
  if (Status s = w->create(); !s) return s;
  return std::unique_ptr<io::AnimationWriter>(std::move(w));
}

Result<std::unique_ptr<io::SplatSequenceWriter>> open_shard_splat_writer(
    const std::string& dir, const std::string& extension, std::int64_t first) {
  auto w = std::make_unique<ShardSplatWriter>(without_trailing_slashes(dir), extension, first);
  if (Status s = w->create(); !s) return s;
  return std::unique_ptr<io::SplatSequenceWriter>(std::move(w));
}

}  // namespace splatrig::cli
