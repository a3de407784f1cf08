// Contact-aware binding: a synthetic person whose arms hang against the torso (the generator
// knows which part every Gaussian belongs to), the untouched A and T poses, determinism,
// degenerate clouds and option checks.
#include "splatrig/rig/contact_binding.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "splatrig/core/synthetic_human.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/body_regions.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::rig {
namespace {

// The region each generator part belongs to; the neck is left out (its skin is the torso's at
// the shoulders and the head's above).
int region_of(splatrig::BodyPart p) {
  switch (p) {
    case splatrig::BodyPart::kHead:
      return static_cast<int>(BodyRegion::kHead);
    case splatrig::BodyPart::kTorso:
    case splatrig::BodyPart::kPelvis:
      return static_cast<int>(BodyRegion::kTorso);
    case splatrig::BodyPart::kLeftUpperArm:
    case splatrig::BodyPart::kLeftForearm:
    case splatrig::BodyPart::kLeftHand:
      return static_cast<int>(BodyRegion::kLeftArm);
    case splatrig::BodyPart::kRightUpperArm:
    case splatrig::BodyPart::kRightForearm:
    case splatrig::BodyPart::kRightHand:
      return static_cast<int>(BodyRegion::kRightArm);
    case splatrig::BodyPart::kLeftThigh:
    case splatrig::BodyPart::kLeftShin:
    case splatrig::BodyPart::kLeftFoot:
      return static_cast<int>(BodyRegion::kLeftLeg);
    case splatrig::BodyPart::kRightThigh:
    case splatrig::BodyPart::kRightShin:
    case splatrig::BodyPart::kRightFoot:
      return static_cast<int>(BodyRegion::kRightLeg);
    default:
      return -1;
  }
}

struct Person {
  SyntheticHuman human;
  Skeleton skeleton;
};

Person make_person(SyntheticPose pose, std::size_t count) {
  Person p;
  SyntheticHumanOptions o;
  o.count = count;
  o.sh_degree = 0;
  o.pose = pose;
  p.human = make_synthetic_human(o);
  p.skeleton = Skeleton::with_mediapipe_connections();
  for (int j = 0; j < kMediaPipeJointCount; ++j)
    p.skeleton.position[static_cast<std::size_t>(j)] =
        p.human.joints[static_cast<std::size_t>(j)].cast<double>();
  return p;
}

// The A-pose person with both arms turned down about the shoulders by `down_deg` more, so that
// they hang against the torso: arm Gaussians (positions and orientations) and arm joints.
Person relaxed_person(double down_deg, std::size_t count) {
  Person p = make_person(SyntheticPose::kA, count);
  for (const int side : {0, 1}) {
    const int shoulder = side == 0 ? 11 : 12;
    const Eigen::Vector3d c = p.skeleton.position[static_cast<std::size_t>(shoulder)];
    const double angle = (side == 0 ? -1.0 : 1.0) * down_deg * M_PI / 180.0;
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Quaterniond qr(r);
    for (const int j : side == 0 ? std::array<int, 5>{13, 15, 17, 19, 21}
                                 : std::array<int, 5>{14, 16, 18, 20, 22}) {
      Eigen::Vector3d& x = p.skeleton.position[static_cast<std::size_t>(j)];
      x = c + r * (x - c);
    }
    const BodyRegion arm = side == 0 ? BodyRegion::kLeftArm : BodyRegion::kRightArm;
    GaussianCloud& g = p.human.cloud;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (region_of(p.human.part[i]) != static_cast<int>(arm)) continue;
      Eigen::Vector3d x(g.pos[3 * i], g.pos[3 * i + 1], g.pos[3 * i + 2]);
      x = c + r * (x - c);
      for (int a = 0; a < 3; ++a)
        g.pos[3 * i + static_cast<std::size_t>(a)] = static_cast<float>(x[a]);
      const Eigen::Quaterniond q(g.quat_wxyz[4 * i], g.quat_wxyz[4 * i + 1], g.quat_wxyz[4 * i + 2],
                                 g.quat_wxyz[4 * i + 3]);
      const Eigen::Quaterniond q2 = qr * q;
      g.quat_wxyz[4 * i] = static_cast<float>(q2.w());
      g.quat_wxyz[4 * i + 1] = static_cast<float>(q2.x());
      g.quat_wxyz[4 * i + 2] = static_cast<float>(q2.y());
      g.quat_wxyz[4 * i + 3] = static_cast<float>(q2.z());
    }
  }
  return p;
}

// Share of the Gaussians (with a region) whose bone's region is the generator's, per region
// pair: ours_counts[truth][ours].
struct Agreement {
  double share = 0;
  std::array<std::array<std::size_t, kBodyRegionCount>, kBodyRegionCount> counts{};
};

Agreement agreement(const Person& p, const Binding& b) {
  Agreement a;
  std::size_t n = 0, ok = 0;
  const auto bones = bones_of(b.bone_set);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const int truth = region_of(p.human.part[i]);
    if (truth < 0 || b.bone[i] == kUnbound) continue;
    const int ours = static_cast<int>(body_region_of_bone(bones[b.bone[i]]));
    ++a.counts[static_cast<std::size_t>(truth)][static_cast<std::size_t>(ours)];
    ++n;
    ok += truth == ours;
  }
  a.share = n ? static_cast<double>(ok) / static_cast<double>(n) : 0;
  return a;
}

Binding nearest_binding(const Person& p) {
  Result<Binding> b = bind_gaussians(
      p.human.cloud.pos, bone_segments(rig_joint_positions(p.skeleton), kDefaultBoneSet),
      kDefaultBoneSet);
  EXPECT_TRUE(b.is_ok());
  return b ? *b : Binding{};
}

TEST(ContactBinding, ArmsAgainstTheTorsoKeepTheFlanksOnTheTorso) {
  const Person p = relaxed_person(40, 60'000);
  const Agreement before = agreement(p, nearest_binding(p));
  Result<ContactBinding> cb = bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet);
  ASSERT_TRUE(cb.is_ok()) << cb.status().to_string();
  ASSERT_TRUE(cb->normals_used);
  const Agreement after = agreement(p, cb->binding);
  const auto torso_to_arms = [](const Agreement& a) {
    return a.counts[0][static_cast<std::size_t>(BodyRegion::kLeftArm)] +
           a.counts[0][static_cast<std::size_t>(BodyRegion::kRightArm)];
  };
  std::printf(
      "relaxed synthetic person: region agreement %.2f %% -> %.2f %%, torso Gaussians on "
      "the arms %zu -> %zu\n",
      100 * before.share, 100 * after.share, torso_to_arms(before), torso_to_arms(after));
  EXPECT_GT(after.share, before.share + 0.01);
  EXPECT_LT(torso_to_arms(after), torso_to_arms(before) / 4);
}

// Colour is evidence of which surface a Gaussian is on (surface_graph.h: a join crosses no
// colour step above 0.1): the same relaxed person with sleeves of another colour than the shirt
// binds closer to the truth than with one grey everywhere, and a colour offset alone (every
// Gaussian shifted alike) changes nothing.
TEST(ContactBinding, SleevesOfAnotherColourThanTheShirtStayApart) {
  Person grey = relaxed_person(40, 60'000);
  for (float& c : grey.human.cloud.sh_dc) c = 0.0f;
  Person lighter = grey;
  for (float& c : lighter.human.cloud.sh_dc) c = 0.5f;
  Person sleeves = grey;
  for (std::size_t i = 0; i < sleeves.human.cloud.size(); ++i) {
    const int r = region_of(sleeves.human.part[i]);
    const bool arm =
        r == static_cast<int>(BodyRegion::kLeftArm) || r == static_cast<int>(BodyRegion::kRightArm);
    if (arm) sleeves.human.cloud.sh_dc[3 * i] = 1.0f;  // 0.28 redder in sRGB
  }
  Result<ContactBinding> g = bind_contact_aware(grey.human.cloud, grey.skeleton, kDefaultBoneSet);
  Result<ContactBinding> l =
      bind_contact_aware(lighter.human.cloud, lighter.skeleton, kDefaultBoneSet);
  Result<ContactBinding> s =
      bind_contact_aware(sleeves.human.cloud, sleeves.skeleton, kDefaultBoneSet);
  ASSERT_TRUE(g.is_ok() && l.is_ok() && s.is_ok());
  EXPECT_EQ(g->binding.bone, l->binding.bone);
  const Agreement a = agreement(grey, g->binding), b = agreement(sleeves, s->binding);
  std::printf("relaxed synthetic person: region agreement, one grey %.2f %%, sleeves %.2f %%\n",
              100 * a.share, 100 * b.share);
  EXPECT_GT(b.share, a.share + 0.01);
}

TEST(ContactBinding, PosesWithoutContactStayAsTheyWere) {
  for (const SyntheticPose pose : {SyntheticPose::kA, SyntheticPose::kT}) {
    const Person p = make_person(pose, 60'000);
    const Agreement before = agreement(p, nearest_binding(p));
    Result<ContactBinding> cb = bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet);
    ASSERT_TRUE(cb.is_ok());
    const Agreement after = agreement(p, cb->binding);
    std::printf("%s pose: region agreement %.2f %% -> %.2f %% (%zu moved)\n",
                pose == SyntheticPose::kA ? "A" : "T", 100 * before.share, 100 * after.share,
                cb->changed);
    EXPECT_GE(after.share, before.share - 0.002);
  }
}

TEST(ContactBinding, SameBytesForEveryThreadCount) {
  const Person p = relaxed_person(40, 30'000);
  ContactBindOptions o;
  o.thread_count = 1;
  Result<ContactBinding> one = bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet, o);
  ASSERT_TRUE(one.is_ok());
  for (const int threads : {2, 3, 0}) {
    o.thread_count = threads;
    Result<ContactBinding> many = bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet, o);
    ASSERT_TRUE(many.is_ok());
    EXPECT_EQ(many->binding.bone, one->binding.bone) << threads;
    EXPECT_EQ(many->ruled_out, one->ruled_out) << threads;
  }
  // The weights that follow are the same too, and never blend into a ruled-out region.
  Result<SkinWeights> w =
      smooth_weights(p.human.cloud.pos, one->binding, p.skeleton, {}, one->ruled_out);
  ASSERT_TRUE(w.is_ok());
  const auto bones = bones_of(kDefaultBoneSet);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < w->size(); ++i) {
    if (one->ruled_out[i] == 0 || w->is_unbound(i)) continue;
    for (int k = 0; k < kMaxBonesPerGaussian; ++k) {
      if (w->weight[i][k] > 0) {
        EXPECT_EQ(one->ruled_out[i] & region_bit(body_region_of_bone(bones[w->bone[i][k]])), 0)
            << i;
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 100u);
}

// A flat Gaussian's thinnest axis has no sign of its own: turning every other Gaussian half a
// turn about its longest axis (the same ellipsoid, its normal reversed) must not change the
// binding, because the normals are turned outwards first (normal_orientation.h).
TEST(ContactBinding, TheSignOfTheThinAxesDoesNotMatter) {
  const Person p = relaxed_person(40, 30'000);
  GaussianCloud turned = p.human.cloud;
  for (std::size_t i = 0; i < turned.size(); i += 2) {
    const float* s = &turned.log_scale[3 * i];
    const int longest = s[0] >= s[1] && s[0] >= s[2] ? 0 : s[1] >= s[2] ? 1 : 2;
    Eigen::Quaterniond half(0, 0, 0, 0);
    half.coeffs()[longest] = 1;  // coeffs() is x, y, z, w
    float* q = &turned.quat_wxyz[4 * i];
    const Eigen::Quaterniond r = Eigen::Quaterniond(q[0], q[1], q[2], q[3]) * half;
    q[0] = static_cast<float>(r.w());
    q[1] = static_cast<float>(r.x());
    q[2] = static_cast<float>(r.y());
    q[3] = static_cast<float>(r.z());
  }
  Result<ContactBinding> a = bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet);
  Result<ContactBinding> b = bind_contact_aware(turned, p.skeleton, kDefaultBoneSet);
  ASSERT_TRUE(a.is_ok() && b.is_ok());
  ASSERT_TRUE(a->normals_used);
  std::printf("normals turned outwards: %zu and %zu of %zu; %zu told by the open air, %zu sure\n",
              a->flipped, b->flipped, turned.size(), a->open_air, a->oriented);
  EXPECT_NE(a->flipped, b->flipped);
  EXPECT_EQ(a->open_air, b->open_air);
  EXPECT_EQ(a->oriented, b->oriented);
  EXPECT_GT(a->open_air, turned.size() / 2);
  EXPECT_EQ(a->binding.bone, b->binding.bone);
  EXPECT_EQ(a->ruled_out, b->ruled_out);
}

TEST(ContactBinding, IsotropicCloudsFallBackToTheNearestBone) {
  Person p = relaxed_person(40, 20'000);
  for (std::size_t i = 0; i < p.human.cloud.size(); ++i)
    for (std::size_t a = 0; a < 3; ++a) p.human.cloud.log_scale[3 * i + a] = -5.0f;
  Result<ContactBinding> cb = bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet);
  ASSERT_TRUE(cb.is_ok());
  EXPECT_FALSE(cb->normals_used);
  EXPECT_EQ(cb->flat_fraction, 0.0);
  EXPECT_EQ(cb->binding.bone, nearest_binding(p).bone);
  EXPECT_EQ(cb->changed, 0u);
}

TEST(ContactBinding, ABoneReachesPastItsThicknessFloatersStayUnbound) {
  Person p = make_person(SyntheticPose::kA, 20'000);
  p.human.cloud.pos[0] = 3.0f;  // Gaussian 0 a floater 3 m to the side
  ContactBindOptions o;
  o.max_distance_m = 0.1f;  // a quarter of this person's Gaussians are farther from every bone
  Result<Binding> nearest = bind_gaussians(
      p.human.cloud.pos, bone_segments(rig_joint_positions(p.skeleton), kDefaultBoneSet),
      kDefaultBoneSet, {o.max_distance_m, 0});
  ASSERT_TRUE(nearest.is_ok());
  Result<ContactBinding> cb = bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet, o);
  ASSERT_TRUE(cb.is_ok()) << cb.status().to_string();
  EXPECT_GT(nearest->unbound_count(), 1000u);
  EXPECT_EQ(cb->binding.bone[0], kUnbound);
  EXPECT_EQ(cb->reached + cb->binding.unbound_count(), nearest->unbound_count());
  EXPECT_EQ(cb->binding.unbound_count(), 1u);  // the floater only
  EXPECT_GT(agreement(p, cb->binding).share, 0.9);
}

TEST(ContactBinding, BadOptionsAreUsageErrors) {
  const Person p = make_person(SyntheticPose::kA, 2000);
  ContactBindOptions o;
  o.iterations = 0;
  EXPECT_EQ(bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet, o).status().code(),
            ErrorCode::kUsage);
  o = {};
  o.patch_share = 0.4f;
  EXPECT_EQ(bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet, o).status().code(),
            ErrorCode::kUsage);
  o = {};
  o.margin_m = -1;
  EXPECT_EQ(bind_contact_aware(p.human.cloud, p.skeleton, kDefaultBoneSet, o).status().code(),
            ErrorCode::kUsage);
}

}  // namespace
}  // namespace splatrig::rig
