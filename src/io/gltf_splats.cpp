// KHR_gaussian_splatting glTF splats (gltf_splats.h): read through tinygltf, written with
// GltfWriter.
#include "splatrig/io/gltf_splats.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "float_scan.h"
#include "splatrig/core/sh.h"
#include "splatrig/core/transform.h"
#include "splatrig/io/gltf_document.h"
#include "splatrig/io/gltf_writer.h"

namespace splatrig::io {

namespace {

constexpr const char* kExtension = "KHR_gaussian_splatting";
constexpr const char* kFormat = "splatrig.gltf_splats/1";
constexpr std::size_t kMaxElements = kGltfMaxBytes / 4;

std::string attribute(const std::string& name) {
  return std::string(kExtension) + ":" + name;
}
std::string sh_attribute(int degree, int coef) {
  return attribute("SH_DEGREE_" + std::to_string(degree) + "_COEF_" + std::to_string(coef));
}
// Index of SH_DEGREE_l_COEF_n in sh_rest's K coefficients (band 1 starts at 0).
int rest_index(int degree, int coef) {
  return degree * degree - 1 + coef;
}

// The sigmoid and the logit in double, rounded once to float: the file's opacities and the logits
// read back are correctly rounded (float's own sigmoid is off by up to 0.8 ulp, and the logit of
// a rounded opacity then by many). Scales use float exp (glibc's expf is correctly rounded but in
// rare cases) and read back through a double log.
float sigmoid_rounded(float x) {
  return static_cast<float>(1.0 / (1.0 + std::exp(-static_cast<double>(x))));
}
float logit_rounded(float p) {
  // 0 and 1 have no logit: clamped to the nearest floats inside (0, 1).
  const double q = std::clamp(static_cast<double>(p),
                              static_cast<double>(std::numeric_limits<float>::denorm_min()),
                              1.0 - std::ldexp(1.0, -24));
  return static_cast<float>(std::log(q / (1.0 - q)));
}

Status bad(const std::string& source, const std::string& message) {
  return format_error(message).with_file(source);
}

// ---- writing ---------------------------------------------------------------------------------

Status not_finite(std::size_t i, const char* what) {
  return usage_error("Gaussian " + std::to_string(i) + ": " + what + " is not finite");
}

}  // namespace

Result<int> gltf_add_splats(GltfWriter& w, const GaussianCloud& c, const std::string& name) {
  if (Status s = c.validate(); !s) return s;
  const std::size_t n = c.size();
  const auto k = static_cast<std::size_t>(c.rest_count());
  nlohmann::json& doc = w.doc();
  if (!doc.contains("extensionsUsed") ||
      std::find(doc["extensionsUsed"].begin(), doc["extensionsUsed"].end(), kExtension) ==
          doc["extensionsUsed"].end())
    doc["extensionsUsed"].push_back(kExtension);
  nlohmann::json attributes;
  // A vertex attribute of n elements of `floats` floats, converted by `convert` (one Gaussian's
  // values into dst; false when they are not finite) and named in errors by `what`.
  const auto add = [&](const std::string& attribute_name, std::size_t floats, const char* type,
                       const char* what, auto convert) {
    const int view = w.add_view(
        n, floats * sizeof(float),
        [convert, floats, what](std::size_t first, std::size_t count, std::byte* dst) -> Status {
          auto* out = reinterpret_cast<float*>(dst);
          for (std::size_t i = first; i < first + count; ++i, out += floats)
            if (!convert(i, out)) return not_finite(i, what);
          return Status::ok();
        },
        kGltfArrayBuffer);
    attributes[attribute_name] = w.add_accessor(view, 0, kGltfFloat, type, n);
  };
  // A view of n elements of `floats` floats copied from src as they are (non-finite refused).
  // A view of the cloud's own array (written as it is), once every value is known finite.
  Status first_error;
  const auto borrowed_view = [&w, &first_error](const FloatArray& values, std::size_t floats,
                                                const char* what, int stride) {
    if (const std::size_t at = detail::first_non_finite(values); at < values.size() && first_error)
      first_error = not_finite(at / floats, what);
    return w.add_view(std::as_bytes(std::span(values.data(), values.size())), kGltfArrayBuffer,
                      stride);
  };
  // POSITION, with its bounds (glTF requires them).
  const float* pos = c.pos.data();
  attributes["POSITION"] =
      w.add_accessor(borrowed_view(c.pos, 3, "position", 0), 0, kGltfFloat, "VEC3", n);
  if (n > 0) {
    std::array<float, 3> lo{pos[0], pos[1], pos[2]}, hi = lo;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], pos[3 * i + a]);
        hi[a] = std::max(hi[a], pos[3 * i + a]);
      }
    nlohmann::json& accessor = doc["accessors"][attributes["POSITION"].get<std::size_t>()];
    accessor["min"] = lo;
    accessor["max"] = hi;
  }
  // Rotation: unit, x y z w.
  const float* quat = c.quat_wxyz.data();
  add(attribute("ROTATION"), 4, "VEC4", "rotation (zero or not finite)",
      [quat](std::size_t i, float* dst) {
        const float* q = quat + 4 * i;
        const double len = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] +
                                     double(q[2]) * q[2] + double(q[3]) * q[3]);
        if (!std::isfinite(len) || !(len > 0)) return false;
        dst[0] = static_cast<float>(q[1] / len);
        dst[1] = static_cast<float>(q[2] / len);
        dst[2] = static_cast<float>(q[3] / len);
        dst[3] = static_cast<float>(q[0] / len);
        return true;
      });
  // Scale: linear, kept inside the finite positive float range.
  const float* log_scale = c.log_scale.data();
  add(attribute("SCALE"), 3, "VEC3", "scale", [log_scale](std::size_t i, float* dst) {
    for (std::size_t a = 0; a < 3; ++a) {
      const float s = log_scale[3 * i + a];
      if (std::isnan(s)) return false;
      dst[a] = std::clamp(std::exp(s), std::numeric_limits<float>::denorm_min(),
                          std::numeric_limits<float>::max());
    }
    return true;
  });
  // Opacity: after the sigmoid.
  const float* logit = c.opacity_logit.data();
  add(attribute("OPACITY"), 1, "SCALAR", "opacity", [logit](std::size_t i, float* dst) {
    if (std::isnan(logit[i])) return false;
    dst[0] = sigmoid_rounded(logit[i]);
    return true;
  });
  // SH degree 0; the higher degrees' coefficients interleaved in one view as the cloud holds
  // them (Gaussian-major), one accessor per coefficient at its offset.
  const float* dc = c.sh_dc.data();
  attributes[sh_attribute(0, 0)] =
      w.add_accessor(borrowed_view(c.sh_dc, 3, "colour (f_dc)", 0), 0, kGltfFloat, "VEC3", n);
  if (k > 0) {
    const int view =
        borrowed_view(c.sh_rest, 3 * k, "SH coefficient", static_cast<int>(3 * k * sizeof(float)));
    for (int l = 1; l <= c.sh_degree; ++l)
      for (int coef = 0; coef <= 2 * l; ++coef)
        attributes[sh_attribute(l, coef)] =
            w.add_accessor(view, static_cast<std::size_t>(rest_index(l, coef)) * 3 * sizeof(float),
                           kGltfFloat, "VEC3", n);
  }
  // COLOR_0: the diffuse colour and opacity as bytes, for loaders without the extension.
  const int colours = w.add_view(
      n, 4,
      [dc, logit](std::size_t first, std::size_t count, std::byte* dst) -> Status {
        const auto byte = [](double x) {
          return static_cast<std::byte>(std::clamp(std::nearbyint(x * 255.0), 0.0, 255.0));
        };
        for (std::size_t i = first; i < first + count; ++i, dst += 4) {
          for (std::size_t ch = 0; ch < 3; ++ch) dst[ch] = byte(0.5 + kShC0 * dc[3 * i + ch]);
          dst[3] = byte(sigmoid(logit[i]));
        }
        return Status::ok();
      },
      kGltfArrayBuffer);
  attributes["COLOR_0"] = w.add_accessor(colours, 0, kGltfUnsignedByte, "VEC4", n, true);
  if (!first_error) return first_error;
  nlohmann::json primitive = {{"mode", 0},
                              {"attributes", std::move(attributes)},
                              {"extensions",
                               {{kExtension,
                                 {{"kernel", "ellipse"},
                                  {"colorSpace", "srgb_rec709_display"},
                                  {"projection", "perspective"},
                                  {"sortingMethod", "cameraDistance"}}}}}};
  doc["meshes"].push_back(
      {{"name", name}, {"primitives", nlohmann::json::array({std::move(primitive)})}});
  return static_cast<int>(doc["meshes"].size()) - 1;
}

namespace {

// ---- reading ---------------------------------------------------------------------------------

// A node's local matrix (column vectors).
Eigen::Matrix4d local_matrix(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row)
        m(row, col) = n.matrix[static_cast<std::size_t>(col * 4 + row)];
    return m;
  }
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), s = Eigen::Vector3d::Ones();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (n.translation.size() == 3) t = {n.translation[0], n.translation[1], n.translation[2]};
  if (n.scale.size() == 3) s = {n.scale[0], n.scale[1], n.scale[2]};
  if (n.rotation.size() == 4)
    q = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
  if (q.norm() > 0) q.normalize();
  m.topLeftCorner<3, 3>() = q.toRotationMatrix() * s.asDiagonal();
  m.topRightCorner<3, 1>() = t;
  return m;
}

struct Placed {
  int mesh;
  Eigen::Matrix4d world;
  int node;  // -1: a mesh used by no node
};

// A node hidden with KHR_node_visibility ("visible": false), it and all below it.
bool hidden(const tinygltf::Node& n) {
  const auto ext = n.extensions.find("KHR_node_visibility");
  if (ext == n.extensions.end() || !ext->second.IsObject() || !ext->second.Has("visible"))
    return false;
  const tinygltf::Value& visible = ext->second.Get("visible");
  return visible.IsBool() && !visible.Get<bool>();
}

// Meshes in scene order with their nodes' world transforms (each node visited once; hidden
// subtrees skipped).
std::vector<Placed> placed_meshes(const tinygltf::Model& m) {
  std::vector<Placed> out;
  std::vector<char> seen(m.nodes.size(), 0);
  std::vector<std::pair<int, Eigen::Matrix4d>> stack;
  const auto visit_from = [&](int root) {
    stack.push_back({root, Eigen::Matrix4d::Identity()});
    while (!stack.empty()) {
      auto [i, parent] = stack.back();
      stack.pop_back();
      if (i < 0 || static_cast<std::size_t>(i) >= m.nodes.size() ||
          seen[static_cast<std::size_t>(i)])
        continue;
      seen[static_cast<std::size_t>(i)] = 1;
      const tinygltf::Node& n = m.nodes[static_cast<std::size_t>(i)];
      if (hidden(n)) continue;
      const Eigen::Matrix4d world = parent * local_matrix(n);
      if (n.mesh >= 0) out.push_back({n.mesh, world, i});
      for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.push_back({*c, world});
    }
  };
  if (m.defaultScene >= 0 && static_cast<std::size_t>(m.defaultScene) < m.scenes.size()) {
    for (const int r : m.scenes[static_cast<std::size_t>(m.defaultScene)].nodes) visit_from(r);
  } else if (!m.scenes.empty()) {
    for (const int r : m.scenes[0].nodes) visit_from(r);
  }
  if (out.empty())
    for (std::size_t i = 0; i < m.nodes.size(); ++i) visit_from(static_cast<int>(i));
  if (out.empty())
    for (std::size_t i = 0; i < m.meshes.size(); ++i)
      out.push_back({static_cast<int>(i), Eigen::Matrix4d::Identity(), -1});
  return out;
}

// The world matrix as a similarity, or why not.
Result<Similarity> as_similarity(const Eigen::Matrix4d& w, const std::string& where,
                                 const std::string& source) {
  if (!w.allFinite()) return bad(source, where + ": its transform is not finite");
  const Eigen::Matrix3d a = w.topLeftCorner<3, 3>();
  const double det = a.determinant();
  if (!(det > 0)) return bad(source, where + ": its transform mirrors or collapses the splats");
  Similarity s;
  s.scale = std::cbrt(det);
  s.rotation = a / s.scale;
  s.translation = w.topRightCorner<3, 1>();
  if ((s.rotation.transpose() * s.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
      1e-4)
    return bad(source, where + ": its transform is not a similarity (non-uniform scale or shear)");
  // Re-orthonormalise (float files are rarely exact to 1e-6).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(s.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s.rotation = svd.matrixU() * svd.matrixV().transpose();
  return s;
}

std::string string_of(const tinygltf::Value& obj, const char* key) {
  if (!obj.IsObject() || !obj.Has(key)) return "";
  const tinygltf::Value& v = obj.Get(key);
  return v.IsString() ? v.Get<std::string>() : std::string("?");
}

Result<GaussianCloud> read_primitive(const tinygltf::Model& m, const tinygltf::Primitive& p,
                                     const std::string& where, const std::string& source,
                                     std::vector<std::string>* warnings) {
  if (p.mode != TINYGLTF_MODE_POINTS)
    return bad(source, where + ": mode " + std::to_string(p.mode) +
                           ", a splat primitive must be POINTS (0)");
  const tinygltf::Value& ext = p.extensions.at(kExtension);
  if (const std::string kernel = string_of(ext, "kernel"); !kernel.empty() && kernel != "ellipse")
    return bad(source, where + ": kernel \"" + kernel.substr(0, 40) +
                           "\" is not supported (only \"ellipse\")");
  if (string_of(ext, "colorSpace") == "lin_rec709_display" && warnings)
    warnings->push_back(where +
                        ": colours are in the linear colour space lin_rec709_display; they are "
                        "used as display colours");
  const auto find = [&](const std::string& name) -> int {
    const auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  };
  const auto need = [&](const std::string& name, int components) -> Result<std::vector<float>> {
    const int index = find(name);
    if (index < 0) return bad(source, where + ": no " + name + " attribute");
    return gltf_accessor_floats(m, index, components, kMaxElements, where + " " + name, source);
  };
  Result<std::vector<float>> pos = need("POSITION", 3);
  if (!pos) return pos.status();
  const std::size_t n = pos->size() / 3;
  const auto check_count = [&](const std::vector<float>& v, int components,
                               const std::string& name) -> Status {
    if (v.size() != n * static_cast<std::size_t>(components))
      return bad(source, where + ": " + name + " has " +
                             std::to_string(v.size() / static_cast<std::size_t>(components)) +
                             " elements, POSITION " + std::to_string(n));
    return Status::ok();
  };
  Result<std::vector<float>> rot = need(attribute("ROTATION"), 4);
  if (!rot) return rot.status();
  Result<std::vector<float>> scale = need(attribute("SCALE"), 3);
  if (!scale) return scale.status();
  Result<std::vector<float>> opacity = need(attribute("OPACITY"), 1);
  if (!opacity) return opacity.status();
  Result<std::vector<float>> dc = need(sh_attribute(0, 0), 3);
  if (!dc) return dc.status();
  for (const auto& [v, c, name] : {std::tuple{&*rot, 4, attribute("ROTATION")},
                                   {&*scale, 3, attribute("SCALE")},
                                   {&*opacity, 1, attribute("OPACITY")},
                                   {&*dc, 3, sh_attribute(0, 0)}})
    if (Status s = check_count(*v, c, name); !s) return s;
  // The SH degree: complete degrees without gaps.
  int degree = 0;
  for (int l = 1; l <= kMaxShDegree; ++l) {
    int present = 0;
    for (int coef = 0; coef <= 2 * l; ++coef) present += find(sh_attribute(l, coef)) >= 0;
    if (present == 0) break;
    if (present != 2 * l + 1)
      return bad(source, where + ": SH degree " + std::to_string(l) + " is incomplete (" +
                             std::to_string(present) + " of " + std::to_string(2 * l + 1) +
                             " coefficients)");
    degree = l;
  }
  if (degree < kMaxShDegree && find(sh_attribute(degree + 2, 0)) >= 0)
    return bad(source, where + ": SH degree " + std::to_string(degree + 2) + " without degree " +
                           std::to_string(degree + 1));
  GaussianCloud c;
  c.sh_degree = degree;
  c.resize(n);
  std::copy(pos->begin(), pos->end(), c.pos.begin());
  std::copy(dc->begin(), dc->end(), c.sh_dc.begin());
  for (std::size_t i = 0; i < n; ++i) {
    const float* q = &(*rot)[4 * i];
    if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0)
      return bad(source, where + ": splat " + std::to_string(i) + " has a zero rotation");
    c.quat_wxyz[4 * i + 0] = q[3];
    c.quat_wxyz[4 * i + 1] = q[0];
    c.quat_wxyz[4 * i + 2] = q[1];
    c.quat_wxyz[4 * i + 3] = q[2];
    for (std::size_t a = 0; a < 3; ++a) {
      const float s = (*scale)[3 * i + a];
      if (s < 0)
        return bad(source, where + ": splat " + std::to_string(i) + " has a negative scale");
      c.log_scale[3 * i + a] = static_cast<float>(
          std::log(static_cast<double>(std::max(s, std::numeric_limits<float>::denorm_min()))));
    }
    const float o = (*opacity)[i];
    if (!(o >= 0 && o <= 1))
      return bad(source, where + ": splat " + std::to_string(i) + " has opacity " +
                             std::to_string(o) + " (0..1 expected)");
    c.opacity_logit[i] = logit_rounded(o);
  }
  const auto k = static_cast<std::size_t>(c.rest_count());
  for (int l = 1; l <= degree; ++l)
    for (int coef = 0; coef <= 2 * l; ++coef) {
      Result<std::vector<float>> v = need(sh_attribute(l, coef), 3);
      if (!v) return v.status();
      if (Status s = check_count(*v, 3, sh_attribute(l, coef)); !s) return s;
      const auto r = static_cast<std::size_t>(rest_index(l, coef));
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t ch = 0; ch < 3; ++ch) c.sh_rest[(i * k + r) * 3 + ch] = (*v)[3 * i + ch];
    }
  return c;
}

// Appends b to a, both cut to the lower SH degree.
void append(GaussianCloud& a, const GaussianCloud& b) {
  if (a.empty() && a.sh_degree == 0 && a.pos.empty()) {
    a = b;
    return;
  }
  const int degree = std::min(a.sh_degree, b.sh_degree);
  const auto cut = [degree](const GaussianCloud& c) {
    if (c.sh_degree == degree) return c;
    GaussianCloud d = c;
    d.sh_degree = degree;
    const auto from = static_cast<std::size_t>(c.rest_count()),
               to = static_cast<std::size_t>(d.rest_count());
    d.sh_rest.resize(c.size() * to * 3);
    for (std::size_t i = 0; i < c.size(); ++i)
      std::copy_n(&c.sh_rest[i * from * 3], to * 3, &d.sh_rest[i * to * 3]);
    return d;
  };
  GaussianCloud x = cut(a);
  const GaussianCloud y = cut(b);
  const auto cat = [](FloatArray& p, const FloatArray& q) {
    p.insert(p.end(), q.begin(), q.end());
  };
  cat(x.pos, y.pos);
  cat(x.log_scale, y.log_scale);
  cat(x.quat_wxyz, y.quat_wxyz);
  cat(x.opacity_logit, y.opacity_logit);
  cat(x.sh_dc, y.sh_dc);
  cat(x.sh_rest, y.sh_rest);
  a = std::move(x);
}

}  // namespace

Result<GaussianCloud> read_gltf_splats(std::span<const std::byte> bytes, const std::string& source,
                                       const std::string& base_dir,
                                       std::vector<std::string>* warnings,
                                       std::vector<std::pair<std::string, std::string>>* fields) {
  Result<tinygltf::Model> model = load_gltf(bytes, source, base_dir);
  if (!model) return model.status();
  const tinygltf::Model& m = *model;
  GaussianCloud out;
  bool any = false;
  std::size_t primitives = 0;
  std::string kernel, colour_space;
  for (const Placed& placed : placed_meshes(m)) {
    if (placed.mesh < 0 || static_cast<std::size_t>(placed.mesh) >= m.meshes.size())
      return bad(source, "node " + std::to_string(placed.node) + " names mesh " +
                             std::to_string(placed.mesh) + ", which does not exist");
    const tinygltf::Mesh& mesh = m.meshes[static_cast<std::size_t>(placed.mesh)];
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& p = mesh.primitives[pi];
      if (p.extensions.find(kExtension) == p.extensions.end()) continue;
      const std::string where =
          "mesh " + std::to_string(placed.mesh) + " primitive " + std::to_string(pi);
      Result<GaussianCloud> part = read_primitive(m, p, where, source, warnings);
      if (!part) return part.status();
      if (placed.world != Eigen::Matrix4d::Identity()) {
        Result<Similarity> xf = as_similarity(
            placed.world, placed.node >= 0 ? "node " + std::to_string(placed.node) : where, source);
        if (!xf) return xf.status();
        if (Status s = apply_similarity(*part, *xf); !s) return std::move(s).with_file(source);
      }
      append(out, *part);
      any = true;
      if (primitives++ == 0) {
        const tinygltf::Value& ext = p.extensions.at(kExtension);
        const auto text = [&ext](const char* key) {
          return ext.IsObject() && ext.Has(key) && ext.Get(key).IsString()
                     ? ext.Get(key).Get<std::string>()
                     : std::string("-");
        };
        kernel = text("kernel");
        colour_space = text("colorSpace");
      }
    }
  }
  if (!any)
    return bad(source, std::string("no splats: no mesh primitive with the ") + kExtension +
                           " extension (a plain glTF mesh is not a splat file)");
  if (Status s = out.validate(); !s) return std::move(s).with_file(source);
  if (fields) {
    std::string used;
    for (const std::string& e : m.extensionsUsed) used += (used.empty() ? "" : ",") + e;
    *fields = {{"generator", m.asset.generator.empty() ? "-" : m.asset.generator},
               {"splat_primitives", std::to_string(primitives)},
               {"kernel", kernel},
               {"color_space", colour_space},
               {"extensions_used", used}};
  }
  return out;
}

Status write_gltf_splats(const GaussianCloud& cloud, std::FILE* out, bool binary) {
  GltfWriter w(kFormat);
  Result<int> mesh = gltf_add_splats(w, cloud, "splats");
  if (!mesh) return mesh.status();
  w.doc()["nodes"] = nlohmann::json::array({{{"name", "splats"}, {"mesh", *mesh}}});
  w.doc()["scenes"] = nlohmann::json::array({{{"nodes", {0}}}});
  w.doc()["scene"] = 0;
  return w.write(out, binary);
}

}  // namespace splatrig::io
