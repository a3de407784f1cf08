// Loading the FFmpeg module on first use, and io's entry points that forward to it
// (ffmpeg_module.h).
#include "ffmpeg_module.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace splatrig::io {

namespace detail {

namespace {

constexpr const char* kModuleFile = "splatrig_ffmpeg.so";

std::vector<std::string> module_candidates() {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  if (const char* env = std::getenv("SPLATRIG_FFMPEG_MODULE"); env && *env) out.emplace_back(env);
  auto beside = [&](const fs::path& dir) {
    for (const fs::path& p : {dir / kModuleFile, (dir / ".." / "lib" / kModuleFile).lexically_normal(),
                              (dir / ".." / "lib" / "splatrig" / kModuleFile).lexically_normal()})
      if (std::find(out.begin(), out.end(), p.string()) == out.end()) out.push_back(p.string());
  };
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) beside(exe.parent_path());
  // The object holding this code, when it is a shared library of its own.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&module_candidates), &info) && info.dli_fname &&
      *info.dli_fname) {
    const fs::path self = fs::absolute(info.dli_fname, ec);
    if (!ec) beside(self.parent_path());
  }
  // The build tree this library was built in, then where it is installed (lib/splatrig).
  for (const char* dir : {SPLATRIG_FFMPEG_BUILD_DIR, SPLATRIG_FFMPEG_INSTALL_DIR}) {
    const std::string p = (fs::path(dir) / kModuleFile).string();
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  }
  return out;
}

Result<const FfmpegApi*> load_module() {
  std::string tried;
  for (const std::string& path : module_candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle)
      return unreadable_error(std::string("cannot load the FFmpeg module (video, GIF and MP4 "
                                          "need it): ") + dlerror())
          .with_file(path);
    using Entry = const FfmpegApi* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "splatrig_ffmpeg_api"));
    const FfmpegApi* api = entry ? entry() : nullptr;
    if (!api || api->version != kFfmpegApiVersion)
      return unreadable_error("not the FFmpeg module of this splatrig build").with_file(path);
    return api;  // never unloaded: writers and readers it made may outlive any scope
  }
  return unreadable_error("the FFmpeg module " + std::string(kModuleFile) +
                          " (video, GIF and MP4 need it) was not found; looked for " + tried +
                          " (set SPLATRIG_FFMPEG_MODULE to its path)");
}

}  // namespace

Result<const FfmpegApi*> ffmpeg_api() {
  static const Result<const FfmpegApi*> api = load_module();
  return api;
}

WriterResult open_gif_writer(const std::string& path, const AnimationOptions& options) {
  Result<const FfmpegApi*> api = ffmpeg_api();
  if (!api) return api.status();
  return (*api)->open_gif(path, options);
}

WriterResult open_mp4_writer(const std::string& path, const AnimationOptions& options) {
  Result<const FfmpegApi*> api = ffmpeg_api();
  if (!api) return api.status();
  return (*api)->open_mp4(path, options);
}

}  // namespace detail

Result<std::unique_ptr<VideoReader>> VideoReader::open(const std::string& path) {
  Result<const detail::FfmpegApi*> api = detail::ffmpeg_api();
  if (!api) return api.status();
  return (*api)->open_video(path);
}

}  // namespace splatrig::io
