#include "splatrig/io/splat_file.h"

#include <filesystem>

#include "splatrig/io/compressed_ply.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/gltf_splats.h"
#include "splatrig/io/inria_ply.h"
#include "splatrig/io/ply_header.h"
#include "splatrig/io/splat_format.h"
#include "splatrig/io/spz.h"

namespace splatrig::io {

const char* splat_format_name(SplatFormat format) {
  switch (format) {
    case SplatFormat::kInriaPly:
      return "INRIA 3DGS ply";
    case SplatFormat::kCompressedPly:
      return "PlayCanvas compressed ply";
    case SplatFormat::kSplat:
      return "antimatter15 splat";
    case SplatFormat::kGltf:
      return "glTF KHR_gaussian_splatting";
    case SplatFormat::kSpz:
      return "Niantic spz";
  }
  return "?";
}

namespace {

Result<LoadedSplats> read_ply_bytes(std::span<const std::byte> bytes) {
  if (!has_ply_magic(bytes))
    return format_error("has a .ply extension but is not a PLY file (no 'ply' magic line)")
        .at_byte(0);
  Result<PlyHeader> header = parse_ply_header(bytes);
  if (!header) return header.status();
  LoadedSplats out;
  std::string elements;
  for (const PlyElement& e : header->elements)
    elements += (elements.empty() ? "" : ",") + e.name + ":" + std::to_string(e.count);
  out.info.fields = {
      {"encoding", header->format == PlyFormat::kAscii             ? "ascii"
                   : header->format == PlyFormat::kBinaryBigEndian ? "binary_big_endian"
                                                                   : "binary_little_endian"},
      {"elements", elements}};
  const int vi = header->find("vertex");
  if (vi >= 0)
    for (const auto& p : header->elements[static_cast<std::size_t>(vi)].properties)
      out.info.properties.push_back(p.name);
  Result<GaussianCloud> cloud = [&]() -> Result<GaussianCloud> {
    if (is_compressed_ply(*header)) {
      out.info.format = SplatFormat::kCompressedPly;
      return read_compressed_ply(*header, bytes, &out.info.warnings);
    }
    out.info.format = SplatFormat::kInriaPly;
    return read_inria_ply(*header, bytes, &out.info.warnings);
  }();
  if (!cloud) return cloud.status();
  out.cloud = std::move(cloud).value();
  return out;
}

}  // namespace

Result<LoadedSplats> read_splat_bytes(std::span<const std::byte> bytes, const std::string& name,
                                      const std::string& base_dir) {
  const std::string ext = lower_extension(name);
  Result<LoadedSplats> r = [&]() -> Result<LoadedSplats> {
    if (ext == ".ply") return read_ply_bytes(bytes);
    if (ext == ".splat") {
      if (has_ply_magic(bytes))
        return format_error("has a .splat extension but is a PLY file (rename it to .ply)")
            .at_byte(0);
      Result<GaussianCloud> cloud = read_splat(bytes);
      if (!cloud) return cloud.status();
      LoadedSplats out;
      out.cloud = std::move(cloud).value();
      out.info.format = SplatFormat::kSplat;
      return out;
    }
    if (ext == ".glb" || ext == ".gltf") {
      LoadedSplats out;
      Result<GaussianCloud> cloud =
          read_gltf_splats(bytes, name, base_dir, &out.info.warnings, &out.info.fields);
      if (!cloud) return cloud.status();
      out.cloud = std::move(cloud).value();
      out.info.format = SplatFormat::kGltf;
      return out;
    }
    if (ext == ".spz") {
      LoadedSplats out;
      SpzHeader h;
      Result<GaussianCloud> cloud = read_spz(bytes, &h, &out.info.warnings);
      if (!cloud) return cloud.status();
      out.cloud = std::move(cloud).value();
      out.info.format = SplatFormat::kSpz;
      char flags[8];
      std::snprintf(flags, sizeof flags, "0x%02x", h.flags);
      out.info.fields = {{"version", std::to_string(h.version)},
                         {"sh_degree", std::to_string(h.sh_degree)},
                         {"fractional_bits", std::to_string(h.fractional_bits)},
                         {"flags", std::string(flags) + (h.flags & 1 ? " (antialiased)" : "")}};
      return out;
    }
    return format_error("unknown splat file extension '" + ext +
                        "' (supported: .ply, .splat, .glb, .gltf, .spz)");
  }();
  if (!r) return r.status().with_file(name);
  r->info.file_bytes = bytes.size();
  if (r->cloud.empty()) r->info.warnings.push_back("the file holds no Gaussians");
  return r;
}

Result<LoadedSplats> read_splat_file(const std::string& path) {
  Result<FileBytes> file = FileBytes::open(path);
  if (!file) return file.status();
  std::error_code ec;
  std::string dir = std::filesystem::absolute(path, ec).parent_path().string();
  if (ec) dir.clear();
  return read_splat_bytes(file->bytes(), path, dir);
}

Status write_splat_file(const GaussianCloud& cloud, const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".ply" && ext != ".splat" && ext != ".glb" && ext != ".gltf" && ext != ".spz")
    return usage_error("cannot write '" + ext +
                       "' files (supported: .ply, .splat, .glb, .gltf, .spz)")
        .with_file(path);
  if (Status s = cloud.validate(); !s) return std::move(s).with_file(path);
  const bool compressed =
      path.size() >= 15 && lower_extension(path.substr(0, path.size() - 4)) == ".compressed";
  return write_file_atomic(path, [&](std::FILE* out) {
    if (ext == ".splat") return write_splat(cloud, out);
    if (ext == ".glb" || ext == ".gltf") return write_gltf_splats(cloud, out, ext == ".glb");
    if (ext == ".spz") return write_spz(cloud, out);
    return compressed ? write_compressed_ply(cloud, out) : write_inria_ply(cloud, out);
  });
}

}  // namespace splatrig::io
