// Private to rig: outward surface normals for a Gaussian cloud (contact-aware binding).
//
// A flat Gaussian's thinnest axis is its surface normal up to sign, and a trained 3DGS cloud
// gives either sign. Where two parts touch the sign is what tells them apart: the skin of a
// thigh beside a resting hand faces the hand (its outward normal points at the hand's bone), a
// flank faces the arm hanging against it, the inside of the arm faces the flank.
//   1. open_side(): a voxel grid of the cloud (each flat Gaussian marks the cells its disc
//      covers); the empty cells reachable from the grid's border are the open air. A Gaussian
//      whose normal's line reaches the air one cell or two out on one side only points that way.
//   2. orient_normals(): the others take the sign of their surface patch. Along the surface
//      graph's joins (surface_graph.h) neighbours take agreeing signs (a parity union-find over
//      the joins in a fixed order; a join that would close an inconsistent loop is skipped), and
//      each patch takes the sign its members vote for: those of step 1 with their sign, the
//      others with a small weight for their hint (how far the normal points away from the
//      Gaussian's nearest bone, in [-1, 1]). A patch is `sure` where at least kSureVotes of its
//      members saw the air and kSureAgreement of their votes agree: two surfaces pressed
//      together (a palm on a thigh) can join into one patch with the wrong sign for one of them,
//      and their step-1 votes then disagree.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "surface_graph.h"

namespace splatrig::rig::detail {

inline constexpr double kSureVotes = 3;
inline constexpr double kSureAgreement = 0.8;

// Per Gaussian which way its normal's line leaves the body into the open air: +1 along the
// normal, -1 against it, 0 where that cannot be told (both ways or neither) or not flat.
// pos, normal [N, 3]; flat [N]; disc_radius [N], metres (the radius each flat Gaussian marks
// around its centre in its plane). Returns all 0 for a grid over 2^28 cells. The same for every
// thread count (0: all).
std::vector<std::int8_t> open_side(std::span<const float> pos, std::span<const float> normal,
                                   std::span<const std::uint8_t> flat,
                                   std::span<const float> disc_radius, float voxel_m,
                                   int thread_count = 0);

// Flips normal[3i..3i+2] of the flat Gaussians to point outwards (steps 1 and 2); returns how
// many were flipped. open [N] from open_side, hint [N]. sure [N] (written): 1 where the sign is
// known (step 1, or a sure patch). Deterministic.
std::size_t orient_normals(const SurfaceGraph& graph, std::span<float> normal,
                           std::span<const std::uint8_t> flat, std::span<const std::int8_t> open,
                           std::span<const float> hint, std::vector<std::uint8_t>& sure);

}  // namespace splatrig::rig::detail
