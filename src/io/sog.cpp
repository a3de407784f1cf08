// PlayCanvas SOG reading (v2, v3) and writing (v2, v3) (sog.h): libwebp for the images, libzip
// for the bundle, nlohmann-json for meta.json.
#include "splatrig/io/sog.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <filesystem>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>

#include "float_scan.h"
#include "image_codecs.h"
#include "sog_codebooks.h"
#include "splatrig/core/parallel_for.h"
#include "splatrig/io/file_bytes.h"
#include "splatrig/io/stream_write.h"
#include "zip_archive.h"

namespace splatrig::io {

namespace {

using Json = nlohmann::json;
constexpr int kMaxSide = 16383;  // WebP's limit
constexpr std::size_t kMaxMetaBytes = std::size_t{64} << 20;
constexpr std::size_t kMaxImageFileBytes = std::size_t{1} << 30;
constexpr double kHalfPi = 1.57079632679489661923;

Status bad(const std::string& message) {
  return format_error("sog: " + message);
}

double log_transform(double v) {
  return std::copysign(std::log(std::abs(v) + 1.0), v);
}
double inverse_log_transform(double t) {
  return std::copysign(std::exp(std::abs(t)) - 1.0, t);
}

// ---- reading -------------------------------------------------------------------------------

struct Property {
  std::vector<std::string> files;
  std::array<float, 256> codebook{};
};

// meta[key].files: `count` plain file names (no folders: the names are untrusted).
Result<std::vector<std::string>> file_names(const Json& meta, const char* key, std::size_t count) {
  const Json* p = meta.contains(key) ? &meta[key] : nullptr;
  if (!p || !p->is_object() || !p->contains("files") || !(*p)["files"].is_array() ||
      (*p)["files"].size() < count)
    return bad(std::string("meta.json '") + key + "' needs 'files' with " +
               std::to_string(count) + " names");
  std::vector<std::string> names;
  for (std::size_t k = 0; k < count; ++k) {
    const Json& f = (*p)["files"][k];
    if (!f.is_string()) return bad(std::string("meta.json '") + key + ".files' holds a non-string");
    const std::string s = f.get<std::string>();
    if (s.empty() || s == "." || s == ".." || s.find_first_of("/\\") != std::string::npos ||
        s.find('\0') != std::string::npos)
      return bad(std::string("meta.json '") + key + "' names '" + s +
                 "': only plain file names beside meta.json are read");
    names.push_back(s);
  }
  return names;
}

Result<std::array<float, 256>> codebook_of(const Json& meta, const char* key) {
  const Json& p = meta[key];
  if (!p.contains("codebook") || !p["codebook"].is_array() || p["codebook"].size() != 256)
    return bad(std::string("meta.json '") + key + ".codebook' must hold 256 numbers");
  std::array<float, 256> book{};
  for (std::size_t e = 0; e < 256; ++e) {
    const Json& v = p["codebook"][e];
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      return bad(std::string("meta.json '") + key + ".codebook' entry " + std::to_string(e) +
                 " is not a finite number");
    book[e] = static_cast<float>(v.get<double>());
  }
  return book;
}


}  // namespace

Result<GaussianCloud> read_sog(std::span<const std::byte> meta_bytes, const SogFileLoader& load,
                               SogInfo* info_out, std::vector<std::string>* warnings) {
  const Json meta = Json::parse(reinterpret_cast<const char*>(meta_bytes.data()),
                                reinterpret_cast<const char*>(meta_bytes.data()) + meta_bytes.size(),
                                nullptr, false);
  if (meta.is_discarded() || !meta.is_object()) return bad("meta.json is not a JSON object");
  SogInfo info;
  if (!meta.contains("version"))
    return bad("meta.json has no 'version': SOG version 1 is not read (versions 2 and 3 are)");
  if (!meta["version"].is_number_integer() || (meta["version"] != 2 && meta["version"] != 3))
    return bad("meta.json version " + meta["version"].dump() + " is not supported (2 and 3 are)");
  info.version = meta["version"].get<int>();
  if (!meta.contains("count") || !meta["count"].is_number_unsigned() || meta["count"] == 0)
    return bad("meta.json 'count' must be a positive integer");
  info.count = meta["count"].get<std::uint64_t>();
  if (info.count > static_cast<std::uint64_t>(kMaxSide) * kMaxSide)
    return bad("meta.json 'count' " + std::to_string(info.count) + " is more than images hold");
  if (meta.contains("asset") && meta["asset"].is_object() && meta["asset"].contains("generator") &&
      meta["asset"]["generator"].is_string())
    info.generator = meta["asset"]["generator"].get<std::string>();
  if (meta.contains("model") && meta["model"].is_string()) {
    info.model = meta["model"].get<std::string>();
    if (info.model != "default" && warnings)
      warnings->push_back("splat model '" + info.model + "': read as ordinary 3D Gaussians");
  }

  Result<std::vector<std::string>> means_files = file_names(meta, "means", 2);
  if (!means_files) return means_files.status();
  std::array<double, 3> mins{}, maxs{};
  for (const char* key : {"mins", "maxs"}) {
    const Json& a = meta["means"].contains(key) ? meta["means"][key] : Json();
    if (!a.is_array() || a.size() != 3)
      return bad(std::string("meta.json 'means.") + key + "' must hold 3 numbers");
    for (std::size_t k = 0; k < 3; ++k) {
      if (!a[k].is_number() || !std::isfinite(a[k].get<double>()))
        return bad(std::string("meta.json 'means.") + key + "' holds a non-finite value");
      (key[1] == 'i' ? mins : maxs)[k] = a[k].get<double>();
    }
  }
  Result<std::vector<std::string>> scale_files = file_names(meta, "scales", 1);
  if (!scale_files) return scale_files.status();
  Result<std::array<float, 256>> scale_book = codebook_of(meta, "scales");
  if (!scale_book) return scale_book.status();
  Result<std::vector<std::string>> quat_files = file_names(meta, "quats", 1);
  if (!quat_files) return quat_files.status();
  Result<std::vector<std::string>> sh0_files = file_names(meta, "sh0", 1);
  if (!sh0_files) return sh0_files.status();
  Result<std::array<float, 256>> sh0_book = codebook_of(meta, "sh0");
  if (!sh0_book) return sh0_book.status();

  int bands = 0;
  std::uint64_t palette = 0;
  std::vector<std::string> shn_files;
  std::array<float, 256> shn_book{};
  if (meta.contains("shN") && !meta["shN"].is_null()) {
    const Json& s = meta["shN"];
    if (!s.is_object() || !s.contains("bands") || !s["bands"].is_number_integer() ||
        s["bands"] < 1 || s["bands"] > 4)
      return bad("meta.json 'shN.bands' must be 1 to 4");
    bands = s["bands"].get<int>();
    if (!s.contains("count") || !s["count"].is_number_unsigned() || s["count"] == 0 ||
        s["count"] > (info.version == 2 ? 65536u : 262144u))
      return bad("meta.json 'shN.count' must be 1 to " +
                 std::string(info.version == 2 ? "65536" : "262144"));
    palette = s["count"].get<std::uint64_t>();
    Result<std::vector<std::string>> f = file_names(meta, "shN", 2);
    if (!f) return f.status();
    shn_files = *f;
    Result<std::array<float, 256>> book = codebook_of(meta, "shN");
    if (!book) return book.status();
    shn_book = *book;
    if (bands > 3 && warnings) warnings->push_back("SH band 4 dropped (bands 1 to 3 are kept)");
  }
  info.sh_bands = bands;
  info.palette_entries = palette;
  info.scale_codebook = *scale_book;
  info.sh0_codebook = *sh0_book;
  info.shn_codebook = shn_book;
  info.means_mins = mins;
  info.means_maxs = maxs;

  // The images: every per-Gaussian one of the same size, holding count texels.
  const std::vector<std::string> per_gaussian = {(*means_files)[0], (*means_files)[1],
                                                 (*scale_files)[0], (*quat_files)[0],
                                                 (*sh0_files)[0]};
  // The files are read one by one (a bundle's reader is not thread-safe), decoded in parallel.
  std::vector<std::string> names = per_gaussian;
  // Labels are per Gaussian (checked with the others); the centroids go last.
  if (bands > 0) names.insert(names.end(), {shn_files[1], shn_files[0]});
  std::vector<std::vector<std::byte>> encoded;
  for (const std::string& name : names) {
    Result<std::vector<std::byte>> bytes = load(name);
    if (!bytes) return bytes.status();
    encoded.push_back(std::move(bytes).value());
  }
  std::vector<std::optional<Result<Image>>> decoded(names.size());
  splatrig::detail::parallel_for(names.size(), 0, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t m = b0; m < b1; ++m) decoded[m] = detail::decode_webp_rgba(encoded[m], names[m]);
  });
  std::vector<Image> img;
  for (std::size_t m = 0; m < names.size(); ++m) {
    if (!*decoded[m]) return decoded[m]->status();
    encoded[m] = {};
    img.push_back(std::move(*decoded[m]).value());
  }
  std::optional<Image> centroids;
  if (bands > 0) {
    centroids = std::move(img.back());
    img.pop_back();
  }
  info.width = img[0].width;
  info.height = img[0].height;
  for (std::size_t k = 0; k < img.size(); ++k) {
    const std::string& name = names[k];
    if (img[k].width != info.width || img[k].height != info.height)
      return bad("'" + name + "' is " + std::to_string(img[k].width) + "x" +
                 std::to_string(img[k].height) + ", not " + std::to_string(info.width) + "x" +
                 std::to_string(info.height) + " like '" + per_gaussian[0] + "'");
  }
  if (static_cast<std::uint64_t>(info.width) * static_cast<std::uint64_t>(info.height) < info.count)
    return bad("images of " + std::to_string(info.width) + "x" + std::to_string(info.height) +
               " hold fewer than the " + std::to_string(info.count) + " Gaussians of meta.json");
  const std::size_t k_file = bands == 0 ? 0 : static_cast<std::size_t>((bands + 1) * (bands + 1) - 1);
  if (bands > 0) {
    if (static_cast<std::size_t>(centroids->width) != 64 * k_file ||
        static_cast<std::uint64_t>(centroids->height) * 64 < palette)
      return bad("'" + shn_files[0] + "' is " + std::to_string(centroids->width) + "x" +
                 std::to_string(centroids->height) + ": " + std::to_string(palette) +
                 " entries of " + std::to_string(k_file) + " coefficients need " +
                 std::to_string(64 * k_file) + "x" + std::to_string((palette + 63) / 64));
  }

  const std::size_t n = info.count;
  GaussianCloud c;
  c.sh_degree = std::min(bands, 3);
  c.resize(n);
  const std::size_t k = static_cast<std::size_t>(c.rest_count());
  const std::uint8_t* lo = img[0].pixels.data();
  const std::uint8_t* hi = img[1].pixels.data();
  const std::uint8_t* sc = img[2].pixels.data();
  const std::uint8_t* qu = img[3].pixels.data();
  const std::uint8_t* s0 = img[4].pixels.data();
  const std::uint8_t* lb = bands > 0 ? img[5].pixels.data() : nullptr;
  const std::uint8_t* ce = bands > 0 ? centroids->pixels.data() : nullptr;
  const std::size_t ce_width = bands > 0 ? static_cast<std::size_t>(centroids->width) : 0;
  const bool v3 = info.version == 3;
  std::array<double, 3> span_of{};
  for (std::size_t a = 0; a < 3; ++a) span_of[a] = maxs[a] - mins[a] != 0 ? maxs[a] - mins[a] : 1.0;
  // Opacity per byte, the ends half a step inside (0, 1).
  std::array<float, 256> logit_of{};
  for (int b = 0; b < 256; ++b) {
    const double a = v3 ? std::pow(std::clamp(b, 0, 204) == 0 ? 0.5 / 204.0
                                   : b >= 204 ? 203.5 / 204.0 : b / 204.0, 2.0)
                        : std::clamp(b / 255.0, 0.5 / 255.0, 254.5 / 255.0);
    logit_of[static_cast<std::size_t>(b)] = static_cast<float>(std::log(a / (1.0 - a)));
  }
  std::mutex mutex;
  std::size_t bad_position = n, above_one = 0;
  splatrig::detail::parallel_for(n, 0, 8192, [&](std::size_t b0, std::size_t b1) {
    std::size_t first_bad = n, high = 0;
    for (std::size_t i = b0; i < b1; ++i) {
      const std::size_t t = i * 4;
      for (std::size_t a = 0; a < 3; ++a) {
        const double u = static_cast<double>(lo[t + a] | (hi[t + a] << 8));
        const auto p = static_cast<float>(inverse_log_transform(mins[a] + span_of[a] * u / 65535.0));
        if (!std::isfinite(p) && first_bad == n) first_bad = i;
        c.pos[i * 3 + a] = p;
        c.log_scale[i * 3 + a] = (*scale_book)[sc[t + a]];
        c.sh_dc[i * 3 + a] = (*sh0_book)[s0[t + a]];
      }
      c.opacity_logit[i] = logit_of[s0[t + 3]];
      if (v3 && s0[t + 3] > 204) ++high;
      float* q = &c.quat_wxyz[i * 4];
      if (v3) {
        const double px = (qu[t] - 128) / 127.0, py = (qu[t + 1] - 128) / 127.0,
                     pz = (qu[t + 2] - 128) / 127.0;
        const double r = std::sqrt(px * px + py * py + pz * pz);
        const double f = r > 1e-12 ? std::sin(kHalfPi * r) / r : kHalfPi;
        q[0] = static_cast<float>(std::cos(kHalfPi * r));
        q[1] = static_cast<float>(px * f);
        q[2] = static_cast<float>(py * f);
        q[3] = static_cast<float>(pz * f);
      } else if (qu[t + 3] < 252) {
        q[0] = 1, q[1] = q[2] = q[3] = 0;  // no largest-component tag: identity, as splat-transform
      } else {
        const std::size_t largest = qu[t + 3] - 252u;
        double sum = 0;
        for (std::size_t j = 0, m = 0; j < 4; ++j) {
          if (j == largest) continue;
          const double v = (qu[t + m] / 255.0 * 2.0 - 1.0) / std::sqrt(2.0);
          q[j] = static_cast<float>(v);
          sum += v * v;
          ++m;
        }
        q[largest] = static_cast<float>(std::sqrt(std::max(0.0, 1.0 - sum)));
      }
      if (k > 0) {
        const std::size_t label = lb[t] | (lb[t + 1] << 8) | (v3 ? lb[t + 2] << 16 : 0);
        float* d = &c.sh_rest[i * k * 3];
        if (label >= palette) {
          std::fill_n(d, k * 3, 0.0f);
        } else {
          const std::size_t row = label / 64, col = (label % 64) * k_file;
          for (std::size_t j = 0; j < k; ++j) {
            const std::uint8_t* px = ce + (row * ce_width + col + j) * 4;
            for (std::size_t ch = 0; ch < 3; ++ch) d[j * 3 + ch] = shn_book[px[ch]];
          }
        }
      }
    }
    const std::lock_guard lock(mutex);
    bad_position = std::min(bad_position, first_bad);
    above_one += high;
  });
  if (bad_position < n)
    return bad("Gaussian " + std::to_string(bad_position) +
               ": position beyond the float range (means.mins/maxs too large)");
  if (above_one > 0 && warnings)
    warnings->push_back(std::to_string(above_one) +
                        " opacities above 1 (version 3 allows up to 1.5625) read as just below 1");
  if (info_out) *info_out = info;
  return c;
}

Result<GaussianCloud> read_sog_bundle(std::span<const std::byte> bytes, const std::string& name,
                                      SogInfo* info, std::vector<std::string>* warnings) {
  Result<std::unique_ptr<detail::ZipReader>> zip = detail::ZipReader::open(bytes, name);
  if (!zip) return zip.status();
  const detail::ZipReader& z = **zip;
  Result<std::vector<std::byte>> meta = z.read("meta.json", kMaxMetaBytes);
  if (!meta) return meta.status();
  return read_sog(
      *meta, [&](const std::string& member) { return z.read(member, kMaxImageFileBytes); }, info,
      warnings);
}

// ---- writing -------------------------------------------------------------------------------

namespace {

// Texel order: Morton (Z-order) codes of 10 bits per axis over the subset's own box; runs of
// more than 256 equal codes are ordered again within their own box. Ties keep index order.
void morton_order(const GaussianCloud& c, std::span<std::uint32_t> idx) {
  std::array<float, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  for (std::uint32_t i : idx)
    for (std::size_t a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], c.pos[i * 3 + a]);
      hi[a] = std::max(hi[a], c.pos[i * 3 + a]);
    }
  std::array<double, 3> scale{};
  bool any = false;
  for (std::size_t a = 0; a < 3; ++a) {
    const double len = static_cast<double>(hi[a]) - lo[a];
    scale[a] = len > 0 && std::isfinite(len) ? 1024.0 / len : 0.0;
    any |= scale[a] > 0;
  }
  if (!any) return;
  auto spread = [](std::uint32_t v) {  // 10 bits -> every third bit
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x030000ffu;
    v = (v | (v << 8)) & 0x0300f00fu;
    v = (v | (v << 4)) & 0x030c30c3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keyed(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::uint32_t i = idx[k];
    std::uint32_t code = 0;
    for (std::size_t a = 0; a < 3; ++a) {
      const auto v = static_cast<std::uint32_t>(
          std::min(1023.0, (static_cast<double>(c.pos[i * 3 + a]) - lo[a]) * scale[a]));
      code |= spread(v) << a;
    }
    keyed[k] = {code, i};
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = keyed[k].second;
  for (std::size_t run = 0; run < keyed.size();) {
    std::size_t end = run + 1;
    while (end < keyed.size() && keyed[end].first == keyed[run].first) ++end;
    if (end - run > 256) morton_order(c, idx.subspan(run, end - run));
    run = end;
  }
}

std::uint8_t to_byte(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::floor(v + 0.5), 0.0, 255.0));
}

Json codebook_json(const std::array<float, 256>& book) {
  Json a = Json::array();
  for (float v : book) a.push_back(static_cast<double>(v));
  return a;
}

}  // namespace

Result<std::vector<std::pair<std::string, std::vector<std::byte>>>> encode_sog(
    const GaussianCloud& cloud, const SogWriteOptions& options) {
  if (Status s = cloud.validate(); !s) return s;
  if (options.version != 2 && options.version != 3)
    return usage_error("SOG version " + std::to_string(options.version) + " (2 or 3 are written)");
  if (options.webp_effort < 0 || options.webp_effort > 6)
    return usage_error("WebP effort " + std::to_string(options.webp_effort) + " (0 to 6)");
  if (options.palette_iterations < 1 || options.palette_entries < 0)
    return usage_error("SH palette needs entries >= 0 (0: automatic) and iterations >= 1");
  const std::size_t n = cloud.size();
  if (n == 0) return usage_error("SOG cannot hold an empty cloud");
  for (const FloatArray* a : {&cloud.pos, &cloud.log_scale, &cloud.quat_wxyz, &cloud.opacity_logit,
                              &cloud.sh_dc, &cloud.sh_rest}) {
    if (const std::size_t at = detail::first_non_finite(*a); at < a->size())
      return usage_error("Gaussian " + std::to_string(at / (a->size() / n)) +
                         " has a non-finite value; SOG cannot hold it");
  }
  const int width = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)) / 4.0)) * 4;
  const int height =
      static_cast<int>(std::ceil(static_cast<double>(n) / width / 4.0)) * 4;
  if (width > kMaxSide || height > kMaxSide)
    return usage_error(std::to_string(n) + " Gaussians need " + std::to_string(width) + "x" +
                       std::to_string(height) + " images, more than WebP's 16383");
  const bool v3 = options.version == 3;

  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  if (options.spatial_order) morton_order(cloud, order);

  std::array<double, 3> mins{}, maxs{};
  for (std::size_t a = 0; a < 3; ++a) {
    float lo = cloud.pos[a], hi = cloud.pos[a];
    for (std::size_t i = 0; i < n; ++i) {
      lo = std::min(lo, cloud.pos[i * 3 + a]);
      hi = std::max(hi, cloud.pos[i * 3 + a]);
    }
    mins[a] = log_transform(lo);
    maxs[a] = log_transform(hi);
  }
  const std::array<float, 256> scale_book = detail::build_codebook(cloud.log_scale);
  const std::array<float, 256> sh0_book = detail::build_codebook(cloud.sh_dc);

  auto blank = [&](int w, int h) {
    Image im;
    im.width = w;
    im.height = h;
    im.channels = 4;
    im.pixels.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4, 0);
    return im;
  };
  Image means_l = blank(width, height), means_u = blank(width, height),
        quats = blank(width, height), scales = blank(width, height), sh0 = blank(width, height);
  splatrig::detail::parallel_for(n, 0, 8192, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t t = b0; t < b1; ++t) {
      const std::size_t i = order[t], p = t * 4;
      for (std::size_t a = 0; a < 3; ++a) {
        const double range = maxs[a] - mins[a];
        const double u = range > 0 ? std::floor((log_transform(cloud.pos[i * 3 + a]) - mins[a]) /
                                                    range * 65535.0 + 0.5)
                                   : 0.0;
        const auto q = static_cast<std::uint32_t>(std::clamp(u, 0.0, 65535.0));
        means_l.pixels[p + a] = static_cast<std::uint8_t>(q & 0xffu);
        means_u.pixels[p + a] = static_cast<std::uint8_t>(q >> 8);
        scales.pixels[p + a] = detail::codebook_index(scale_book, cloud.log_scale[i * 3 + a]);
        sh0.pixels[p + a] = detail::codebook_index(sh0_book, cloud.sh_dc[i * 3 + a]);
      }
      means_l.pixels[p + 3] = means_u.pixels[p + 3] = scales.pixels[p + 3] = 255;
      const double a = 1.0 / (1.0 + std::exp(-static_cast<double>(cloud.opacity_logit[i])));
      sh0.pixels[p + 3] = v3 ? (a > 0 ? to_byte(204.0 * std::sqrt(a)) : 0) : to_byte(255.0 * a);
      std::array<double, 4> q{};
      double len = 0;
      for (std::size_t j = 0; j < 4; ++j) {
        q[j] = cloud.quat_wxyz[i * 4 + j];
        len += q[j] * q[j];
      }
      len = std::sqrt(len);
      if (!(len > 0)) {
        q = {1, 0, 0, 0};
      } else {
        for (double& v : q) v /= len;
      }
      if (v3) {
        if (q[0] < 0)
          for (double& v : q) v = -v;
        const double s = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        const double f = s > 1e-12 ? std::atan2(s, q[0]) / s / kHalfPi : 1.0 / kHalfPi;
        for (std::size_t j = 0; j < 3; ++j) quats.pixels[p + j] = to_byte(127.0 * f * q[j + 1] + 128.0);
        quats.pixels[p + 3] = 255;
      } else {
        std::size_t largest = 0;
        for (std::size_t j = 1; j < 4; ++j)
          if (std::abs(q[j]) > std::abs(q[largest])) largest = j;
        const double sign = q[largest] < 0 ? -std::sqrt(2.0) : std::sqrt(2.0);
        for (std::size_t j = 0, m = 0; j < 4; ++j)
          if (j != largest) quats.pixels[p + m++] = to_byte(255.0 * (q[j] * sign * 0.5 + 0.5));
        quats.pixels[p + 3] = static_cast<std::uint8_t>(252 + largest);
      }
    }
  });

  std::vector<std::pair<std::string, Image>> images;
  images.emplace_back("means_l.webp", std::move(means_l));
  images.emplace_back("means_u.webp", std::move(means_u));
  images.emplace_back("quats.webp", std::move(quats));
  images.emplace_back("scales.webp", std::move(scales));
  images.emplace_back("sh0.webp", std::move(sh0));

  Json meta = Json::object();
  meta["version"] = options.version;
  meta["asset"] = {{"generator", "splatrig"}};
  meta["count"] = n;
  meta["means"] = {{"mins", mins}, {"maxs", maxs}, {"files", {"means_l.webp", "means_u.webp"}}};
  meta["scales"] = {{"codebook", codebook_json(scale_book)}, {"files", {"scales.webp"}}};
  meta["quats"] = {{"files", {"quats.webp"}}};
  meta["sh0"] = {{"codebook", codebook_json(sh0_book)}, {"files", {"sh0.webp"}}};

  const std::size_t k = static_cast<std::size_t>(cloud.rest_count());
  if (k > 0) {
    // Points in the ply's channel-major order: f_rest_{c K + j}.
    const std::size_t dim = 3 * k;
    std::vector<float> points(n * dim);
    splatrig::detail::parallel_for(n, 0, 8192, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t i = b0; i < b1; ++i)
        for (std::size_t j = 0; j < k; ++j)
          for (std::size_t ch = 0; ch < 3; ++ch)
            points[i * dim + ch * k + j] = cloud.sh_rest[(i * k + j) * 3 + ch];
    });
    std::size_t entries = static_cast<std::size_t>(options.palette_entries);
    if (entries == 0) {
      const double e = std::floor(std::log2(static_cast<double>(n) / 1024.0));
      entries = static_cast<std::size_t>(std::min(64.0, std::exp2(e)) * 1024.0);
      entries = std::max<std::size_t>(entries, 1);
    }
    entries = std::min(entries, v3 ? std::size_t{262144} : std::size_t{65536});
    const detail::Palette palette =
        detail::cluster_palette(points, n, dim, entries, options.palette_iterations);
    const std::array<float, 256> shn_book = detail::build_codebook(palette.centroids);
    const int rows = static_cast<int>((palette.entries + 63) / 64);
    Image centroids = blank(static_cast<int>(64 * k), rows);
    for (std::size_t e = 0; e < palette.entries; ++e)
      for (std::size_t j = 0; j < k; ++j) {
        std::uint8_t* px =
            centroids.pixels.data() + ((e / 64) * 64 * k + (e % 64) * k + j) * 4;
        for (std::size_t ch = 0; ch < 3; ++ch)
          px[ch] = detail::codebook_index(shn_book, palette.centroids[e * dim + ch * k + j]);
        px[3] = 255;
      }
    Image labels = blank(width, height);
    for (std::size_t t = 0; t < n; ++t) {
      const std::uint32_t label = palette.labels[order[t]];
      labels.pixels[t * 4] = static_cast<std::uint8_t>(label & 0xffu);
      labels.pixels[t * 4 + 1] = static_cast<std::uint8_t>((label >> 8) & 0xffu);
      labels.pixels[t * 4 + 2] = v3 ? static_cast<std::uint8_t>((label >> 16) & 0xffu) : 0;
      labels.pixels[t * 4 + 3] = 255;
    }
    images.emplace_back("shN_centroids.webp", std::move(centroids));
    images.emplace_back("shN_labels.webp", std::move(labels));
    meta["shN"] = {{"count", palette.entries},
                   {"bands", cloud.sh_degree},
                   {"codebook", codebook_json(shn_book)},
                   {"files", {"shN_centroids.webp", "shN_labels.webp"}}};
  }

  std::vector<std::pair<std::string, std::vector<std::byte>>> files(images.size());
  std::mutex mutex;
  Status failure;
  splatrig::detail::parallel_for(images.size(), 0, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t m = b0; m < b1; ++m) {
      Result<std::vector<std::byte>> webp =
          detail::encode_webp_lossless(images[m].second, options.webp_effort);
      if (!webp) {
        const std::lock_guard lock(mutex);
        if (failure) failure = webp.status();
        return;
      }
      files[m] = {images[m].first, std::move(webp).value()};
    }
  });
  if (!failure) return failure;
  const std::string text = meta.dump();
  files.emplace_back("meta.json", std::vector<std::byte>(reinterpret_cast<const std::byte*>(text.data()),
                                                         reinterpret_cast<const std::byte*>(text.data()) + text.size()));
  return files;
}

Status write_sog_bundle(const GaussianCloud& cloud, std::FILE* out, const SogWriteOptions& options) {
  auto files = encode_sog(cloud, options);
  if (!files) return files.status();
  std::vector<std::pair<std::string, std::span<const std::byte>>> members;
  for (const auto& [name, bytes] : *files) members.emplace_back(name, bytes);
  Result<std::vector<std::byte>> zip = detail::make_stored_zip(members);
  if (!zip) return zip.status();
  return write_bytes(out, zip->data(), zip->size());
}

Status write_sog_folder(const GaussianCloud& cloud, const std::string& meta_path,
                        const SogWriteOptions& options) {
  const std::filesystem::path target(meta_path);
  if (target.filename().string().size() < 9 ||
      !target.filename().string().ends_with("meta.json"))
    return usage_error("a SOG folder is written by naming its meta.json").with_file(meta_path);
  auto files = encode_sog(cloud, options);
  if (!files) return files.status().with_file(meta_path);
  const std::filesystem::path dir = target.parent_path();
  for (const auto& file : *files) {
    const std::vector<std::byte>& bytes = file.second;
    const std::string path = file.first == "meta.json" ? meta_path : (dir / file.first).string();
    Status s = write_file_atomic(
        path, [&](std::FILE* out) { return write_bytes(out, bytes.data(), bytes.size()); });
    if (!s) return s;
  }
  return Status::ok();
}

}  // namespace splatrig::io
