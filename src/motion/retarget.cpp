// Retargeting observed joint positions onto the rig (see retarget.h for the choices).
#include "splatrig/motion/retarget.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "splatrig/core/landmark_ids.h"

namespace splatrig::motion {

namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using rig::kChest;
using rig::kHeadJoint;
using rig::kNeck;
using rig::kPelvis;
using rig::kRigJointCount;
using rig::kSpine;
using rig::kUpperChest;
namespace lm = landmark;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// The spine chain from the pelvis up to the head, in tree order.
constexpr std::array<int, 6> kChain = {kPelvis, kSpine, kChest, kUpperChest, kNeck, kHeadJoint};

// Observed positions: the landmarks, a clip's spine chain (34..38) and the pelvis (the hips'
// midpoint when both are seen; an observed 33 is ignored, as are 39 and 40).
using RigObserved = std::array<std::optional<Vector3d>, kRigJointCount>;

RigObserved rig_observed(const ObservedJoints& observed) {
  RigObserved o;
  for (int j = 0; j < rig::kMediaPipeJointCount; ++j) o[j] = observed[j];
  for (int j : {kSpine, kChest, kUpperChest, kNeck, kHeadJoint}) o[j] = observed[j];
  if (observed[lm::kLeftHip] && observed[lm::kRightHip])
    o[kPelvis] = 0.5 * *observed[lm::kLeftHip] + 0.5 * *observed[lm::kRightHip];
  return o;
}

// The observed neck (else the shoulders' midpoint) and head (else 3/4 of the ears' midpoint and
// 1/4 of the nose, as the rig places it by default).
std::optional<Vector3d> neck_point(const RigObserved& o) {
  if (o[kNeck]) return o[kNeck];
  if (o[lm::kLeftShoulder] && o[lm::kRightShoulder])
    return 0.5 * (*o[lm::kLeftShoulder] + *o[lm::kRightShoulder]);
  return std::nullopt;
}
std::optional<Vector3d> head_point(const RigObserved& o) {
  if (o[kHeadJoint]) return o[kHeadJoint];
  if (o[lm::kNose] && o[lm::kLeftEar] && o[lm::kRightEar])
    return 0.375 * (*o[lm::kLeftEar] + *o[lm::kRightEar]) + 0.25 * *o[lm::kNose];
  return std::nullopt;
}

// A vector between two points of one rigid part, in the rest pose and as observed.
struct VectorPair {
  Vector3d rest;
  Vector3d seen;
};

// Works out rest/observed vectors from joint positions, treating too-short vectors as missing.
struct Vectors {
  const std::array<Vector3d, kRigJointCount>& rest;
  const RigObserved& seen;
  double rest_eps;  // lengths at or below these are "zero" (relative to each skeleton's size)
  double seen_eps;

  // b - a, or nullopt when either end is missing or the vector is degenerate.
  std::optional<VectorPair> between(int a, int b) const {
    if (!seen[a] || !seen[b]) return std::nullopt;
    return checked({rest[b] - rest[a], *seen[b] - *seen[a]});
  }
  // The shoulders' midpoint at rest and as observed (nullopt unless both shoulders are seen).
  Vector3d shoulders_rest() const {
    return 0.5 * (rest[lm::kLeftShoulder] + rest[lm::kRightShoulder]);
  }
  std::optional<Vector3d> shoulders_seen() const {
    if (!seen[lm::kLeftShoulder] || !seen[lm::kRightShoulder]) return std::nullopt;
    return 0.5 * (*seen[lm::kLeftShoulder] + *seen[lm::kRightShoulder]);
  }
  // The trunk's chord, pelvis -> shoulders' midpoint.
  std::optional<VectorPair> chord() const {
    const std::optional<Vector3d> s = shoulders_seen();
    if (!s || !seen[kPelvis]) return std::nullopt;
    return checked({shoulders_rest() - rest[kPelvis], *s - *seen[kPelvis]});
  }
  // Shoulders' midpoint -> b.
  std::optional<VectorPair> from_shoulders(int b) const {
    const std::optional<Vector3d> s = shoulders_seen();
    if (!s || !seen[b]) return std::nullopt;
    return checked({rest[b] - shoulders_rest(), *seen[b] - *s});
  }
  std::optional<VectorPair> checked(const VectorPair& v) const {
    if (!(v.rest.norm() > rest_eps) || !(v.seen.norm() > seen_eps)) return std::nullopt;
    return v;
  }
};

// The component of v perpendicular to unit u, normalised, or nullopt when v is (nearly) along u.
std::optional<Vector3d> perpendicular(const Vector3d& v, const Vector3d& u, double min_sin) {
  const Vector3d p = v - v.dot(u) * u;
  const double n = v.norm();
  if (!(n > 0) || !(p.norm() > min_sin * n)) return std::nullopt;
  return p.normalized();
}

// Orthonormal frame [u, n, u x n] with u along `primary` and n in the half-plane of `secondary`.
std::optional<Matrix3d> frame(const Vector3d& primary, const Vector3d& secondary) {
  const Vector3d u = primary.normalized();
  const std::optional<Vector3d> n = perpendicular(secondary, u, 1e-6);
  if (!n) return std::nullopt;
  Matrix3d f;
  f.col(0) = u;
  f.col(1) = *n;
  f.col(2) = u.cross(*n);
  return f;
}

// The rotation taking rest to seen for the primary vector exactly, rolled so that the secondary
// lies in the same half-plane; nullopt when either pair is degenerate.
std::optional<Quaterniond> two_vector_rotation(const VectorPair& primary,
                                               const VectorPair& secondary) {
  const std::optional<Matrix3d> fr = frame(primary.rest, secondary.rest);
  const std::optional<Matrix3d> fs = frame(primary.seen, secondary.seen);
  if (!fr || !fs) return std::nullopt;
  return Quaterniond(Matrix3d(*fs * fr->transpose())).normalized();
}

// The same, fitting both vectors symmetrically: frames from the bisectors of the two unit
// vectors, so the error of an angle mismatch is split between them.
std::optional<Quaterniond> symmetric_rotation(const VectorPair& a, const VectorPair& b) {
  auto bisector_frame = [](const Vector3d& x, const Vector3d& y) -> std::optional<Matrix3d> {
    const Vector3d xu = x.normalized(), yu = y.normalized();
    const Vector3d c = xu.cross(yu);
    if (!(c.norm() > 1e-6)) return std::nullopt;
    Matrix3d f;
    f.col(0) = (xu + yu).normalized();
    f.col(1) = (xu - yu).normalized();
    f.col(2) = f.col(0).cross(f.col(1));
    return f;
  };
  const std::optional<Matrix3d> fr = bisector_frame(a.rest, b.rest);
  const std::optional<Matrix3d> fs = bisector_frame(a.seen, b.seen);
  if (!fr || !fs) return std::nullopt;
  return Quaterniond(Matrix3d(*fs * fr->transpose())).normalized();
}

// The shortest arc taking the parent-carried rest vector to the observed one, applied on top of
// the parent's world rotation: no twist relative to the parent.
Quaterniond shortest_arc_after(const Quaterniond& parent_world, const VectorPair& v) {
  const Quaterniond arc = Quaterniond::FromTwoVectors(parent_world * v.rest, v.seen);
  return (arc * parent_world).normalized();
}

double smoothstep(double e0, double e1, double x) {
  if (x <= e0) return 0;
  if (x >= e1) return 1;
  const double t = (x - e0) / (e1 - e0);
  return t * t * (3 - 2 * t);
}

struct Limb {
  int root;        // shoulder / hip: its bone is the upper segment
  int mid;         // elbow / knee
  int end;         // wrist / ankle
  double forward;  // +1: the hinge flexes towards +z (elbow), -1: towards -z (knee)
};
constexpr std::array<Limb, 4> kLimbs = {{{lm::kLeftShoulder, lm::kLeftElbow, lm::kLeftWrist, +1},
                                         {lm::kRightShoulder, lm::kRightElbow, lm::kRightWrist, +1},
                                         {lm::kLeftHip, lm::kLeftKnee, lm::kLeftAnkle, -1},
                                         {lm::kRightHip, lm::kRightKnee, lm::kRightAnkle, -1}}};

// The rest limb's bend direction (unit, perpendicular to the upper segment): its own bend when
// it is bent by at least min_sin, else the anatomical flexion direction.
Vector3d rest_bend_direction(const Vector3d& upper, const Vector3d& lower, double forward,
                             double min_sin) {
  const Vector3d u = upper.normalized();
  if (std::optional<Vector3d> b = perpendicular(lower, u, min_sin)) return *b;
  if (std::optional<Vector3d> b = perpendicular(forward * Vector3d::UnitZ(), u, 0.1)) return *b;
  return *perpendicular(Vector3d::UnitY(), u, 0.0);  // a limb along z: any fixed choice
}

class FrameSolver {
 public:
  FrameSolver(const Vectors& v, const RetargetOptions& o) : v_(v), o_(o) {
    world_.fill(Quaterniond::Identity());
    set_.fill(false);
  }

  rig::Pose solve(RetargetReport* report) {
    solve_torso();
    for (const Limb& limb : kLimbs) solve_limb(limb);
    if (o_.limb_roll) {
      solve_hand(lm::kLeftWrist);
      solve_hand(lm::kRightWrist);
      solve_foot(lm::kLeftAnkle);
      solve_foot(lm::kRightAnkle);
    } else {
      for (int j : {lm::kLeftWrist, lm::kRightWrist}) solve_single(j, hand_primary(j));
      for (int j : {lm::kLeftAnkle, lm::kRightAnkle}) solve_single(j, foot_primary(j));
    }
    const rig::JointTree& tree = rig::joint_tree();
    rig::Pose pose;
    for (int k = 0; k < kRigJointCount; ++k) {
      const int j = tree.order[k];
      const int p = tree.parent[j];
      const Quaterniond parent = p < 0 ? Quaterniond::Identity() : world_[p];
      if (!set_[j]) {
        world_[j] = parent;  // unaligned or no bones of its own: the parent's rotation
        continue;
      }
      pose.local[j] = (parent.conjugate() * world_[j]).normalized();
    }
    if (report) {
      report->unaligned = unaligned_;
      std::sort(report->unaligned.begin(), report->unaligned.end());
    }
    return pose;
  }

 private:
  // The world rotation of joint j's parent, as solved so far (joints are solved parent first).
  Quaterniond parent_world(int j) const {
    const int p = rig::joint_tree().parent[j];
    if (p < 0) return Quaterniond::Identity();
    return set_[p] ? world_[p] : parent_world(p);
  }
  void set(int j, const Quaterniond& q) {
    world_[j] = q.normalized();
    set_[j] = true;
  }

  void solve_torso() {
    if (!o_.torso) return;
    // Pelvis: the hip line and the trunk's chord, or the first observed spine joint of a clip.
    const std::optional<VectorPair> hips = v_.between(lm::kRightHip, lm::kLeftHip);
    const std::optional<VectorPair> chord = v_.chord();
    int first_spine = -1;  // the lowest observed joint of spine, chest, upper chest
    for (int j : {kSpine, kChest, kUpperChest})
      if (first_spine < 0 && o_.spine && v_.between(kPelvis, j)) first_spine = j;
    const std::optional<VectorPair> up =
        first_spine >= 0 ? v_.between(kPelvis, first_spine) : chord;
    if (hips && up) {
      if (std::optional<Quaterniond> q = symmetric_rotation(*hips, *up)) set(kPelvis, *q);
    }
    if (!set_[kPelvis]) {
      if (hips)
        set(kPelvis, Quaterniond::FromTwoVectors(hips->rest, hips->seen));
      else if (up)
        set(kPelvis, Quaterniond::FromTwoVectors(up->rest, up->seen));
      else
        unaligned_.push_back(kPelvis);
    }
    // Upper chest: the shoulder line and a clip's upper chest -> neck fitted together, else the
    // shoulder line exactly, rolled by the chord.
    const std::optional<VectorPair> shoulders = v_.between(lm::kRightShoulder, lm::kLeftShoulder);
    const std::optional<VectorPair> to_neck =
        o_.spine ? v_.between(kUpperChest, kNeck) : std::nullopt;
    if (shoulders && to_neck)
      if (std::optional<Quaterniond> q = symmetric_rotation(*shoulders, *to_neck))
        set(kUpperChest, *q);
    if (!set_[kUpperChest]) two_vector_or_arc(kUpperChest, shoulders, chord);
    if (set_[kUpperChest]) {
      const Quaterniond pelvis = set_[kPelvis] ? world_[kPelvis] : Quaterniond::Identity();
      if (o_.spine) {
        // The turn from the hips' frame to the shoulders' spread evenly over the chain, then
        // (without observed spine joints) the chain turned about the pelvis so that the
        // shoulders' midpoint lies on the observed chord.
        const Quaterniond rel = (pelvis.conjugate() * world_[kUpperChest]).normalized();
        const Quaterniond id = Quaterniond::Identity();
        set(kSpine, pelvis * id.slerp(1.0 / 3.0, rel));
        set(kChest, pelvis * id.slerp(2.0 / 3.0, rel));
        if (chord && first_spine < 0) {
          const auto& r = v_.rest;
          const Vector3d posed = world_[kPelvis] * (r[kSpine] - r[kPelvis]) +
                                 world_[kSpine] * (r[kChest] - r[kSpine]) +
                                 world_[kChest] * (r[kUpperChest] - r[kChest]) +
                                 world_[kUpperChest] * (v_.shoulders_rest() - r[kUpperChest]);
          const Quaterniond c = Quaterniond::FromTwoVectors(posed, chord->seen);
          for (int j : {kPelvis, kSpine, kChest, kUpperChest})
            if (set_[j]) set(j, c * world_[j]);
        }
      } else {
        set(kSpine, pelvis);  // one rigid trunk: spine and chest stay straight
        set(kChest, pelvis);
      }
    }
    // Head: ear line, rolled by the ears -> nose direction.
    std::optional<VectorPair> ears = v_.between(lm::kRightEar, lm::kLeftEar);
    std::optional<VectorPair> face;
    if (v_.seen[lm::kNose] && v_.seen[lm::kLeftEar] && v_.seen[lm::kRightEar])
      face = v_.checked(
          {v_.rest[lm::kNose] - 0.5 * (v_.rest[lm::kLeftEar] + v_.rest[lm::kRightEar]),
           *v_.seen[lm::kNose] - 0.5 * (*v_.seen[lm::kLeftEar] + *v_.seen[lm::kRightEar])});
    // Neck: with a spine, half way from the upper chest to the head (then pointed at the head,
    // below); without, the shoulder line rolled by the nose (the neck -> nose bone of the tree
    // set points as observed).
    if (o_.spine) {
      two_vector_or_arc(kHeadJoint, ears, face);
      if (set_[kUpperChest] && set_[kHeadJoint])
        set(kNeck, world_[kUpperChest].slerp(0.5, world_[kHeadJoint]));
      else if (set_[kUpperChest])
        set(kNeck, world_[kUpperChest]);
      point_chain();
    } else {
      two_vector_or_arc(kNeck, shoulders, v_.from_shoulders(0));
      two_vector_or_arc(kHeadJoint, ears, face);
    }
  }

  // Points the spine chain's bones at its observed joints: for each two consecutive observed
  // points of (pelvis, spine, chest, upper chest, neck, head) the rig joints between them turn
  // together (a shortest arc, about the lower one) so that the posed direction between the two
  // points is the observed one. The pelvis is not turned (it has its fit above): from it, the
  // joints above turn about the spine joint so that the upper point lands on the observed ray
  // from the pelvis. The neck and head fall back to the landmarks
  // (neck_point, head_point); without an observed spine joint (a video) the segment from the
  // pelvis is left to the chord fit above, and only the neck is pointed at the head.
  void point_chain() {
    std::array<std::optional<Vector3d>, kChain.size()> seen;
    for (std::size_t k = 0; k < kChain.size(); ++k) seen[k] = v_.seen[kChain[k]];
    const bool any_spine = seen[1] || seen[2] || seen[3];
    seen[4] = neck_point(v_.seen);
    seen[5] = head_point(v_.seen);
    std::size_t a = any_spine ? 0 : 4;
    for (std::size_t b = a + 1; b < kChain.size(); ++b) {
      if (!seen[a]) {
        a = b;
        continue;
      }
      if (!seen[b]) continue;
      const std::size_t first = std::max<std::size_t>(a, 1);
      bool all_set = set_[kPelvis] || first > a;
      Vector3d posed = Vector3d::Zero();
      for (std::size_t k = first; k < b; ++k) {
        all_set = all_set && set_[kChain[k]];
        posed += world_[kChain[k]] * (v_.rest[kChain[k + 1]] - v_.rest[kChain[k]]);
      }
      Vector3d target = *seen[b] - *seen[a];
      if (first > a && all_set) {
        // From the posed spine joint (p, relative to the pelvis) to the ray t * d, t > 0: the
        // point at the sub-chain's length from p nearest its current direction.
        const Vector3d p = world_[kChain[a]] * (v_.rest[kChain[first]] - v_.rest[kChain[a]]);
        const Vector3d d = target.normalized();
        const double dp = d.dot(p), disc = dp * dp - p.squaredNorm() + posed.squaredNorm();
        if (target.norm() > v_.seen_eps && disc >= 0) {
          const double root = std::sqrt(disc);
          const Vector3d near = (dp - root) * d - p, far = (dp + root) * d - p;
          const bool use_far = dp - root <= 0 || far.normalized().dot(posed.normalized()) >=
                                                     near.normalized().dot(posed.normalized());
          target = use_far ? far : near;
        }
      }
      if (all_set && first < b && posed.norm() > v_.rest_eps && target.norm() > v_.seen_eps) {
        const Quaterniond arc = Quaterniond::FromTwoVectors(posed, target);
        for (std::size_t k = first; k < b; ++k) set(kChain[k], arc * world_[kChain[k]]);
      }
      a = b;
    }
  }

  // Primary exactly with the secondary's roll; the shortest arc after the parent without a usable
  // secondary; unaligned without the primary.
  void two_vector_or_arc(int j, const std::optional<VectorPair>& primary,
                         const std::optional<VectorPair>& secondary) {
    if (!primary) {
      unaligned_.push_back(j);
      return;
    }
    if (secondary) {
      if (std::optional<Quaterniond> q = two_vector_rotation(*primary, *secondary)) {
        set(j, *q);
        return;
      }
    }
    set(j, shortest_arc_after(parent_world(j), *primary));
  }

  void solve_single(int j, const std::optional<VectorPair>& primary) {
    if (!primary) {
      unaligned_.push_back(j);
      return;
    }
    set(j, shortest_arc_after(parent_world(j), *primary));
  }

  void solve_limb(const Limb& limb) {
    const std::optional<VectorPair> upper = v_.between(limb.root, limb.mid);
    const std::optional<VectorPair> lower = v_.between(limb.mid, limb.end);
    std::optional<Vector3d> hinge_rest;  // the rig's hinge axis, rest upper-segment frame
    if (!upper) {
      unaligned_.push_back(limb.root);
    } else {
      const Quaterniond arc = shortest_arc_after(parent_world(limb.root), *upper);
      Quaterniond q = arc;
      if (o_.limb_roll && lower) {
        const double min_sin = std::sin(o_.roll_min_bend_deg / kDegPerRad);
        const double full_sin = std::sin(o_.roll_full_bend_deg / kDegPerRad);
        const Vector3d u_rest = upper->rest.normalized();
        const Vector3d a_rest =
            u_rest.cross(rest_bend_direction(upper->rest, lower->rest, limb.forward, full_sin))
                .normalized();
        hinge_rest = a_rest;
        const Vector3d u = upper->seen.normalized();
        const Vector3d f = lower->seen.normalized();
        const Vector3d p = f - f.dot(u) * u;  // the observed bend, |p| = sin(bend)
        const double bend_sin = p.norm();
        const double w = smoothstep(min_sin, full_sin, bend_sin);
        if (w > 0) {
          // Roll psi about u (on top of the shortest arc) such that the observed lower segment
          // is reachable from the rest one by a rotation about the rolled hinge: it must make
          // the same angle with the hinge as at rest, b(psi) . f = a_rest . f_rest, with
          // b(psi) the hinge after the roll. Of the two solutions, the one nearest the roll that
          // puts the rest bend direction onto the observed one (exact when the rest lower
          // segment lies in its hinge plane).
          const Vector3d b = arc * a_rest;  // perpendicular to u
          const Vector3d ub = u.cross(b);
          const double phi = std::atan2(ub.dot(f), b.dot(f));
          const double c = a_rest.dot(lower->rest.normalized());
          const double half = std::acos(std::clamp(c / bend_sin, -1.0, 1.0));
          const Vector3d target = u.cross(p / bend_sin);  // the hinge that maps bend to bend
          const double psi0 = std::atan2(u.dot(b.cross(target)), b.dot(target));
          double psi = phi + half;
          if (std::abs(std::remainder(phi - half - psi0, 2 * std::numbers::pi)) <
              std::abs(std::remainder(psi - psi0, 2 * std::numbers::pi)))
            psi = phi - half;
          const Quaterniond hinge = (Quaterniond(Eigen::AngleAxisd(psi, u)) * arc).normalized();
          q = w >= 1 ? hinge : arc.slerp(w, hinge);
        }
      }
      set(limb.root, q);
    }
    if (!lower) {
      unaligned_.push_back(limb.mid);
      return;
    }
    // Elbow / knee: a rotation about the hinge (as rolled above) that brings the rest lower
    // segment as near to the observed one as a hinge can, then the (usually zero) shortest arc
    // left. Without a hinge, or for a lower segment nearly along the hinge (not a hinge pose),
    // the shortest arc after the upper segment.
    const Quaterniond parent = parent_world(limb.mid);
    if (hinge_rest) {
      const Vector3d h = parent * *hinge_rest;
      const Vector3d g = parent * lower->rest.normalized();
      const Vector3d f = lower->seen.normalized();
      const Vector3d gp = g - g.dot(h) * h, fp = f - f.dot(h) * h;
      if (fp.norm() > 0.5 && gp.norm() > 0.5) {
        const double theta = std::atan2(h.dot(gp.cross(fp)), gp.dot(fp));
        const Quaterniond turned = Quaterniond(Eigen::AngleAxisd(theta, h)) * parent;
        set(limb.mid, shortest_arc_after(turned, *lower));
        return;
      }
    }
    set(limb.mid, shortest_arc_after(parent, *lower));
  }

  // A hand's knuckles, a foot's heel and toe (side 0 left, 1 right).
  static int pinky_of(int wrist) { return lm::kLeftPinky + (wrist - lm::kLeftWrist); }
  static int index_of(int wrist) { return lm::kLeftIndex + (wrist - lm::kLeftWrist); }
  static int heel_of(int ankle) { return lm::kLeftHeel + (ankle - lm::kLeftAnkle); }
  static int toe_of(int ankle) { return lm::kLeftFootIndex + (ankle - lm::kLeftAnkle); }

  std::optional<VectorPair> hand_primary(int wrist) const {
    const int pinky = pinky_of(wrist), index = index_of(wrist);
    if (v_.seen[wrist] && v_.seen[pinky] && v_.seen[index])
      return v_.checked({0.5 * (v_.rest[pinky] + v_.rest[index]) - v_.rest[wrist],
                         0.5 * (*v_.seen[pinky] + *v_.seen[index]) - *v_.seen[wrist]});
    if (std::optional<VectorPair> i = v_.between(wrist, index)) return i;
    return v_.between(wrist, pinky);
  }
  void solve_hand(int wrist) {
    const int pinky = pinky_of(wrist), index = index_of(wrist);
    two_vector_or_arc(wrist, hand_primary(wrist), v_.between(pinky, index));
  }

  std::optional<VectorPair> foot_primary(int ankle) const {
    if (std::optional<VectorPair> toe = v_.between(ankle, toe_of(ankle))) return toe;
    return v_.between(ankle, heel_of(ankle));  // heel only
  }
  void solve_foot(int ankle) {
    const std::optional<VectorPair> toe = v_.between(ankle, toe_of(ankle));
    if (toe)
      two_vector_or_arc(ankle, toe, v_.between(ankle, heel_of(ankle)));
    else
      two_vector_or_arc(ankle, foot_primary(ankle), std::nullopt);
  }

  const Vectors& v_;
  const RetargetOptions& o_;
  std::array<Quaterniond, kRigJointCount> world_;
  std::array<bool, kRigJointCount> set_;
  std::vector<int> unaligned_;
};

// The largest distance of any present point from the first present one (0 when none).
template <class Points>
double extent(const Points& points) {
  const Vector3d* first = nullptr;
  double e = 0;
  for (const auto& p : points) {
    if (!p) continue;
    if (!first)
      first = &*p;
    else
      e = std::max(e, (*p - *first).norm());
  }
  return e;
}

constexpr std::array<rig::JointPair, 8> kLimbBones = {{{lm::kLeftShoulder, lm::kLeftElbow},
                                                       {lm::kLeftElbow, lm::kLeftWrist},
                                                       {lm::kRightShoulder, lm::kRightElbow},
                                                       {lm::kRightElbow, lm::kRightWrist},
                                                       {lm::kLeftHip, lm::kLeftKnee},
                                                       {lm::kLeftKnee, lm::kLeftAnkle},
                                                       {lm::kRightHip, lm::kRightKnee},
                                                       {lm::kRightKnee, lm::kRightAnkle}}};

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

void collect_errors(const std::array<Vector3d, kRigJointCount>& rest, const rig::Pose& pose,
                    const ObservedJoints& observed, std::vector<double>& out) {
  const rig::PosedSkeleton posed = rig::forward_kinematics(rest, pose);
  for (const rig::JointPair& b : kLimbBones) {
    if (!observed[b.a] || !observed[b.b]) continue;
    const Vector3d seen = *observed[b.b] - *observed[b.a];
    const Vector3d rig_bone = posed.position[b.b] - posed.position[b.a];
    if (!(seen.norm() > 0) || !(rig_bone.norm() > 0)) continue;
    out.push_back(angle_deg(rig_bone, seen));
  }
}

void collect_torso_errors(const std::array<Vector3d, kRigJointCount>& rest, const rig::Pose& pose,
                          const ObservedJoints& observed, std::vector<double>& out) {
  const RigObserved seen = rig_observed(observed);
  std::optional<Vector3d> chest = seen[kChest];
  const std::optional<Vector3d> neck = neck_point(seen), head = head_point(seen);
  if (!chest && seen[kPelvis] && seen[lm::kLeftShoulder] && seen[lm::kRightShoulder])
    chest = 0.5 * *seen[kPelvis] + 0.25 * (*seen[lm::kLeftShoulder] + *seen[lm::kRightShoulder]);
  const std::array<std::optional<Vector3d>, 4> points = {seen[kPelvis], chest, neck, head};
  constexpr std::array<int, 4> kIds = {kPelvis, kChest, kNeck, kHeadJoint};
  const rig::PosedSkeleton posed = rig::forward_kinematics(rest, pose);
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    if (!points[k] || !points[k + 1]) continue;
    const Vector3d source = *points[k + 1] - *points[k];
    const Vector3d rig_bone = posed.position[kIds[k + 1]] - posed.position[kIds[k]];
    if (!(source.norm() > 0) || !(rig_bone.norm() > 0)) continue;
    out.push_back(angle_deg(rig_bone, source));
  }
}

BoneAngleStats stats_of(std::vector<double> errors) {
  BoneAngleStats s;
  s.bones = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  double sum = 0;
  for (double e : errors) sum += e;
  s.mean_deg = sum / static_cast<double>(errors.size());
  const auto rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(errors.size())));
  s.p95_deg = errors[std::max<std::size_t>(rank, 1) - 1];
  s.max_deg = errors.back();
  return s;
}

// Every frame's errors (collect_errors or collect_torso_errors) pooled into one set of figures.
using CollectFn = void (*)(const std::array<Vector3d, kRigJointCount>&, const rig::Pose&,
                           const ObservedJoints&, std::vector<double>&);
Result<BoneAngleStats> pooled_errors(const rig::Skeleton& rest, std::span<const rig::Pose> poses,
                                     std::span<const ObservedJoints> observed, CollectFn collect,
                                     const char* what) {
  if (poses.size() != observed.size())
    return usage_error(std::string(what) + ": " + std::to_string(poses.size()) + " poses but " +
                       std::to_string(observed.size()) + " observed frames");
  const std::array<Vector3d, kRigJointCount> rest_pos = rig::rig_joint_positions(rest);
  std::vector<double> errors;
  for (std::size_t t = 0; t < poses.size(); ++t) collect(rest_pos, poses[t], observed[t], errors);
  return stats_of(std::move(errors));
}

Quaterniond aligned(const Quaterniond& q, const Quaterniond& reference) {
  return q.dot(reference) < 0 ? Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

void smooth_poses(std::vector<rig::Pose>& poses, const RetargetOptions& o) {
  if (o.smoothing == RotationSmoothing::kNone || poses.size() < 2) return;
  if (o.smoothing == RotationSmoothing::kExponential) {
    for (std::size_t t = 1; t < poses.size(); ++t)
      for (int j = 0; j < kRigJointCount; ++j)
        poses[t].local[j] =
            poses[t - 1].local[j].slerp(o.smoothing_alpha, poses[t].local[j]).normalized();
    return;
  }
  const std::vector<rig::Pose> raw = poses;
  const auto n = static_cast<std::ptrdiff_t>(raw.size());
  const std::ptrdiff_t r = o.smoothing_radius;
  for (std::ptrdiff_t t = 0; t < n; ++t) {
    for (int j = 0; j < kRigJointCount; ++j) {
      const Quaterniond& centre = raw[t].local[j];
      Eigen::Vector4d sum = Eigen::Vector4d::Zero();
      for (std::ptrdiff_t s = std::max<std::ptrdiff_t>(0, t - r); s <= std::min(n - 1, t + r); ++s)
        sum += aligned(raw[s].local[j], centre).coeffs();
      if (sum.norm() > 0) poses[t].local[j] = Quaterniond(sum / sum.norm());
    }
  }
}

}  // namespace

Status RetargetOptions::validate() const {
  if (!std::isfinite(roll_min_bend_deg) || !std::isfinite(roll_full_bend_deg) ||
      !(roll_min_bend_deg >= 0) || !(roll_min_bend_deg < roll_full_bend_deg) ||
      !(roll_full_bend_deg <= 90))
    return usage_error("retarget options: roll bend thresholds must satisfy 0 <= min (" +
                       std::to_string(roll_min_bend_deg) + ") < full (" +
                       std::to_string(roll_full_bend_deg) + ") <= 90 degrees");
  if (!(smoothing_alpha > 0 && smoothing_alpha <= 1))
    return usage_error("retarget options: smoothing alpha " + std::to_string(smoothing_alpha) +
                       " is not in (0, 1]");
  if (smoothing_radius < 1)
    return usage_error("retarget options: smoothing radius " + std::to_string(smoothing_radius) +
                       " is below 1");
  return {};
}

Result<rig::Pose> retarget_frame(const rig::Skeleton& rest, const ObservedJoints& observed,
                                 const RetargetOptions& options, RetargetReport* report) {
  if (Status s = options.validate(); !s) return s;
  if (Status s = rest.validate(); !s) return usage_error("rest skeleton: " + s.message());
  for (int j = 0; j < kRigJointCount; ++j)
    if (observed[j] && !observed[j]->allFinite())
      return usage_error("observed joint " + std::to_string(j) + " (" + rig::joint_name(j) +
                         "): position is not finite");
  const std::array<Vector3d, kRigJointCount> rest_pos = rig::rig_joint_positions(rest);
  const RigObserved seen = rig_observed(observed);
  std::array<std::optional<Vector3d>, kRigJointCount> rest_opt;
  for (int j = 0; j < kRigJointCount; ++j) rest_opt[j] = rest_pos[j];
  const Vectors v{rest_pos, seen, 1e-9 * extent(rest_opt), 1e-9 * extent(seen)};
  FrameSolver solver(v, options);
  return solver.solve(report);
}

std::vector<rig::RotationCommand> pose_to_commands(const rig::Pose& pose) {
  const rig::JointTree& tree = rig::joint_tree();
  std::array<Quaterniond, kRigJointCount> world;
  std::vector<rig::RotationCommand> out;
  for (int k = 0; k < kRigJointCount; ++k) {
    const int j = tree.order[k];
    const int p = tree.parent[j];
    const Quaterniond parent = p < 0 ? Quaterniond::Identity() : world[p];
    world[j] = parent * pose.local[j].normalized();
    const Quaterniond& l = pose.local[j];
    if (l.w() == 1.0 && l.x() == 0.0 && l.y() == 0.0 && l.z() == 0.0) continue;
    // Applied to the rest pose after the parent's commands, a world command D on j sets
    // L_j = Q_p^-1 D Q_p; so D = Q_p L_j Q_p^-1.
    const Eigen::AngleAxisd d((parent * l * parent.conjugate()).normalized());
    if (!(d.angle() != 0.0)) continue;
    rig::RotationCommand c;
    c.joint = j;
    c.axis = d.axis().normalized();
    c.axis_name = 0;
    c.angle_deg = d.angle() * kDegPerRad;
    out.push_back(c);
  }
  return out;
}

Result<motion::Motion> retarget_sequence(const rig::Skeleton& rest,
                                      std::span<const ObservedJoints> frames, double fps,
                                      const RetargetOptions& options,
                                      std::vector<RetargetReport>* reports) {
  if (frames.empty()) return usage_error("retarget: no frames");
  if (!std::isfinite(fps) || !(fps > 0))
    return usage_error("retarget: fps " + std::to_string(fps) + " is not finite and > 0");
  if (Status s = options.validate(); !s) return s;
  std::vector<rig::Pose> poses;
  poses.reserve(frames.size());
  if (reports) reports->assign(frames.size(), {});
  for (std::size_t t = 0; t < frames.size(); ++t) {
    Result<rig::Pose> p =
        retarget_frame(rest, frames[t], options, reports ? &(*reports)[t] : nullptr);
    if (!p) return usage_error("frame " + std::to_string(t) + ": " + p.status().message());
    poses.push_back(*p);
  }
  smooth_poses(poses, options);
  motion::Motion motion;
  motion.fps = fps;
  motion.frames.reserve(poses.size());
  for (const rig::Pose& p : poses) motion.frames.push_back({pose_to_commands(p)});
  return motion;
}

BoneAngleStats bone_angle_errors(const rig::Skeleton& rest, const rig::Pose& pose,
                                 const ObservedJoints& observed) {
  std::vector<double> errors;
  collect_errors(rig::rig_joint_positions(rest), pose, observed, errors);
  return stats_of(std::move(errors));
}

Result<BoneAngleStats> bone_angle_errors(const rig::Skeleton& rest,
                                         std::span<const rig::Pose> poses,
                                         std::span<const ObservedJoints> observed) {
  return pooled_errors(rest, poses, observed, collect_errors, "bone_angle_errors");
}

Result<BoneAngleStats> torso_angle_errors(const rig::Skeleton& rest,
                                          std::span<const rig::Pose> poses,
                                          std::span<const ObservedJoints> observed) {
  return pooled_errors(rest, poses, observed, collect_torso_errors, "torso_angle_errors");
}

}  // namespace splatrig::motion
