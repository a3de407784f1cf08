// splatrig info FILE [--json]
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/splat_file.h"
#include "splatrig/motion/gltf_clip.h"

namespace splatrig::cli {

namespace {

struct InfoArgs {
  std::string input;
  bool json = false;
};

// A .glb/.gltf motion clip (no splats in it): its animations.
int info_gltf_clip(const InfoArgs& a) {
  Result<motion::GltfClip> clip = motion::read_gltf_clip(a.input);
  if (!clip) return report(clip.status());
  if (a.json) {
    nlohmann::ordered_json j;
    j["format"] = "splatrig.info/1";
    j["file"] = a.input;
    j["file_format"] = "gltf-clip";
    j["nodes"] = clip->nodes.size();
    j["joints"] = clip->joints.size();
    nlohmann::ordered_json anims = nlohmann::ordered_json::array();
    for (const motion::GltfAnimation& an : clip->animations)
      anims.push_back({{"name", an.name},
                       {"channels", an.channels.size()},
                       {"key_times", an.key_times.size()},
                       {"start_s", an.start_s},
                       {"end_s", an.end_s}});
    j["animations"] = anims;
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    return kExitOk;
  }
  std::printf("file:          %s\n%s", a.input.c_str(), motion::describe_gltf_clip(*clip).c_str());
  return kExitOk;
}

int run_info(const InfoArgs& a) {
  const std::string file_ext = io::lower_extension(a.input);
  const bool gltf = file_ext == ".glb" || file_ext == ".gltf";
  Result<io::LoadedSplats> loaded = io::read_splat_file(a.input);
  // A glTF file without splat primitives is a motion clip.
  if (!loaded && gltf && loaded.status().message().rfind("no splats", 0) == 0)
    return info_gltf_clip(a);
  if (!loaded) return report(loaded.status());
  const GaussianCloud& c = loaded->cloud;
  const io::SplatFileInfo& info = loaded->info;
  const Aabb box = bounding_box(c);
  const Aabb robust = robust_bounds(c);
  const RobustExtent ext = robust_extent(c);
  print_warnings(a.input, info.warnings);
  if (a.json) {
    nlohmann::ordered_json j;
    j["format"] = "splatrig.info/1";
    j["file"] = a.input;
    j["file_format"] = io::splat_format_name(info.format);
    j["file_bytes"] = info.file_bytes;
    j["count"] = c.size();
    j["sh_degree"] = c.sh_degree;
    j["bbox"] = {{"min", box.min}, {"max", box.max}};
    j["robust_bbox"] = {{"min", robust.min}, {"max", robust.max}, {"quantiles", {0.01, 0.99}}};
    j["robust_center"] = ext.center;
    j["robust_extent"] = ext.extent;
    j["properties"] = info.properties;
    if (!info.fields.empty()) {
      nlohmann::ordered_json fields = nlohmann::ordered_json::object();
      for (const auto& [name, value] : info.fields) fields[name] = value;
      j["format_fields"] = fields;
    }
    j["warnings"] = info.warnings;
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  auto v3 = [](const std::array<float, 3>& v) {
    char b[96];
    std::snprintf(b, sizeof b, "(%.4f, %.4f, %.4f)", static_cast<double>(v[0]),
                  static_cast<double>(v[1]), static_cast<double>(v[2]));
    return std::string(b);
  };
  std::printf("file:          %s\n", a.input.c_str());
  std::printf("format:        %s, %llu bytes\n", io::splat_format_name(info.format),
              static_cast<unsigned long long>(info.file_bytes));
  if (!info.fields.empty()) {
    std::string header;
    for (const auto& [name, value] : info.fields)
      header += (header.empty() ? "" : " ") + name + "=" + value;
    std::printf("header:        %s\n", header.c_str());
  }
  std::printf("gaussians:     %zu\n", c.size());
  std::printf("sh degree:     %d\n", c.sh_degree);
  std::printf("bbox:          %s .. %s\n", v3(box.min).c_str(), v3(box.max).c_str());
  std::printf("robust bbox:   %s .. %s (1%%-99%% per axis)\n", v3(robust.min).c_str(),
              v3(robust.max).c_str());
  std::printf("robust centre: %s, extent %.4f\n", v3(ext.center).c_str(),
              static_cast<double>(ext.extent));
  if (!info.properties.empty()) {
    // Runs of f_rest_<k> print as one range: "f_rest_0..44".
    std::string props;
    std::size_t rest_first = 0, rest_count = 0;
    auto flush_rest = [&] {
      if (rest_count == 0) return;
      props += (props.empty() ? "" : " ") + info.properties[rest_first];
      if (rest_count > 1) props += ".." + std::to_string(rest_count - 1);
      rest_count = 0;
    };
    for (std::size_t i = 0; i < info.properties.size(); ++i) {
      const std::string& p = info.properties[i];
      if (p == "f_rest_" + std::to_string(rest_count)) {
        if (rest_count++ == 0) rest_first = i;
        continue;
      }
      flush_rest();
      props += (props.empty() ? "" : " ") + p;
    }
    flush_rest();
    std::printf("properties:    %zu: %s\n", info.properties.size(), props.c_str());
  }
  if (gltf)  // splats and animations in one file (an exported avatar): list the animations too
    if (Result<motion::GltfClip> clip = motion::read_gltf_clip(a.input); clip)
      std::printf("%s", motion::describe_gltf_clip(*clip).c_str());
  return kExitOk;
}

}  // namespace

void add_info_command(CLI::App& app, Action& run) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand(
      "info",
      "Print what a splat file holds: count, SH degree, bounds, extent, properties; for a glTF "
      "file (.glb, .gltf) its KHR_gaussian_splatting splats, or for a glTF motion clip its nodes, "
      "joints and animations (name, channels, key times, duration), the names `transfer "
      "--animation` takes.");
  sub->add_option("FILE", args->input,
                  "Splat file (.ply, .compressed.ply, .splat, .glb, .gltf) or glTF clip (.glb, "
                  ".gltf)")
      ->required();
  sub->add_flag("--json", args->json, "Print JSON (\"format\": \"splatrig.info/1\") instead");
  sub->footer(kExitCodeHelp);
  sub->callback([args, &run] { run = [args] { return run_info(*args); }; });
}

}  // namespace splatrig::cli
