// Safe glTF loading through tinygltf (gltf_document.h).
#include "splatrig/io/gltf_document.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "splatrig/core/byte_codec.h"

namespace splatrig::io {

namespace {

Status bad(const std::string& source, const std::string& message) {
  return format_error(message).with_file(source);
}

// Images are never decoded: a clip needs none, and untrusted image bytes stay untouched.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

// External buffers: only files beside the .gltf (base_dir + a plain relative name).
struct FsGuard {
  std::string base_dir;
};
bool fs_exists(const std::string& path, void* user) {
  const auto* g = static_cast<const FsGuard*>(user);
  if (g->base_dir.empty() || path.rfind(g->base_dir + "/", 0) != 0) return false;
  const std::string rest = path.substr(g->base_dir.size() + 1);
  if (rest.empty() || rest.find("..") != std::string::npos || rest.front() == '/') return false;
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
std::string fs_expand(const std::string& path, void*) {
  return path;
}
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path,
             void* user) {
  if (!fs_exists(path, user)) {
    if (err) *err = "external file refused or missing: " + path;
    return false;
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > kGltfMaxBytes) return false;
  std::ifstream f(path, std::ios::binary);
  out->resize(static_cast<std::size_t>(size));
  return static_cast<bool>(
      f.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(out->size())));
}
bool fs_write(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

// The GLB container checked before tinygltf sees it (2.7 trusts the chunk lengths): header
// "glTF", version 2, length = the file's; a JSON chunk, then at most a BIN chunk, all inside.
Status check_glb(std::span<const std::byte> b, const std::string& source) {
  if (b.size() < 20) return bad(source, "GLB: shorter than its 20-byte header");
  if (load_u32_le(b.data() + 4) != 2)
    return bad(source,
               "GLB: version " + std::to_string(load_u32_le(b.data() + 4)) + " (2 expected)");
  if (load_u32_le(b.data() + 8) != b.size())
    return bad(source, "GLB: the header says " + std::to_string(load_u32_le(b.data() + 8)) +
                           " bytes, the file has " + std::to_string(b.size()));
  const std::size_t json = load_u32_le(b.data() + 12);
  if (std::memcmp(b.data() + 16, "JSON", 4) != 0)
    return bad(source, "GLB: the first chunk is not JSON");
  if (json > b.size() - 20) return bad(source, "GLB: the JSON chunk runs past the end");
  const std::size_t rest = b.size() - 20 - json;
  if (rest == 0) return Status::ok();
  if (rest < 8) return bad(source, "GLB: a truncated chunk after the JSON");
  const std::size_t bin = load_u32_le(b.data() + 20 + json);
  if (std::memcmp(b.data() + 24 + json, "BIN\0", 4) != 0)
    return bad(source, "GLB: the second chunk is not BIN");
  if (bin != rest - 8) return bad(source, "GLB: the BIN chunk's length does not match the file");
  return Status::ok();
}

}  // namespace

Result<tinygltf::Model> load_gltf(std::span<const std::byte> bytes, const std::string& source,
                                  const std::string& base_dir) {
  if (bytes.size() > kGltfMaxBytes)
    return bad(source, "larger than " + std::to_string(kGltfMaxBytes >> 20) + " MiB");
  if (bytes.empty()) return bad(source, "empty file");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  FsGuard guard{base_dir};
  loader.SetFsCallbacks({fs_exists, fs_expand, fs_read, fs_write, &guard});
  tinygltf::Model model;
  std::string err, warn;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary)
    if (Status st = check_glb(bytes, source); !st) return st;
  bool ok = false;
  try {  // tinygltf 2.7 throws std::out_of_range on some dangling indices (a scene's node)
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, size, base_dir)
                : loader.LoadASCIIFromString(&model, &err, &warn,
                                             reinterpret_cast<const char*>(data), size, base_dir);
  } catch (const std::exception&) {
    return bad(source, "glTF: an index points past its array");
  }
  if (!ok) {
    std::string first = err.substr(0, err.find('\n'));
    if (first.empty()) first = "not a readable glTF file";
    for (char& c : first)
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    return bad(source, "glTF: " + first.substr(0, 200));
  }
  return model;
}

Result<std::vector<float>> gltf_accessor_floats(const tinygltf::Model& m, int index, int want,
                                                std::size_t max_count, const std::string& what,
                                                const std::string& source) {
  if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size())
    return bad(source, what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(index)];
  const std::string name = what + " (accessor " + std::to_string(index) + ")";
  if (a.sparse.isSparse) return bad(source, name + ": sparse accessors are not supported");
  // Float, or normalised integers (glTF's quantized forms: KHR_mesh_quantization, animations).
  std::size_t component_bytes = 0;
  switch (a.componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      component_bytes = 4;
      break;
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      component_bytes = 1;
      break;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      component_bytes = 2;
      break;
    default:
      return bad(source, name +
                             ": expected float (5126) or normalised 8/16-bit components, found " +
                             std::to_string(a.componentType));
  }
  if (component_bytes != 4 && !a.normalized)
    return bad(source, name +
                           ": non-float components must be normalized integers (unnormalised "
                           "quantization is not supported)");
  const int components = a.type == TINYGLTF_TYPE_SCALAR ? 1
                         : a.type == TINYGLTF_TYPE_VEC2 ? 2
                         : a.type == TINYGLTF_TYPE_VEC3 ? 3
                         : a.type == TINYGLTF_TYPE_VEC4 ? 4
                                                        : 0;
  if (components != want)
    return bad(source, name + ": expected " + std::to_string(want) + " components per element");
  if (a.count == 0 || a.count > max_count)
    return bad(source, name + ": " + std::to_string(a.count) + " elements (1 to " +
                           std::to_string(max_count) + " allowed)");
  if (a.bufferView < 0 || static_cast<std::size_t>(a.bufferView) >= m.bufferViews.size())
    return bad(source, name + ": no buffer view");
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= m.buffers.size())
    return bad(source, name + ": its buffer view names no buffer");
  const std::vector<unsigned char>& data = m.buffers[static_cast<std::size_t>(v.buffer)].data;
  const std::size_t elem = component_bytes * static_cast<std::size_t>(want);
  const std::size_t stride = v.byteStride == 0 ? elem : v.byteStride;
  if (stride < elem) return bad(source, name + ": byte stride below the element size");
  if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset ||
      a.byteOffset > v.byteLength || elem > v.byteLength - a.byteOffset ||
      (a.count - 1) > (v.byteLength - a.byteOffset - elem) / stride)
    return bad(source, name + ": reaches past the end of its buffer");
  const std::size_t start = v.byteOffset + a.byteOffset;
  std::vector<float> out(a.count * static_cast<std::size_t>(want));
  if (component_bytes == 4 && stride == elem) {
    std::memcpy(out.data(), data.data() + start, out.size() * sizeof(float));
  } else if (component_bytes == 4) {
    for (std::size_t i = 0; i < a.count; ++i)
      std::memcpy(out.data() + i * static_cast<std::size_t>(want), data.data() + start + i * stride,
                  elem);
  } else {
    // glTF 2.0 section 3.11: signed c / (2^(b-1) - 1) clamped at -1, unsigned c / (2^b - 1).
    const int type = a.componentType;
    for (std::size_t i = 0; i < a.count; ++i) {
      const unsigned char* e = data.data() + start + i * stride;
      for (std::size_t c = 0; c < static_cast<std::size_t>(want); ++c) {
        float& f = out[i * static_cast<std::size_t>(want) + c];
        if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
          f = static_cast<float>(e[c]) / 255.0f;
        } else if (type == TINYGLTF_COMPONENT_TYPE_BYTE) {
          f = std::max(static_cast<float>(static_cast<std::int8_t>(e[c])) / 127.0f, -1.0f);
        } else {
          const std::uint16_t u = load_u16_le(reinterpret_cast<const std::byte*>(e) + 2 * c);
          f = type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                  ? static_cast<float>(u) / 65535.0f
                  : std::max(static_cast<float>(static_cast<std::int16_t>(u)) / 32767.0f, -1.0f);
        }
      }
    }
  }
  for (const float f : out)
    if (!std::isfinite(f)) return bad(source, name + ": a value is not finite");
  return out;
}

}  // namespace splatrig::io
