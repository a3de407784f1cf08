// splatrig render AVATAR -o OUT.png [--view V | --yaw DEG --pitch DEG | --camera CAM.json]
//   [--width W --height H] [--background R,G,B] [--sh-degree N] [--depth DEPTH.png]
//   [--save-camera] [--threads N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "render_settings.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/image.h"
#include "splatrig/render/camera.h"
#include "splatrig/render/renderer.h"

namespace splatrig::cli {

namespace {

constexpr int kDefaultSide = 768;

struct RenderArgs {
  std::string input, output, view, camera_file, depth_output;
  double yaw = 0, pitch = 0;
  bool save_camera = false;
  RenderSettings settings;
};

Status check_image_path(const std::string& path, const char* option) {
  const std::string ext = io::lower_extension(path);
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") return Status::ok();
  return usage_error(std::string(option) + " '" + path +
                     "': images are written as .png, .jpg or .jpeg");
}

// Depth as an 8-bit grey picture for looking at, not for measuring: near is bright (255), the
// farthest covered pixel dark (32), uncovered pixels (alpha < 0.5) black.
io::Image depth_picture(const render::Frame& frame) {
  io::Image im{frame.width, frame.height, 1,
               std::vector<std::uint8_t>(static_cast<std::size_t>(frame.width) * frame.height)};
  float near = std::numeric_limits<float>::max(), far = 0;
  auto covered = [&](std::size_t i) { return frame.alpha[i] >= 0.5f && frame.depth[i] > 0; };
  for (std::size_t i = 0; i < im.pixels.size(); ++i)
    if (covered(i)) {
      near = std::min(near, frame.depth[i]);
      far = std::max(far, frame.depth[i]);
    }
  const float range = far > near ? far - near : 1.0f;
  for (std::size_t i = 0; i < im.pixels.size(); ++i)
    if (covered(i))
      im.pixels[i] =
          static_cast<std::uint8_t>(std::lround(255 - 223 * (frame.depth[i] - near) / range));
  return im;
}

// Scales a camera's intrinsics to a new image size (the same view, more or fewer pixels).
render::Camera resized(render::Camera cam, int width, int height) {
  const double sx = static_cast<double>(width) / cam.width;
  const double sy = static_cast<double>(height) / cam.height;
  cam.fx *= sx;
  cam.cx *= sx;
  cam.fy *= sy;
  cam.cy *= sy;
  cam.width = width;
  cam.height = height;
  return cam;
}

std::string camera_output_path(const std::string& output) {
  return std::filesystem::path(output).replace_extension(".camera.json").string();
}

// Outputs written so far by this run; removed again if a later one fails, so a failed run
// leaves nothing.
class WrittenOutputs {
 public:
  ~WrittenOutputs() {
    if (keep_) return;
    for (const auto& p : paths_) std::remove(p.c_str());
  }
  Status add(Status s, const std::string& path) {
    if (s) paths_.push_back(path);
    return s;
  }
  void keep() { keep_ = true; }

 private:
  std::vector<std::string> paths_;
  bool keep_ = false;
};

int run_render(const RenderArgs& a) {
  // Everything that can be checked without the avatar first: usage errors come before I/O.
  if (Status s = check_image_path(a.output, "-o"); !s) return report(s);
  if (!a.depth_output.empty())
    if (Status s = check_image_path(a.depth_output, "--depth"); !s) return report(s);
  Result<render::RenderOptions> options = render_options(a.settings);
  if (!options) return report(options.status());
  options->want_depth = !a.depth_output.empty();
  render::View view = render::View::kFront;
  if (!a.view.empty()) {
    Result<render::View> v = render::parse_view(a.view);
    if (!v) return report(v.status());
    view = *v;
  }
  if (!std::isfinite(a.yaw) || !std::isfinite(a.pitch))
    return report(usage_error("--yaw and --pitch must be finite angles in degrees"));
  if (!a.camera_file.empty() && (a.settings.width > 0) != (a.settings.height > 0))
    return report(
        usage_error("with --camera, give both --width and --height (to rescale the "
                    "camera) or neither (to use its own size)"));

  Result<GaussianCloud> cloud = load_avatar(a.input);
  if (!cloud) return report(cloud.status());

  render::Camera camera;
  std::string described;
  if (!a.camera_file.empty()) {
    Result<render::Camera> c = render::read_camera_json(a.camera_file);
    if (!c) return report(c.status());
    camera = a.settings.width > 0 ? resized(*c, a.settings.width, a.settings.height) : *c;
    described = "camera " + a.camera_file;
  } else {
    render::FramingOptions framing;
    resolve_size(a.settings, kDefaultSide, &framing.width, &framing.height);
    if (Status s = framing.validate(); !s) return report(s);
    if (!a.view.empty() || (a.yaw == 0 && a.pitch == 0)) {
      camera = render::view_camera(*cloud, view, framing);
      described = std::string(render::view_name(view)) + " view";
    } else {
      camera = render::orbit_camera(*cloud, a.yaw, a.pitch, framing);
      char text[64];
      std::snprintf(text, sizeof text, "yaw %g deg, pitch %g deg", a.yaw, a.pitch);
      described = text;
    }
  }

  render::Renderer renderer;
  render::Frame frame;
  const auto start = std::chrono::steady_clock::now();
  if (Status s = renderer.render(*cloud, camera, *options, &frame); !s) return report(s);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  WrittenOutputs written;
  if (Status s = written.add(io::write_image(render::to_image(frame), a.output), a.output); !s)
    return report(s);
  if (!a.depth_output.empty())
    if (Status s =
            written.add(io::write_image(depth_picture(frame), a.depth_output), a.depth_output);
        !s)
      return report(s);
  if (a.save_camera) {
    const std::string path = camera_output_path(a.output);
    if (Status s = written.add(render::write_camera_json(camera, path), path); !s) return report(s);
  }
  written.keep();
  std::fprintf(stderr, "splatrig: rendered %zu Gaussians at %dx%d (%s) in %.0f ms, wrote %s\n",
               cloud->size(), camera.width, camera.height, described.c_str(), ms, a.output.c_str());
  return kExitOk;
}

}  // namespace

void add_render_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* sub = app.add_subcommand(
      "render",
      "Render an avatar to a PNG or JPEG with the CPU 3DGS rasterizer. The camera frames the "
      "avatar automatically (a named --view, or an orbit by --yaw/--pitch around the middle of "
      "its 1-99 % bounds, outlier floaters ignored), or comes from a camera JSON (ours or an INRIA "
      "cameras.json entry).");
  sub->add_option("AVATAR", args->input, "Input splat file (.ply, .compressed.ply, .splat, .glb, .gltf)")
      ->required();
  sub->add_option("-o,--output", args->output, "Output image, .png or .jpg (written atomically)")
      ->required();
  auto* view = sub->add_option("--view", args->view,
                               "Named view: front, back, left, right or top (default front)");
  auto* yaw = sub->add_option("--yaw", args->yaw,
                              "Orbit angle about +y towards the avatar's left, degrees");
  auto* pitch = sub->add_option("--pitch", args->pitch, "Orbit elevation, degrees (90: top)");
  auto* camera = sub->add_option("--camera", args->camera_file,
                                 "Camera JSON (splatrig.camera/1 or an INRIA cameras.json entry)");
  view->excludes(yaw)->excludes(pitch)->excludes(camera);
  camera->excludes(yaw)->excludes(pitch);
  add_render_settings(sub, &args->settings, kDefaultSide);
  sub->add_option("--depth", args->depth_output,
                  "Also write depth as a grey picture (near bright, far dark, empty black); for "
                  "looking at, not for measuring");
  sub->add_flag("--save-camera", args->save_camera,
                "Also write the camera used next to the output, as OUT.camera.json (reusable "
                "with --camera)");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_render(*args); }; });
}

}  // namespace splatrig::cli
