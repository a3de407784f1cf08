#include "splatrig/core/synthetic_human.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "splatrig/core/landmark_ids.h"
#include "split_mix_rng.h"

namespace splatrig {

namespace {

using Eigen::Matrix3f;
using Eigen::Vector3f;

struct Rng : detail::SplitMix64 {
  Vector3f unit_vector() {  // uniform on the sphere
    const float z = uniform(-1, 1);
    const float phi = uniform(0, 2 * std::numbers::pi_v<float>);
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
};

enum class Material : std::uint8_t {
  kSkin,
  kShirt,
  kBelt,
  kTrousers,
  kShoe,
  kHair,
  kEyeWhite,
  kIris,
  kLips,
  kNose,
};

Vector3f material_rgb(Material m) {
  switch (m) {
    case Material::kSkin:
      return {0.86f, 0.65f, 0.52f};
    case Material::kNose:
      return {0.80f, 0.56f, 0.45f};
    case Material::kShirt:
      return {0.18f, 0.38f, 0.72f};
    case Material::kBelt:
      return {0.30f, 0.18f, 0.10f};
    case Material::kTrousers:
      return {0.24f, 0.25f, 0.32f};
    case Material::kShoe:
      return {0.35f, 0.20f, 0.12f};
    case Material::kHair:
      return {0.23f, 0.14f, 0.08f};
    case Material::kEyeWhite:
      return {0.95f, 0.95f, 0.93f};
    case Material::kIris:
      return {0.10f, 0.07f, 0.05f};
    case Material::kLips:
      return {0.72f, 0.30f, 0.30f};
  }
  return {0.5f, 0.5f, 0.5f};
}

// How a solid picks the material of a surface point.
enum class Coloring : std::uint8_t {
  kFixed,     // the solid's material
  kHead,      // hair above the hairline and at the back, skin on the face
  kByHeight,  // shirt above the waist, a belt, trousers below
  kSleeve,    // shirt near the shoulder end, skin beyond
};

struct Solid {
  enum class Kind : std::uint8_t { kCapsule, kEllipsoid } kind;
  // Capsule: segment a→b with radius ra at a, rb at b (a tapered cone with spherical ends).
  Vector3f a = Vector3f::Zero(), b = Vector3f::Zero();
  float ra = 0, rb = 0;
  // Ellipsoid: centre, unit axes as columns, radii along them.
  Vector3f center = Vector3f::Zero();
  Matrix3f axes = Matrix3f::Identity();
  Vector3f radii = Vector3f::Zero();

  BodyPart part = BodyPart::kTorso;
  Material material = Material::kSkin;
  Coloring coloring = Coloring::kFixed;
  float density = 1;  // relative Gaussian density (small features get more)

  float smallest_radius() const {
    return kind == Kind::kCapsule ? std::min(ra, rb) : radii.minCoeff();
  }
  float area() const {
    if (kind == Kind::kCapsule) {
      const float len = (b - a).norm();
      const float slant = std::sqrt(len * len + (ra - rb) * (ra - rb));
      return std::numbers::pi_v<float> * ((ra + rb) * slant + 2 * ra * ra + 2 * rb * rb);
    }
    // Knud Thomsen's approximation of the ellipsoid's area (within ~1 %).
    const float p = 1.6075f;
    const float x = std::pow(radii.x(), p), y = std::pow(radii.y(), p), z = std::pow(radii.z(), p);
    return 4 * std::numbers::pi_v<float> * std::pow((x * y + x * z + y * z) / 3, 1 / p);
  }
  // Approximate signed distance (negative inside); only its sign near the surface matters.
  float distance(const Vector3f& p) const {
    if (kind == Kind::kCapsule) {
      const Vector3f ab = b - a;
      const float t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
      return (p - (a + t * ab)).norm() - (ra + t * (rb - ra));
    }
    const Vector3f q = axes.transpose() * (p - center);
    return (q.cwiseQuotient(radii).norm() - 1) * radii.minCoeff();
  }
  // A point on the surface, uniform by area (up to the capsule seams), with its outward normal
  // and, for capsules, the position along the axis (0 at a, 1 at b).
  void sample(Rng& rng, Vector3f* pos, Vector3f* normal, float* along) const {
    if (kind == Kind::kEllipsoid) {
      // The sphere mapped onto the ellipsoid, thinned by the area stretch.
      const Vector3f& r = radii;
      const float g_max = std::max({r.y() * r.z(), r.x() * r.z(), r.x() * r.y()});
      Vector3f v;
      do {
        v = rng.unit_vector();
      } while (
          rng.uniform(0, g_max) >
          Vector3f(r.y() * r.z() * v.x(), r.x() * r.z() * v.y(), r.x() * r.y() * v.z()).norm());
      *pos = center + axes * r.cwiseProduct(v);
      *normal = (axes * v.cwiseQuotient(r)).normalized();
      *along = 0.5f;
      return;
    }
    const Vector3f ab = b - a;
    const float len = ab.norm();
    const Vector3f axis = ab / len;
    const float slant = std::sqrt(len * len + (ra - rb) * (ra - rb));
    const float side = std::numbers::pi_v<float> * (ra + rb) * slant;
    const float cap_a = 2 * std::numbers::pi_v<float> * ra * ra;
    const float cap_b = 2 * std::numbers::pi_v<float> * rb * rb;
    const float pick = rng.uniform(0, side + cap_a + cap_b);
    if (pick >= side) {
      const bool at_a = pick < side + cap_a;
      Vector3f v = rng.unit_vector();
      const float outward = at_a ? -1.0f : 1.0f;
      if (v.dot(axis) * outward < 0) v -= 2 * v.dot(axis) * axis;
      *pos = (at_a ? a : b) + (at_a ? ra : rb) * v;
      *normal = v;
      *along = at_a ? 0.0f : 1.0f;
      return;
    }
    const float r_max = std::max(ra, rb);
    float t, r;
    do {
      t = rng.uniform(0, 1);
      r = ra + t * (rb - ra);
    } while (rng.uniform(0, r_max) > r);
    const Vector3f helper = std::abs(axis.y()) < 0.9f ? Vector3f::UnitY() : Vector3f::UnitX();
    const Vector3f e1 = helper.cross(axis).normalized();
    const Vector3f e2 = axis.cross(e1);
    const float phi = rng.uniform(0, 2 * std::numbers::pi_v<float>);
    const Vector3f u = std::cos(phi) * e1 + std::sin(phi) * e2;
    *pos = a + t * ab + r * u;
    *normal = (u + axis * ((ra - rb) / len)).normalized();
    *along = t;
  }
};

Solid capsule(Vector3f a, Vector3f b, float ra, float rb, BodyPart part, Material m,
              float density = 1, Coloring coloring = Coloring::kFixed) {
  Solid s{Solid::Kind::kCapsule};
  s.a = a;
  s.b = b;
  s.ra = ra;
  s.rb = rb;
  s.part = part;
  s.material = m;
  s.density = density;
  s.coloring = coloring;
  return s;
}

Solid ellipsoid(Vector3f center, Vector3f radii, BodyPart part, Material m, float density = 1,
                Coloring coloring = Coloring::kFixed, Matrix3f axes = Matrix3f::Identity()) {
  Solid s{Solid::Kind::kEllipsoid};
  s.center = center;
  s.radii = radii;
  s.axes = axes;
  s.part = part;
  s.material = m;
  s.density = density;
  s.coloring = coloring;
  return s;
}

// Key points of the body in one pose; the solids and the landmarks are both built from them.
struct Layout {
  Vector3f head_center{0, 1.59f, 0};
  Vector3f head_radii{0.078f, 0.11f, 0.095f};
  Vector3f shoulder[2], elbow[2], wrist[2], hip[2], knee[2], ankle[2];
  Vector3f arm_dir[2];           // shoulder → wrist, unit
  Vector3f hand_width{0, 0, 1};  // across the palm, thumb side
};

constexpr float kUpperArm = 0.29f, kForearm = 0.25f;

Layout make_layout(SyntheticPose pose) {
  Layout l;
  const float droop = pose == SyntheticPose::kA ? std::numbers::pi_v<float> / 4 : 0.0f;
  for (int s = 0; s < 2; ++s) {  // 0 = left (+x), 1 = right (−x)
    const float side = s == 0 ? 1.0f : -1.0f;
    l.shoulder[s] = {side * 0.185f, 1.415f, -0.01f};
    l.arm_dir[s] = Vector3f(side * std::cos(droop), -std::sin(droop), 0);
    l.elbow[s] = l.shoulder[s] + kUpperArm * l.arm_dir[s];
    l.wrist[s] = l.elbow[s] + kForearm * l.arm_dir[s];
    l.hip[s] = {side * 0.09f, 0.92f, 0};
    l.knee[s] = {side * 0.095f, 0.49f, 0.01f};
    l.ankle[s] = {side * 0.095f, 0.085f, -0.01f};
  }
  return l;
}

// A point on the head ellipsoid's front at normalised (x, y) offsets from its centre, lifted
// `out` metres along the surface normal's z.
Vector3f on_face(const Layout& l, float x, float y, float out) {
  const Vector3f& c = l.head_center;
  const Vector3f& r = l.head_radii;
  const float u = x / r.x(), v = (y - c.y()) / r.y();
  const float z = r.z() * std::sqrt(std::max(0.0f, 1 - u * u - v * v));
  return {x, y, c.z() + z + out};
}

constexpr float kEyeX = 0.032f, kEyeY = 1.61f, kMouthX = 0.022f, kMouthY = 1.535f;

std::vector<Solid> make_solids(const Layout& l) {
  std::vector<Solid> s;
  using B = BodyPart;
  using M = Material;
  // Head and face.
  s.push_back(ellipsoid(l.head_center, l.head_radii, B::kHead, M::kSkin, 1.5f, Coloring::kHead));
  for (float side : {1.0f, -1.0f}) {
    const Vector3f eye = on_face(l, side * kEyeX, kEyeY, -0.004f);
    s.push_back(ellipsoid(eye, {0.013f, 0.0085f, 0.008f}, B::kHead, M::kEyeWhite, 5));
    s.push_back(ellipsoid(eye + Vector3f(0, 0, 0.0065f), {0.0055f, 0.0055f, 0.0035f}, B::kHead,
                          M::kIris, 6));
    const Vector3f brow_in = on_face(l, side * 0.017f, 1.633f, 0);
    const Vector3f brow_out = on_face(l, side * 0.05f, 1.629f, 0);
    s.push_back(capsule(brow_in, brow_out, 0.004f, 0.0035f, B::kHead, M::kHair, 5));
    const Vector3f ear{side * 0.076f, 1.59f, -0.005f};
    s.push_back(ellipsoid(ear, {0.013f, 0.03f, 0.02f}, B::kHead, M::kSkin, 2));
  }
  const Vector3f nose = on_face(l, 0, 1.585f, 0.002f);
  s.push_back(ellipsoid(nose, {0.013f, 0.026f, 0.018f}, B::kHead, M::kNose, 3));
  s.push_back(capsule(on_face(l, kMouthX, kMouthY, -0.002f), on_face(l, -kMouthX, kMouthY, -0.002f),
                      0.0065f, 0.0065f, B::kHead, M::kLips, 4));
  // Neck and trunk.
  s.push_back(capsule({0, 1.37f, -0.012f}, {0, 1.5f, -0.008f}, 0.05f, 0.046f, B::kNeck, M::kSkin));
  s.push_back(capsule({-0.165f, 1.395f, -0.012f}, {0.165f, 1.395f, -0.012f}, 0.055f, 0.055f,
                      B::kTorso, M::kShirt));
  s.push_back(ellipsoid({0, 1.24f, -0.005f}, {0.165f, 0.2f, 0.105f}, B::kTorso, M::kShirt, 1,
                        Coloring::kByHeight));
  s.push_back(ellipsoid({0, 1.13f, -0.003f}, {0.156f, 0.12f, 0.1f}, B::kTorso, M::kShirt, 1,
                        Coloring::kByHeight));
  s.push_back(ellipsoid({0, 1.05f, 0}, {0.152f, 0.16f, 0.098f}, B::kTorso, M::kShirt, 1,
                        Coloring::kByHeight));
  s.push_back(ellipsoid({0, 0.935f, 0}, {0.165f, 0.11f, 0.105f}, B::kPelvis, M::kTrousers, 1,
                        Coloring::kByHeight));
  // Arms and hands; index 0 is the left (+x) side.
  const B upper[2] = {B::kLeftUpperArm, B::kRightUpperArm};
  const B fore[2] = {B::kLeftForearm, B::kRightForearm};
  const B hand[2] = {B::kLeftHand, B::kRightHand};
  for (int k = 0; k < 2; ++k) {
    s.push_back(capsule(l.shoulder[k], l.elbow[k], 0.055f, 0.043f, upper[k], M::kShirt, 1,
                        Coloring::kSleeve));
    s.push_back(capsule(l.elbow[k], l.wrist[k], 0.042f, 0.03f, fore[k], M::kSkin));
    const Vector3f d = l.arm_dir[k], w = l.hand_width;
    Matrix3f axes;
    axes.col(0) = d;
    axes.col(1) = w;
    axes.col(2) = d.cross(w);
    s.push_back(ellipsoid(l.wrist[k] + 0.047f * d, {0.05f, 0.043f, 0.015f}, hand[k], M::kSkin, 1.5f,
                          Coloring::kFixed, axes));
    const float offset[4] = {0.028f, 0.01f, -0.008f, -0.026f};  // index .. pinky
    const float length[4] = {0.072f, 0.08f, 0.074f, 0.06f};
    for (int f = 0; f < 4; ++f) {
      const Vector3f base = l.wrist[k] + 0.085f * d + offset[f] * w;
      s.push_back(capsule(base, base + length[f] * d, 0.0085f, 0.0075f, hand[k], M::kSkin, 2));
    }
    s.push_back(capsule(l.wrist[k] + 0.02f * d + 0.028f * w, l.wrist[k] + 0.07f * d + 0.062f * w,
                        0.011f, 0.009f, hand[k], M::kSkin, 2));
  }
  // Legs and feet.
  const B thigh[2] = {B::kLeftThigh, B::kRightThigh};
  const B shin[2] = {B::kLeftShin, B::kRightShin};
  const B foot[2] = {B::kLeftFoot, B::kRightFoot};
  for (int k = 0; k < 2; ++k) {
    const float side = k == 0 ? 1.0f : -1.0f;
    s.push_back(capsule(l.hip[k], l.knee[k], 0.085f, 0.058f, thigh[k], M::kTrousers));
    s.push_back(capsule(l.knee[k], l.ankle[k], 0.056f, 0.038f, shin[k], M::kTrousers));
    // Both ends touch y = 0.
    s.push_back(capsule({side * 0.095f, 0.042f, -0.045f}, {side * 0.105f, 0.032f, 0.148f}, 0.042f,
                        0.032f, foot[k], M::kShoe));
  }
  return s;
}

Material material_at(const Solid& s, const Layout& l, const Vector3f& p, float along) {
  switch (s.coloring) {
    case Coloring::kFixed:
      return s.material;
    case Coloring::kHead: {
      const Vector3f u = (p - l.head_center).cwiseQuotient(l.head_radii);
      const float hairline = 0.5f - 0.85f * std::clamp(-u.z() + 0.1f, 0.0f, 1.0f);
      return u.y() > hairline ? Material::kHair : Material::kSkin;
    }
    case Coloring::kByHeight:
      if (p.y() > 0.975f) return Material::kShirt;
      return p.y() > 0.95f ? Material::kBelt : Material::kTrousers;
    case Coloring::kSleeve:
      return along < 0.5f ? Material::kShirt : Material::kSkin;
  }
  return s.material;
}

// Largest-remainder split of `total` in proportion to `weights` (ties to the lower index).
std::vector<std::size_t> apportion(const std::vector<double>& weights, std::size_t total) {
  double sum = 0;
  for (double w : weights) sum += w;
  std::vector<std::size_t> n(weights.size());
  std::vector<std::pair<double, std::size_t>> rest;
  std::size_t given = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const double exact = static_cast<double>(total) * weights[i] / sum;
    n[i] = static_cast<std::size_t>(std::floor(exact));
    given += n[i];
    rest.emplace_back(exact - std::floor(exact), i);
  }
  std::stable_sort(rest.begin(), rest.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  for (std::size_t k = 0; given < total; ++k, ++given) ++n[rest[k % rest.size()].second];
  return n;
}

constexpr float kShC0 = 0.28209479177387814f;  // SH band-0 constant
constexpr float kShC1 = 0.4886025119029199f;   // SH band-1 constant

}  // namespace

const char* body_part_name(BodyPart part) {
  switch (part) {
    case BodyPart::kHead:
      return "head";
    case BodyPart::kNeck:
      return "neck";
    case BodyPart::kTorso:
      return "torso";
    case BodyPart::kPelvis:
      return "pelvis";
    case BodyPart::kLeftUpperArm:
      return "left_upper_arm";
    case BodyPart::kRightUpperArm:
      return "right_upper_arm";
    case BodyPart::kLeftForearm:
      return "left_forearm";
    case BodyPart::kRightForearm:
      return "right_forearm";
    case BodyPart::kLeftHand:
      return "left_hand";
    case BodyPart::kRightHand:
      return "right_hand";
    case BodyPart::kLeftThigh:
      return "left_thigh";
    case BodyPart::kRightThigh:
      return "right_thigh";
    case BodyPart::kLeftShin:
      return "left_shin";
    case BodyPart::kRightShin:
      return "right_shin";
    case BodyPart::kLeftFoot:
      return "left_foot";
    case BodyPart::kRightFoot:
      return "right_foot";
  }
  return "unknown";
}

Status SyntheticHumanOptions::validate() const {
  if (count == 0 || count > 100'000'000)
    return usage_error("Gaussian count " + std::to_string(count) + " is outside 1..100000000");
  if (sh_degree < 0 || sh_degree > kMaxShDegree)
    return usage_error("SH degree " + std::to_string(sh_degree) + " is outside 0..3");
  return {};
}

std::array<Vector3f, kSyntheticJointCount> synthetic_human_joints(SyntheticPose pose) {
  const Layout l = make_layout(pose);
  std::array<Vector3f, kSyntheticJointCount> j;
  namespace lm = landmark;
  j[lm::kNose] = on_face(l, 0, 1.585f, 0.02f);  // nose tip
  for (int k = 0; k < 2; ++k) {
    const float side = k == 0 ? 1.0f : -1.0f;
    const int eye = lm::kLeftEyeInner + 3 * k;  // inner, centre, outer: 1-3 left, 4-6 right
    j[eye + 0] = on_face(l, side * 0.019f, kEyeY, 0.002f);
    j[eye + 1] = on_face(l, side * kEyeX, kEyeY, 0.006f);
    j[eye + 2] = on_face(l, side * 0.045f, kEyeY, 0.002f);
    j[lm::kLeftEar + k] = {side * 0.085f, 1.59f, -0.005f};                // ears
    j[lm::kMouthLeft + k] = on_face(l, side * kMouthX, kMouthY, 0.003f);  // mouth corners
    const Vector3f d = l.arm_dir[k], w = l.hand_width;
    j[lm::kLeftShoulder + k] = l.shoulder[k];
    j[lm::kLeftElbow + k] = l.elbow[k];
    j[lm::kLeftWrist + k] = l.wrist[k];
    j[lm::kLeftPinky + k] = l.wrist[k] + 0.09f * d - 0.026f * w;  // pinky knuckle
    j[lm::kLeftIndex + k] = l.wrist[k] + 0.09f * d + 0.028f * w;  // index knuckle
    j[lm::kLeftThumb + k] = l.wrist[k] + 0.07f * d + 0.062f * w;  // thumb tip
    j[lm::kLeftHip + k] = l.hip[k];
    j[lm::kLeftKnee + k] = l.knee[k];
    j[lm::kLeftAnkle + k] = l.ankle[k];
    j[lm::kLeftHeel + k] = {side * 0.095f, 0.035f, -0.07f};       // heel
    j[lm::kLeftFootIndex + k] = {side * 0.105f, 0.025f, 0.165f};  // toe tip
  }
  return j;
}

SyntheticHuman make_synthetic_human(const SyntheticHumanOptions& o) {
  assert(o.validate().is_ok());
  const Layout layout = make_layout(o.pose);
  const std::vector<Solid> solids = make_solids(layout);

  std::vector<double> weights;
  for (const Solid& s : solids) weights.push_back(static_cast<double>(s.area() * s.density));
  const std::vector<std::size_t> quota = apportion(weights, o.count);

  SyntheticHuman h;
  h.joints = synthetic_human_joints(o.pose);
  GaussianCloud& c = h.cloud;
  c.sh_degree = o.sh_degree;
  c.resize(o.count, o.with_normals);
  h.part.resize(o.count);
  const std::size_t k_rest = static_cast<std::size_t>(c.rest_count());
  const Vector3f light = Vector3f(0.25f, 0.6f, 0.75f).normalized();
  constexpr float kInsideMargin = 0.0005f;  // metres; samples deeper in another solid are hidden
  constexpr int kMaxTries = 64;

  std::size_t i = 0;
  for (std::size_t si = 0; si < solids.size(); ++si) {
    const Solid& s = solids[si];
    if (quota[si] == 0) continue;
    Rng rng{{(static_cast<std::uint64_t>(o.seed) << 32 | si) * 0x2545F4914F6CDD1Dull + 7}};
    // Disc size from the local spacing, kept well below the solid's own curvature radius.
    const float spacing = std::sqrt(s.area() / static_cast<float>(quota[si]));
    const float sigma = std::clamp(1.1f * spacing, 0.0006f, 0.35f * s.smallest_radius());
    for (std::size_t n = 0; n < quota[si]; ++n, ++i) {
      Vector3f p, nrm;
      float along = 0;
      for (int attempt = 0; attempt < kMaxTries; ++attempt) {
        s.sample(rng, &p, &nrm, &along);
        bool hidden = false;
        for (std::size_t oj = 0; oj < solids.size() && !hidden; ++oj)
          hidden = oj != si && solids[oj].distance(p) < -kInsideMargin;
        if (!hidden) break;
      }
      for (int a = 0; a < 3; ++a) c.pos[i * 3 + a] = p[a];
      // The disc lies in the tangent plane: local z along the normal, thin.
      const Vector3f helper = std::abs(nrm.y()) < 0.9f ? Vector3f::UnitY() : Vector3f::UnitX();
      Matrix3f frame;
      frame.col(0) = helper.cross(nrm).normalized();
      frame.col(1) = nrm.cross(frame.col(0));
      frame.col(2) = nrm;
      Eigen::Quaternionf q(frame);
      q.normalize();
      if (q.w() < 0) q.coeffs() = -q.coeffs();
      c.quat_wxyz[i * 4 + 0] = q.w();
      c.quat_wxyz[i * 4 + 1] = q.x();
      c.quat_wxyz[i * 4 + 2] = q.y();
      c.quat_wxyz[i * 4 + 3] = q.z();
      const float jitter_t = rng.uniform(0.9f, 1.1f);
      c.log_scale[i * 3 + 0] = std::log(sigma * jitter_t);
      c.log_scale[i * 3 + 1] = std::log(sigma * jitter_t);
      c.log_scale[i * 3 + 2] = std::log(sigma * 0.25f);
      c.opacity_logit[i] = rng.uniform(3.0f, 4.5f);  // opacity 0.95..0.99
      // Colour: the material, a little baked light, a little noise.
      const float shade = 0.62f + 0.38f * std::max(0.0f, nrm.dot(light));
      const float grain = rng.uniform(0.95f, 1.05f);
      const Vector3f rgb = material_rgb(material_at(s, layout, p, along)) * (shade * grain);
      for (int a = 0; a < 3; ++a) c.sh_dc[i * 3 + a] = (rgb[a] - 0.5f) / kShC0;
      if (k_rest > 0) {
        // Band 1: ~4 % brighter seen head-on than at grazing angles (the INRIA evaluation
        // adds C1·(−y·f0 + z·f1 − x·f2) for the view direction camera → point); higher bands
        // carry only a faint sheen.
        float* rest = &c.sh_rest[i * k_rest * 3];
        const float k1 = 0.04f / kShC1;
        for (int a = 0; a < 3; ++a) {
          rest[0 * 3 + a] = k1 * nrm.y();
          rest[1 * 3 + a] = -k1 * nrm.z();
          rest[2 * 3 + a] = k1 * nrm.x();
        }
        for (std::size_t m = 9; m < k_rest * 3; ++m) rest[m] = rng.uniform(-0.01f, 0.01f);
      }
      h.part[i] = s.part;
    }
  }
  assert(i == o.count);
  return h;
}

}  // namespace splatrig
