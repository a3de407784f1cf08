// Skinning against the ground-truth posed avatars: pose mapping, errors, gaps, weights, JSON.
#include "splatrig/eval/skinning_eval.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "splatrig/core/landmark_ids.h"
#include "splatrig/render/camera.h"
#include "splatrig/render/renderer.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/body_regions.h"
#include "splatrig/rig/contact_binding.h"
#include "splatrig/rig/rig_dir.h"
#include "splatrig/rig/skinning.h"

namespace splatrig::eval {

namespace {

constexpr float kPictureGrey = 0.6f;

Eigen::Quaterniond rotation_of(const Eigen::Matrix4d& s) {
  return Eigen::Quaterniond(Eigen::Matrix3d(s.topLeftCorner<3, 3>())).normalized();
}

// Front and side cameras as the GT renders place them: 4 m away, looking at half height, the
// person's height (or arm span, if larger) filling 85 % of the image.
std::array<render::Camera, 2> gap_cameras(const GaussianCloud& rest, int size) {
  const Aabb b = robust_bounds(rest, 0.001f);
  const double height = b.max[1] - b.min[1];
  const double span = std::max(b.max[0] - b.min[0], b.max[2] - b.min[2]);
  const double extent = std::max({height, span, 1e-3});
  const double distance = 4.0;
  const double focal = 0.85 * size * distance / extent;
  const Eigen::Vector3d target(0.5 * (b.max[0] + b.min[0]), b.min[1] + 0.5 * height,
                               0.5 * (b.max[2] + b.min[2]));
  return {render::look_at(target + Eigen::Vector3d(0, 0, distance), target,
                          Eigen::Vector3d::UnitY(), size, size, focal),
          render::look_at(target + Eigen::Vector3d(distance, 0, 0), target,
                          Eigen::Vector3d::UnitY(), size, size, focal)};
}

// The weights of Gaussian i summed per rig joint (sparse, at most 4 entries).
struct JointWeights {
  std::array<int, 4> joint{};
  std::array<double, 4> w{};
  int n = 0;
  void add(int j, double v) {
    for (int k = 0; k < n; ++k)
      if (joint[static_cast<std::size_t>(k)] == j) {
        w[static_cast<std::size_t>(k)] += v;
        return;
      }
    joint[static_cast<std::size_t>(n)] = j;
    w[static_cast<std::size_t>(n++)] = v;
  }
  bool has(int j) const {
    for (int k = 0; k < n; ++k)
      if (joint[static_cast<std::size_t>(k)] == j) return true;
    return false;
  }
  double get(int j) const {
    for (int k = 0; k < n; ++k)
      if (joint[static_cast<std::size_t>(k)] == j) return w[static_cast<std::size_t>(k)];
    return 0;
  }
};

double half_l1(const JointWeights& a, const JointWeights& b) {
  double d = 0;
  for (int k = 0; k < a.n; ++k)
    d += std::abs(a.w[static_cast<std::size_t>(k)] - b.get(a.joint[static_cast<std::size_t>(k)]));
  for (int k = 0; k < b.n; ++k)
    if (!a.has(b.joint[static_cast<std::size_t>(k)])) d += b.w[static_cast<std::size_t>(k)];
  return 0.5 * d;
}

// Errors of one posed cloud against the GT posed cloud.
void position_errors(const GaussianCloud& ours, const GaussianCloud& gt,
                     const std::vector<std::uint8_t>& near,
                     const std::vector<std::uint8_t>& contact, std::size_t prop_first,
                     ModeFigures& f) {
  const std::size_t n = gt.size();
  double sum = 0, near_sum = 0, max = 0, contact_sum = 0, prop_sum = 0;
  std::size_t near_n = 0, contact_n = 0, prop_n = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = static_cast<double>(ours.pos[3 * i]) - gt.pos[3 * i];
    const double dy = static_cast<double>(ours.pos[3 * i + 1]) - gt.pos[3 * i + 1];
    const double dz = static_cast<double>(ours.pos[3 * i + 2]) - gt.pos[3 * i + 2];
    const double e = std::sqrt(dx * dx + dy * dy + dz * dz);
    sum += e;
    max = std::max(max, e);
    if (near[i]) {
      near_sum += e;
      ++near_n;
    }
    if (contact[i]) {
      contact_sum += e;
      ++contact_n;
    }
    if (i >= prop_first) {
      prop_sum += e;
      ++prop_n;
    }
  }
  f.prop_mean_m = prop_n ? prop_sum / static_cast<double>(prop_n) : 0;
  f.contact_mean_m = contact_n ? contact_sum / static_cast<double>(contact_n) : 0;
  f.mean_m = n ? sum / static_cast<double>(n) : 0;
  f.near_mean_m = near_n ? near_sum / static_cast<double>(near_n) : 0;
  f.max_m = max;
}

void paint_pixel(io::Image& img, int x0, int y, int x, std::array<std::uint8_t, 3> c) {
  std::uint8_t* p =
      &img.pixels[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) +
                       static_cast<std::size_t>(x0 + x))];
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

// The GT region of every Gaussian: its dominant rig joint's (weights summed per rig joint).
std::vector<rig::BodyRegion> gt_regions(const GtAvatar& avatar) {
  std::vector<rig::BodyRegion> out(avatar.weights.size(), rig::BodyRegion::kTorso);
  for (std::size_t i = 0; i < avatar.weights.size(); ++i) {
    JointWeights jw;
    for (std::size_t s = 0; s < 4; ++s)
      if (avatar.weights.weight[i][s] > 0)
        jw.add(avatar.rig_joint_of_model[avatar.weights.bone[i][s]], avatar.weights.weight[i][s]);
    int best = 0;
    for (int k = 1; k < jw.n; ++k)
      if (jw.w[static_cast<std::size_t>(k)] > jw.w[static_cast<std::size_t>(best)]) best = k;
    if (jw.n > 0) out[i] = rig::body_region_of_joint(jw.joint[static_cast<std::size_t>(best)]);
  }
  return out;
}

// Paints the cloud white on the flagged Gaussians and black elsewhere, view-independent.
void paint_mask(GaussianCloud& cloud, const std::vector<std::uint8_t>& mask) {
  for (std::size_t i = 0; i < cloud.size(); ++i)
    rig::paint_flat_colour(cloud, i,
                           mask[i] ? std::array<float, 3>{1, 1, 1} : std::array<float, 3>{0, 0, 0});
  std::fill(cloud.sh_rest.begin(), cloud.sh_rest.end(), 0.0f);
}

}  // namespace

std::vector<std::uint8_t> contact_gaussians(const GtAvatar& avatar, double contact_m,
                                            double junction_m) {
  const GaussianCloud& c = avatar.cloud;
  const std::size_t n = c.size();
  std::vector<std::uint8_t> out(n, 0);
  if (n == 0 || !(contact_m > 0)) return out;
  const std::vector<rig::BodyRegion> region = gt_regions(avatar);
  const auto rest = rig::rig_joint_positions(avatar.skeleton);
  // Near the joint where a limb meets the torso (limb-torso pairs do not count there).
  std::vector<std::uint8_t> at_junction(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int j = rig::attachment_joint(region[i]);
    const Eigen::Vector3d p(c.pos[3 * i], c.pos[3 * i + 1], c.pos[3 * i + 2]);
    for (const int a : {landmark::kLeftShoulder, landmark::kRightShoulder, landmark::kLeftHip,
                        landmark::kRightHip}) {
      if (j >= 0 && j != a) continue;  // a limb: only its own junction; the torso: any
      if ((p - rest[static_cast<std::size_t>(a)]).norm() <= junction_m) at_junction[i] |= 1;
    }
  }
  // A grid of contact_m cells.
  const double cell = contact_m;
  std::map<std::array<long, 3>, std::vector<std::uint32_t>> grid;
  const auto key = [&](std::size_t i) {
    return std::array<long, 3>{static_cast<long>(std::floor(c.pos[3 * i] / cell)),
                               static_cast<long>(std::floor(c.pos[3 * i + 1] / cell)),
                               static_cast<long>(std::floor(c.pos[3 * i + 2] / cell))};
  };
  for (std::size_t i = 0; i < n; ++i) grid[key(i)].push_back(static_cast<std::uint32_t>(i));
  const double r2 = contact_m * contact_m;
  for (std::size_t i = 0; i < n; ++i) {
    const std::array<long, 3> k = key(i);
    bool found = false;
    for (long dx = -1; dx <= 1 && !found; ++dx)
      for (long dy = -1; dy <= 1 && !found; ++dy)
        for (long dz = -1; dz <= 1 && !found; ++dz) {
          const auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (const std::uint32_t j : it->second) {
            if (!rig::are_rivals(region[i], region[j])) continue;
            const bool limb_torso =
                region[i] == rig::BodyRegion::kTorso || region[j] == rig::BodyRegion::kTorso;
            if (limb_torso && (at_junction[i] || at_junction[j])) continue;
            double d2 = 0;
            for (std::size_t a = 0; a < 3; ++a) {
              const double e = static_cast<double>(c.pos[3 * i + a]) - c.pos[3 * j + a];
              d2 += e * e;
            }
            if (d2 <= r2) {
              found = true;
              break;
            }
          }
        }
    out[i] = found ? 1 : 0;
  }
  return out;
}

Status SkinningEvalOptions::validate() const {
  if (!(near_joint_m > 0) || !std::isfinite(near_joint_m))
    return usage_error("skinning evaluation: near_joint_m must be a finite number > 0");
  if (!(contact_m > 0) || !std::isfinite(contact_m) || !(contact_junction_m >= 0) ||
      !std::isfinite(contact_junction_m))
    return usage_error("skinning evaluation: contact_m must be > 0 and contact_junction_m >= 0");
  if (render_size < 16 || render_size > 4096)
    return usage_error("skinning evaluation: render size must be 16..4096 pixels");
  if (!(covered_alpha > 0 && covered_alpha < 1))
    return usage_error("skinning evaluation: covered alpha must be in (0, 1)");
  return Status::ok();
}

const char* mode_name(int mode) {
  static constexpr const char* kNames[kModeCount] = {"hard", "lbs", "dqs"};
  return mode >= 0 && mode < kModeCount ? kNames[mode] : "?";
}

rig::Pose pose_from_gt(const GtAvatar& avatar, const GtPose& pose) {
  const rig::JointTree& tree = rig::joint_tree();
  std::array<Eigen::Quaterniond, rig::kRigJointCount> world;
  for (int j = 0; j < rig::kRigJointCount; ++j)
    world[static_cast<std::size_t>(j)] = rotation_of(pose.skinning[static_cast<std::size_t>(
        avatar.model_joint_of[static_cast<std::size_t>(j)])]);
  const auto rest = rig::rig_joint_positions(avatar.skeleton);
  const Eigen::Matrix4d& s_pelvis =
      pose.skinning[static_cast<std::size_t>(avatar.model_joint_of[rig::kPelvis])];
  const auto apply = [](const Eigen::Matrix4d& m, const Eigen::Vector3d& x) -> Eigen::Vector3d {
    return m.topLeftCorner<3, 3>() * x + m.topRightCorner<3, 1>();
  };
  rig::Pose p;
  for (int j = 0; j < rig::kRigJointCount; ++j) {
    const int parent = tree.parent[static_cast<std::size_t>(j)];
    const Eigen::Quaterniond& q = world[static_cast<std::size_t>(j)];
    Eigen::Quaterniond local =
        parent < 0 ? q : (world[static_cast<std::size_t>(parent)].conjugate() * q).normalized();
    // Keep rest exactly at rest (bit-exact identity transforms, untouched Gaussians).
    if (std::abs(std::abs(local.w()) - 1.0) < 1e-15) local = Eigen::Quaterniond::Identity();
    p.local[static_cast<std::size_t>(j)] = local;
  }
  // The root: G(x) = R (x - r) + r + t must equal S(x) = R x + s, so t = S(r) - r.
  const Eigen::Vector3d t = apply(s_pelvis, rest[rig::kPelvis]) - rest[rig::kPelvis];
  if (t.norm() > 1e-12) p.root_translation = t;
  return p;
}

double weight_distance(const GtAvatar& avatar, const rig::SkinWeights& ours) {
  const std::span<const rig::JointPair> bones = rig::bones_of(ours.bone_set);
  double sum = 0;
  const std::size_t n = std::min(ours.size(), avatar.weights.size());
  for (std::size_t i = 0; i < n; ++i) {
    JointWeights a, b;
    if (!ours.is_unbound(i))
      for (std::size_t s = 0; s < rig::kMaxBonesPerGaussian; ++s)
        if (ours.weight[i][s] > 0)
          a.add(rig::bone_carrier(bones[ours.bone[i][s]]), ours.weight[i][s]);
    for (std::size_t s = 0; s < 4; ++s)
      if (avatar.weights.weight[i][s] > 0)
        b.add(avatar.rig_joint_of_model[avatar.weights.bone[i][s]], avatar.weights.weight[i][s]);
    sum += a.n == 0 ? 1.0 : half_l1(a, b);
  }
  return n ? sum / static_cast<double>(n) : 0;
}

rig::SkinWeights gt_weights_on_rig(const GtAvatar& avatar, rig::BoneSet set) {
  const std::span<const rig::JointPair> bones = rig::bones_of(set);
  const rig::JointTree& tree = rig::joint_tree();
  std::array<int, rig::kRigJointCount> bone_of{};
  bone_of.fill(-1);
  for (std::size_t k = 0; k < bones.size(); ++k) {
    int& b = bone_of[static_cast<std::size_t>(rig::bone_carrier(bones[k]))];
    if (b < 0) b = static_cast<int>(k);
  }
  // Leaves take their parent's bone; parents come first in the tree's order.
  for (const int j : tree.order) {
    const int parent = tree.parent[static_cast<std::size_t>(j)];
    if (bone_of[static_cast<std::size_t>(j)] < 0 && parent >= 0)
      bone_of[static_cast<std::size_t>(j)] = bone_of[static_cast<std::size_t>(parent)];
  }
  rig::SkinWeights w;
  w.bone_set = set;
  w.bone_count = static_cast<std::uint32_t>(bones.size());
  const std::size_t n = avatar.weights.size();
  w.bone.resize(n);
  w.weight.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    JointWeights jw;  // here: per bone
    for (std::size_t s = 0; s < 4; ++s)
      if (avatar.weights.weight[i][s] > 0)
        jw.add(
            bone_of[static_cast<std::size_t>(avatar.rig_joint_of_model[avatar.weights.bone[i][s]])],
            avatar.weights.weight[i][s]);
    // Falling weight, ties to the lower bone (insertion sort of at most 4).
    std::array<std::size_t, 4> order{0, 1, 2, 3};
    const auto before = [&](std::size_t p, std::size_t q) {
      return jw.w[p] != jw.w[q] ? jw.w[p] > jw.w[q] : jw.joint[p] < jw.joint[q];
    };
    for (std::size_t a = 1; a < static_cast<std::size_t>(jw.n) && a < 4; ++a)
      for (std::size_t b = a; b > 0 && before(order[b], order[b - 1]); --b)
        std::swap(order[b], order[b - 1]);
    double sum = 0;
    for (int k = 0; k < jw.n; ++k) sum += jw.w[static_cast<std::size_t>(k)];
    if (!(sum > 0)) {  // no weight at all: left in place, as unbound Gaussians are
      w.bone[i].fill(rig::kUnbound);
      w.weight[i].fill(0.0f);
      continue;
    }
    for (std::size_t k = 0; k < rig::kMaxBonesPerGaussian; ++k) {
      const bool used = static_cast<int>(k) < jw.n;
      const std::size_t o = order[used ? k : 0];
      w.bone[i][k] = static_cast<std::uint16_t>(jw.joint[o]);
      w.weight[i][k] = used ? static_cast<float>(jw.w[o] / sum) : 0.0f;
    }
  }
  return w;
}

Result<SkinningEvaluation> evaluate_skinning(const GtAvatar& avatar,
                                             const SkinningEvalOptions& options) {
  if (Status s = options.validate(); !s) return s;
  const int threads = options.weights.thread_count;
  SkinningEvaluation out;
  out.avatar = avatar.folder;
  out.gaussians = avatar.cloud.size();
  // The tree and mediapipe sets' neck is the shoulders' midpoint, the top of their one-bone
  // torso, wherever the model's neck joint is.
  rig::Skeleton skeleton = avatar.skeleton;
  if (!rig::bone_set_has_spine(options.bone_set))
    skeleton.placed[rig::kNeck - rig::kFirstPlacedJoint].reset();
  const auto rest = rig::rig_joint_positions(skeleton);
  rig::ContactBindOptions bo = options.binding;
  bo.contact_aware = options.contact_aware;
  bo.thread_count = threads;
  Result<rig::ContactBinding> r =
      rig::bind_contact_aware(avatar.cloud, skeleton, options.bone_set, bo);
  if (!r) return r.status();
  const rig::ContactBinding bound = std::move(*r);
  const rig::Binding* hard = &bound.binding;
  out.unbound = hard->unbound_count();
  out.changed = bound.changed;
  Result<rig::SkinWeights> smooth =
      rig::smooth_weights(avatar.cloud.pos, *hard, skeleton, options.weights, bound.ruled_out);
  if (!smooth) return smooth.status();
  const rig::SkinWeights hard_weights = rig::SkinWeights::from_hard(*hard);
  out.weight_distance_hard = weight_distance(avatar, hard_weights);
  out.weight_distance_smooth = weight_distance(avatar, *smooth);
  const rig::SkinWeights true_weights = gt_weights_on_rig(avatar, options.bone_set);
  if (Status s = true_weights.validate(); !s) return s;

  const std::array<render::Camera, 2> cameras = gap_cameras(avatar.cloud, options.render_size);
  render::RenderOptions ro;
  ro.thread_count = threads;
  ro.background = {kPictureGrey, kPictureGrey, kPictureGrey};
  render::Renderer renderer;
  render::Frame gt_frame, frame;
  const std::size_t px =
      static_cast<std::size_t>(options.render_size) * static_cast<std::size_t>(options.render_size);
  const std::vector<std::uint8_t> contact =
      contact_gaussians(avatar, options.contact_m, options.contact_junction_m);
  for (const std::uint8_t c : contact) out.contact += c;

  for (const GtPose& gp : avatar.poses) {
    PoseEvaluation pe;
    pe.k = gp.k;
    pe.name = gp.name;
    Result<GaussianCloud> gt = pose_gt_cloud(avatar, gp, threads);
    if (!gt) return gt.status();
    std::vector<std::uint8_t> near(avatar.cloud.size(), 0);
    const double r2 = options.near_joint_m * options.near_joint_m;
    for (std::size_t i = 0; i < avatar.cloud.size(); ++i) {
      const Eigen::Vector3d p(avatar.cloud.pos[3 * i], avatar.cloud.pos[3 * i + 1],
                              avatar.cloud.pos[3 * i + 2]);
      for (int m : gp.bent)
        if ((p - avatar.model_joints[static_cast<std::size_t>(m)].rest_position).squaredNorm() <=
            r2) {
          near[i] = 1;
          ++pe.near_count;
          break;
        }
    }
    const rig::Pose pose = pose_from_gt(avatar, gp);
    const rig::PosedSkeleton posed = rig::forward_kinematics(rest, pose);
    const std::vector<rig::RigidTransform> xf = rig::bone_transforms(posed, options.bone_set);

    // GT coverage masks per camera (kept for every mode), and how much of each covered pixel
    // the contact Gaussians make (a render of the GT painted white on them).
    std::array<std::vector<std::uint8_t>, 2> gt_mask;
    std::array<std::vector<float>, 2> gt_contact;
    GaussianCloud painted = *gt;
    paint_mask(painted, contact);
    render::RenderOptions black = ro;
    black.background = {0, 0, 0};
    for (int c = 0; c < 2; ++c) {
      if (out.contact > 0) {
        if (Status s =
                renderer.render(painted, cameras[static_cast<std::size_t>(c)], black, &gt_frame);
            !s)
          return s;
        gt_contact[static_cast<std::size_t>(c)].resize(px);
        for (std::size_t q = 0; q < px; ++q)
          gt_contact[static_cast<std::size_t>(c)][q] =
              gt_frame.alpha[q] > 0 ? gt_frame.rgb[3 * q] / gt_frame.alpha[q] : 0.0f;
      }
      if (Status s = renderer.render(*gt, cameras[static_cast<std::size_t>(c)], ro, &gt_frame); !s)
        return s;
      gt_mask[static_cast<std::size_t>(c)].resize(px);
      for (std::size_t q = 0; q < px; ++q) {
        gt_mask[static_cast<std::size_t>(c)][q] = gt_frame.alpha[q] >= options.covered_alpha;
        pe.covered_px += gt_mask[static_cast<std::size_t>(c)][q];
      }
      if (options.pictures && c == 0) {
        const io::Image img = render::to_image(gt_frame);
        pe.picture.width = options.render_size * (kModeCount + 1);
        pe.picture.height = options.render_size;
        pe.picture.channels = 3;
        pe.picture.pixels.assign(3 * px * (kModeCount + 1), 0);
        for (int y = 0; y < options.render_size; ++y)
          for (int x = 0; x < options.render_size; ++x) {
            const std::uint8_t* s =
                &img.pixels[3 * (static_cast<std::size_t>(y) *
                                     static_cast<std::size_t>(options.render_size) +
                                 static_cast<std::size_t>(x))];
            paint_pixel(pe.picture, 0, y, x, {s[0], s[1], s[2]});
          }
      }
    }
    // Errors and gaps of one posed cloud; picture_slot >= 1 also paints it into the picture.
    const auto score = [&](const GaussianCloud& ours, ModeFigures& f, int picture_slot) -> Status {
      position_errors(ours, *gt, near, contact, options.prop_first, f);
      std::size_t open = 0;
      double open_on_contact = 0;
      for (int c = 0; c < 2; ++c) {
        if (Status s = renderer.render(ours, cameras[static_cast<std::size_t>(c)], ro, &frame); !s)
          return s;
        for (std::size_t q = 0; q < px; ++q)
          if (gt_mask[static_cast<std::size_t>(c)][q] && frame.alpha[q] < options.covered_alpha) {
            ++open;
            if (out.contact > 0) open_on_contact += gt_contact[static_cast<std::size_t>(c)][q];
          }
        if (options.pictures && picture_slot >= 1 && c == 0) {
          const io::Image img = render::to_image(frame);
          for (int y = 0; y < options.render_size; ++y)
            for (int x = 0; x < options.render_size; ++x) {
              const std::size_t q =
                  static_cast<std::size_t>(y) * static_cast<std::size_t>(options.render_size) +
                  static_cast<std::size_t>(x);
              const std::uint8_t* s = &img.pixels[3 * q];
              const bool gap = gt_mask[0][q] && frame.alpha[q] < options.covered_alpha;
              paint_pixel(pe.picture, options.render_size * picture_slot, y, x,
                          gap ? std::array<std::uint8_t, 3>{230, 20, 20}
                              : std::array<std::uint8_t, 3>{s[0], s[1], s[2]});
            }
        }
      }
      f.gap_fraction =
          pe.covered_px ? static_cast<double>(open) / static_cast<double>(pe.covered_px) : 0;
      f.contact_gap_share = open ? open_on_contact / static_cast<double>(open) : 0;
      return Status::ok();
    };
    for (int m = 0; m < kModeCount; ++m) {
      GaussianCloud ours = avatar.cloud;
      const rig::Skinning mode = m == 0   ? rig::Skinning::kHard
                                 : m == 1 ? rig::Skinning::kLinear
                                          : rig::Skinning::kDualQuaternion;
      if (Status s = rig::apply_skinning(ours, m == 0 ? hard_weights : *smooth, xf, mode, threads);
          !s)
        return s;
      if (Status s = score(ours, pe.mode[static_cast<std::size_t>(m)], m + 1); !s) return s;
    }
    GaussianCloud ours = avatar.cloud;
    if (Status s = rig::apply_skinning(ours, true_weights, xf, rig::Skinning::kLinear, threads); !s)
      return s;
    if (Status s = score(ours, pe.true_weights, 0); !s) return s;
    out.poses.push_back(std::move(pe));
  }
  return out;
}

std::string skinning_evaluation_to_json(const std::vector<SkinningEvaluation>& evals) {
  nlohmann::ordered_json j;
  j["format"] = "splatrig.skinning_eval/1";
  nlohmann::ordered_json avatars = nlohmann::ordered_json::array();
  // Columns: the modes, then the true weights.
  constexpr int kColumns = kModeCount + 1;
  const auto column_name = [](int c) { return c < kModeCount ? mode_name(c) : "true_weights_lbs"; };
  std::array<double, kColumns> mean{}, near{}, gap_max{};
  std::size_t count = 0;
  for (const SkinningEvaluation& e : evals) {
    nlohmann::ordered_json a;
    a["avatar"] = e.avatar;
    a["gaussians"] = e.gaussians;
    a["unbound"] = e.unbound;
    a["binding_changed"] = e.changed;
    a["contact_gaussians"] = e.contact;
    a["weight_distance"] = {{"hard", e.weight_distance_hard}, {"smooth", e.weight_distance_smooth}};
    nlohmann::ordered_json poses = nlohmann::ordered_json::array();
    for (const PoseEvaluation& p : e.poses) {
      nlohmann::ordered_json q;
      q["k"] = p.k;
      q["name"] = p.name;
      q["near_gaussians"] = p.near_count;
      q["covered_px"] = p.covered_px;
      for (int c = 0; c < kColumns; ++c) {
        const ModeFigures& f =
            c < kModeCount ? p.mode[static_cast<std::size_t>(c)] : p.true_weights;
        q[column_name(c)] = {{"mean_cm", 100 * f.mean_m},
                             {"near_mean_cm", 100 * f.near_mean_m},
                             {"max_cm", 100 * f.max_m},
                             {"gap_percent", 100 * f.gap_fraction},
                             {"contact_mean_cm", 100 * f.contact_mean_m},
                             {"contact_gap_share", f.contact_gap_share}};
        if (f.prop_mean_m > 0) q[column_name(c)]["prop_mean_cm"] = 100 * f.prop_mean_m;
        mean[static_cast<std::size_t>(c)] += f.mean_m;
        near[static_cast<std::size_t>(c)] += f.near_mean_m;
        gap_max[static_cast<std::size_t>(c)] =
            std::max(gap_max[static_cast<std::size_t>(c)], f.gap_fraction);
      }
      ++count;
      poses.push_back(std::move(q));
    }
    a["poses"] = std::move(poses);
    avatars.push_back(std::move(a));
  }
  j["avatars"] = std::move(avatars);
  nlohmann::ordered_json summary;
  const double n = count ? static_cast<double>(count) : 1.0;
  for (int c = 0; c < kColumns; ++c)
    summary[column_name(c)] = {{"mean_cm", 100 * mean[static_cast<std::size_t>(c)] / n},
                               {"near_mean_cm", 100 * near[static_cast<std::size_t>(c)] / n},
                               {"gap_percent_max", 100 * gap_max[static_cast<std::size_t>(c)]}};
  summary["poses"] = count;
  summary["near_ratio_hard_over_lbs"] = near[1] > 0 ? near[0] / near[1] : 0.0;
  summary["near_ratio_hard_over_dqs"] = near[2] > 0 ? near[0] / near[2] : 0.0;
  j["summary"] = std::move(summary);
  return j.dump(2) + "\n";
}

}  // namespace splatrig::eval
