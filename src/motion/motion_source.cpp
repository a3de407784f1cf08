// Any motion source read into frames (motion_source.h).
#include "splatrig/motion/motion_source.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "splatrig/io/file_bytes.h"
#include "splatrig/io/video_reader.h"
#include "splatrig/motion/bvh.h"
#include "splatrig/motion/gltf_clip.h"

namespace splatrig::motion {

namespace {

// Every-N from every, else from fps against the source rate, else 1.
int sampling_step(const SourceOptions& o, double source_fps) {
  if (o.every > 0) return o.every;
  if (o.fps > 0 && source_fps > 0)
    return std::max(1, static_cast<int>(std::lround(source_fps / o.fps)));
  return 1;
}

Result<SourceRead> read_video(const std::string& path, const SourceOptions& o) {
  SourceRead out;
  Result<std::unique_ptr<io::VideoReader>> probe = io::VideoReader::open(path);
  if (!probe) return probe.status();
  out.every = sampling_step(o, (*probe)->fps());
  const std::int64_t hint = (*probe)->frame_count_hint();
  probe->reset();
  TrackOptions to;
  to.landmark_model = o.landmark_model;
  to.model_dir = o.model_dir;
  to.start_s = o.start_s;
  to.end_s = o.end_s;
  to.every = out.every;
  to.threads = o.threads;
  to.partial = o.partial;
  const std::int64_t expected = hint > 0 ? std::max<std::int64_t>(1, hint / out.every) : 0;
  if (o.progress) to.progress = [&](int used, std::int64_t) { o.progress(used, expected); };
  to.on_frame = o.on_frame;
  Result<PoseTrack> track = track_video(path, to);
  if (!track) return track.status();
  out.filled = track->filled;
  out.stopped = track->stopped;
  out.frames = frames_from_track(*track);
  return out;
}

}  // namespace

SourceKind source_kind(const std::string& path) {
  const std::string ext = io::lower_extension(path);
  if (ext == ".bvh") return SourceKind::kBvh;
  if (ext == ".glb" || ext == ".gltf") return SourceKind::kGltf;
  return SourceKind::kVideo;
}

Result<SourceRead> read_motion_source(const std::string& path, const SourceOptions& o) {
  if (!(o.start_s >= 0) || !(o.end_s > o.start_s))
    return usage_error("start/end: need 0 <= start < end (seconds)");
  if (o.fps < 0 || !std::isfinite(o.fps)) return usage_error("fps must be > 0");
  if (o.every < 0) return usage_error("every must be >= 1");
  const SourceKind kind = source_kind(path);
  if (kind != SourceKind::kGltf && !o.animation.empty())
    return usage_error("an animation is chosen for glTF sources (.glb, .gltf) only")
        .with_file(path);
  if (kind == SourceKind::kVideo) {
    if (!o.map.empty()) return usage_error("a joint map is for BVH and glTF sources").with_file(path);
    return read_video(path, o);
  }
  SourceRead out;
  out.kind = kind;
  if (kind == SourceKind::kBvh) {
    Result<BvhClip> clip = read_bvh(path);
    if (!clip) return clip.status();
    Result<BvhMapping> map = map_bvh_joints(*clip, o.map);
    if (!map) return map.status();
    out.every = sampling_step(o, 1.0 / clip->frame_time_s);
    Result<SourceFrames> f = frames_from_bvh(*clip, *map, o.start_s, o.end_s, out.every);
    if (!f) return f.status();
    out.frames = std::move(*f);
    return out;
  }
  if (o.every > 0)
    return usage_error("every is for BVH and video sources (glTF: fps)").with_file(path);
  Result<GltfClip> clip = read_gltf_clip(path);
  if (!clip) return clip.status();
  Result<int> anim = find_animation(*clip, o.animation);
  if (!anim) return anim.status();
  Result<BvhMapping> map = map_gltf_joints(*clip, o.map);
  if (!map) return map.status();
  Result<SourceFrames> f = frames_from_gltf(*clip, *anim, *map, o.start_s, o.end_s, o.fps);
  if (!f) return f.status();
  out.frames = std::move(*f);
  return out;
}

}  // namespace splatrig::motion
