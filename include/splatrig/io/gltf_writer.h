// splatrig/io/gltf_writer.h — writing glTF 2.0 (.glb, .gltf) without building the file in memory:
// the JSON document through nlohmann-json, the one binary buffer streamed from its buffer views,
// each either borrowed bytes (written as they are: a cloud's positions, its SH coefficients) or
// filled element by element in batches by a callback (converted attributes: rotations, scales,
// skin weights). A GLB is then written in one pass with no copy of the buffer; a .gltf embeds the
// buffer as a base64 data URI (tinygltf's encoder), so it is assembled once.
//
//   GltfWriter w;
//   const int view = w.add_view(std::as_bytes(std::span(positions)), kGltfArrayBuffer);
//   const int acc = w.add_accessor(view, 0, kGltfFloat, "VEC3", n);
//   w.doc()["meshes"] = ...;   // nodes, meshes, skins, animations: plain JSON
//   w.write(file, true);
//
// Views are laid out in the order they are added, each 4-byte aligned. Readers: io/gltf_document.h.
#pragma once

#include <cstddef>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "splatrig/core/status.h"

namespace splatrig::io {

// glTF's enumerations (glTF 2.0 spec: accessor.componentType, bufferView.target).
inline constexpr int kGltfUnsignedByte = 5121;
inline constexpr int kGltfUnsignedShort = 5123;
inline constexpr int kGltfFloat = 5126;
inline constexpr int kGltfArrayBuffer = 34962;

class GltfWriter {
 public:
  // Fills elements [first, first + count) of a view into dst (count * element_bytes bytes).
  // Called from several threads at once on disjoint ranges, so it must only read shared state.
  // A non-ok status stops the write; write() returns the error of the lowest failing range.
  using Fill = std::function<Status(std::size_t first, std::size_t count, std::byte* dst)>;

  // asset: version "2.0", generator "splatrig", extras.format = format.
  explicit GltfWriter(const std::string& format);

  nlohmann::json& doc() { return doc_; }

  // A view over bytes that stay alive and unchanged until write() returns. target: 0 for none,
  // kGltfArrayBuffer for vertex attributes; stride: byteStride (0: tightly packed).
  int add_view(std::span<const std::byte> borrowed, int target, int stride = 0);
  // A view over owned bytes.
  int add_view(std::vector<std::byte> owned, int target, int stride = 0);
  // A view of `count` elements of `element_bytes`, produced by fill when written.
  int add_view(std::size_t count, std::size_t element_bytes, Fill fill, int target, int stride = 0);

  // An accessor into a view; returns its index. type: "SCALAR", "VEC3", "VEC4", "MAT4", ...
  int add_accessor(int view, std::size_t byte_offset, int component_type, const char* type,
                   std::size_t count, bool normalized = false);

  // The buffer's length so far (the sum of the views with their padding).
  std::size_t buffer_bytes() const { return buffer_bytes_; }

  // Writes the document and its buffer as GLB (binary) or .gltf JSON from the stream's current
  // position. kWriteFailed when a write fails; a fill's error as it returned it; kUsage when the
  // buffer exceeds what glTF or the format can hold.
  Status write(std::FILE* out, bool binary);

 private:
  struct View {
    std::span<const std::byte> borrowed;
    std::vector<std::byte> owned;
    std::size_t count = 0, element_bytes = 0;
    Fill fill;
    std::size_t offset = 0, bytes = 0;
  };
  // Streams every view (with its padding) to `sink`.
  Status emit(const std::function<Status(const std::byte*, std::size_t)>& sink) const;
  int push(View v, int target, int stride);
  static Status fill_parallel(const View& v, std::size_t first, std::size_t count, std::byte* dst);

  nlohmann::json doc_;
  std::vector<View> views_;
  std::size_t buffer_bytes_ = 0;
};

}  // namespace splatrig::io
