#include "splatrig/autorig/rig_report.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "splatrig/pose/pose_overlay.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::autorig {

namespace {

// A filled square marker in the top-left corner: green when a person was found, red when not.
void corner_mark(io::Image& img, bool ok) {
  const int s = std::max(4, img.width / 32);
  for (int y = 2; y < 2 + s && y < img.height; ++y)
    for (int x = 2; x < 2 + s && x < img.width; ++x) {
      std::uint8_t* p = img.row(y) + x * img.channels;
      p[0] = ok ? 40 : 220;
      p[1] = ok ? 200 : 40;
      p[2] = 40;
    }
}

// The skeleton drawn as a "pose" so draw_pose's look is shared: projected joints, visibility 1.
void draw_skeleton(io::Image& img, const render::Camera& cam, const rig::Skeleton& sk,
                   rig::BoneSet set) {
  pose::PoseResult p;
  p.detected = true;
  for (int j = 0; j < 33; ++j) {
    Eigen::Vector2d px;
    pose::Landmark& l = p.landmarks[static_cast<std::size_t>(j)];
    if (!cam.project(sk.position[static_cast<std::size_t>(j)], &px)) continue;
    l.x = static_cast<float>(px.x() / cam.width);
    l.y = static_cast<float>(px.y() / cam.height);
    l.visibility = l.presence = 1;
  }
  pose::draw_pose(img, p, 0.5f);
  // The rig's own joints (pelvis, spine chain, neck, head, clavicles) and the bones of its set
  // that reach them, in yellow.
  const auto rest = rig::rig_joint_positions(sk);
  std::array<std::optional<Eigen::Vector2d>, rig::kRigJointCount> at;
  for (int j = 0; j < rig::kRigJointCount; ++j) {
    Eigen::Vector2d px;
    if (cam.project(rest[static_cast<std::size_t>(j)], &px)) at[static_cast<std::size_t>(j)] = px;
  }
  const float radius = std::max(1.5f, static_cast<float>(std::max(img.width, img.height)) / 300.0f);
  constexpr std::array<std::uint8_t, 3> kYellow = {255, 215, 0};
  for (const rig::JointPair& b : rig::bones_of(set)) {
    if (b.b < rig::kPelvis) continue;  // a MediaPipe connection, drawn above
    const auto& pa = at[static_cast<std::size_t>(b.a)];
    const auto& pb = at[static_cast<std::size_t>(b.b)];
    if (!pa || !pb) continue;
    pose::draw_segment(img, static_cast<float>(pa->x()), static_cast<float>(pa->y()),
                       static_cast<float>(pb->x()), static_cast<float>(pb->y()), radius, kYellow);
  }
  std::array<bool, rig::kRigJointCount> in_set{};
  for (const rig::JointPair& b : rig::bones_of(set))
    in_set[static_cast<std::size_t>(b.a)] = in_set[static_cast<std::size_t>(b.b)] = true;
  for (int j = rig::kPelvis; j < rig::kRigJointCount; ++j) {
    const auto& dot = at[static_cast<std::size_t>(j)];
    if (!in_set[static_cast<std::size_t>(j)] || !dot) continue;
    const float x = static_cast<float>(dot->x()), y = static_cast<float>(dot->y());
    pose::draw_segment(img, x, y, x, y, radius * 1.8f, {40, 40, 40});
    pose::draw_segment(img, x, y, x, y, radius * 1.1f, kYellow);
  }
}

std::string view_file(int k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "report/view_%02d.png", k);
  return buf;
}

}  // namespace

Result<std::vector<NamedImage>> report_images(const AutoRigResult& result,
                                              const ReportOptions& options) {
  std::vector<NamedImage> out;
  for (std::size_t k = 0; k < result.views.size(); ++k) {
    io::Image img = result.views[k].image;
    pose::draw_pose(img, result.views[k].pose);
    corner_mark(img, result.views[k].pose.detected);
    out.emplace_back(view_file(static_cast<int>(k)), std::move(img));
  }
  if (result.paper_view) {
    io::Image img = result.paper_view->image;
    pose::draw_pose(img, result.paper_view->pose);
    corner_mark(img, result.paper_view->pose.detected);
    out.emplace_back("report/paper_front_view.png", std::move(img));
  }
  if (!result.person_found) return out;

  render::FramingOptions framing;
  framing.width = framing.height = options.image_size;
  render::RenderOptions ro;
  ro.thread_count = options.threads;
  ro.background = {0.6f, 0.6f, 0.6f};
  render::Renderer renderer;
  render::Frame frame;
  const GaussianCloud& avatar = result.rig.avatar;
  for (const auto& [view, name] : {std::pair{render::View::kFront, "report/skeleton_front.png"},
                                   std::pair{render::View::kLeft, "report/skeleton_side.png"}}) {
    const render::Camera cam = render::view_camera(avatar, view, framing);
    if (Status s = renderer.render(avatar, cam, ro, &frame); !s) return s;
    io::Image img = render::to_image(frame);
    draw_skeleton(img, cam, result.rig.skeleton, result.rig.binding.bone_set);
    out.emplace_back(name, std::move(img));
  }
  GaussianCloud painted = rig::paint_copy(avatar);
  if (Status s = rig::paint_segmentation(painted, result.rig.binding); !s) return s;
  const render::Camera cam = render::view_camera(avatar, render::View::kFront, framing);
  ro.background = {0, 0, 0};
  if (Status s = renderer.render(painted, cam, ro, &frame); !s) return s;
  out.emplace_back("report/segmentation.png", render::to_image(frame));
  return out;
}

std::string report_json(const AutoRigResult& r, const std::string& source_name) {
  nlohmann::ordered_json j;
  j["format"] = "splatrig.rig_report/1";
  j["avatar"] = source_name;
  j["person_found"] = r.person_found;
  if (!r.person_found) j["failure"] = r.failure;
  j["up_in_file"] = {r.up_world.x(), r.up_world.y(), r.up_world.z()};
  j["facing_in_file"] = {r.facing_world.x(), r.facing_world.y(), r.facing_world.z()};
  j["up_flipped_from_first_guess"] = r.up_flipped;
  j["height"] = r.axes.height();
  j["units"] = r.units;
  nlohmann::ordered_json views = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < r.views.size(); ++k) {
    const RenderedView& v = r.views[k];
    nlohmann::ordered_json e = {{"view", k},
                                {"yaw_deg", v.yaw_deg},
                                {"pitch_deg", v.pitch_deg},
                                {"detected", v.pose.detected},
                                {"detection_score", v.pose.detection_score},
                                {"pose_flag", v.pose.pose_flag},
                                {"render_ms", v.render_ms},
                                {"detect_ms", v.detect_ms}};
    if (r.triangulation && k < r.triangulation->swapped.size())
      e["relabelled_left_right"] = bool(r.triangulation->swapped[k]);
    const render::Camera& c = v.camera;
    e["camera"] = {
        {"width", c.width},
        {"height", c.height},
        {"fx", c.fx},
        {"fy", c.fy},
        {"cx", c.cx},
        {"cy", c.cy},
        {"world_to_camera_rotation",
         {{c.rotation_cam_world(0, 0), c.rotation_cam_world(0, 1), c.rotation_cam_world(0, 2)},
          {c.rotation_cam_world(1, 0), c.rotation_cam_world(1, 1), c.rotation_cam_world(1, 2)},
          {c.rotation_cam_world(2, 0), c.rotation_cam_world(2, 1), c.rotation_cam_world(2, 2)}}},
        {"camera_position",
         {c.position_world().x(), c.position_world().y(), c.position_world().z()}}};
    if (v.pose.detected) {
      nlohmann::ordered_json lms = nlohmann::ordered_json::array();
      for (const pose::Landmark& l : v.pose.landmarks)
        lms.push_back({double{l.x} * c.width, double{l.y} * c.height, double{l.visibility}});
      e["landmarks_px"] = lms;  // [x, y, visibility] per landmark, this view's pixels
    }
    views.push_back(e);
  }
  j["views"] = views;
  if (r.triangulation) {
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    for (int k = 0; k < 33; ++k) {
      const TriangulatedPoint& p = r.triangulation->joints[static_cast<std::size_t>(k)];
      const Eigen::Vector3d& s = r.centering_shift[static_cast<std::size_t>(k)];
      joints.push_back({{"id", k},
                        {"name", rig::joint_name(k)},
                        {"triangulated", p.ok},
                        {"views_used", p.used},
                        {"reprojection_rms_px", p.rms_px},
                        {"centering_shift", s.norm()}});
    }
    j["joints"] = joints;
  }
  const AutoRigTimings& t = r.timings;
  j["timings_ms"] = {{"axes", t.axes_ms},
                     {"load_models", t.load_models_ms},
                     {"render", t.render_ms},
                     {"detect", t.detect_ms},
                     {"triangulate", t.triangulate_ms},
                     {"center", t.center_ms},
                     {"transform", t.transform_ms},
                     {"bind", t.bind_ms},
                     {"total", t.total_ms},
                     {"views_rendered", t.views_rendered}};
  if (r.person_found) {
    j["gaussians"] = r.rig.binding.size();
    j["unbound"] = r.rig.binding.unbound_count();
  }
  return j.dump(1);
}

std::string report_html(const AutoRigResult& r, const std::vector<NamedImage>& images,
                        const std::string& source_name) {
  std::string h =
      "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>splatrig rig report</title>\n"
      "<style>body{font-family:sans-serif;background:#222;color:#ddd;margin:2em}"
      "img{width:256px;margin:4px;border:1px solid #555}figure{display:inline-block;margin:4px}"
      "figcaption{font-size:12px}table{border-collapse:collapse}td,th{padding:2px 8px;"
      "border-bottom:1px solid #444;font-size:13px}</style></head><body>\n";
  h += "<h1>Rig report</h1>\n<p>Avatar: " + source_name + "</p>\n";
  if (!r.person_found) h += "<p style=\"color:#f66\">Not rigged: " + r.failure + "</p>\n";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<p>Up in the file's frame (%.3f, %.3f, %.3f), facing (%.3f, %.3f, %.3f); "
                "height %.3f %s. Timings: render %.0f ms, detection %.0f ms, triangulation "
                "%.1f ms, centring %.1f ms, binding %.1f ms, total %.0f ms (%d views).</p>\n",
                r.up_world.x(), r.up_world.y(), r.up_world.z(), r.facing_world.x(),
                r.facing_world.y(), r.facing_world.z(), r.axes.height(), r.units.c_str(),
                r.timings.render_ms, r.timings.detect_ms, r.timings.triangulate_ms,
                r.timings.center_ms, r.timings.bind_ms, r.timings.total_ms,
                r.timings.views_rendered);
  h += buf;
  auto figure = [&](const std::string& name) {
    const std::string rel = name.rfind("report/", 0) == 0 ? name.substr(7) : name;
    h += "<figure><img src=\"" + rel + "\"><figcaption>" + rel + "</figcaption></figure>\n";
  };
  h += "<h2>Skeleton and segmentation</h2>\n";
  for (const auto& [name, img] : images)
    if (name.find("view_") == std::string::npos) figure(name);
  h += "<h2>Views (landmarks as detected; green corner: person found)</h2>\n";
  for (const auto& [name, img] : images)
    if (name.find("view_") != std::string::npos) figure(name);
  if (r.triangulation) {
    h += "<h2>Triangulation</h2>\n<table><tr><th>id</th><th>joint</th><th>views</th>"
         "<th>reprojection rms px</th><th>centring shift</th></tr>\n";
    for (int k = 0; k < 33; ++k) {
      const TriangulatedPoint& p = r.triangulation->joints[static_cast<std::size_t>(k)];
      std::snprintf(buf, sizeof buf,
                    "<tr><td>%d</td><td>%s</td><td>%zu</td><td>%.1f</td><td>%.4f</td></tr>\n", k,
                    rig::joint_name(k), p.used.size(), p.rms_px,
                    r.centering_shift[static_cast<std::size_t>(k)].norm());
      h += buf;
    }
    h += "</table>\n";
  }
  h += "</body></html>\n";
  return h;
}

}  // namespace splatrig::autorig
