// splatrig/rig/rig_dir.h — the rig directory (RIG/) and segmentation colours.
//
// RIG/rig.json      {"format": "splatrig.rig/1", "avatar": "avatar.ply", "skeleton":
//                    "skeleton.json", "binding": "binding.bin", "alignment": {"scale", "rotation"
//                    (3 rows), "translation"}, "bone_set": "tree", "bones": B, "gaussians": N,
//                    "unbound": U}
// RIG/avatar.ply     the aligned avatar (io/splat_file.h), rig frame
// RIG/skeleton.json  skeleton.h JSON
// RIG/binding.bin    binding.h binary
// RIG/weights.bin    skin_weights.h binary, optional (rig.json "weights": "weights.bin")
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/core/status.h"
#include "splatrig/core/transform.h"
#include "splatrig/io/image.h"
#include "splatrig/rig/attachment.h"
#include "splatrig/rig/binding.h"
#include "splatrig/rig/skeleton.h"
#include "splatrig/rig/skin_weights.h"

namespace splatrig::rig {

struct RigData {
  GaussianCloud avatar;  // aligned, in the rig frame
  Skeleton skeleton;
  Binding binding;       // binding.size() == avatar.size()
  Similarity alignment;  // the transform that was applied to the original avatar (record only)
  // Smooth skin weights (same Gaussians, same bone set), or empty: the hard binding only.
  std::optional<SkinWeights> weights;
  // Not written: per Gaussian the body parts contact-aware binding ruled out and the rigid bit
  // of attachments (contact_binding.h), which smooth_weights() needs; empty after a plain
  // nearest-bone binding or when read back.
  std::vector<std::uint8_t> ruled_out;
  // Gaussians attached rigidly to joints (attachment.h), recorded in rig.json "attachments":
  // {"kind", "joint", "joint_name", "gaussians", and "attach" (the --attach text) for spheres
  // and boxes, "indices" (and "source") for index lists and detected props}. Not read back.
  std::vector<Attachment> attachments;
};

// Writes the four files into dir (created if missing; existing files replaced). Each file is
// written atomically; rig.json last, so a directory without rig.json is incomplete. usage_error
// when binding and avatar sizes disagree or a part is invalid; kWriteFailed naming the file.
Status write_rig_dir(const RigData& rig, const std::string& dir);

// Reads and cross-checks a rig directory: rig.json's format and fields, each file present and
// readable (kUnreadable naming it), the binding's Gaussian count against the avatar's and
// rig.json's, bone set and bone count against rig.json. kBadFormat naming the file.
Result<RigData> read_rig_dir(const std::string& dir);

// kUsage naming dir unless it can take a rig: missing, empty, or an existing rig (has rig.json).
// "out/rig/" names the same directory as "out/rig".
Status check_rig_dir_output(const std::string& dir);

// Writes a rig directory all or nothing: the rig files (write_rig_dir) plus the `images` (file
// name -> image, e.g. segmentation.png or report/view_00.png) and `texts` (file name -> contents,
// e.g. report/report.html) go to a hidden temporary directory next to `dir`, which then becomes
// `dir` (a rename) or, when `dir` already holds a rig or is empty, has its files moved into `dir`
// one by one, rig.json last (an old weights.bin the new rig lacks is removed, and an old report/
// when the new rig brings one). Errors: check_rig_dir_output's; kWriteFailed naming the file. A
// failure leaves no temporary directory behind.
Status write_rig_dir_atomic(const RigData& rig, const std::string& dir,
                            const std::vector<std::pair<std::string, io::Image>>& images = {},
                            const std::vector<std::pair<std::string, std::string>>& texts = {});

// A distinct colour per bone (sRGB in [0,1], well-spread hues, deterministic), grey for unbound.
std::array<float, 3> bone_colour(std::uint32_t bone);
std::array<float, 3> unbound_colour();

// Gaussian i shows the flat colour rgb (sRGB in [0, 1]): sh_dc = (rgb - 0.5) / 0.28209479.
// Its sh_rest is left as it is (the pictures below zero the whole array once). i < size().
void paint_flat_colour(GaussianCloud& cloud, std::size_t i, const std::array<float, 3>& rgb);

// A copy of cloud to paint for a picture: all but the SH above band 0 (sh_degree 0), which the
// painters zero anyway; a flat colour renders the same from it, bit for bit, and neither the
// copy nor the render touches the higher bands.
GaussianCloud paint_copy(const GaussianCloud& cloud);

// Recolours the cloud for a segmentation render: sh_dc set so that the colour is bone_colour()
// (f_dc = (rgb - 0.5) / 0.28209479), sh_rest zeroed (view-independent). usage_error when the
// sizes disagree.
Status paint_segmentation(GaussianCloud& cloud, const Binding& binding);

}  // namespace splatrig::rig
