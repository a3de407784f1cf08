// splatrig/io/gltf_document.h — loading glTF 2.0 (.gltf, .glb) safely through tinygltf (Debian's
// libtinygltf-dev; writing is io/gltf_writer.h), shared by the splat reader (io/gltf_splats.h) and
// the motion clip reader (motion/gltf_clip.h).
//
// tinygltf 2.7 trusts its input in places, so the GLB container is checked first (header,
// lengths, chunk order), images are never decoded, a .gltf's external buffers are read only from
// beside the file (no absolute paths, no ".."), and index errors it throws become format errors.
// Accessors are then read only through gltf_accessor_floats, which checks them against their
// buffer before reading.
#pragma once

#include <tiny_gltf.h>

#include <cstddef>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "splatrig/core/status.h"

namespace splatrig::io {

// Files above this are refused before parsing.
inline constexpr std::size_t kGltfMaxBytes = std::size_t{1} << 30;

// Parses a .glb (by its "glTF" magic) or .gltf (JSON) document. base_dir: where a .gltf's
// external buffers may be read from ("" for none). Errors are kBadFormat naming `source`:
// "a.glb: GLB: the BIN chunk's length does not match the file".
Result<tinygltf::Model> load_gltf(std::span<const std::byte> bytes, const std::string& source,
                                  const std::string& base_dir);

// Accessor `index` as floats, [count, components]: float components (5126), or normalised
// 8/16-bit integers (5120-5123 with "normalized": glTF's dequantisation, signed c/127 or
// c/32767 clamped at -1, unsigned c/255 or c/65535), SCALAR (1),
// VEC2..VEC4 (2..4) matching `components`, 1..max_count elements, inside its buffer view and
// buffer, not sparse, every value finite. `what` names it in errors ("POSITION (accessor 3): ...").
Result<std::vector<float>> gltf_accessor_floats(const tinygltf::Model& model, int index,
                                                int components, std::size_t max_count,
                                                const std::string& what, const std::string& source);

}  // namespace splatrig::io
