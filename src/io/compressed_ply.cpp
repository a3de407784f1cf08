// PlayCanvas / SuperSplat compressed .ply: decoder for untrusted input and the encoder.
//
// The layout (see the header) follows the PlayCanvas engine's gsplat-compressed-data.js and
// splat-transform's decompress-ply.ts (decoders) and SuperSplat's splat-serialize.ts /
// splat-transform's compressed-chunk.ts (encoders). Where the two decoders differ, we follow
// the one that inverts the encoder: SH bytes are bin centres ((b + 0.5)/256, ends pinned), as
// splat-transform reads them (the engine uses b·8/255 − 4, up to 1/64 apart).
#include "splatrig/io/compressed_ply.h"

#include "opacity_byte.h"
#include "splatrig/core/byte_codec.h"
#include "splatrig/core/sh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <utility>

namespace splatrig::io {

namespace {

constexpr auto kShC0 = static_cast<float>(splatrig::kShC0);
constexpr double kSqrt2 = 1.4142135623730951;
constexpr float kMaxAbsLogScale = 20.0f;  // encoder clamp of the chunk scale bounds
constexpr double kMinRange = 1e-5;        // encoder: narrower chunk ranges quantize to min

constexpr std::array<std::string_view, 12> kBoundNames = {
    "min_x",       "min_y",       "min_z",       "max_x",       "max_y",       "max_z",
    "min_scale_x", "min_scale_y", "min_scale_z", "max_scale_x", "max_scale_y", "max_scale_z"};
constexpr std::array<std::string_view, 6> kColorNames = {"min_r", "min_g", "min_b",
                                                         "max_r", "max_g", "max_b"};
constexpr std::array<std::string_view, 4> kPackedNames = {"packed_position", "packed_rotation",
                                                          "packed_scale", "packed_color"};
constexpr std::size_t kChunkFloats = kBoundNames.size() + kColorNames.size();  // as written

// In double and saturated, so that hostile bounds near ±FLT_MAX cannot produce inf (or an
// out-of-range float conversion).
float saturate(double v) {
  return static_cast<float>(
      std::clamp(v, -static_cast<double>(FLT_MAX), static_cast<double>(FLT_MAX)));
}
float lerp(float lo, float hi, double t) {
  return saturate(lo * (1.0 - t) + hi * t);
}

// bits / (2^k − 1) for the 11-, 10- and 8-bit fields, so the hot loop does no division.
struct UnormTables {
  std::array<double, 2048> u11{};
  std::array<double, 1024> u10{};
  std::array<double, 256> u8{};
};
const UnormTables& unorm_tables() {
  static const UnormTables tables = [] {
    UnormTables t;
    for (std::size_t b = 0; b < t.u11.size(); ++b) t.u11[b] = static_cast<double>(b) / 2047.0;
    for (std::size_t b = 0; b < t.u10.size(); ++b) t.u10[b] = static_cast<double>(b) / 1023.0;
    for (std::size_t b = 0; b < t.u8.size(); ++b) t.u8[b] = static_cast<double>(b) / 255.0;
    return t;
  }();
  return tables;
}

// SH coefficient per byte: the centre of the encoder's bin, ends pinned to ±4.
const std::array<float, 256>& sh_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int b = 0; b < 256; ++b) {
      const double n = b == 0 ? 0.0 : b == 255 ? 1.0 : (b + 0.5) / 256.0;
      t[b] = static_cast<float>((n - 0.5) * 8.0);
    }
    return t;
  }();
  return table;
}

// Byte offset of every property inside one row of e.
std::vector<std::size_t> row_offsets(const PlyElement& e) {
  std::vector<std::size_t> offs;
  std::size_t off = 0;
  for (const auto& p : e.properties) {
    offs.push_back(off);
    off += static_cast<std::size_t>(ply_type_size(p.type));
  }
  return offs;
}

// Finds property `name` of type `type` in e; its byte offset inside the row goes to *offset.
Status find_property(const PlyElement& e, const std::vector<std::size_t>& offs,
                     std::string_view name, PlyType type, std::size_t* offset) {
  const int k = e.find(name);
  if (k < 0)
    return format_error("compressed PLY: element '" + e.name + "' has no property '" +
                        std::string(name) + "'")
        .at_header_line(e.header_line);
  const PlyProperty& p = e.properties[k];
  if (p.is_list || p.type != type)
    return format_error("compressed PLY: property '" + p.name + "' of element '" + e.name +
                        "' is " + (p.is_list ? "a list" : ply_type_name(p.type)) + ", expected " +
                        ply_type_name(type))
        .at_header_line(p.header_line);
  *offset = offs[k];
  return {};
}

void warn_unused(const PlyElement& e, std::size_t used, std::vector<std::string>* warnings) {
  if (!warnings || used == e.properties.size()) return;
  for (const auto& p : e.properties) {
    const std::string_view n = p.name;
    const bool known =
        std::find(kBoundNames.begin(), kBoundNames.end(), n) != kBoundNames.end() ||
        std::find(kColorNames.begin(), kColorNames.end(), n) != kColorNames.end() ||
        std::find(kPackedNames.begin(), kPackedNames.end(), n) != kPackedNames.end() ||
        n.starts_with("f_rest_");
    if (!known)
      warnings->push_back("ignored property '" + p.name + "' of element '" + e.name + "'");
  }
}

// The 12 or 18 bounds of one chunk, in kBoundNames then kColorNames order.
struct ChunkBounds {
  std::array<float, kChunkFloats> v{};
};

// Where every value lives, from the header alone.
struct Layout {
  int chunk = -1, vertex = -1, sh = -1;               // element indices (sh: -1 when absent)
  std::array<std::size_t, kChunkFloats> bound_off{};  // byte offsets inside a chunk row
  std::size_t bound_count = 0;                        // 12, or 18 with colour bounds
  std::array<std::size_t, 4> packed_off{};            // inside a vertex row, kPackedNames order
  int sh_degree = 0;
  std::vector<std::size_t> sh_off;  // [3K] offset of f_rest_k inside an sh row
};

Result<Layout> resolve_layout(const PlyHeader& header, std::vector<std::string>* warnings) {
  if (header.format != PlyFormat::kBinaryLittleEndian)
    return format_error(std::string("compressed PLY must be binary_little_endian, this one is ") +
                        (header.format == PlyFormat::kAscii ? "ascii" : "binary_big_endian"));
  Layout l;
  l.chunk = header.find("chunk");
  l.vertex = header.find("vertex");
  l.sh = header.find("sh");
  if (l.chunk < 0) return format_error("compressed PLY: no element 'chunk'");
  if (l.vertex < 0) return format_error("compressed PLY: no element 'vertex'");
  const PlyElement& chunk_el = header.elements[l.chunk];
  const PlyElement& vertex_el = header.elements[l.vertex];

  // 12 bounds, optionally the 6 colour bounds (all or none).
  const auto chunk_offs = row_offsets(chunk_el);
  std::size_t color_props = 0;
  for (auto name : kColorNames) color_props += chunk_el.find(name) >= 0 ? 1 : 0;
  if (color_props != 0 && color_props != kColorNames.size())
    return format_error("compressed PLY: element 'chunk' has " + std::to_string(color_props) +
                        " of the 6 colour bounds min_r..max_b (need all or none)")
        .at_header_line(chunk_el.header_line);
  l.bound_count = kBoundNames.size() + color_props;
  for (std::size_t k = 0; k < l.bound_count; ++k) {
    const std::string_view name =
        k < kBoundNames.size() ? kBoundNames[k] : kColorNames[k - kBoundNames.size()];
    if (Status s = find_property(chunk_el, chunk_offs, name, PlyType::kFloat32, &l.bound_off[k]);
        !s)
      return s;
  }
  warn_unused(chunk_el, l.bound_count, warnings);

  const auto vertex_offs = row_offsets(vertex_el);
  for (std::size_t k = 0; k < kPackedNames.size(); ++k)
    if (Status s = find_property(vertex_el, vertex_offs, kPackedNames[k], PlyType::kUint32,
                                 &l.packed_off[k]);
        !s)
      return s;
  warn_unused(vertex_el, kPackedNames.size(), warnings);

  const std::uint64_t n = vertex_el.count;
  const std::uint64_t want_chunks =
      n / kCompressedChunkGaussians + (n % kCompressedChunkGaussians != 0 ? 1 : 0);
  if (chunk_el.count != want_chunks)
    return format_error("compressed PLY: " + std::to_string(chunk_el.count) + " chunks for " +
                        std::to_string(n) + " Gaussians, expected " + std::to_string(want_chunks) +
                        " (one per 256)")
        .at_header_line(chunk_el.header_line);

  // Optional SH: f_rest_0..M-1, M in {9, 24, 45}, uchar, one row per Gaussian.
  if (l.sh >= 0) {
    const PlyElement& sh_el = header.elements[l.sh];
    std::size_t m = 0;
    for (const auto& p : sh_el.properties) m += p.name.starts_with("f_rest_") ? 1 : 0;
    for (int d = 1; d <= kMaxShDegree; ++d)
      if (m == static_cast<std::size_t>(3 * sh_rest_count(d))) l.sh_degree = d;
    if (l.sh_degree == 0)
      return format_error("compressed PLY: element 'sh' has " + std::to_string(m) +
                          " f_rest properties, expected 9, 24 or 45")
          .at_header_line(sh_el.header_line);
    if (sh_el.count != n)
      return format_error("compressed PLY: element 'sh' has " + std::to_string(sh_el.count) +
                          " rows for " + std::to_string(n) + " Gaussians")
          .at_header_line(sh_el.header_line);
    const auto offs = row_offsets(sh_el);
    l.sh_off.resize(m);
    for (std::size_t k = 0; k < m; ++k)
      if (Status s = find_property(sh_el, offs, "f_rest_" + std::to_string(k), PlyType::kUint8,
                                   &l.sh_off[k]);
          !s)
        return s;
    warn_unused(sh_el, m, warnings);
  }
  if (warnings)
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
      const int ei = static_cast<int>(e);
      if (ei != l.chunk && ei != l.vertex && ei != l.sh)
        warnings->push_back("ignored element '" + header.elements[e].name + "'");
    }
  return l;
}

// Reads and checks every chunk's bounds. base: the chunk element's first byte.
Result<std::vector<ChunkBounds>> read_chunk_bounds(const PlyElement& chunk_el, const Layout& l,
                                                   std::span<const std::byte> bytes,
                                                   std::size_t base) {
  const std::size_t row = chunk_el.row_bytes();
  // The count was checked against the file size by binary_element_offsets.
  std::vector<ChunkBounds> chunks(static_cast<std::size_t>(chunk_el.count));
  for (std::size_t c = 0; c < chunks.size(); ++c)
    for (std::size_t k = 0; k < l.bound_count; ++k) {
      const std::size_t at = base + c * row + l.bound_off[k];
      const float v = load_f32_le(bytes.data() + at);
      if (!std::isfinite(v)) {
        const std::string_view name =
            k < kBoundNames.size() ? kBoundNames[k] : kColorNames[k - kBoundNames.size()];
        return format_error("compressed PLY: chunk " + std::to_string(c) + " " + std::string(name) +
                            " is " + (std::isnan(v) ? "NaN" : "infinite"))
            .at_byte(at);
      }
      chunks[c].v[k] = v;
    }
  return chunks;
}

// Unpacks the smallest-three rotation into q_wxyz[4].
void unpack_rotation(std::uint32_t packed, const UnormTables& t, float* q_wxyz) {
  const double rest[3] = {(t.u10[(packed >> 20) & 1023u] - 0.5) * kSqrt2,
                          (t.u10[(packed >> 10) & 1023u] - 0.5) * kSqrt2,
                          (t.u10[packed & 1023u] - 0.5) * kSqrt2};
  const double sum = rest[0] * rest[0] + rest[1] * rest[1] + rest[2] * rest[2];
  const double largest = std::sqrt(std::max(0.0, 1.0 - sum));
  const std::uint32_t which = packed >> 30;
  int r = 0;
  for (std::uint32_t j = 0; j < 4; ++j)
    q_wxyz[j] = static_cast<float>(j == which ? largest : rest[r++]);
}

}  // namespace

bool is_compressed_ply(const PlyHeader& header) {
  const int chunk = header.find("chunk");
  const int vertex = header.find("vertex");
  if (chunk < 0 || vertex < 0) return false;
  const PlyElement& v = header.elements[vertex];
  return std::all_of(kPackedNames.begin(), kPackedNames.end(),
                     [&](std::string_view name) { return v.find(name) >= 0; });
}

Result<GaussianCloud> read_compressed_ply(const PlyHeader& header, std::span<const std::byte> bytes,
                                          std::vector<std::string>* warnings) {
  auto layout = resolve_layout(header, warnings);
  if (!layout) return layout.status();
  const Layout& l = *layout;

  // Sizes against the file, before any allocation.
  const int last_used = std::max({l.chunk, l.vertex, l.sh});
  auto offsets = binary_element_offsets(header, last_used, bytes.size());
  if (!offsets) return offsets.status();
  if (warnings && last_used + 1 == static_cast<int>(header.elements.size())) {
    const PlyElement& last = header.elements[last_used];
    const std::size_t end =
        (*offsets)[last_used] + static_cast<std::size_t>(last.count) * last.row_bytes();
    if (bytes.size() > end)
      warnings->push_back(std::to_string(bytes.size() - end) + " trailing bytes after byte " +
                          std::to_string(end) + " ignored");
  }
  auto chunks = read_chunk_bounds(header.elements[l.chunk], l, bytes, (*offsets)[l.chunk]);
  if (!chunks) return chunks.status();

  GaussianCloud cloud;
  cloud.sh_degree = l.sh_degree;
  cloud.resize(static_cast<std::size_t>(header.elements[l.vertex].count));
  const auto& opacity = detail::opacity_logit_of_alpha_byte();
  const UnormTables& t = unorm_tables();
  const bool has_color = l.bound_count == kChunkFloats;
  const std::size_t vertex_base = (*offsets)[l.vertex];
  const std::size_t vertex_row = header.elements[l.vertex].row_bytes();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float* b = (*chunks)[i / kCompressedChunkGaussians].v.data();
    const std::byte* row = bytes.data() + vertex_base + i * vertex_row;
    const std::uint32_t pp = load_u32_le(row + l.packed_off[0]);
    const std::uint32_t pr = load_u32_le(row + l.packed_off[1]);
    const std::uint32_t ps = load_u32_le(row + l.packed_off[2]);
    const std::uint32_t pc = load_u32_le(row + l.packed_off[3]);

    float* pos = &cloud.pos[i * 3];
    pos[0] = lerp(b[0], b[3], t.u11[pp >> 21]);
    pos[1] = lerp(b[1], b[4], t.u10[(pp >> 11) & 1023u]);
    pos[2] = lerp(b[2], b[5], t.u11[pp & 2047u]);
    float* ls = &cloud.log_scale[i * 3];
    ls[0] = lerp(b[6], b[9], t.u11[ps >> 21]);
    ls[1] = lerp(b[7], b[10], t.u10[(ps >> 11) & 1023u]);
    ls[2] = lerp(b[8], b[11], t.u11[ps & 2047u]);
    unpack_rotation(pr, t, &cloud.quat_wxyz[i * 4]);
    for (int ch = 0; ch < 3; ++ch) {
      const double u = t.u8[(pc >> (24 - 8 * ch)) & 0xffu];
      const double value = has_color ? b[12 + ch] * (1.0 - u) + b[15 + ch] * u : u;
      cloud.sh_dc[i * 3 + ch] = saturate((value - 0.5) / kShC0);
    }
    cloud.opacity_logit[i] = opacity[pc & 0xffu];
  }

  if (l.sh_degree > 0) {
    const auto& sh = sh_table();
    const std::size_t k_per = static_cast<std::size_t>(sh_rest_count(l.sh_degree));
    const std::size_t sh_base = (*offsets)[l.sh];
    const std::size_t sh_row = header.elements[l.sh].row_bytes();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const std::byte* row = bytes.data() + sh_base + i * sh_row;
      float* dst = &cloud.sh_rest[i * k_per * 3];
      // File: channel-major (f_rest_{c*K + j}); memory: [K, 3].
      for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t j = 0; j < k_per; ++j)
          dst[j * 3 + c] = sh[static_cast<std::uint8_t>(row[l.sh_off[c * k_per + j]])];
    }
  }
  return cloud;
}

// ---------------------------------------------------------------------------------------------
// Encoder.

namespace {

// Maps x into [0, 1] over [lo, hi] exactly as the SuperSplat encoder does.
double normalize(float x, float lo, float hi) {
  if (x <= lo) return 0.0;
  if (x >= hi) return 1.0;
  const double range = static_cast<double>(hi) - static_cast<double>(lo);
  return range < kMinRange ? 0.0 : (static_cast<double>(x) - lo) / range;
}

std::uint32_t pack_unorm(double v, int bits) {
  const double t = static_cast<double>((1u << bits) - 1u);
  return static_cast<std::uint32_t>(std::clamp(std::floor(v * t + 0.5), 0.0, t));
}

std::uint32_t pack_111011(double x, double y, double z) {
  return (pack_unorm(x, 11) << 21) | (pack_unorm(y, 10) << 11) | pack_unorm(z, 11);
}

// Smallest three: largest |component| (first on ties) made positive and dropped.
std::uint32_t pack_rotation(const float* q_wxyz) {
  double q[4];
  double norm2 = 0;
  for (int j = 0; j < 4; ++j) {
    q[j] = q_wxyz[j];
    norm2 += q[j] * q[j];
  }
  const double inv = 1.0 / std::sqrt(norm2);
  std::uint32_t largest = 0;
  for (std::uint32_t j = 0; j < 4; ++j) {
    q[j] *= inv;
    if (std::abs(q[j]) > std::abs(q[largest])) largest = j;
  }
  const double sign = q[largest] < 0 ? -1.0 : 1.0;
  std::uint32_t packed = largest;
  for (std::uint32_t j = 0; j < 4; ++j)
    if (j != largest) packed = (packed << 10) | pack_unorm(sign * q[j] / kSqrt2 + 0.5, 10);
  return packed;
}

float color_of(float f_dc) {
  return f_dc * kShC0 + 0.5f;
}

std::uint8_t sh_byte(float v) {
  const double b = std::trunc((static_cast<double>(v) / 8.0 + 0.5) * 256.0);
  return static_cast<std::uint8_t>(std::clamp(b, 0.0, 255.0));
}

Status check_encodable(const GaussianCloud& cloud) {
  if (Status s = cloud.validate(); !s) return s;
  auto bad = [](std::size_t i, const char* what) {
    return usage_error("Gaussian " + std::to_string(i) + " cannot be encoded: " + what);
  };
  const std::size_t k3 = static_cast<std::size_t>(cloud.rest_count()) * 3;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(cloud.pos[i * 3 + a])) return bad(i, "non-finite position");
      if (!std::isfinite(cloud.sh_dc[i * 3 + a])) return bad(i, "non-finite colour");
      if (std::isnan(cloud.log_scale[i * 3 + a])) return bad(i, "NaN log scale");
    }
    if (std::isnan(cloud.opacity_logit[i])) return bad(i, "NaN opacity");
    double norm2 = 0;
    for (int j = 0; j < 4; ++j) {
      const double q = cloud.quat_wxyz[i * 4 + j];
      if (!std::isfinite(q)) return bad(i, "non-finite quaternion");
      norm2 += q * q;
    }
    if (!(norm2 > 0)) return bad(i, "zero-length quaternion");
    for (std::size_t k = 0; k < k3; ++k)
      if (std::isnan(cloud.sh_rest[i * k3 + k])) return bad(i, "NaN SH coefficient");
  }
  return {};
}

Status write_all(std::FILE* out, const std::vector<std::byte>& buf, std::size_t size) {
  if (size != 0 && std::fwrite(buf.data(), 1, size, out) != size)
    return write_error("compressed PLY: write failed");
  return {};
}

// Min/max over Gaussians [begin, end) of value(i).
template <class F>
std::pair<float, float> min_max(std::size_t begin, std::size_t end, F value) {
  float lo = value(begin), hi = lo;
  for (std::size_t i = begin + 1; i < end; ++i) {
    const float v = value(i);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

}  // namespace

Status write_compressed_ply(const GaussianCloud& cloud, std::FILE* out) {
  if (!out) return usage_error("write_compressed_ply: no output stream");
  if (Status s = check_encodable(cloud); !s) return s;
  const std::size_t n = cloud.size();
  const std::size_t chunk_count = (n + kCompressedChunkGaussians - 1) / kCompressedChunkGaussians;
  const std::size_t k_per = static_cast<std::size_t>(cloud.rest_count());

  std::string header = "ply\nformat binary_little_endian 1.0\ncomment Generated by splatrig\n";
  header += "element chunk " + std::to_string(chunk_count) + "\n";
  for (auto name : kBoundNames) header += "property float " + std::string(name) + "\n";
  for (auto name : kColorNames) header += "property float " + std::string(name) + "\n";
  header += "element vertex " + std::to_string(n) + "\n";
  for (auto name : kPackedNames) header += "property uint " + std::string(name) + "\n";
  if (k_per > 0) {
    header += "element sh " + std::to_string(n) + "\n";
    for (std::size_t k = 0; k < 3 * k_per; ++k)
      header += "property uchar f_rest_" + std::to_string(k) + "\n";
  }
  header += "end_header\n";
  if (std::fwrite(header.data(), 1, header.size(), out) != header.size())
    return write_error("compressed PLY: write failed");

  // Pass 1: chunk bounds (pos, clamped log scale, colour).
  std::vector<ChunkBounds> chunks(chunk_count);
  std::vector<std::byte> buf(chunk_count * kChunkFloats * 4);
  for (std::size_t c = 0; c < chunk_count; ++c) {
    const std::size_t begin = c * kCompressedChunkGaussians;
    const std::size_t end = std::min(n, begin + kCompressedChunkGaussians);
    float* b = chunks[c].v.data();
    for (std::size_t a = 0; a < 3; ++a) {
      const auto [plo, phi] =
          min_max(begin, end, [&](std::size_t i) { return cloud.pos[i * 3 + a]; });
      const auto [slo, shi] =
          min_max(begin, end, [&](std::size_t i) { return cloud.log_scale[i * 3 + a]; });
      const auto [clo, chi] =
          min_max(begin, end, [&](std::size_t i) { return color_of(cloud.sh_dc[i * 3 + a]); });
      b[a] = plo;
      b[3 + a] = phi;
      b[6 + a] = std::clamp(slo, -kMaxAbsLogScale, kMaxAbsLogScale);
      b[9 + a] = std::clamp(shi, -kMaxAbsLogScale, kMaxAbsLogScale);
      b[12 + a] = clo;
      b[15 + a] = chi;
    }
    for (std::size_t k = 0; k < kChunkFloats; ++k)
      store_f32_le(&buf[(c * kChunkFloats + k) * 4], b[k]);
  }
  if (Status s = write_all(out, buf, buf.size()); !s) return s;

  // Pass 2: packed vertices, one chunk at a time.
  buf.assign(kCompressedChunkGaussians * 16, std::byte{0});
  for (std::size_t c = 0; c < chunk_count; ++c) {
    const std::size_t begin = c * kCompressedChunkGaussians;
    const std::size_t end = std::min(n, begin + kCompressedChunkGaussians);
    const float* b = chunks[c].v.data();
    for (std::size_t i = begin; i < end; ++i) {
      const float* p = &cloud.pos[i * 3];
      const float* s = &cloud.log_scale[i * 3];
      const float* f = &cloud.sh_dc[i * 3];
      const std::uint32_t pp = pack_111011(normalize(p[0], b[0], b[3]), normalize(p[1], b[1], b[4]),
                                           normalize(p[2], b[2], b[5]));
      const std::uint32_t ps = pack_111011(
          normalize(s[0], b[6], b[9]), normalize(s[1], b[7], b[10]), normalize(s[2], b[8], b[11]));
      const std::uint32_t pr = pack_rotation(&cloud.quat_wxyz[i * 4]);
      const double alpha = 1.0 / (1.0 + std::exp(-static_cast<double>(cloud.opacity_logit[i])));
      const std::uint32_t pc = (pack_unorm(normalize(color_of(f[0]), b[12], b[15]), 8) << 24) |
                               (pack_unorm(normalize(color_of(f[1]), b[13], b[16]), 8) << 16) |
                               (pack_unorm(normalize(color_of(f[2]), b[14], b[17]), 8) << 8) |
                               pack_unorm(alpha, 8);
      std::byte* row = &buf[(i - begin) * 16];
      store_u32_le(row, pp);
      store_u32_le(row + 4, pr);
      store_u32_le(row + 8, ps);
      store_u32_le(row + 12, pc);
    }
    if (Status st = write_all(out, buf, (end - begin) * 16); !st) return st;
  }

  // Pass 3: SH bytes, channel-major per row.
  if (k_per > 0) {
    const std::size_t row_bytes = 3 * k_per;
    buf.assign(kCompressedChunkGaussians * row_bytes, std::byte{0});
    for (std::size_t begin = 0; begin < n; begin += kCompressedChunkGaussians) {
      const std::size_t end = std::min(n, begin + kCompressedChunkGaussians);
      for (std::size_t i = begin; i < end; ++i) {
        const float* src = &cloud.sh_rest[i * k_per * 3];
        std::byte* row = &buf[(i - begin) * row_bytes];
        for (std::size_t c = 0; c < 3; ++c)
          for (std::size_t j = 0; j < k_per; ++j)
            row[c * k_per + j] = static_cast<std::byte>(sh_byte(src[j * 3 + c]));
      }
      if (Status st = write_all(out, buf, (end - begin) * row_bytes); !st) return st;
    }
  }
  return {};
}

}  // namespace splatrig::io
