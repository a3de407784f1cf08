// The Python module `splatrig` (pybind11): splat files, Gaussian clouds as NumPy arrays without
// copies, transforms, rendering, BlazePose, rigging, binding and posing, motions (transfer,
// animate) and evaluation. Our Status errors become
// splatrig.Error subclasses carrying the same one-line message; long calls release the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "splatrig/splatrig.h"

namespace py = pybind11;
using namespace splatrig;

namespace {

// splatrig.Error and its subclasses, one per ErrorCode (set in the module init).
py::object g_errors[5];

[[noreturn]] void raise(const Status& s) {
  const int code = static_cast<int>(s.code());
  PyErr_SetString(g_errors[code >= 1 && code <= 4 ? code : 0].ptr(), s.to_string().c_str());
  throw py::error_already_set();
}
void check(const Status& s) {
  if (!s) raise(s);
}
template <class T>
T take(Result<T>&& r) {
  if (!r) raise(r.status());
  return std::move(*r);
}

// Runs f with the GIL released (f must not touch Python objects); its result is checked after.
template <class F>
auto nogil(F&& f) {
  py::gil_scoped_release free;
  return f();
}

using CloudPtr = std::shared_ptr<GaussianCloud>;

// A NumPy view of one of the cloud's arrays: no copy; the array keeps the cloud alive.
py::array view(const CloudPtr& c, FloatArray& a, std::vector<py::ssize_t> shape) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = sizeof(float);
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = step;
    step *= shape[i];
  }
  return py::array(py::dtype::of<float>(), shape, strides, a.data(), py::cast(c));
}

// Copies a float32 array of the given trailing shape into dst (n rows).
void fill(FloatArray& dst, const py::array_t<float, py::array::c_style | py::array::forcecast>& src,
          std::size_t n, std::vector<py::ssize_t> tail, const char* name) {
  std::size_t per = 1;
  for (auto t : tail) per *= static_cast<std::size_t>(t);
  if (static_cast<std::size_t>(src.size()) != n * per || src.ndim() < 1 ||
      static_cast<std::size_t>(src.shape(0)) != n)
    raise(usage_error(std::string(name) + ": expected " + std::to_string(n) + " rows of " +
                      std::to_string(per) + " values"));
  dst.assign(src.data(), src.data() + n * per);
}

Result<rig::RotationCommand> command_from(const py::handle& h) {
  if (py::isinstance<py::str>(h)) return rig::parse_command_string(h.cast<std::string>());
  // A dict as in pose.json: {"joint": 24 | "right_hip", "axis": "x" | [x, y, z], "angle": deg}.
  const std::string text = py::module_::import("json").attr("dumps")(h).cast<std::string>();
  Result<std::vector<rig::RotationCommand>> one =
      rig::parse_commands_json("[" + text + "]", "command");
  if (!one) return one.status();
  return one->front();
}

Result<rig::Pose> pose_from(const py::iterable& commands) {
  std::vector<rig::RotationCommand> list;
  for (const py::handle h : commands) {
    Result<rig::RotationCommand> c = command_from(h);
    if (!c) return c.status();
    list.push_back(*c);
  }
  return rig::pose_from_commands(list);
}

py::array image_array(io::Image&& image) {
  auto* owned = new io::Image(std::move(image));
  py::capsule free_it(owned, [](void* p) { delete static_cast<io::Image*>(p); });
  return py::array(py::dtype::of<std::uint8_t>(),
                   {static_cast<py::ssize_t>(owned->height), static_cast<py::ssize_t>(owned->width),
                    static_cast<py::ssize_t>(owned->channels)},
                   owned->pixels.data(), free_it);
}

io::Image image_from(const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 3 || (a.shape(2) != 3 && a.shape(2) != 4))
    raise(usage_error("image: expected an [H, W, 3] (or 4) uint8 array"));
  io::Image im;
  im.height = static_cast<int>(a.shape(0));
  im.width = static_cast<int>(a.shape(1));
  im.channels = static_cast<int>(a.shape(2));
  im.pixels.assign(a.data(), a.data() + a.size());
  if (im.channels == 4) {  // BlazePose takes RGB
    io::Image rgb;
    rgb.width = im.width, rgb.height = im.height, rgb.channels = 3;
    rgb.pixels.resize(static_cast<std::size_t>(im.width) * im.height * 3);
    for (std::size_t i = 0; i < rgb.pixels.size() / 3; ++i)
      for (int c = 0; c < 3; ++c) rgb.pixels[i * 3 + c] = im.pixels[i * 4 + c];
    return rgb;
  }
  return im;
}

render::Camera camera_for(const GaussianCloud& c, int width, int height, double yaw, double pitch,
                          double margin) {
  render::FramingOptions f;
  f.width = width;
  f.height = height;
  f.margin = margin;
  check(f.validate());
  return render::orbit_camera(c, yaw, pitch, f);
}

// A rig: RigData shared so that its avatar can be handed out as a Cloud view.
struct Rig {
  std::shared_ptr<rig::RigData> data = std::make_shared<rig::RigData>();
};

struct Motion {
  motion::Motion data;
};

// A motion given as a splatrig.Motion or a path to a motion or pose file.
motion::Motion motion_from(const py::handle& h) {
  if (py::isinstance<Motion>(h)) return h.cast<const Motion&>().data;
  const std::string path = h.cast<std::filesystem::path>().string();
  return take(motion::read_motion_or_pose(path));
}

// binding= 'contact' (true) or 'nearest' (false); UsageError else.
bool contact_binding(const std::string& binding) {
  if (binding != "contact" && binding != "nearest")
    raise(usage_error("binding '" + binding + "': use contact or nearest"));
  return binding == "contact";
}

py::object parse_json(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

py::dict angle_stats(const motion::BoneAngleStats& s) {
  py::dict d;
  d["mean_deg"] = s.mean_deg;
  d["p95_deg"] = s.p95_deg;
  d["max_deg"] = s.max_deg;
  d["bones"] = s.bones;
  return d;
}

}  // namespace

PYBIND11_MODULE(splatrig, m) {
  m.doc() =
      "splatrig: rig and animate 3D Gaussian Splatting avatars.\n\n"
      "  cloud = splatrig.read('avatar.ply')        # .ply .compressed.ply .splat .spz .sog .glb\n"
      "  cloud.pos[:, 1] += 0.1                      # NumPy views, no copies\n"
      "  r = splatrig.auto_rig(cloud)                # orientation, BlazePose, skeleton, binding\n"
      "  posed = r.pose(['right_hip:x:-75', {'joint': 26, 'axis': 'x', 'angle': 45}])\n"
      "  image = splatrig.render(posed, width=512, height=512)   # [H, W, 3] uint8\n"
      "Errors raise splatrig.Error (UsageError, UnreadableError, FormatError, WriteError) with\n"
      "the CLI's one-line messages. Frames: +y up, +z facing, +x the avatar's left, metres.";

  g_errors[0] = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("splatrig.Error", "A splatrig error (the CLI's message).",
                                PyExc_RuntimeError, nullptr));
  const char* names[] = {nullptr, "UsageError", "UnreadableError", "FormatError", "WriteError"};
  PyObject* bases[] = {nullptr, PyExc_ValueError, PyExc_OSError, PyExc_ValueError, PyExc_OSError};
  m.attr("Error") = g_errors[0];
  for (int i = 1; i <= 4; ++i) {
    py::tuple b = py::make_tuple(g_errors[0], py::handle(bases[i]));
    g_errors[i] = py::reinterpret_steal<py::object>(PyErr_NewException(
        (std::string("splatrig.") + names[i]).c_str(), b.ptr(), nullptr));
    m.attr(names[i]) = g_errors[i];
  }

  // ---- Cloud --------------------------------------------------------------------------------
  py::class_<GaussianCloud, CloudPtr> cloud(m, "Cloud", R"(Gaussians as arrays (float32, row-major, one row per Gaussian):
pos [N,3], log_scale [N,3] (natural log of the std devs), quat_wxyz [N,4],
opacity_logit [N], sh_dc [N,3], sh_rest [N,K,3] (K = 3, 8, 15 for SH degree 1..3),
normal [N,3] or None. The arrays are views of the cloud's memory: writing to them changes the
cloud, and they keep it alive. Operations that make a new cloud (read, pose) return a new one.)");
  cloud.def(py::init([](std::size_t n, int sh_degree) {
          if (sh_degree < 0 || sh_degree > 3) raise(usage_error("sh_degree must be 0..3"));
          auto c = std::make_shared<GaussianCloud>();
          c->sh_degree = sh_degree;
          c->resize(n);
          return c;
        }),
        py::arg("count") = 0, py::arg("sh_degree") = 0,
        "A cloud of `count` Gaussians, every value 0 (fill the arrays).")
      .def_static(
          "from_arrays",
          [](const py::array_t<float, py::array::c_style | py::array::forcecast>& pos,
             const py::array_t<float, py::array::c_style | py::array::forcecast>& log_scale,
             const py::array_t<float, py::array::c_style | py::array::forcecast>& quat_wxyz,
             const py::array_t<float, py::array::c_style | py::array::forcecast>& opacity_logit,
             const py::array_t<float, py::array::c_style | py::array::forcecast>& sh_dc,
             const py::object& sh_rest) {
            auto c = std::make_shared<GaussianCloud>();
            const std::size_t n = pos.ndim() >= 1 ? static_cast<std::size_t>(pos.shape(0)) : 0;
            int degree = 0;
            py::array_t<float, py::array::c_style | py::array::forcecast> rest;
            if (!sh_rest.is_none()) {
              rest = sh_rest.cast<py::array_t<float, py::array::c_style | py::array::forcecast>>();
              const std::size_t per = n ? static_cast<std::size_t>(rest.size()) / n : 0;
              degree = per == 9 ? 1 : per == 24 ? 2 : per == 45 ? 3 : -1;
              if (degree < 0 || (n && static_cast<std::size_t>(rest.size()) != n * per))
                raise(usage_error("sh_rest: expected [N, K, 3] with K = 3, 8 or 15"));
            }
            c->sh_degree = degree;
            fill(c->pos, pos, n, {3}, "pos");
            fill(c->log_scale, log_scale, n, {3}, "log_scale");
            fill(c->quat_wxyz, quat_wxyz, n, {4}, "quat_wxyz");
            fill(c->opacity_logit, opacity_logit, n, {}, "opacity_logit");
            fill(c->sh_dc, sh_dc, n, {3}, "sh_dc");
            if (degree > 0) fill(c->sh_rest, rest, n, {c->rest_count(), 3}, "sh_rest");
            check(c->validate());
            return c;
          },
          py::arg("pos"), py::arg("log_scale"), py::arg("quat_wxyz"), py::arg("opacity_logit"),
          py::arg("sh_dc"), py::arg("sh_rest") = py::none(),
          "A new cloud from arrays (copied; float32; SH degree from sh_rest's shape).")
      .def("__len__", &GaussianCloud::size)
      .def_property_readonly("sh_degree", [](const GaussianCloud& c) { return c.sh_degree; })
      .def_property_readonly("pos", [](const CloudPtr& c) {
        return view(c, c->pos, {static_cast<py::ssize_t>(c->size()), 3}); })
      .def_property_readonly("log_scale", [](const CloudPtr& c) {
        return view(c, c->log_scale, {static_cast<py::ssize_t>(c->size()), 3}); })
      .def_property_readonly("quat_wxyz", [](const CloudPtr& c) {
        return view(c, c->quat_wxyz, {static_cast<py::ssize_t>(c->size()), 4}); })
      .def_property_readonly("opacity_logit", [](const CloudPtr& c) {
        return view(c, c->opacity_logit, {static_cast<py::ssize_t>(c->size())}); })
      .def_property_readonly("sh_dc", [](const CloudPtr& c) {
        return view(c, c->sh_dc, {static_cast<py::ssize_t>(c->size()), 3}); })
      .def_property_readonly("sh_rest", [](const CloudPtr& c) {
        return view(c, c->sh_rest, {static_cast<py::ssize_t>(c->size()), c->rest_count(), 3}); })
      .def_property_readonly("normal", [](const CloudPtr& c) -> py::object {
        if (c->normal.empty()) return py::none();
        return view(c, c->normal, {static_cast<py::ssize_t>(c->size()), 3}); })
      .def("copy", [](const GaussianCloud& c) { return std::make_shared<GaussianCloud>(c); },
           "A deep copy.")
      .def("validate", [](const GaussianCloud& c) { check(c.validate()); },
           "Raises UsageError when array sizes disagree with the count and SH degree.")
      .def("__repr__", [](const GaussianCloud& c) {
        return "<splatrig.Cloud " + std::to_string(c.size()) + " Gaussians, SH degree " +
               std::to_string(c.sh_degree) + ">"; });

  // ---- io -----------------------------------------------------------------------------------
  m.def("read", [](const std::filesystem::path& path) {
          return std::make_shared<GaussianCloud>(
              take(nogil([&] { return io::read_splat_file(path.string()); })).cloud);
        }, py::arg("path"),
        "Reads a splat file: INRIA .ply, PlayCanvas .compressed.ply, .splat, .spz, .sog (or its "
        "meta.json), glTF/GLB (KHR_gaussian_splatting).");
  m.def("write", [](const GaussianCloud& c, const std::filesystem::path& path) {
          check(nogil([&] { return io::write_splat_file(c, path.string()); }));
        }, py::arg("cloud"), py::arg("path"),
        "Writes a splat file, format by extension (.ply, .compressed.ply, .splat, .spz, .sog, "
        ".glb, .gltf); all or nothing.");
  m.def("read_image", [](const std::filesystem::path& path) {
          return image_array(take(nogil([&] { return io::read_image(path.string()); })));
        }, py::arg("path"), "Reads a PNG or JPEG into an [H, W, C] uint8 array.");
  m.def("write_image", [](const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& a,
                          const std::filesystem::path& path) {
          io::Image im = image_from(a);
          check(nogil([&] { return io::write_image(im, path.string()); }));
        }, py::arg("image"), py::arg("path"), "Writes an [H, W, 3|4] uint8 array as PNG or JPEG.");

  // ---- core ---------------------------------------------------------------------------------
  m.def("transform", [](GaussianCloud& c, double scale, const Eigen::Matrix3d& rotation,
                        const Eigen::Vector3d& translation, int threads) {
          Similarity xf;
          xf.scale = scale;
          xf.rotation = rotation;
          xf.translation = translation;
          check(xf.validate());
          check(nogil([&] { return apply_similarity(c, xf, threads); }));
        }, py::arg("cloud"), py::arg("scale") = 1.0,
        py::arg("rotation") = Eigen::Matrix3d::Identity(),
        py::arg("translation") = Eigen::Vector3d::Zero(), py::arg("threads") = 0,
        "Applies x -> scale * rotation @ x + translation to every Gaussian in place: positions, "
        "orientations, scales and SH coefficients.");

  // ---- render -------------------------------------------------------------------------------
  m.def("render", [](const GaussianCloud& c, int width, int height, double yaw, double pitch,
                     double margin, std::array<float, 3> background, int threads) {
          const render::Camera camera = camera_for(c, width, height, yaw, pitch, margin);
          render::RenderOptions o;
          o.background = background;
          o.thread_count = threads;
          render::Frame frame;
          check(nogil([&] { return render::Renderer().render(c, camera, o, &frame); }));
          return image_array(render::to_image(frame));
        }, py::arg("cloud"), py::arg("width") = 512, py::arg("height") = 512,
        py::arg("yaw") = 0.0, py::arg("pitch") = 0.0, py::arg("margin") = 0.08,
        py::arg("background") = std::array<float, 3>{0, 0, 0}, py::arg("threads") = 0,
        "Renders the cloud (3DGS: EWA splatting, SH colour, sorted alpha blending) from a camera "
        "orbiting its vertical (+y) axis: yaw 0 looks at its front (+z), degrees towards its "
        "left. Returns an [H, W, 3] uint8 array.");

  // ---- pose (BlazePose) ---------------------------------------------------------------------
  m.def("detect", [](const py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>& a,
                     bool heavy, const std::string& model_dir) -> py::object {
          io::Image im = image_from(a);
          pose::PoseEstimatorOptions o;
          o.landmark_model = heavy ? pose::ModelKind::kPoseLandmarkHeavy
                                   : pose::ModelKind::kPoseLandmarkFull;
          o.model_dir = model_dir;
          const pose::PoseResult r = take(nogil([&]() -> Result<pose::PoseResult> {
            Result<std::unique_ptr<pose::PoseEstimator>> est = pose::PoseEstimator::create(o);
            if (!est) return est.status();
            return (*est)->detect(im);
          }));
          if (!r.detected) return py::none();
          py::array_t<float> image({33, 5}), world({33, 5});
          for (int i = 0; i < 33; ++i) {
            const pose::Landmark& l = r.landmarks[static_cast<std::size_t>(i)];
            const pose::Landmark& w = r.world[static_cast<std::size_t>(i)];
            const float li[5] = {l.x, l.y, l.z, l.visibility, l.presence};
            const float wi[5] = {w.x, w.y, w.z, w.visibility, w.presence};
            for (int k = 0; k < 5; ++k) {
              image.mutable_at(i, k) = li[k];
              world.mutable_at(i, k) = wi[k];
            }
          }
          py::dict out;
          out["landmarks"] = image;
          out["world_landmarks"] = world;
          out["score"] = r.detection_score;
          return out;
        }, py::arg("image"), py::arg("heavy") = false, py::arg("model_dir") = "",
        "MediaPipe BlazePose (the official models, on XNNPACK) on an [H, W, 3] uint8 image. "
        "Returns None when no person is found, else {'landmarks': [33, 5] (x, y in [0, 1], z, "
        "visibility, presence), 'world_landmarks': [33, 5] (metres, hip-centred, +y down), "
        "'score'}.");

  // ---- rig ----------------------------------------------------------------------------------
  py::class_<Rig>(m, "Rig", "A rigged avatar: rest avatar in the rig frame, skeleton, binding, "
                            "optional smooth skin weights.")
      .def_property_readonly("avatar", [](const Rig& r) {
        return CloudPtr(r.data, &r.data->avatar); },
        "The rest avatar in the rig frame (a view: no copy; treat as read-only).")
      .def_property_readonly("joints", [](const Rig& r) {
        const auto rest = rig::rig_joint_positions(r.data->skeleton);
        Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> j(rest.size(), 3);
        for (std::size_t i = 0; i < rest.size(); ++i) j.row(static_cast<Eigen::Index>(i)) = rest[i].transpose();
        return j; }, "Rest joint positions [41, 3], rig frame (ids as the skeleton JSON).")
      .def_property_readonly("bone_count", [](const Rig& r) { return r.data->binding.bone_count; })
      .def_property_readonly("has_weights", [](const Rig& r) { return r.data->weights.has_value(); })
      .def("add_smooth_weights", [](Rig& r, int threads) {
          check(nogil([&] { return rig::add_smooth_weights(*r.data, threads); }));
        }, py::arg("threads") = 0, "Computes smooth skin weights from the binding (for lbs/dqs).")
      .def("pose", [](const Rig& r, const py::iterable& commands, const std::string& skinning,
                      int threads) {
          const rig::Pose pose = take(pose_from(commands));
          const rig::Skinning mode = take(rig::parse_skinning(skinning));
          auto posed = std::make_shared<GaussianCloud>();
          check(nogil([&] { return rig::pose_avatar(*r.data, pose, mode, threads, *posed); }));
          return posed;
        }, py::arg("commands"), py::arg("skinning") = "dqs", py::arg("threads") = 0,
        "A posed copy of the avatar. commands: rotations applied in order, each a string "
        "'JOINT:AXIS:DEG' ('24:x:-75', 'right_knee:x:45') or a dict {'joint': 24 or a name, "
        "'axis': 'x' or [x, y, z], 'angle': degrees} (rig frame). skinning: 'hard', 'lbs' or "
        "'dqs' (a rig without weights is posed hard).")
      .def("write", [](const Rig& r, const std::filesystem::path& dir) {
          check(nogil([&] { return rig::write_rig_dir_atomic(*r.data, dir.string()); }));
        }, py::arg("dir"), "Writes the rig directory (rig.json last), as `splatrig bind` does.");
  m.def("read_rig", [](const std::filesystem::path& dir) {
          Rig r;
          *r.data = take(nogil([&] { return rig::read_rig_dir(dir.string()); }));
          return r;
        }, py::arg("dir"), "Reads a rig directory written by `splatrig rig` or `bind`.");
  m.def("auto_rig", [](const GaussianCloud& c, const std::string& name, int views, bool heavy,
                       bool weights, int threads) {
          autorig::AutoRigOptions o;
          o.views = views;
          o.landmark_model = heavy ? pose::ModelKind::kPoseLandmarkHeavy
                                   : pose::ModelKind::kPoseLandmarkFull;
          o.threads = threads;
          check(o.validate());
          Rig r;
          autorig::AutoRigResult a = take(nogil([&] { return autorig::auto_rig(c, name, o); }));
          if (!a.person_found) raise(format_error("no person found: " + a.failure).with_file(name));
          *r.data = std::move(a.rig);
          if (weights) {
            check(nogil([&] { return rig::add_smooth_weights(*r.data, threads); }));
          }
          return r;
        }, py::arg("cloud"), py::arg("name") = "avatar", py::arg("views") = 8,
        py::arg("heavy") = true, py::arg("weights") = true, py::arg("threads") = 0,
        "Rigs an avatar with no manual step (as `splatrig rig`): finds up and facing, renders "
        "`views` views, runs BlazePose, triangulates the skeleton, binds the Gaussians "
        "(contact-aware) and, with weights, adds smooth skin weights. The cloud is copied.");

  m.def("bind", [](const GaussianCloud& c, const std::filesystem::path& skeleton,
                   const std::string& bones, bool align, const std::string& binding,
                   float max_distance, bool weights, int threads) {
          rig::AvatarBindOptions o;
          o.bone_set = take(rig::parse_bone_set(bones));
          o.contact_aware = contact_binding(binding);
          if (!(max_distance > 0)) raise(usage_error("max_distance must be a distance > 0 (m)"));
          o.max_distance_m = max_distance;
          o.align = align;
          o.smooth_weights = weights;
          o.thread_count = threads;
          rig::Skeleton sk = take(rig::read_skeleton_json(skeleton.string()));
          GaussianCloud avatar = c;
          Rig r;
          *r.data = take(nogil([&] {
            return rig::bind_avatar(std::move(avatar), std::move(sk), o);
          })).rig;
          return r;
        }, py::arg("cloud"), py::arg("skeleton"), py::arg("bones") = "humanoid",
        py::arg("align") = true, py::arg("binding") = "contact", py::arg("max_distance") = 0.25f,
        py::arg("weights") = true, py::arg("threads") = 0,
        "Rigs an avatar to a given skeleton (a skeleton JSON file), as `splatrig bind`: aligns it "
        "(unless align=False), binds every Gaussian to a bone ('contact': the body part whose "
        "surface it lies on; 'nearest': the nearest bone; farther than max_distance metres past "
        "every bone's thickness: unbound), and adds smooth weights. The cloud is copied.");

  // ---- motion -------------------------------------------------------------------------------
  py::class_<Motion>(m, "Motion", "A motion (splatrig.motion/1): frames of rotation commands, "
                                  "each applied to the rest pose, at fps (timed frames carry t).")
      .def_property_readonly("fps", [](const Motion& mo) { return mo.data.fps; })
      .def("__len__", [](const Motion& mo) { return mo.data.frames.size(); })
      .def_property_readonly("times", [](const Motion& mo) {
          std::vector<double> t;
          for (std::size_t k = 0; k < mo.data.frames.size(); ++k)
            t.push_back(motion::frame_time(mo.data, k));
          return t; }, "Each frame's time, seconds.")
      .def("to_json", [](const Motion& mo) { return motion::motion_to_json(mo.data); },
           "The motion.json text, as `transfer` writes it.")
      .def("write", [](const Motion& mo, const std::filesystem::path& path) {
          check(motion::write_motion_json(mo.data, path.string()));
        }, py::arg("path"), "Writes motion.json (atomic).")
      .def("__repr__", [](const Motion& mo) {
          return "<splatrig.Motion " + std::to_string(mo.data.frames.size()) + " frames at " +
                 std::to_string(mo.data.fps) + " fps>"; });
  m.def("read_motion", [](const std::filesystem::path& path) {
          return Motion{take(motion::read_motion_or_pose(path.string()))};
        }, py::arg("path"), "Reads a motion.json, or a pose file as a one-frame motion.");

  m.def("transfer", [](const Rig& r, const std::filesystem::path& source, double fps, int every,
                       double start, double end, const py::object& map,
                       const std::string& animation, const std::string& model, int smooth,
                       bool partial, int threads) {
          motion::SourceOptions so;
          so.fps = fps;
          so.every = every;
          so.start_s = start;
          so.end_s = end;
          so.map = map.is_none() ? std::string() : map.cast<std::filesystem::path>().string();
          so.animation = animation;
          if (motion::source_kind(source.string()) == motion::SourceKind::kVideo)
            so.landmark_model = take(pose::parse_landmark_model(model));
          so.partial = partial;
          so.threads = threads;
          motion::RetargetOptions ro;
          ro.spine = rig::bone_set_has_spine(r.data->binding.bone_set);
          if (smooth < 0) raise(usage_error("smooth must be >= 0 frames"));
          if (smooth > 0) {
            ro.smoothing = motion::RotationSmoothing::kMovingAverage;
            ro.smoothing_radius = smooth;
          }
          struct Out {
            motion::SourceRead source;
            motion::TransferResult result;
          };
          Out out = take(nogil([&]() -> Result<Out> {
            Result<motion::SourceRead> src = motion::read_motion_source(source.string(), so);
            if (!src) return src.status();
            Result<motion::TransferResult> tr = motion::transfer(r.data->skeleton, src->frames, ro);
            if (!tr) return tr.status();
            return Out{std::move(*src), std::move(*tr)};
          }));
          py::dict d;
          d["motion"] = Motion{std::move(out.result.motion)};
          d["limb_error"] = angle_stats(out.result.limb_error);
          d["torso_error"] = angle_stats(out.result.torso_error);
          d["filled"] = out.source.filled;
          return d;
        }, py::arg("rig"), py::arg("source"), py::arg("fps") = 0.0, py::arg("every") = 0,
        py::arg("start") = 0.0, py::arg("end") = std::numeric_limits<double>::infinity(),
        py::arg("map") = py::none(), py::arg("animation") = "",
        py::arg("model") = "full", py::arg("smooth") = 0, py::arg("partial") = false,
        py::arg("threads") = 0,
        "Motion transfer, as `splatrig transfer`: a video (BlazePose tracking), a .bvh clip or a "
        "glTF/GLB animation clip retargeted onto the rig. Returns {'motion': Motion, "
        "'limb_error' and 'torso_error': {'mean_deg', 'p95_deg', 'max_deg', 'bones'} (the rig's "
        "bones against the source's), 'filled': video frames with nobody, filled}.");

  m.def("animate", [](const Rig& r, const py::object& motion_or_path, const std::string& output,
                      int steps, const std::string& interp, double fps, const std::string& skinning,
                      int width, int height, double yaw, std::array<float, 3> background,
                      int sh_degree, int threads) -> py::object {
          const motion::Motion mo = motion_from(motion_or_path);
          const motion::Interpolation mode =
              interp == "angle" ? motion::Interpolation::kAngular
                                : take(motion::parse_interpolation(interp));
          const rig::Skinning skin = take(rig::parse_skinning(skinning));
          render::RenderOptions ro;
          ro.background = background;
          ro.sh_degree = sh_degree;
          ro.thread_count = threads;
          check(ro.validate());
          const motion::AnimationFrames frames = take(motion::animation_frames(mo, steps, mode, fps));
          // Hard posing on a copy sorted by bone, as `animate` does (the same images).
          const bool hard = skin == rig::Skinning::kHard || !r.data->weights;
          std::shared_ptr<rig::RigData> posed_rig = r.data;
          if (hard) {
            posed_rig = std::make_shared<rig::RigData>(*r.data);
            take(rig::sort_by_bone(posed_rig->avatar, posed_rig->binding));
          }
          const render::Camera camera =
              motion::animation_camera(posed_rig->avatar, width, height, yaw);
          const rig::Skinning used = hard ? rig::Skinning::kHard : skin;
          if (!output.empty()) {
            std::unique_ptr<io::AnimationWriter> writer =
                take(io::open_animation(output, {width, height, frames.fps}));
            check(nogil([&] {
              Status s = motion::render_frames(
                  *posed_rig, frames.poses, used, camera, ro,
                  [&](std::size_t, const io::Image& image) { return writer->add_frame(image); });
              return s ? writer->finish() : s;
            }));
            py::dict d;
            d["frames"] = frames.poses.size();
            d["fps"] = frames.fps;
            return d;
          }
          py::array_t<std::uint8_t> video(
              {static_cast<py::ssize_t>(frames.poses.size()), static_cast<py::ssize_t>(height),
               static_cast<py::ssize_t>(width), py::ssize_t{3}});
          std::uint8_t* dst = video.mutable_data();
          const std::size_t frame_bytes = static_cast<std::size_t>(width) * height * 3;
          check(nogil([&] {
            return motion::render_frames(*posed_rig, frames.poses, used, camera, ro,
                                         [&](std::size_t k, const io::Image& image) {
                                           std::copy(image.pixels.begin(), image.pixels.end(),
                                                     dst + k * frame_bytes);
                                           return Status::ok();
                                         });
          }));
          return video;
        }, py::arg("rig"), py::arg("motion"), py::arg("output") = "", py::arg("steps") = 0,
        py::arg("interp") = "slerp", py::arg("fps") = 0.0, py::arg("skinning") = "dqs",
        py::arg("width") = 512, py::arg("height") = 512, py::arg("yaw") = 0.0,
        py::arg("background") = std::array<float, 3>{0, 0, 0}, py::arg("sh_degree") = -1,
        py::arg("threads") = 0,
        "Animates the rig with a motion (a Motion or a motion/pose file), as `splatrig animate`: "
        "key frames get `steps` (0: 10) interpolated poses between them ('slerp' or 'angle'), "
        "timed motions are resampled at fps (0: their own); every frame posed and rendered from "
        "one camera framed on the rest avatar. With output (anim.gif, anim.mp4 or a directory "
        "frames/) the frames are written there and {'frames', 'fps'} returned; without, an "
        "[F, H, W, 3] uint8 array.");

  // ---- eval ---------------------------------------------------------------------------------
  m.def("evaluate_rig", [](const Rig& r, const std::filesystem::path& gt) {
          const eval::GroundTruthJoints truth = take(eval::read_ground_truth_joints(gt.string()));
          const eval::RigEvaluation e =
              take(eval::evaluate_rig(r.data->skeleton, r.data->alignment, truth));
          return parse_json(eval::evaluation_to_json(e, {"", gt.string()}));
        }, py::arg("rig"), py::arg("gt"),
        "The rig's joints against ground truth (gt.json or a skeleton JSON, in the avatar file's "
        "frame), as `splatrig eval RIG --gt GT.json --json`: per joint and per group errors.");
  m.def("evaluate_skinning", [](const std::filesystem::path& gt_avatar, const std::string& bones,
                                const std::string& binding, int threads) {
          eval::SkinningEvalOptions o;
          o.bone_set = take(rig::parse_bone_set(bones));
          o.contact_aware = contact_binding(binding);
          o.weights.thread_count = threads;
          std::vector<eval::SkinningEvaluation> all;
          all.push_back(take(nogil([&]() -> Result<eval::SkinningEvaluation> {
            Result<eval::GtAvatar> avatar = eval::read_gt_avatar(gt_avatar.string());
            if (!avatar) return avatar.status();
            return eval::evaluate_skinning(*avatar, o);
          })));
          return parse_json(eval::skinning_evaluation_to_json(all));
        }, py::arg("gt_avatar"), py::arg("bones") = "humanoid", py::arg("binding") = "contact",
        py::arg("threads") = 0,
        "Skinning accuracy on a ground-truth avatar folder (avatar.ply, gt.json, weights.bin, "
        "posed_<k>.json), as `splatrig eval --skinning DIR --json`: our binding and weights "
        "against the true ones, posed with each GT pose.");

  m.attr("__version__") = SPLATRIG_VERSION;
}
