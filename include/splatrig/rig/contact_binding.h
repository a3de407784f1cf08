// splatrig/rig/contact_binding.h — binding that stays right where body parts touch.
//
// Nearest-bone binding (binding.h) measures a Gaussian's distance to each bone's line segment.
// A wide torso is not a line: with the arms hanging against it, its flanks are nearer to the
// upper arms' bones than to the spine, and go up with the arms; thighs together trade inner-thigh
// skin; a hand resting on the thigh takes the thigh's side with it. The Gaussians themselves say
// which surface they lie on:
//   1. Part model: every bone gets a cross-section radius field (part_model.h) fitted from the
//      cloud; each Gaussian's cost for a bone is its distance to that modelled surface plus a
//      term for a normal (its thinnest axis) across it, or facing_m where its outward normal
//      points at the bone: that skin faces the part from outside (a thigh's side beside a
//      resting hand, a flank under the arm, the inside of the arm against the flank). The
//      normals are first turned to point outwards (normal_orientation.h: the open air around
//      the cloud, then surface patches), so the sign a trained cloud gives them does not
//      matter; where their sign stays unsure, the facing term is not used. For two rival body
//      parts (body_regions.h: torso, arms, legs) a Gaussian that one part explains better than
//      the other by more than margin_m rules the other out, except within junction_m of the
//      joint where a limb meets the torso (there the joint decides, as before). The models are
//      refitted from the parts found, `iterations` times.
//   2. Surface patches (surface_graph.h): flat Gaussians joined to neighbours in their tangent
//      plane with agreeing normals and colours, cut where the limbs meet the torso. Two touching
//      parts share few joins. In a patch of at least kMinPatch Gaussians where one part holds at
//      least patch_share, the Gaussians of its rival parts go to it; to the torso only where
//      the part model does not explain them better by more than margin_m (a patch can run from
//      the flank round a closed armpit's fold onto the arm).
//   3. Each Gaussian is bound to its nearest bone among the parts not ruled out; `ruled_out`
//      keeps, per Gaussian, the ruled-out parts, so that smooth weights do not blend into them
//      at a joint (skin_weights.h). Not on a seam: within twice junction_m of where a limb
//      meets the torso, around the limb's first quarter, the skin joins and still blends,
//      unless the limb is an arm hanging within 40 degrees of straight down (its armpit is
//      closed: skin there touches). Wherever nothing is ruled out, weights are as before.
//   4. Props: a surface patch (step 2) of which at least prop_min_share (and kMinProp) lie
//      farther than prop_gap_m from every modelled body surface, within prop_touch_m of a
//      hand's bones, at most prop_max_extent_m across and reaching more than 1.25 palm lengths
//      from the wrist, is something held: its unexplained Gaussians and those bound to the
//      hand become a detected attachment (attachment.h), rigid with that hand.
// Attachments (attachment.h) bind chosen Gaussians rigidly to a joint on top of this.
// A cloud with too few flat Gaussians (min_flat_fraction; e.g. all isotropic) has no normals to
// use: nearest-bone binding is returned and normals_used says so.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/attachment.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/body_regions.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::rig {

// Bit 7 of a ruled_out mask: the Gaussian is attached rigidly (no blending at all).
inline constexpr std::uint8_t kRigidBit = 0x80;

struct ContactBindOptions {
  // false: nearest-bone binding only (binding.h), as `--binding nearest` asks; the result then
  // has an all-zero ruled_out mask and nothing else.
  bool contact_aware = true;
  // > 0: farther than this past every bone's thickness (the median distance of its Gaussians)
  // stays unbound (binding.h bind_within_reach)
  float max_distance_m = 0.25f;
  // Lengths below are for a person of 1.75 m; they scale with the skeleton's height.
  float margin_m = 0.01f;
  float junction_m = 0.08f;
  float normal_weight_m = 0.02f;
  float facing_m = 0.02f;    // a surface facing a part from outside (step 1)
  int iterations = 3;        // 1..8 part-model fits
  bool patches = true;       // step 2
  float patch_share = 0.8f;  // (0.5, 1]
  float min_flat_fraction = 0.2f;
  std::size_t max_fit_samples = 250000;  // the models are fitted from at most this many
  bool detect_props = true;              // step 4
  float prop_gap_m = 0.03f;
  float prop_touch_m = 0.06f;
  float prop_min_share = 0.2f;
  float prop_max_extent_m = 0.6f;
  int thread_count = 0;
};

inline constexpr std::size_t kMinPatch = 50;
inline constexpr std::size_t kMinProp = 100;

struct ContactBinding {
  Binding binding;
  // [N] bit region_bit(p): region p was ruled out and the Gaussian must not blend into it
  // (see 3.); kRigidBit: attached rigidly.
  std::vector<std::uint8_t> ruled_out;
  std::size_t reached = 0;   // beyond max_distance_m but within a bone's reach (bind_within_reach)
  std::size_t changed = 0;   // bound to another body part than nearest-bone binding would
  std::size_t by_model = 0;  // ... of which by the part model (step 1)
  std::size_t by_patch = 0;  // ... moved by a surface patch's vote (step 2)
  std::vector<Attachment> props;  // detected (step 4), applied to binding and ruled_out
  bool contact_aware = true;      // as asked (ContactBindOptions::contact_aware)
  bool normals_used = true;
  double flat_fraction = 0;  // Gaussians with a usable normal
  std::size_t flipped = 0;   // normals turned to point outwards (normal_orientation.h)
  std::size_t open_air = 0;  // ... of which the open air told the sign
  std::size_t oriented = 0;  // ... sure of their sign (the open air or a sure patch)
  double scale = 1;          // the skeleton's height / 1.75 m
  // Wall time of the steps, ms: nearest-bone binding (with the reach), normals, the surface
  // graph (with the thicknesses and cut disks), orienting the normals, fitting the part model,
  // deciding every Gaussian; model_ms is graph to decide, patch_ms the patches and props.
  double nearest_ms = 0, normals_ms = 0, graph_ms = 0, orient_ms = 0, fit_ms = 0, decide_ms = 0;
  double model_ms = 0, patch_ms = 0;
};

// Thinnest axis of every Gaussian ([N, 3], unit) and whether it is usable ([N]: the smallest
// scale at most 0.4 of the middle one, a finite unit quaternion).
void gaussian_normals(const GaussianCloud& cloud, std::vector<float>& normal,
                      std::vector<std::uint8_t>& flat);

// The skeleton's height (head to feet along +y, from the nose, eyes and heels/foot indices),
// metres; 1.75 when it cannot be told.
double skeleton_height(const Skeleton& skeleton);

// Contact-aware binding of a cloud in the skeleton's (rig) frame. usage_error on bad options or
// inputs (as bind_gaussians); deterministic and byte-identical for every thread count.
Result<ContactBinding> bind_contact_aware(const GaussianCloud& cloud, const Skeleton& skeleton,
                                          BoneSet set, const ContactBindOptions& options = {});

}  // namespace splatrig::rig
