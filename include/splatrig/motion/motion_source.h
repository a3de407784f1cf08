// splatrig/motion/motion_source.h — any motion source read into frames for transfer(): a video
// (BlazePose tracking, pose_track.h), a BVH clip (bvh.h) or a glTF/GLB animation clip
// (gltf_clip.h), told apart by the file's extension. What `splatrig transfer` reads.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "splatrig/core/status.h"
#include "splatrig/motion/pose_track.h"
#include "splatrig/motion/transfer.h"
#include "splatrig/pose/pose_estimator.h"

namespace splatrig::motion {

enum class SourceKind { kVideo, kBvh, kGltf };

// .bvh: kBvh; .glb, .gltf: kGltf; anything else a video (FFmpeg decides whether it reads it).
SourceKind source_kind(const std::string& path);

struct SourceOptions {
  double start_s = 0;  // source frames with time in [start_s, end_s) are used
  double end_s = std::numeric_limits<double>::infinity();
  // Sampling. Video and BVH: every `every`-th frame, else every round(source fps / fps)-th, else
  // all. glTF: every 1/fps seconds, else the clip's key times (every must be 0).
  double fps = 0;
  int every = 0;
  std::string map;        // BVH and glTF: a splatrig.bvh_map/1 joint map file (empty: by name)
  std::string animation;  // glTF: the animation, by name or index (empty: the first)
  // Video only.
  pose::ModelKind landmark_model = pose::ModelKind::kPoseLandmarkFull;
  std::string model_dir;  // empty: pose::model_dir()
  int threads = 0;        // <= 0: all cores
  bool partial = false;   // a decoding error mid-clip keeps the frames before it
  // Optional, video: after each used frame (frames so far, the expected count or 0).
  std::function<void(int, std::int64_t)> progress;
  // Optional, video: every used frame with its detection.
  std::function<void(const io::Image&, const pose::PoseResult&)> on_frame;
};

struct SourceRead {
  SourceKind kind = SourceKind::kVideo;
  SourceFrames frames;
  int every = 1;        // the sampling step used (video and BVH)
  int filled = 0;       // video: frames with nobody, filled from their neighbours
  std::string stopped;  // video with partial: why decoding stopped early (empty: the whole clip)
};

// Reads the source's frames. usage_error for options that do not apply to its kind (map for a
// video, animation for a non-glTF source, every for glTF) or out of range (start/end, fps); the
// readers' errors (naming the file) otherwise.
Result<SourceRead> read_motion_source(const std::string& path, const SourceOptions& options);

}  // namespace splatrig::motion
