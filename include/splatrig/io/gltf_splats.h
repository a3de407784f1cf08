// splatrig/io/gltf_splats.h — Gaussian splats in glTF 2.0 (.glb, .gltf) with the Khronos
// extension KHR_gaussian_splatting (release candidate, KhronosGroup/glTF
// extensions/2.0/Khronos/KHR_gaussian_splatting): each splat field is a POINTS primitive whose
// primitive extension object holds "kernel" ("ellipse") and "colorSpace", with attributes
//   POSITION                                   VEC3  float
//   KHR_gaussian_splatting:ROTATION            VEC4  unit quaternion, x y z w (glTF order)
//   KHR_gaussian_splatting:SCALE               VEC3  linear standard deviations (not log)
//   KHR_gaussian_splatting:OPACITY             SCALAR linear 0..1 (after the sigmoid)
//   KHR_gaussian_splatting:SH_DEGREE_l_COEF_n  VEC3  raw SH coefficients (RGB), n = 0..2l by m
//                                              from -l to l; degree 0 required, degrees
//                                              complete and without gaps
//   COLOR_0 (optional fallback)                VEC4  diffuse colour and opacity
// glTF is +y up, as the rig frame is; positions are written as the cloud has them.
//
// Written (write_gltf_splats, streamed by io/gltf_writer.h): one node, one mesh, one primitive;
// every attribute float except COLOR_0; the SH coefficients of degrees 1..3 interleaved in one
// buffer view (byteStride 12 K for K coefficients, as the cloud holds them) with one accessor
// each; COLOR_0 (unsigned bytes, normalised: round((0.5 + C0 f_dc) 255) clamped, sigmoid(opacity)
// 255, as splat-transform writes it); kernel "ellipse", colorSpace "srgb_rec709_display",
// projection "perspective", sortingMethod "cameraDistance"; "KHR_gaussian_splatting" in
// extensionsUsed; asset.generator "splatrig", asset.extras.format "splatrig.gltf_splats/1".
// Float32 round trip (ply -> glb -> ply): positions and SH bit-exact; rotations normalised
// (the same rotation, unit length); scales exp then log and opacities sigmoid then logit, each
// within a few float32 ulps (opacity logits beyond +-16 saturate: sigmoid rounds to 1).
#pragma once

#include <cstddef>
#include <cstdio>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "splatrig/core/gaussian_cloud.h"
#include "splatrig/io/gltf_document.h"
#include "splatrig/io/gltf_writer.h"

namespace splatrig::io {

// Decodes every KHR_gaussian_splatting primitive reachable from the default scene (else from
// every node; else every mesh, untransformed) and not hidden (KHR_node_visibility), each through
// its node's world transform, which must be a similarity (rotation, positive uniform scale,
// translation: the Gaussians and their SH are transformed exactly). Several primitives are
// concatenated in node order (at the lowest SH degree among them). Untrusted input is safe
// (gltf_document.h). Errors are kBadFormat naming `source` and what is wrong: no splat primitive, a
// primitive not POINTS, an unknown kernel, a missing or misshapen attribute (float, or normalised
// 8/16-bit integers as quantized writers store rotations, scales and opacities), counts that
// disagree, a negative scale, an opacity outside 0..1, a zero quaternion, a node transform that is
// not a similarity. warnings (optional): e.g. colours in a linear colour space. fields (optional):
// the file's own facts, name and value: "generator", "splat_primitives", "kernel", "color_space",
// "extensions_used".
Result<GaussianCloud> read_gltf_splats(
    std::span<const std::byte> bytes, const std::string& source, const std::string& base_dir,
    std::vector<std::string>* warnings = nullptr,
    std::vector<std::pair<std::string, std::string>>* fields = nullptr);

// Encodes the cloud (must validate(); non-finite values refused with kUsage naming the Gaussian)
// as GLB (binary) or as .gltf JSON with its buffer embedded (a data URI). Written from the
// stream's current position; kWriteFailed when a write fails.
Status write_gltf_splats(const GaussianCloud& cloud, std::FILE* out, bool binary);

// Adds the cloud to w as one KHR_gaussian_splatting POINTS primitive of a new mesh named `name`
// (and the extension to extensionsUsed); returns the mesh's index. The cloud is read when w
// writes, so it must outlive w.write() unchanged. Non-finite values: kUsage naming the Gaussian
// (positions and SH here; rotations, scales and opacities when w writes). For writers that place
// splats in their own nodes (the avatar export).
Result<int> gltf_add_splats(GltfWriter& w, const GaussianCloud& cloud, const std::string& name);

}  // namespace splatrig::io
