#include "splatrig/io/inria_ply.h"

#include "float_scan.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/io/stream_write.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string_view>

namespace splatrig::io {

namespace {

constexpr std::string_view kRequired[] = {"x",       "y",       "z",       "f_dc_0",  "f_dc_1",
                                          "f_dc_2",  "opacity", "scale_0", "scale_1", "scale_2",
                                          "rot_0",   "rot_1",   "rot_2",   "rot_3"};

// Where one vertex property goes in the cloud; dst == nullptr for ignored properties.
struct Field {
  std::size_t src_offset = 0;  // byte offset within a binary row
  PlyType type = PlyType::kFloat32;
  float* dst = nullptr;        // the first Gaussian's slot
  std::size_t stride = 0;      // floats between consecutive Gaussians
};

bool is_finite_bits(float v) { return !detail::non_finite_bits(std::bit_cast<std::uint32_t>(v)); }

// f_rest_<k> → k; -1 if the name is not of that form.
int f_rest_index(std::string_view name) {
  constexpr std::string_view prefix = "f_rest_";
  if (name.substr(0, prefix.size()) != prefix || name.size() == prefix.size()) return -1;
  const std::string_view digits = name.substr(prefix.size());
  int k = -1;
  auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), k);
  if (ec != std::errc() || p != digits.data() + digits.size()) return -1;
  return k;
}

struct Layout {
  int sh_degree = 0;
  bool has_normals = false;
};

Result<Layout> detect_layout(const PlyElement& e) {
  Layout layout;
  int rest_total = 0, max_rest = -1;
  for (const auto& p : e.properties) {
    if (p.is_list)
      return format_error("vertex property '" + p.name + "' is a list; splat files have none")
          .at_header_line(p.header_line);
    const int k = f_rest_index(p.name);
    if (k >= 0) {
      ++rest_total;
      max_rest = std::max(max_rest, k);
    }
  }
  if (rest_total != max_rest + 1)
    return format_error("f_rest_* properties are not numbered 0.." +
                        std::to_string(rest_total - 1))
        .at_header_line(e.header_line);
  switch (rest_total) {
    case 0: layout.sh_degree = 0; break;
    case 9: layout.sh_degree = 1; break;
    case 24: layout.sh_degree = 2; break;
    case 45: layout.sh_degree = 3; break;
    default:
      return format_error(std::to_string(rest_total) +
                          " f_rest_* properties: expected 0, 9, 24 or 45 (SH degree 0-3)")
          .at_header_line(e.header_line);
  }
  for (auto name : kRequired)
    if (e.find(name) < 0)
      return format_error("missing required vertex property '" + std::string(name) + "'")
          .at_header_line(e.header_line);
  layout.has_normals = e.find("nx") >= 0 && e.find("ny") >= 0 && e.find("nz") >= 0;
  return layout;
}

// Binds every property to its destination in the (already sized) cloud.
std::vector<Field> bind_fields(const PlyElement& e, GaussianCloud& c,
                               std::vector<std::string>* warnings) {
  const std::size_t k_rest = static_cast<std::size_t>(c.rest_count());
  std::vector<Field> fields;
  std::string ignored;
  std::size_t offset = 0;
  for (const PlyProperty& p : e.properties) {
    Field f;
    f.src_offset = offset;
    f.type = p.type;
    offset += static_cast<std::size_t>(ply_type_size(p.type));
    const std::string_view n = p.name;
    auto bind = [&](FloatArray& a, std::size_t stride, std::size_t index) {
      f.dst = a.data() + index;
      f.stride = stride;
    };
    if (n == "x" || n == "y" || n == "z") bind(c.pos, 3, static_cast<std::size_t>(n[0] - 'x'));
    else if ((n == "nx" || n == "ny" || n == "nz") && !c.normal.empty())
      bind(c.normal, 3, static_cast<std::size_t>(n[1] - 'x'));
    else if (n.starts_with("f_dc_") && n.size() == 6 && n[5] >= '0' && n[5] <= '2')
      bind(c.sh_dc, 3, static_cast<std::size_t>(n[5] - '0'));
    else if (n == "opacity") bind(c.opacity_logit, 1, 0);
    else if (n.starts_with("scale_") && n.size() == 7 && n[6] >= '0' && n[6] <= '2')
      bind(c.log_scale, 3, static_cast<std::size_t>(n[6] - '0'));
    else if (n.starts_with("rot_") && n.size() == 5 && n[4] >= '0' && n[4] <= '3')
      bind(c.quat_wxyz, 4, static_cast<std::size_t>(n[4] - '0'));
    else if (const int k = f_rest_index(n); k >= 0) {
      // Channel-major in the file: f_rest_{channel * K + coefficient}.
      const std::size_t channel = static_cast<std::size_t>(k) / k_rest;
      const std::size_t coeff = static_cast<std::size_t>(k) % k_rest;
      bind(c.sh_rest, k_rest * 3, coeff * 3 + channel);
    } else {
      ignored += (ignored.empty() ? "" : ", ") + p.name;
    }
    fields.push_back(f);
  }
  if (!ignored.empty() && warnings)
    warnings->push_back("ignoring unknown vertex properties: " + ignored);
  return fields;
}

// True when the vertex rows are exactly what write_inria_ply writes (and the INRIA code):
// x y z [nx ny nz] f_dc_0..2 f_rest_0.. opacity scale_0..2 rot_0..3, all float32, nothing else.
bool is_canonical_layout(const PlyElement& e, const GaussianCloud& c) {
  const std::vector<std::string> names = inria_property_names(c.sh_degree, !c.normal.empty());
  if (e.properties.size() != names.size()) return false;
  for (std::size_t k = 0; k < names.size(); ++k)
    if (e.properties[k].name != names[k] || e.properties[k].type != PlyType::kFloat32)
      return false;
  return true;
}

// Unpacks canonical little-endian rows [b0, b1) starting at src into the cloud: straight-line
// copies per row, the channel-major f_rest block transposed into sh_rest's [K, 3] order.
template <std::size_t K, bool kNormals>
void unpack_canonical(const std::byte* src, std::size_t b0, std::size_t b1, GaussianCloud& c) {
  constexpr std::size_t kRowBytes = (3 + (kNormals ? 3 : 0) + 3 + 3 * K + 1 + 3 + 4) * 4;
  for (std::size_t i = b0; i < b1; ++i, src += kRowBytes) {
    const std::byte* r = src;
    std::memcpy(&c.pos[i * 3], r, 12), r += 12;
    if constexpr (kNormals) std::memcpy(&c.normal[i * 3], r, 12), r += 12;
    std::memcpy(&c.sh_dc[i * 3], r, 12), r += 12;
    if constexpr (K > 0) {
      float rest[3 * K];
      std::memcpy(rest, r, sizeof rest), r += sizeof rest;
      float* d = &c.sh_rest[i * 3 * K];
      for (std::size_t m = 0; m < K; ++m)
        for (std::size_t ch = 0; ch < 3; ++ch) d[m * 3 + ch] = rest[ch * K + m];
    }
    std::memcpy(&c.opacity_logit[i], r, 4), r += 4;
    std::memcpy(&c.log_scale[i * 3], r, 12), r += 12;
    std::memcpy(&c.quat_wxyz[i * 4], r, 16);
  }
}

void unpack_canonical_rows(const std::byte* src, std::size_t b0, std::size_t b1,
                           GaussianCloud& c) {
  const bool n = !c.normal.empty();
  switch (c.sh_degree) {
    case 0: return n ? unpack_canonical<0, true>(src, b0, b1, c) : unpack_canonical<0, false>(src, b0, b1, c);
    case 1: return n ? unpack_canonical<3, true>(src, b0, b1, c) : unpack_canonical<3, false>(src, b0, b1, c);
    case 2: return n ? unpack_canonical<8, true>(src, b0, b1, c) : unpack_canonical<8, false>(src, b0, b1, c);
    default: return n ? unpack_canonical<15, true>(src, b0, b1, c) : unpack_canonical<15, false>(src, b0, b1, c);
  }
}

// The inverse: rows [b0, b1) of the cloud packed at dst in the canonical layout, normals
// written as zeros when the cloud has none.
template <std::size_t K>
void pack_canonical(const GaussianCloud& c, std::size_t b0, std::size_t b1, std::byte* dst) {
  const bool normals = !c.normal.empty();
  const float zeros[3] = {0.0f, 0.0f, 0.0f};
  for (std::size_t i = b0; i < b1; ++i) {
    std::memcpy(dst, &c.pos[i * 3], 12), dst += 12;
    std::memcpy(dst, normals ? &c.normal[i * 3] : zeros, 12), dst += 12;
    std::memcpy(dst, &c.sh_dc[i * 3], 12), dst += 12;
    if constexpr (K > 0) {
      float rest[3 * K];
      const float* s = &c.sh_rest[i * 3 * K];
      for (std::size_t m = 0; m < K; ++m)
        for (std::size_t ch = 0; ch < 3; ++ch) rest[ch * K + m] = s[m * 3 + ch];
      std::memcpy(dst, rest, sizeof rest), dst += sizeof rest;
    }
    std::memcpy(dst, &c.opacity_logit[i], 4), dst += 4;
    std::memcpy(dst, &c.log_scale[i * 3], 12), dst += 12;
    std::memcpy(dst, &c.quat_wxyz[i * 4], 16), dst += 16;
  }
}

void pack_canonical_rows(const GaussianCloud& c, std::size_t b0, std::size_t b1,
                         std::byte* dst) {
  switch (c.sh_degree) {
    case 0: return pack_canonical<0>(c, b0, b1, dst);
    case 1: return pack_canonical<3>(c, b0, b1, dst);
    case 2: return pack_canonical<8>(c, b0, b1, dst);
    default: return pack_canonical<15>(c, b0, b1, dst);
  }
}

Status read_binary(const PlyHeader& h, const PlyElement& e, std::span<const std::byte> bytes,
                   std::size_t begin, const std::vector<Field>& fields, GaussianCloud& c) {
  const bool big = h.format == PlyFormat::kBinaryBigEndian;
  const bool native_floats =
      !big && std::endian::native == std::endian::little &&
      std::all_of(fields.begin(), fields.end(),
                  [](const Field& f) { return f.type == PlyType::kFloat32; });
  const std::size_t row_bytes = e.row_bytes();
  const std::size_t rot0_offset = fields[static_cast<std::size_t>(e.find("rot_0"))].src_offset;
  const std::byte* base = bytes.data() + begin;

  // Rows are independent: decode chunks in parallel; each chunk stops at its first bad row and
  // the lowest bad row wins, so the error is the same whatever the thread count.
  struct ChunkError {
    std::size_t row = SIZE_MAX;
    Status status;
  };
  // Checks rows [row_begin, row_end) after they were copied; the first bad row's error.
  auto check = [&](std::size_t row_begin, std::size_t row_end) -> ChunkError {
    for (std::size_t i = row_begin; i < row_end; ++i) {
      for (const Field& f : fields)
        if (f.dst && !is_finite_bits(f.dst[i * f.stride])) [[unlikely]]
          return {i, format_error("vertex " + std::to_string(i) +
                                  " has a non-finite value (NaN or Inf)")
                         .at_byte(begin + i * row_bytes + f.src_offset)};
      const float* q = &c.quat_wxyz[i * 4];
      if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] <= 0.0f) [[unlikely]]
        return {i, format_error("vertex " + std::to_string(i) +
                                " has a zero-length rotation quaternion")
                       .at_byte(begin + i * row_bytes + rot0_offset)};
    }
    return {};
  };
  // Whether any decoded rotation in rows [b0, b1) has zero length.
  auto has_zero_quat = [&](std::size_t b0, std::size_t b1) {
    bool zero = false;
    for (std::size_t i = b0; i < b1; ++i) {
      const float* q = &c.quat_wxyz[i * 4];
      zero |= q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] <= 0.0f;
    }
    return zero;
  };
  // Blocks of rows small enough that their source bytes stay in cache while each field is
  // copied column by column (a tight strided loop per field instead of a branchy row loop).
  constexpr std::size_t kBlockRows = 256;
  // Rows of any layout: each field copied column by column within a block.
  auto decode_fields = [&](std::size_t row_begin, std::size_t row_end) -> ChunkError {
    for (std::size_t b0 = row_begin; b0 < row_end; b0 += kBlockRows) {
      const std::size_t b1 = std::min(row_end, b0 + kBlockRows);
      std::uint32_t bad = 0;
      for (const Field& f : fields) {
        if (!f.dst) continue;
        const std::byte* src = base + b0 * row_bytes + f.src_offset;
        float* dst = f.dst + b0 * f.stride;
        if (native_floats) {
          for (std::size_t i = 0; i < b1 - b0; ++i) {
            std::uint32_t bits;
            std::memcpy(&bits, src + i * row_bytes, sizeof bits);
            bad |= static_cast<std::uint32_t>(detail::non_finite_bits(bits));
            dst[i * f.stride] = std::bit_cast<float>(bits);
          }
        } else {
          for (std::size_t i = 0; i < b1 - b0; ++i) {
            const auto v = static_cast<float>(read_ply_scalar(src + i * row_bytes, f.type, big));
            bad |= static_cast<std::uint32_t>(!is_finite_bits(v));
            dst[i * f.stride] = v;
          }
        }
      }
      if (bad || has_zero_quat(b0, b1)) [[unlikely]]
        return check(b0, b1);
    }
    return {};
  };
  // Rows in the canonical layout: whole rows unpacked at once, then the block's bytes scanned
  // for NaN/Inf (every property is bound, so every float in the row is a value).
  const bool canonical = native_floats && is_canonical_layout(e, c);
  auto decode_canonical = [&](std::size_t row_begin, std::size_t row_end) -> ChunkError {
    for (std::size_t b0 = row_begin; b0 < row_end; b0 += kBlockRows) {
      const std::size_t b1 = std::min(row_end, b0 + kBlockRows);
      const std::byte* src = base + b0 * row_bytes;
      unpack_canonical_rows(src, b0, b1, c);
      std::uint32_t bad = 0;
      const std::size_t words = (b1 - b0) * row_bytes / 4;
      for (std::size_t w = 0; w < words; ++w) {
        std::uint32_t bits;
        std::memcpy(&bits, src + w * 4, sizeof bits);
        bad |= static_cast<std::uint32_t>(detail::non_finite_bits(bits));
      }
      if (bad || has_zero_quat(b0, b1)) [[unlikely]]
        return check(b0, b1);
    }
    return {};
  };
  ChunkError first;
  std::mutex first_mutex;
  splatrig::detail::parallel_for(c.size(), 0, 16384, [&](std::size_t row_begin, std::size_t row_end) {
    ChunkError found = canonical ? decode_canonical(row_begin, row_end)
                                 : decode_fields(row_begin, row_end);
    if (found.status) return;
    const std::lock_guard lock(first_mutex);
    if (found.row < first.row) first = std::move(found);
  });
  return first.status;
}

// ASCII: whitespace-separated numbers, rows in element order.
Status read_ascii(const PlyHeader& h, int vertex_index, std::span<const std::byte> bytes,
                  const std::vector<Field>& fields, GaussianCloud& c) {
  const char* p = reinterpret_cast<const char*>(bytes.data());
  const char* end = p + bytes.size();
  const char* cur = p + h.data_offset;
  auto next_token = [&](double* out) -> bool {
    while (cur < end && (*cur == ' ' || *cur == '\t' || *cur == '\n' || *cur == '\r')) ++cur;
    if (cur >= end) return false;
    auto [q, ec] = std::from_chars(cur, end, *out);
    if (ec != std::errc()) return false;
    cur = q;
    return true;
  };
  double v = 0;
  for (int ei = 0; ei < vertex_index; ++ei) {
    const PlyElement& skip = h.elements[ei];
    if (skip.has_lists())
      return format_error("element '" + skip.name + "' before vertex has list properties")
          .at_header_line(skip.header_line);
    for (std::uint64_t r = 0; r < skip.count; ++r)
      for (std::size_t k = 0; k < skip.properties.size(); ++k)
        if (!next_token(&v))
          return format_error("bad or missing number in element '" + skip.name + "'")
              .at_byte(static_cast<std::uint64_t>(cur - p));
  }
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto row_at = static_cast<std::uint64_t>(cur - p);
    for (const Field& f : fields) {
      if (!next_token(&v))
        return format_error("vertex " + std::to_string(i) + ": bad or missing number")
            .at_byte(static_cast<std::uint64_t>(cur - p));
      const auto fv = static_cast<float>(v);
      if (!f.dst) continue;
      if (!is_finite_bits(fv))
        return format_error("vertex " + std::to_string(i) + " has a non-finite value (NaN or Inf)")
            .at_byte(row_at);
      f.dst[i * f.stride] = fv;
    }
    // Rows are lines: a row cut short at the end of the file must not pass as a shorter number.
    while (cur < end && (*cur == ' ' || *cur == '\t' || *cur == '\r')) ++cur;
    if (cur >= end || *cur != '\n')
      return format_error("vertex " + std::to_string(i) +
                          ": row does not end with a newline (truncated, or too many values)")
          .at_byte(static_cast<std::uint64_t>(cur - p));
    const float* q = &c.quat_wxyz[i * 4];
    if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] <= 0.0f)
      return format_error("vertex " + std::to_string(i) + " has a zero-length rotation quaternion")
          .at_byte(row_at);
  }
  if (vertex_index + 1 == static_cast<int>(h.elements.size())) {
    while (cur < end && (*cur == ' ' || *cur == '\t' || *cur == '\r' || *cur == '\n')) ++cur;
    if (cur != end)
      return format_error("data after the last declared vertex (the header's count is too small?)")
          .at_byte(static_cast<std::uint64_t>(cur - p));
  }
  return {};
}

}  // namespace

Result<GaussianCloud> read_inria_ply(const PlyHeader& h, std::span<const std::byte> bytes,
                                     std::vector<std::string>* warnings) {
  const int vi = h.find("vertex");
  if (vi < 0) return format_error("no 'vertex' element in the PLY header").at_header_line(1);
  const PlyElement& e = h.elements[static_cast<std::size_t>(vi)];
  Result<Layout> layout = detect_layout(e);
  if (!layout) return layout.status();

  std::size_t begin = h.data_offset;
  if (h.format == PlyFormat::kAscii) {
    // Each value takes at least two characters ("0 "): bounds the count before allocating.
    const std::size_t avail = bytes.size() - h.data_offset;
    if (e.properties.empty() || e.count > avail / (2 * e.properties.size()) + 1)
      return format_error("truncated: header declares " + std::to_string(e.count) +
                          " vertices, more than the " + std::to_string(avail) +
                          " bytes of ASCII data can hold")
          .at_byte(bytes.size());
  } else {
    Result<std::vector<std::size_t>> offsets = binary_element_offsets(h, vi, bytes.size());
    if (!offsets) return offsets.status();
    begin = offsets->back();
    const std::size_t end = begin + static_cast<std::size_t>(e.count) * e.row_bytes();
    if (vi + 1 == static_cast<int>(h.elements.size()) && end != bytes.size())
      return format_error("header declares " + std::to_string(e.count) + " vertices (" +
                          std::to_string(end - begin) + " bytes of data) but the file has " +
                          std::to_string(bytes.size() - end) + " bytes more")
          .at_byte(end);
  }

  GaussianCloud c;
  c.sh_degree = layout->sh_degree;
  c.resize(static_cast<std::size_t>(e.count), layout->has_normals);
  const std::vector<Field> fields = bind_fields(e, c, warnings);
  const Status s = h.format == PlyFormat::kAscii ? read_ascii(h, vi, bytes, fields, c)
                                                 : read_binary(h, e, bytes, begin, fields, c);
  if (!s) return s;
  return c;
}

std::vector<std::string> inria_property_names(int sh_degree, bool with_normals) {
  std::vector<std::string> names = {"x", "y", "z"};
  if (with_normals) names.insert(names.end(), {"nx", "ny", "nz"});
  names.insert(names.end(), {"f_dc_0", "f_dc_1", "f_dc_2"});
  for (int k = 0; k < 3 * sh_rest_count(sh_degree); ++k)
    names.push_back("f_rest_" + std::to_string(k));
  names.push_back("opacity");
  names.insert(names.end(), {"scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"});
  return names;
}

Status write_inria_ply(const GaussianCloud& c, std::FILE* out) {
  static_assert(std::endian::native == std::endian::little, "the writer emits native floats");
  if (Status s = c.validate(); !s) return s;
  // Normals are always written (zeros when absent), as the INRIA code does.
  const auto names = inria_property_names(c.sh_degree, true);
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                       std::to_string(c.size()) + "\n";
  for (const auto& n : names) header += "property float " + n + "\n";
  header += "end_header\n";
  if (Status s = write_bytes(out, header.data(), header.size(), "write error in header"); !s)
    return s;

  const std::size_t row_bytes = names.size() * sizeof(float);
  return write_rows_pipelined(out, c.size(), row_bytes,
                              [&](std::size_t first, std::size_t count, std::byte* dst) {
                                pack_canonical_rows(c, first, first + count, dst);
                              });
}

}  // namespace splatrig::io
