// splatrig rig AVATAR -o RIG_DIR [--method multiview|paper] [--views K] [--model lite|full|heavy]
//   [--up AXIS] [--front AXIS] [--pitch DEG] [--depth-factor F] [--no-center] [--bones SET]
//   [--view-size PX] [--model-dir DIR] [--threads N] [--json]
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "progress.h"
#include "render_settings.h"
#include "rig_common.h"
#include "splatrig/autorig/auto_rig.h"
#include "splatrig/autorig/orientation.h"
#include "splatrig/autorig/rig_report.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/image.h"

namespace splatrig::cli {

namespace {

namespace fs = std::filesystem;

struct RigArgs {
  std::string avatar, output, method = "multiview", model = "heavy", up, front, bones = "humanoid",
                              model_dir, weights = "smooth", binding = "contact";
  std::vector<std::string> attach;
  int views = 8, view_size = 512, threads = 0;
  double pitch = 10, depth_factor = 0.1;
  bool no_center = false, json = false;
};

// Where the report goes when there is no rig: next to the rig directory, so that the rig
// directory itself is never half-made.
std::string failed_report_dir(const std::string& output) {
  fs::path p = fs::path(output).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();
  return p.string() + ".report";
}

Status write_failed_report(const autorig::AutoRigResult& r, const std::string& dir,
                           const std::string& source) {
  Result<std::vector<autorig::NamedImage>> images = autorig::report_images(r);
  if (!images) return images.status();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return write_error("cannot create the report directory").with_file(dir);
  for (const auto& [name, img] : *images) {
    const std::string file = (fs::path(dir) / fs::path(name).filename()).string();
    if (Status s = io::write_image(img, file); !s) return s;
  }
  if (Status s = io::write_text_file_atomic((fs::path(dir) / "report.html").string(),
                                             autorig::report_html(r, *images, source));
      !s)
    return s;
  return io::write_text_file_atomic((fs::path(dir) / "rig_report.json").string(),
                                    autorig::report_json(r, source));
}

void print_summary(const autorig::AutoRigResult& r, const std::string& out) {
  const auto& t = r.timings;
  std::printf("up in file frame (%.3f, %.3f, %.3f)%s, facing (%.3f, %.3f, %.3f), height %.3f %s\n",
              r.up_world.x(), r.up_world.y(), r.up_world.z(),
              r.up_flipped ? " [flipped from the first guess]" : "", r.facing_world.x(),
              r.facing_world.y(), r.facing_world.z(), r.axes.height(), r.units.c_str());
  int detected = 0;
  for (const auto& v : r.views) detected += v.pose.detected ? 1 : 0;
  std::printf("views: %zu rendered, %d with a person\n", r.views.size(), detected);
  std::printf(
      "time: axes %.1f ms, models %.1f ms, render %.1f ms, detection %.1f ms, triangulation %.2f "
      "ms, "
      "centring %.1f ms, transform %.1f ms, binding %.1f ms, total %.1f ms\n",
      t.axes_ms, t.load_models_ms, t.render_ms, t.detect_ms, t.triangulate_ms, t.center_ms,
      t.transform_ms, t.bind_ms, t.total_ms);
  if (r.contact) std::printf("%s\n", contact_summary(*r.contact).c_str());
  std::printf("gaussians %zu, unbound %zu; wrote %s (report in %s/report/report.html)\n",
              r.rig.binding.size(), r.rig.binding.unbound_count(), out.c_str(), out.c_str());
}

int run_rig(const RigArgs& a) {
  autorig::AutoRigOptions o;
  {
    Result<autorig::SkeletonMethod> m = autorig::parse_skeleton_method(a.method);
    if (!m) return report(m.status());
    o.method = *m;
    Result<pose::ModelKind> k = pose::parse_landmark_model(a.model);
    if (!k) return report(k.status());
    o.landmark_model = *k;
    Result<rig::BoneSet> b = rig::parse_bone_set(a.bones);
    if (!b) return report(b.status());
    o.bones = *b;
  }
  if (!a.up.empty()) {
    Result<Eigen::Vector3d> up = autorig::parse_axis(a.up, "--up");
    if (!up) return report(up.status());
    o.up_world = *up;
  }
  if (!a.front.empty()) {
    Result<Eigen::Vector3d> f = autorig::parse_axis(a.front, "--front");
    if (!f) return report(f.status());
    o.facing_world = *f;
  }
  o.views = a.views;
  o.pitch_deg = a.pitch;
  o.paper_depth_factor = a.depth_factor;
  o.center_joints = !a.no_center;
  o.model_dir = a.model_dir;
  o.view.image_size = a.view_size;
  o.view.threads = a.threads;
  o.threads = a.threads;
  if (Status s = o.validate(); !s) return report(s);
  if (Result<bool> w = parse_weights_option(a.weights); !w) return report(w.status());
  Result<bool> contact_aware = parse_binding_option(a.binding);
  if (!contact_aware) return report(contact_aware.status());
  o.contact_binding = *contact_aware;
  if (Status s = rig::check_rig_dir_output(a.output); !s) return report(s);
  Result<std::vector<rig::Attachment>> attachments = parse_attachments(a.attach);
  if (!attachments) return report(attachments.status());

  Result<GaussianCloud> cloud = load_avatar(a.avatar);
  if (!cloud) return report(cloud.status());

  std::unique_ptr<ProgressBar> bar;
  std::string stage;
  o.progress = [&](std::string_view name, int done, int total) {
    if (name != stage) {
      bar.reset();
      stage = std::string(name);
      bar = std::make_unique<ProgressBar>("rig: " + stage, std::max(1, total));
    }
    if (done > 0) bar->advance();
  };
  Result<autorig::AutoRigResult> r = autorig::auto_rig(std::move(*cloud), a.avatar, o);
  bar.reset();
  if (!r) return report(r.status());

  if (!r->person_found) {
    const std::string dir = failed_report_dir(a.output);
    const Status s = write_failed_report(*r, dir, a.avatar);
    std::fprintf(stderr, "splatrig: error: %s: %s; no rig written%s\n", a.avatar.c_str(),
                 r->failure.c_str(),
                 s ? (" (the views are in " + dir + "/report.html)").c_str() : "");
    if (!s) report(s);
    return kExitNoPerson;
  }

  if (Status s = rig::add_attachments(
          r->rig, r->contact ? r->contact->props : std::vector<rig::Attachment>{},
          std::move(*attachments));
      !s)
    return report(s);
  if (Status s = add_skin_weights(r->rig, a.weights, a.threads); !s) return report(s);
  Result<std::vector<autorig::NamedImage>> images = autorig::report_images(*r, {512, a.threads});
  if (!images) return report(images.status());
  Result<std::vector<autorig::NamedImage>> weight_images = weight_pictures(r->rig, 512, a.threads);
  if (!weight_images) return report(weight_images.status());
  for (auto& w : *weight_images) images->push_back(std::move(w));
  Result<std::vector<autorig::NamedImage>> views =
      binding_pictures(r->rig, "report/", 512, a.threads);
  if (!views) return report(views.status());
  for (auto& v : *views) images->push_back(std::move(v));
  std::vector<std::pair<std::string, std::string>> texts = {
      {"report/report.html", autorig::report_html(*r, *images, a.avatar)},
      {"report/rig_report.json", autorig::report_json(*r, a.avatar)}};
  // segmentation.png at the top as `bind` writes it, too.
  for (const auto& [name, img] : *images)
    if (name == "report/segmentation.png") {
      images->emplace_back("segmentation.png", img);
      break;
    }
  if (Status s = rig::write_rig_dir_atomic(r->rig, a.output, *images, texts); !s)
    return report(s);
  if (a.json)
    std::printf("%s\n", autorig::report_json(*r, a.avatar).c_str());
  else
    print_summary(*r, a.output);
  return kExitOk;
}

}  // namespace

void add_rig_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<RigArgs>();
  CLI::App* sub = app.add_subcommand(
      "rig",
      "Rig an avatar automatically, from any frame: finds its up axis (robust principal axes, "
      "confirmed by detection, upside down too if needed) and facing (BlazePose's world "
      "landmarks in K views around it), estimates the 33-joint skeleton (multiview: landmarks "
      "triangulated from the K exact cameras, limb joints centred in the limb; paper: one "
      "frontal view + MediaPipe depth flattened + Procrustes on hands and feet), puts the "
      "avatar into the rig frame (+y up, +z facing, +x its left; the file's units, metres when "
      "its height is a person's), binds every Gaussian to a bone (contact-aware: see --binding) "
      "and writes the rig "
      "directory (avatar.ply, skeleton.json, binding.bin, rig.json with the file → rig "
      "transform, segmentation.png) plus report/: every view with its landmarks, the skeleton "
      "over front and side renders, the segmentation, report.html and rig_report.json. No "
      "person in any view: exit 6 and no rig, the views go to RIG_DIR.report/.");
  sub->add_option("AVATAR", args->avatar, "Input splat file (.ply, .compressed.ply, .splat, .glb, .gltf)")
      ->required();
  sub->add_option("-o,--output", args->output,
                  "Rig directory to write (created; an existing rig in it is replaced; any other "
                  "non-empty directory is refused). All or nothing.")
      ->required();
  sub->add_option("--method", args->method, "Skeleton method: multiview (default) or paper")
      ->capture_default_str();
  sub->add_option("--views", args->views, "Views around the avatar (2..64)")->capture_default_str();
  sub->add_option("--pitch", args->pitch, "Elevation of the views, degrees")->capture_default_str();
  sub->add_option("--model", args->model, "BlazePose landmark model: lite, full or heavy")
      ->capture_default_str();
  sub->add_option("--up", args->up,
                  "The file's up axis (+x, -x, +y, -y, +z, -z), instead of finding it")
      ->type_name("AXIS");
  sub->add_option("--front", args->front,
                  "The file's facing axis (the way the avatar looks), instead of finding it")
      ->type_name("AXIS");
  sub->add_option("--depth-factor", args->depth_factor,
                  "Paper method: MediaPipe's depth is multiplied by this (0 flat .. 1 as is)")
      ->capture_default_str();
  sub->add_flag("--no-center", args->no_center,
                "Multiview: keep the triangulated limb joints (no centring in the limb)");
  add_binding_options(sub, args->binding, args->attach);
  sub->add_option("--weights", args->weights,
                  "Skin weights: smooth (default; weights.bin + weights_<joint>.png) or hard")
      ->capture_default_str();
  sub->add_option("--bones", args->bones,
                  "Bone set: humanoid (a spine chain, neck, head and clavicles; the default), tree "
                  "(a one-bone torso) or mediapipe")
      ->capture_default_str();
  sub->add_option("--view-size", args->view_size, "Size of the square views, pixels")
      ->capture_default_str();
  sub->add_option("--model-dir", args->model_dir,
                  "Model directory (default $SPLATRIG_MODEL_DIR or ~/.cache/splatrig/models)");
  sub->add_option("--threads", args->threads, "Threads (default 0: all cores)")
      ->check(CLI::Range(0, 1024));
  sub->add_flag("--json", args->json, "Print the rig report (splatrig.rig_report/1) on stdout");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_rig(*args); }; });
}

}  // namespace splatrig::cli
