// Streaming glTF 2.0 writer (gltf_writer.h).
#include "splatrig/io/gltf_writer.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>

#include "splatrig/core/bulk_allocator.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/io/stream_write.h"

// libtinygltf's base64 encoder: exported by the library, but its header declares it only inside
// the implementation part (TINYGLTF_IMPLEMENTATION), so it is declared here.
namespace tinygltf {
std::string base64_encode(unsigned char const* bytes, unsigned int len);
}

namespace splatrig::io {

namespace {

constexpr std::size_t kAlign = 4;
constexpr std::size_t kBatchBytes = std::size_t{4} << 20;      // one batch of a filled view
constexpr std::size_t kMinPartBytes = std::size_t{256} << 10;  // one thread's share at least

std::size_t padded(std::size_t bytes) {
  return (bytes + kAlign - 1) / kAlign * kAlign;
}

}  // namespace

// Fills elements [first, first + count) of v into dst, split across threads; the error of the
// lowest failing part (so the first bad element, whatever the thread count).
Status GltfWriter::fill_parallel(const View& v, std::size_t first, std::size_t count,
                                 std::byte* dst) {
  std::mutex mutex;
  std::size_t failed_at = count;
  Status failure;
  detail::parallel_for(count, 0, std::max<std::size_t>(1, kMinPartBytes / v.element_bytes),
                       [&](std::size_t begin, std::size_t end) {
                         Status s =
                             v.fill(first + begin, end - begin, dst + begin * v.element_bytes);
                         if (s) return;
                         const std::lock_guard<std::mutex> lock(mutex);
                         if (begin < failed_at) {
                           failed_at = begin;
                           failure = std::move(s);
                         }
                       });
  return failed_at == count ? Status::ok() : failure;
}

GltfWriter::GltfWriter(const std::string& format) {
  doc_["asset"] = {{"version", "2.0"}, {"generator", "splatrig"}, {"extras", {{"format", format}}}};
}

int GltfWriter::push(View v, int target, int stride) {
  v.offset = buffer_bytes_;
  buffer_bytes_ += padded(v.bytes);
  nlohmann::json view = {{"buffer", 0}, {"byteOffset", v.offset}, {"byteLength", v.bytes}};
  if (target != 0) view["target"] = target;
  if (stride != 0) view["byteStride"] = stride;
  doc_["bufferViews"].push_back(std::move(view));
  views_.push_back(std::move(v));
  return static_cast<int>(views_.size()) - 1;
}

int GltfWriter::add_view(std::span<const std::byte> borrowed, int target, int stride) {
  View v;
  v.borrowed = borrowed;
  v.bytes = borrowed.size();
  return push(std::move(v), target, stride);
}

int GltfWriter::add_view(std::vector<std::byte> owned, int target, int stride) {
  View v;
  v.bytes = owned.size();
  v.owned = std::move(owned);
  return push(std::move(v), target, stride);
}

int GltfWriter::add_view(std::size_t count, std::size_t element_bytes, Fill fill, int target,
                         int stride) {
  View v;
  v.count = count;
  v.element_bytes = element_bytes;
  v.bytes = count * element_bytes;
  v.fill = std::move(fill);
  return push(std::move(v), target, stride);
}

int GltfWriter::add_accessor(int view, std::size_t byte_offset, int component_type,
                             const char* type, std::size_t count, bool normalized) {
  nlohmann::json a = {
      {"bufferView", view}, {"componentType", component_type}, {"type", type}, {"count", count}};
  if (byte_offset != 0) a["byteOffset"] = byte_offset;
  if (normalized) a["normalized"] = true;
  doc_["accessors"].push_back(std::move(a));
  return static_cast<int>(doc_["accessors"].size()) - 1;
}

Status GltfWriter::emit(const std::function<Status(const std::byte*, std::size_t)>& sink) const {
  static constexpr std::array<std::byte, kAlign> kZeros{};
  std::vector<std::byte, BulkAllocator<std::byte>> batch;  // huge pages: no faults per write
  for (const View& v : views_) {
    if (v.fill) {
      const std::size_t per =
          std::max<std::size_t>(1, kBatchBytes / std::max<std::size_t>(1, v.element_bytes));
      batch.resize(std::min(per, v.count) * v.element_bytes);
      for (std::size_t first = 0; first < v.count; first += per) {
        const std::size_t count = std::min(per, v.count - first);
        if (Status s = fill_parallel(v, first, count, batch.data()); !s) return s;
        if (Status s = sink(batch.data(), count * v.element_bytes); !s) return s;
      }
    } else {
      const std::span<const std::byte> bytes =
          v.owned.empty() ? v.borrowed : std::span<const std::byte>(v.owned);
      if (Status s = sink(bytes.data(), bytes.size()); !s) return s;
    }
    if (Status s = sink(kZeros.data(), padded(v.bytes) - v.bytes); !s) return s;
  }
  return Status::ok();
}

Status GltfWriter::write(std::FILE* out, bool binary) {
  doc_.erase("buffers");
  if (!views_.empty()) doc_["buffers"] = nlohmann::json::array({{{"byteLength", buffer_bytes_}}});
  if (binary) {
    std::string json = doc_.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    json.resize(padded(json.size()), ' ');
    const std::size_t total = 12 + 8 + json.size() + (views_.empty() ? 0 : 8 + buffer_bytes_);
    if (total > std::numeric_limits<std::uint32_t>::max())
      return usage_error("glTF: " + std::to_string(total) +
                         " bytes is more than a GLB holds (4 GiB)");
    std::array<std::byte, 4> word{};
    const auto u32 = [&](std::uint32_t v) {
      store_u32_le(word.data(), v);
      return write_bytes(out, word.data(), word.size());
    };
    for (Status s : {write_bytes(out, "glTF", 4), u32(2), u32(static_cast<std::uint32_t>(total)),
                     u32(static_cast<std::uint32_t>(json.size())), write_bytes(out, "JSON", 4),
                     write_bytes(out, json.data(), json.size())})
      if (!s) return s;
    if (views_.empty()) return Status::ok();
    if (Status s = u32(static_cast<std::uint32_t>(buffer_bytes_)); !s) return s;
    if (Status s = write_bytes(out, "BIN\0", 4); !s) return s;
    return emit([out](const std::byte* data, std::size_t bytes) { return write_bytes(out, data, bytes); });
  }
  if (!views_.empty()) {
    if (buffer_bytes_ > std::numeric_limits<unsigned int>::max() / 2)
      return usage_error("glTF: a " + std::to_string(buffer_bytes_) +
                         "-byte buffer is too large to embed in a .gltf (write a .glb)");
    std::vector<unsigned char> buffer;
    buffer.reserve(buffer_bytes_);
    const Status s = emit([&buffer](const std::byte* data, std::size_t bytes) {
      const auto* p = reinterpret_cast<const unsigned char*>(data);
      buffer.insert(buffer.end(), p, p + bytes);
      return Status::ok();
    });
    if (!s) return s;
    doc_["buffers"][0]["uri"] =
        "data:application/octet-stream;base64," +
        tinygltf::base64_encode(buffer.data(), static_cast<unsigned int>(buffer.size()));
  }
  const std::string json = doc_.dump(1, ' ', false, nlohmann::json::error_handler_t::replace);
  return write_bytes(out, json.data(), json.size());
}

}  // namespace splatrig::io
