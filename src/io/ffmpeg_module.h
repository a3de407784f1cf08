// Internal: the FFmpeg half of io (video reading, GIF and MP4 writing) is built as a module,
// splatrig_ffmpeg.so, and loaded on first use, so that a command that touches no video does not
// load FFmpeg and its ~150 shared libraries at start-up (50 ms of every process here). The module
// holds src/io/ffmpeg/; io forwards VideoReader::open and the GIF and MP4 writers to it. Not
// installed.
#pragma once

#include <memory>
#include <string>

#include "animation_writers.h"
#include "splatrig/io/video_reader.h"

namespace splatrig::io::detail {

inline constexpr int kFfmpegApiVersion = 1;

struct FfmpegApi {
  int version = kFfmpegApiVersion;
  WriterResult (*open_gif)(const std::string& path, const AnimationOptions& options);
  WriterResult (*open_mp4)(const std::string& path, const AnimationOptions& options);
  Result<std::unique_ptr<VideoReader>> (*open_video)(const std::string& path);
};

// The module's entry points (loaded once, thread-safe). It is looked for as
// $SPLATRIG_FFMPEG_MODULE, then beside the program and in ../lib and ../lib/splatrig from it
// (the build tree's bin/, tests/ and lib/; an installed bin/), then in the build tree's lib/ and
// the install prefix's lib/splatrig as configured. Errors (kUnreadable) name where it was
// looked for.
Result<const FfmpegApi*> ffmpeg_api();

// Defined in the module (src/io/ffmpeg/).
WriterResult ffmpeg_open_gif_writer(const std::string& path, const AnimationOptions& options);
WriterResult ffmpeg_open_mp4_writer(const std::string& path, const AnimationOptions& options);
Result<std::unique_ptr<VideoReader>> ffmpeg_open_video(const std::string& path);

}  // namespace splatrig::io::detail

// The module's one exported symbol.
extern "C" const splatrig::io::detail::FfmpegApi* splatrig_ffmpeg_api();
