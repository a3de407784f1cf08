// splatrig/rig/attachment.h — Gaussians bound rigidly to a joint: props held in a hand.
//
// A helmet, a bag or a phone held in a hand is not skin: it must move with the hand alone. An
// attachment names a selection of Gaussians and a joint; binding puts every selected Gaussian on
// a bone that joint carries (a joint that carries none, a fingertip or a face point, gives its
// parent's) with weight 1 and no blending (kRigidBit in the ruled-out mask, contact_binding.h).
// The specification, as `bind/rig --attach SPEC` takes it:
//   X,Y,Z,R:JOINT              a sphere, rig-frame metres
//   X0,Y0,Z0,X1,Y1,Z1:JOINT    a box, two opposite corners
//   FILE:JOINT                 a text file of Gaussian indices (the avatar's order), separated
//                              by whitespace or commas; '#' starts a comment
// JOINT is an id 0..40 or a name (skeleton.h). The rig directory records the attachments
// (rig.json "attachments", index lists copied into the directory) so the rig can be rebuilt.
// Detected props (contact binding: a compact cluster of Gaussians that no body part explains,
// touching a hand) are attachments too, with kind kDetected.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/rig/binding.h"

namespace splatrig::rig {

struct Attachment {
  enum class Kind { kSphere, kBox, kIndices, kDetected };
  Kind kind = Kind::kSphere;
  std::array<double, 4> sphere{};      // x, y, z, r
  std::array<double, 6> box{};         // min corner, max corner (sorted)
  std::vector<std::uint32_t> indices;  // kIndices and kDetected: sorted, unique
  std::string source;                  // kIndices: the file it was read from
  int joint = 0;                       // 0..40
  std::size_t gaussians = 0;           // selected, once applied
};

// Parses a specification (above); reads the index file of FILE:JOINT. kUsage naming the spec:
// no ':JOINT', an unknown joint, a negative radius, not-finite numbers, a box of zero volume,
// 1..3 or 5 numbers; kUnreadable for a missing file; kBadFormat naming the file and line for a
// token that is not an index.
Result<Attachment> parse_attachment(std::string_view spec);

// An index list's text (above; untrusted input): sorted, unique indices. kBadFormat naming
// source_name and the line for a token that is not an index in 0..2^32-2.
Result<std::vector<std::uint32_t>> parse_attachment_indices(std::string_view text,
                                                            const std::string& source_name);

// The specification text that parse_attachment() reads back (an index list as FILE:JOINT with
// the given file name).
std::string attachment_spec(const Attachment& a, const std::string& index_file = "");

// The tree bone the joint's Gaussians follow: the first bone of `set` carried by the joint, or
// by its nearest ancestor that carries one. -1 if none (cannot happen for the bone sets here).
int attachment_bone(int joint, BoneSet set);

// The Gaussians an attachment selects, ascending (an index list as given, indices >= N
// dropped).
std::vector<std::uint32_t> selected_gaussians(const Attachment& a, const GaussianCloud& cloud);

// Applies the attachments in order to a binding of `cloud` (rig frame): selected Gaussians go to
// attachment_bone() and get kRigidBit in ruled_out ([N], resized if empty). Fills each
// attachment's `gaussians`. kUsage naming the attachment: it selects no Gaussian, an index is
// not below N, or two attachments select the same Gaussian (naming both and the Gaussian).
Status apply_attachments(std::vector<Attachment>& attachments, const GaussianCloud& cloud,
                         Binding& binding, std::vector<std::uint8_t>& ruled_out);

}  // namespace splatrig::rig
