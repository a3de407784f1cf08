// KHR_gaussian_splatting glTF splats (gltf_splats.h), through tinygltf.
#include "splatrig/io/gltf_splats.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include "splatrig/core/sh.h"
#include "splatrig/core/transform.h"
#include "splatrig/io/gltf_document.h"

namespace splatrig::io {

namespace {

constexpr const char* kExtension = "KHR_gaussian_splatting";
constexpr const char* kFormat = "splatrig.gltf_splats/1";
constexpr std::size_t kMaxElements = kGltfMaxBytes / 4;

std::string attribute(const std::string& name) { return std::string(kExtension) + ":" + name; }
std::string sh_attribute(int degree, int coef) {
  return attribute("SH_DEGREE_" + std::to_string(degree) + "_COEF_" + std::to_string(coef));
}
// Index of SH_DEGREE_l_COEF_n in sh_rest's K coefficients (band 1 starts at 0).
int rest_index(int degree, int coef) { return degree * degree - 1 + coef; }

Status bad(const std::string& source, const std::string& message) {
  return format_error(message).with_file(source);
}

// ---- writing ---------------------------------------------------------------------------------

Status not_finite(std::size_t i, const char* what) {
  return usage_error("Gaussian " + std::to_string(i) + ": " + what + " is not finite");
}

}  // namespace

Result<tinygltf::Model> gltf_splat_model(const GaussianCloud& c) {
  if (Status s = c.validate(); !s) return s;
  const std::size_t n = c.size();
  const int k = c.rest_count();
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "splatrig";
  m.asset.extras = tinygltf::Value(tinygltf::Value::Object{{"format", tinygltf::Value(std::string(kFormat))}});
  m.extensionsUsed = {kExtension};
  m.buffers.emplace_back();
  m.buffers[0].data.reserve(n * sizeof(float) * (3 + 4 + 3 + 1 + 3 + 3 * static_cast<std::size_t>(k)) +
                            n * 4 + 64);
  std::vector<float> v(n * 4);
  // Every splat attribute is vertex data.
  const auto vertex_data = [&m](int accessor) {
    m.bufferViews[static_cast<std::size_t>(m.accessors[static_cast<std::size_t>(accessor)].bufferView)]
        .target = TINYGLTF_TARGET_ARRAY_BUFFER;
    return accessor;
  };
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_POINTS;
  // POSITION, with its bounds (glTF requires them).
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      const float p = c.pos[3 * i + static_cast<std::size_t>(a)];
      if (!std::isfinite(p)) return not_finite(i, "position");
      lo[static_cast<std::size_t>(a)] = i == 0 ? p : std::min<double>(lo[static_cast<std::size_t>(a)], p);
      hi[static_cast<std::size_t>(a)] = i == 0 ? p : std::max<double>(hi[static_cast<std::size_t>(a)], p);
    }
  prim.attributes["POSITION"] = vertex_data(gltf_add_accessor(m, c.pos.data(), n * 3 * sizeof(float),
                                             TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n,
                                             false));
  if (n > 0) {
    m.accessors.back().minValues = {lo[0], lo[1], lo[2]};
    m.accessors.back().maxValues = {hi[0], hi[1], hi[2]};
  }
  // Rotation: unit, x y z w.
  for (std::size_t i = 0; i < n; ++i) {
    const float* q = &c.quat_wxyz[4 * i];
    const double len = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] +
                                 double(q[2]) * q[2] + double(q[3]) * q[3]);
    if (!std::isfinite(len)) return not_finite(i, "rotation");
    if (!(len > 0)) return usage_error("Gaussian " + std::to_string(i) + ": zero-length rotation");
    v[4 * i + 0] = static_cast<float>(q[1] / len);
    v[4 * i + 1] = static_cast<float>(q[2] / len);
    v[4 * i + 2] = static_cast<float>(q[3] / len);
    v[4 * i + 3] = static_cast<float>(q[0] / len);
  }
  prim.attributes[attribute("ROTATION")] = vertex_data(gltf_add_accessor(
      m, v.data(), n * 4 * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, n, false));
  // Scale: linear, kept inside the finite positive float range.
  for (std::size_t i = 0; i < 3 * n; ++i) {
    const float s = c.log_scale[i];
    if (std::isnan(s)) return not_finite(i / 3, "scale");
    v[i] = std::clamp(std::exp(s), std::numeric_limits<float>::denorm_min(),
                      std::numeric_limits<float>::max());
  }
  prim.attributes[attribute("SCALE")] = vertex_data(gltf_add_accessor(
      m, v.data(), n * 3 * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n, false));
  // Opacity: after the sigmoid.
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(c.opacity_logit[i])) return not_finite(i, "opacity");
    v[i] = sigmoid(c.opacity_logit[i]);
  }
  prim.attributes[attribute("OPACITY")] = vertex_data(gltf_add_accessor(
      m, v.data(), n * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, n, false));
  // SH: degree 0, then each coefficient of the higher degrees, RGB.
  for (std::size_t i = 0; i < 3 * n; ++i)
    if (!std::isfinite(c.sh_dc[i])) return not_finite(i / 3, "colour (f_dc)");
  prim.attributes[sh_attribute(0, 0)] = vertex_data(gltf_add_accessor(
      m, c.sh_dc.data(), n * 3 * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n, false));
  for (int l = 1; l <= c.sh_degree; ++l)
    for (int coef = 0; coef <= 2 * l; ++coef) {
      const auto r = static_cast<std::size_t>(rest_index(l, coef));
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t ch = 0; ch < 3; ++ch) {
          const float f = c.sh_rest[(i * static_cast<std::size_t>(k) + r) * 3 + ch];
          if (!std::isfinite(f)) return not_finite(i, "SH coefficient");
          v[3 * i + ch] = f;
        }
      prim.attributes[sh_attribute(l, coef)] = vertex_data(gltf_add_accessor(m, v.data(), n * 3 * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT,
                       TINYGLTF_TYPE_VEC3, n, false));
    }
  // COLOR_0: the diffuse colour and opacity as bytes, for loaders without the extension.
  std::vector<std::uint8_t> rgba(4 * n);
  const auto byte = [](double x) {
    return static_cast<std::uint8_t>(std::clamp(std::nearbyint(x * 255.0), 0.0, 255.0));
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t ch = 0; ch < 3; ++ch) rgba[4 * i + ch] = byte(0.5 + kShC0 * c.sh_dc[3 * i + ch]);
    rgba[4 * i + 3] = byte(sigmoid(c.opacity_logit[i]));
  }
  prim.attributes["COLOR_0"] = vertex_data(gltf_add_accessor(m, rgba.data(), rgba.size(),
                                            TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                            TINYGLTF_TYPE_VEC4, n, true));
  tinygltf::Value::Object ext;
  ext["kernel"] = tinygltf::Value(std::string("ellipse"));
  ext["colorSpace"] = tinygltf::Value(std::string("srgb_rec709_display"));
  ext["projection"] = tinygltf::Value(std::string("perspective"));
  ext["sortingMethod"] = tinygltf::Value(std::string("cameraDistance"));
  prim.extensions[kExtension] = tinygltf::Value(ext);
  tinygltf::Mesh mesh;
  mesh.name = "splats";
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.name = "splats";
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  return m;
}

namespace {

// ---- reading ---------------------------------------------------------------------------------

// A node's local matrix (column vectors).
Eigen::Matrix4d local_matrix(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) m(row, col) = n.matrix[static_cast<std::size_t>(col * 4 + row)];
    return m;
  }
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), s = Eigen::Vector3d::Ones();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (n.translation.size() == 3) t = {n.translation[0], n.translation[1], n.translation[2]};
  if (n.scale.size() == 3) s = {n.scale[0], n.scale[1], n.scale[2]};
  if (n.rotation.size() == 4) q = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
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

// Meshes in scene order with their nodes' world transforms (each node visited once).
std::vector<Placed> placed_meshes(const tinygltf::Model& m) {
  std::vector<Placed> out;
  std::vector<char> seen(m.nodes.size(), 0);
  std::vector<std::pair<int, Eigen::Matrix4d>> stack;
  const auto visit_from = [&](int root) {
    stack.push_back({root, Eigen::Matrix4d::Identity()});
    while (!stack.empty()) {
      auto [i, parent] = stack.back();
      stack.pop_back();
      if (i < 0 || static_cast<std::size_t>(i) >= m.nodes.size() || seen[static_cast<std::size_t>(i)]) continue;
      seen[static_cast<std::size_t>(i)] = 1;
      const tinygltf::Node& n = m.nodes[static_cast<std::size_t>(i)];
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
  if ((s.rotation.transpose() * s.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4)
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
    return bad(source, where + ": mode " + std::to_string(p.mode) + ", a splat primitive must be POINTS (0)");
  const tinygltf::Value& ext = p.extensions.at(kExtension);
  if (const std::string kernel = string_of(ext, "kernel"); !kernel.empty() && kernel != "ellipse")
    return bad(source, where + ": kernel \"" + kernel.substr(0, 40) + "\" is not supported (only \"ellipse\")");
  if (string_of(ext, "colorSpace") == "lin_rec709_display" && warnings)
    warnings->push_back(where + ": colours are in the linear colour space lin_rec709_display; they are used as display colours");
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
  const auto check_count = [&](const std::vector<float>& v, int components, const std::string& name) -> Status {
    if (v.size() != n * static_cast<std::size_t>(components))
      return bad(source, where + ": " + name + " has " + std::to_string(v.size() / static_cast<std::size_t>(components)) +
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
  for (const auto& [v, c, name] : {std::tuple{&*rot, 4, attribute("ROTATION")}, {&*scale, 3, attribute("SCALE")},
                                   {&*opacity, 1, attribute("OPACITY")}, {&*dc, 3, sh_attribute(0, 0)}})
    if (Status s = check_count(*v, c, name); !s) return s;
  // The SH degree: complete degrees without gaps.
  int degree = 0;
  for (int l = 1; l <= kMaxShDegree; ++l) {
    int present = 0;
    for (int coef = 0; coef <= 2 * l; ++coef) present += find(sh_attribute(l, coef)) >= 0;
    if (present == 0) break;
    if (present != 2 * l + 1)
      return bad(source, where + ": SH degree " + std::to_string(l) + " is incomplete (" +
                             std::to_string(present) + " of " + std::to_string(2 * l + 1) + " coefficients)");
    degree = l;
  }
  if (degree < kMaxShDegree && find(sh_attribute(degree + 2, 0)) >= 0)
    return bad(source, where + ": SH degree " + std::to_string(degree + 2) + " without degree " + std::to_string(degree + 1));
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
      if (s < 0) return bad(source, where + ": splat " + std::to_string(i) + " has a negative scale");
      c.log_scale[3 * i + a] = std::log(std::max(s, std::numeric_limits<float>::denorm_min()));
    }
    const float o = (*opacity)[i];
    if (!(o >= 0 && o <= 1))
      return bad(source, where + ": splat " + std::to_string(i) + " has opacity " + std::to_string(o) + " (0..1 expected)");
    c.opacity_logit[i] = logit(o);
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
    const auto from = static_cast<std::size_t>(c.rest_count()), to = static_cast<std::size_t>(d.rest_count());
    d.sh_rest.resize(c.size() * to * 3);
    for (std::size_t i = 0; i < c.size(); ++i)
      std::copy_n(&c.sh_rest[i * from * 3], to * 3, &d.sh_rest[i * to * 3]);
    return d;
  };
  GaussianCloud x = cut(a);
  const GaussianCloud y = cut(b);
  const auto cat = [](FloatArray& p, const FloatArray& q) { p.insert(p.end(), q.begin(), q.end()); };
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
                                       std::vector<std::string>* warnings) {
  Result<tinygltf::Model> model = load_gltf(bytes, source, base_dir);
  if (!model) return model.status();
  const tinygltf::Model& m = *model;
  GaussianCloud out;
  bool any = false;
  for (const Placed& placed : placed_meshes(m)) {
    if (placed.mesh < 0 || static_cast<std::size_t>(placed.mesh) >= m.meshes.size())
      return bad(source, "node " + std::to_string(placed.node) + " names mesh " + std::to_string(placed.mesh) + ", which does not exist");
    const tinygltf::Mesh& mesh = m.meshes[static_cast<std::size_t>(placed.mesh)];
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& p = mesh.primitives[pi];
      if (p.extensions.find(kExtension) == p.extensions.end()) continue;
      const std::string where = "mesh " + std::to_string(placed.mesh) + " primitive " + std::to_string(pi);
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
    }
  }
  if (!any)
    return bad(source, std::string("no splats: no mesh primitive with the ") + kExtension +
                           " extension (a plain glTF mesh is not a splat file)");
  if (Status s = out.validate(); !s) return std::move(s).with_file(source);
  return out;
}

Status write_gltf_splats(const GaussianCloud& cloud, std::FILE* out, bool binary) {
  Result<tinygltf::Model> model = gltf_splat_model(cloud);
  if (!model) return model.status();
  return write_gltf(*model, out, binary);
}

}  // namespace splatrig::io
