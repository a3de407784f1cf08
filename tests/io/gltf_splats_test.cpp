// KHR_gaussian_splatting glTF splats: GLB and .gltf round trips (positions, SH and scales
// bit-exact, rotations normalised, opacities within float32's resolution of the sigmoid), the
// file's shape (attribute names, extension object, COLOR_0), node transforms applied, and bad
// files refused with one clear error each (every GLB prefix included).
#include "splatrig/io/gltf_splats.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "splatrig/core/byte_codec.h"
#include "splatrig/core/synthetic_cloud.h"
#include "splatrig/io/gltf_writer.h"
#include "splatrig/io/splat_file.h"
#include "test_support.h"

namespace splatrig::io {
namespace {

using Json = nlohmann::json;

GaussianCloud cloud(int sh_degree = 3, std::size_t n = 300) {
  SyntheticCloudOptions o;
  o.count = n;
  o.sh_degree = sh_degree;
  o.with_normals = false;
  return make_synthetic_cloud(o);
}

std::vector<std::byte> encode(const GaussianCloud& c, bool binary) {
  return testing::capture([&](std::FILE* f) { return write_gltf_splats(c, f, binary); });
}

using testing::bytes_of;
std::string text_of(const std::vector<std::byte>& b) {
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

std::uint32_t ulps(float a, float b) {
  const auto ia = std::bit_cast<std::int32_t>(a), ib = std::bit_cast<std::int32_t>(b);
  return static_cast<std::uint32_t>(ia > ib ? ia - ib : ib - ia);
}

void expect_round_trip(const GaussianCloud& in, const GaussianCloud& out) {
  ASSERT_EQ(out.size(), in.size());
  ASSERT_EQ(out.sh_degree, in.sh_degree);
  EXPECT_EQ(out.pos, in.pos);
  EXPECT_EQ(out.sh_dc, in.sh_dc);
  EXPECT_EQ(out.sh_rest, in.sh_rest);
  std::uint32_t scale_ulps = 0;
  double worst_opacity = 0, worst_rotation = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    for (std::size_t a = 0; a < 3; ++a)
      scale_ulps = std::max(scale_ulps, ulps(in.log_scale[3 * i + a], out.log_scale[3 * i + a]));
    // The opacity (linear, as the file holds it), exactly from each logit, in float32 steps of it.
    const auto linear = [](float x) { return 1.0 / (1.0 + std::exp(-static_cast<double>(x))); };
    const double p = linear(in.opacity_logit[i]);
    const auto f = static_cast<float>(p);
    const double step = static_cast<double>(std::nextafter(f, 2.0f)) - f;
    worst_opacity = std::max(worst_opacity, std::abs(p - linear(out.opacity_logit[i])) / step);
    const auto q = unit_quat_of(in, i);
    for (std::size_t a = 0; a < 4; ++a)
      worst_rotation = std::max<double>(worst_rotation, std::abs(q[a] - out.quat_wxyz[4 * i + a]));
  }
  std::printf(
      "  round trip: log-scale within %u ulp, opacity within %.2f ulp, rotation within %.2g\n",
      scale_ulps, worst_opacity, worst_rotation);
  EXPECT_LE(scale_ulps, 1u);
  EXPECT_LE(worst_opacity, 1.0);  // the file's opacity is the correctly rounded sigmoid
  EXPECT_LE(worst_rotation, 2e-7);
}

TEST(GltfSplats, GlbAndGltfRoundTripEverySHDegree) {
  for (int degree = 0; degree <= 3; ++degree) {
    const GaussianCloud in = cloud(degree);
    for (const bool binary : {true, false}) {
      const std::vector<std::byte> bytes = encode(in, binary);
      EXPECT_EQ(binary, std::memcmp(bytes.data(), "glTF", 4) == 0);
      Result<GaussianCloud> out = read_gltf_splats(bytes, binary ? "a.glb" : "a.gltf", "");
      ASSERT_TRUE(out) << out.status().to_string();
      expect_round_trip(in, *out);
    }
  }
}

TEST(GltfSplats, FileFollowsTheExtension) {
  const GaussianCloud in = cloud(2, 50);
  const Json j = Json::parse(text_of(encode(in, false)));
  EXPECT_EQ(j["asset"]["version"], "2.0");
  EXPECT_EQ(j["asset"]["extras"]["format"], "splatrig.gltf_splats/1");
  EXPECT_EQ(j["extensionsUsed"], Json::parse(R"(["KHR_gaussian_splatting"])"));
  const Json& prim = j["meshes"][0]["primitives"][0];
  EXPECT_EQ(prim["mode"], 0);
  const Json& ext = prim["extensions"]["KHR_gaussian_splatting"];
  EXPECT_EQ(ext["kernel"], "ellipse");
  EXPECT_EQ(ext["colorSpace"], "srgb_rec709_display");
  std::vector<std::string> names;
  for (const auto& [k, v] : prim["attributes"].items()) names.push_back(k);
  const std::vector<std::string> want = {"COLOR_0",
                                         "KHR_gaussian_splatting:OPACITY",
                                         "KHR_gaussian_splatting:ROTATION",
                                         "KHR_gaussian_splatting:SCALE",
                                         "KHR_gaussian_splatting:SH_DEGREE_0_COEF_0",
                                         "KHR_gaussian_splatting:SH_DEGREE_1_COEF_0",
                                         "KHR_gaussian_splatting:SH_DEGREE_1_COEF_1",
                                         "KHR_gaussian_splatting:SH_DEGREE_1_COEF_2",
                                         "KHR_gaussian_splatting:SH_DEGREE_2_COEF_0",
                                         "KHR_gaussian_splatting:SH_DEGREE_2_COEF_1",
                                         "KHR_gaussian_splatting:SH_DEGREE_2_COEF_2",
                                         "KHR_gaussian_splatting:SH_DEGREE_2_COEF_3",
                                         "KHR_gaussian_splatting:SH_DEGREE_2_COEF_4",
                                         "POSITION"};
  EXPECT_EQ(names, want);
  const Json& color = j["accessors"][prim["attributes"]["COLOR_0"].get<int>()];
  EXPECT_EQ(color["componentType"], 5121);
  EXPECT_EQ(color["normalized"], true);
  const Json& position = j["accessors"][prim["attributes"]["POSITION"].get<int>()];
  EXPECT_EQ(position["min"].size(), 3u);
  EXPECT_EQ(position["count"], 50);
}

TEST(GltfSplats, NodeTransformsAreApplied) {
  const GaussianCloud in = cloud(1, 40);
  Json j = Json::parse(text_of(encode(in, false)));
  // Turn 90 degrees about y, scale by 2, move by (1, 0, 0), through a parent node.
  j["nodes"][0]["rotation"] = {0, std::sqrt(0.5), 0, std::sqrt(0.5)};
  j["nodes"].push_back({{"children", {0}}, {"scale", {2, 2, 2}}, {"translation", {1, 0, 0}}});
  j["scenes"][0]["nodes"] = {1};
  Result<GaussianCloud> out = read_gltf_splats(bytes_of(j.dump()), "t.gltf", "");
  ASSERT_TRUE(out) << out.status().to_string();
  for (std::size_t i = 0; i < in.size(); ++i) {
    // R_y(90): (x, y, z) -> (z, y, -x).
    EXPECT_NEAR(out->pos[3 * i + 0], 1 + 2 * in.pos[3 * i + 2], 1e-5);
    EXPECT_NEAR(out->pos[3 * i + 1], 2 * in.pos[3 * i + 1], 1e-5);
    EXPECT_NEAR(out->pos[3 * i + 2], -2 * in.pos[3 * i + 0], 1e-5);
    EXPECT_NEAR(out->log_scale[3 * i], in.log_scale[3 * i] + std::log(2.0f), 1e-5);
  }
  // Non-uniform scale cannot carry Gaussians exactly: refused.
  j["nodes"][1]["scale"] = {2, 1, 1};
  Result<GaussianCloud> bad = read_gltf_splats(bytes_of(j.dump()), "t.gltf", "");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.status().to_string().find("not a similarity"), std::string::npos)
      << bad.status().to_string();
}

// Quantized writers store rotations, scales and opacities as normalised integers (glTF's
// dequantisation: signed c / 32767 or c / 127 clamped at -1, unsigned c / 65535 or c / 255).
TEST(GltfSplats, NormalisedIntegerAttributesAreDequantised) {
  GltfWriter w("test");
  const std::vector<float> pos = {0, 1, 2, -1, 0.5f, 3}, dc = {0.1f, 0.2f, 0.3f, -0.1f, 0, 0.5f},
                           scale = {0.01f, 0.02f, 0.03f, 0.5f, 0.25f, 0.125f};
  const std::vector<std::int16_t> rot = {0, 0, 0, 32767, -32768, 0, 0, 0};  // xyzw: identity, -x
  const std::vector<std::uint8_t> opacity = {255, 51, 0, 0};  // 1, 0.2 (padded to 4 bytes)
  const auto view = [&w](const auto& v) {
    return w.add_view(std::as_bytes(std::span(v.data(), v.size())), kGltfArrayBuffer);
  };
  nlohmann::json attributes = {
      {"POSITION", w.add_accessor(view(pos), 0, kGltfFloat, "VEC3", 2)},
      {"KHR_gaussian_splatting:ROTATION", w.add_accessor(view(rot), 0, 5122, "VEC4", 2, true)},
      {"KHR_gaussian_splatting:SCALE", w.add_accessor(view(scale), 0, kGltfFloat, "VEC3", 2)},
      {"KHR_gaussian_splatting:OPACITY",
       w.add_accessor(view(opacity), 0, kGltfUnsignedByte, "SCALAR", 2, true)},
      {"KHR_gaussian_splatting:SH_DEGREE_0_COEF_0",
       w.add_accessor(view(dc), 0, kGltfFloat, "VEC3", 2)}};
  w.doc()["accessors"][0]["min"] = {-1, 0.5, 2};
  w.doc()["accessors"][0]["max"] = {0, 1, 3};
  w.doc()["meshes"] = Json::array(
      {{{"primitives",
         Json::array({{{"mode", 0},
                       {"attributes", attributes},
                       {"extensions", {{"KHR_gaussian_splatting", {{"kernel", "ellipse"}}}}}}})}}});
  w.doc()["nodes"] = Json::array({{{"mesh", 0}}});
  w.doc()["scenes"] = Json::array({{{"nodes", {0}}}});
  w.doc()["extensionsUsed"] = {"KHR_gaussian_splatting"};
  const std::vector<std::byte> glb =
      testing::capture([&](std::FILE* f) { return w.write(f, true); });
  Result<GaussianCloud> c = read_gltf_splats(glb, "q.glb", "");
  ASSERT_TRUE(c) << c.status().to_string();
  ASSERT_EQ(c->size(), 2u);
  EXPECT_EQ(std::vector<float>(c->quat_wxyz.begin(), c->quat_wxyz.end()),
            (std::vector<float>{1, 0, 0, 0, 0, -1, 0, 0}));
  EXPECT_NEAR(sigmoid(c->opacity_logit[0]), 1.0f, 1e-6);
  EXPECT_NEAR(sigmoid(c->opacity_logit[1]), 0.2f, 1e-6);
  EXPECT_EQ(std::vector<float>(c->pos.begin(), c->pos.end()), pos);
  // Integers that are not normalised are refused, naming the accessor.
  w.doc()["accessors"][1].erase("normalized");
  const std::vector<std::byte> bad =
      testing::capture([&](std::FILE* f) { return w.write(f, true); });
  Result<GaussianCloud> r = read_gltf_splats(bad, "q.glb", "");
  ASSERT_FALSE(r);
  EXPECT_NE(r.status().message().find("normalized"), std::string::npos) << r.status().message();
}

TEST(GltfSplats, BadFilesAreRefusedWithOneLine) {
  const Json good = Json::parse(text_of(encode(cloud(1, 20), false)));
  const auto refused = [](const Json& j, const std::string& want) {
    Result<GaussianCloud> r = read_gltf_splats(bytes_of(j.dump()), "bad.gltf", "");
    ASSERT_FALSE(r) << want;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
    const std::string line = r.status().to_string();
    EXPECT_EQ(line.find('\n'), std::string::npos) << line;
    EXPECT_NE(line.find("bad.gltf"), std::string::npos) << line;
    EXPECT_NE(line.find(want), std::string::npos) << line;
  };
  const std::string prim = "/meshes/0/primitives/0";
  const auto with = [&](const std::string& pointer, const Json& value) {
    Json j = good;
    j[Json::json_pointer(pointer)] = value;
    return j;
  };
  const auto without = [&](const std::string& key) {
    Json j = good;
    j[Json::json_pointer(prim + "/attributes")].erase(key);
    return j;
  };
  refused(with(prim + "/mode", 4), "must be POINTS");
  refused(with(prim + "/extensions/KHR_gaussian_splatting/kernel", "cube"), "kernel \"cube\"");
  refused(without("KHR_gaussian_splatting:SCALE"), "no KHR_gaussian_splatting:SCALE");
  refused(without("POSITION"), "no POSITION");
  refused(without("KHR_gaussian_splatting:SH_DEGREE_1_COEF_1"), "SH degree 1 is incomplete");
  {
    Json j = good;
    j[Json::json_pointer(prim)].erase("extensions");
    refused(j, "no splats");
  }
  {
    Json j = good;  // ROTATION's accessor claims fewer elements than POSITION
    const int a = j[Json::json_pointer(prim + "/attributes/KHR_gaussian_splatting:ROTATION")];
    j["accessors"][a]["count"] = 19;
    refused(j, "has 19 elements, POSITION 20");
  }
  {
    Json j = good;  // an accessor reaching past its buffer
    const int a = j[Json::json_pointer(prim + "/attributes/POSITION")];
    j["accessors"][a]["count"] = 100000;
    refused(j, "past the end");
  }
  {
    Json j = good;  // integers must be normalised; 32-bit integers are not glTF vertex data
    const int a = j[Json::json_pointer(prim + "/attributes/KHR_gaussian_splatting:OPACITY")];
    j["accessors"][a]["componentType"] = 5121;
    refused(j, "must be normalized");
    j["accessors"][a]["componentType"] = 5125;
    refused(j, "expected float (5126) or normalised");
  }
  // Values: a negative scale, an opacity above 1 (the buffer rewritten through a round trip of
  // a cloud whose values are then patched in the binary).
  GaussianCloud c = cloud(0, 4);
  std::vector<std::byte> glb = encode(c, true);
  const auto patch_float = [&](std::vector<std::byte> bytes, float from, float to) {
    for (std::size_t k = 0; k + 4 <= bytes.size(); ++k)
      if (load_u32_le(bytes.data() + k) == std::bit_cast<std::uint32_t>(from)) {
        store_f32_le(bytes.data() + k, to);
        return bytes;
      }
    ADD_FAILURE() << "value not found";
    return bytes;
  };
  {
    Result<GaussianCloud> r =
        read_gltf_splats(patch_float(glb, std::exp(c.log_scale[0]), -1.0f), "bad.glb", "");
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().to_string().find("negative scale"), std::string::npos);
  }
  {
    Result<GaussianCloud> r =
        read_gltf_splats(patch_float(glb, sigmoid(c.opacity_logit[2]), 1.5f), "bad.glb", "");
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().to_string().find("opacity 1.5"), std::string::npos)
        << r.status().to_string();
  }
}

TEST(GltfSplats, EveryPrefixOfAGlbIsRefused) {
  const std::vector<std::byte> glb = encode(cloud(1, 6), true);
  for (std::size_t n = 0; n < glb.size(); ++n) {
    Result<GaussianCloud> r =
        read_gltf_splats(std::span<const std::byte>(glb.data(), n), "cut.glb", "");
    ASSERT_FALSE(r) << "prefix " << n;
    EXPECT_EQ(r.status().code(), ErrorCode::kBadFormat);
  }
  EXPECT_TRUE(read_gltf_splats(glb, "whole.glb", ""));
}

TEST(GltfSplats, SplatFilesReadAndWriteByExtension) {
  const testing::TempDir dir;
  const GaussianCloud in = cloud(3, 100);
  for (const char* name : {"a.glb", "a.gltf"}) {
    ASSERT_TRUE(write_splat_file(in, dir.file(name)));
    Result<LoadedSplats> back = read_splat_file(dir.file(name));
    ASSERT_TRUE(back) << back.status().to_string();
    EXPECT_EQ(back->info.format, SplatFormat::kGltf);
    expect_round_trip(in, back->cloud);
  }
  // The CLI converts both ways and `info` names the format.
  const auto run = testing::run_cli({"convert", dir.file("a.glb"), dir.file("b.ply")});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const auto info = testing::run_cli({"info", dir.file("a.glb")});
  EXPECT_NE(info.out.find("glTF KHR_gaussian_splatting"), std::string::npos) << info.out;
}

}  // namespace
}  // namespace splatrig::io
