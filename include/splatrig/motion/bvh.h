// splatrig/motion/bvh.h — Biovision hierarchy (BVH) motion capture: reader, forward kinematics
// in the file's own frame, and the mapping of its joints onto MediaPipe's 33 landmarks.
//
// A BVH file is a HIERARCHY section (ROOT / JOINT / End Site blocks, each with an OFFSET from its
// parent and an optional CHANNELS list) followed by a MOTION section ("Frames: N",
// "Frame Time: T", then N lines of numbers, one value per channel in hierarchy order).
// Everything here stays in the file's frame and units (the CMU files in ../shared are y-up in
// CMU's scaled units, ankle to head joint ~24 units; the MakeHuman exports are z-up, Blender's
// frame, ankle to head joint ~15 units); converting to the rig frame is the retargeter's job.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/rig/skeleton.h"

namespace splatrig::motion {

enum class BvhChannel : std::uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation,
};

// "Xposition", ..., "Zrotation".
const char* bvh_channel_name(BvhChannel channel);

struct BvhJoint {
  std::string name;  // as in the file; an End Site is named "<parent name>_End"
  int parent = -1;   // index into BvhClip::joints, -1 for a ROOT
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // from the parent, file units
  std::vector<BvhChannel> channels;                  // in file order (each at most once)
  bool end_site = false;                             // "End Site": no channels, no children
  int first_channel = 0;  // column of channels[0] in a frame row of BvhClip::values
};

struct BvhClip {
  std::vector<BvhJoint> joints;  // depth-first as in the file: every parent precedes its children
  double frame_time_s = 0;       // > 0, finite
  int frame_count = 0;           // >= 1
  int channel_count = 0;         // total channels over all joints (the row length of values)
  std::vector<double> values;    // [frame_count, channel_count], degrees and file units, finite
  std::string source_name;       // as given to parse_bvh, for messages

  const double* frame(int f) const { return values.data() + std::size_t(f) * channel_count; }
};

// Limits on untrusted input, beyond "the numbers must be in the text": parse_bvh refuses more
// joints than this, and any number (offset, channel value) with a larger magnitude, so that
// forward kinematics stays finite.
inline constexpr int kBvhMaxJoints = 4096;
inline constexpr double kBvhMaxAbsValue = 1e7;

// Parses BVH text. Safe for untrusted input: every count is checked against the text that is
// left before anything is allocated, truncated text and trailing junk are rejected, NaN and inf
// are rejected. Errors are kBadFormat, named by source_name, with the line:
// "walk.bvh: line 212: expected 96 numbers, found 95". Accepts LF or CRLF line ends, channels
// in any order on any joint, several ROOTs. Each frame must sit on one line.
Result<BvhClip> parse_bvh(std::string_view text, const std::string& source_name);
// Reads and parses a file: kUnreadable when it cannot be read, else as parse_bvh.
Result<BvhClip> read_bvh(const std::string& path);

// World positions of every joint (End Sites included) at frame (0 <= frame < frame_count,
// asserted in debug builds), in the file's frame and units; [joints.size()].
//
// Convention (Biovision; see J. Thingvold's "Biovision BVH" notes,
// research.cs.wisc.edu/graphics/Courses/cs-838-1999/Jeff/BVH, and the aesop-mgf "BVH File Format
// and Transformations" notes): a joint's local transform is T · R, where T translates by its
// OFFSET and R is the product of its rotation channels in the order they are listed ("Zrotation
// Xrotation Yrotation" gives R = Rz · Rx · Ry, angles in degrees, right-handed about the file's
// axes), acting on the column vector of a child's offset. A joint's own rotation moves its
// descendants, never itself. Position channels: on a ROOT they give the root's position directly
// (they replace the OFFSET component, as Blender's importer reads them — most files have a zero
// root OFFSET, where replacing and adding agree); on any other joint they are added to the OFFSET
// (MakeHuman exports write ~0 there).
std::vector<Eigen::Vector3d> bvh_world_positions(const BvhClip& clip, int frame);

// The BVH joint standing for each rig joint, or -1: MediaPipe's landmarks 0..32, and of the
// rig's own joints the spine chain and head (spine 35, chest 36, upper chest 37, neck 34, head
// 38). The pelvis (33) is never mapped (the rig's pelvis is the hips' midpoint), nor are the
// clavicles (39, 40: the skeletons that have them disagree on where they start).
struct BvhMapping {
  std::array<int, rig::kRigJointCount> joint{};  // BVH joint index (never an End Site) or -1
};

// Positions by rig joint id (landmarks 0..32, mapped spine joints 34..38), nullopt where unmapped.
using MappedPositions = std::array<std::optional<Eigen::Vector3d>, rig::kRigJointCount>;

// Maps BVH joints to MediaPipe ids. Built-in name tables cover CMU (LeftUpLeg, LeftLeg, LeftFoot,
// LeftToeBase, LeftArm, LeftForeArm, LeftHand, LFingers/LeftFingerBase, Head), the CMU variant
// (LeftHip, LeftKnee, LeftAnkle, LeftToe, LeftShoulder, LeftElbow, LeftWrist; where both
// LeftShoulder and LeftArm exist, LeftShoulder is the clavicle and LeftArm is 11), Mixamo
// (any "prefix:" such as "mixamorig:" is ignored), MakeHuman (upperleg01.L, lowerleg01.L, foot.L,
// toe1-1.L, upperarm01.L, lowerarm01.L, wrist.L, finger*-*.L, head, eye.L) and SMPL-like L_Hip...
// Names compare case-insensitively, ignoring '_', '-', '.', ' '. The heels (29, 30) and most face
// points have no BVH joint and stay -1. The spine chain is read by the skeleton's convention, told
// by a name only it has: Mixamo (Spine, Spine1, Spine2, Neck, Head), VRM humanoid (spine, chest,
// upperChest, neck, head), SMPL (Spine1..3, Neck, Head), CMU's ASF names (chest = upperback,
// upper chest = thorax, neck = lowerneck, head) and BVH exports (LowerBack, Spine, Spine1, Neck,
// Neck1, Head: chest = Spine, upper chest = Spine1, neck = Neck1; or lowerback, Chest, Chest2,
// lowerneck, Neck, Head: chest = Chest, upper chest = Chest2), MakeHuman (chest = spine02, upper
// chest = spine01, neck01, head). The rig's spine joint moves rigidly with the pelvis, so only a
// skeleton whose lowest spine joint does (Mixamo, VRM, SMPL) maps it; the upper chest is the
// clavicles' parent, as in the rig.
//
// user_map_json_path (optional, "" for none): {"format": "splatrig.bvh_map/1", "joints":
// {"left_hip": "MyLeftThigh", "left_heel": null, "chest": "Torso2", ...}} — MediaPipe joint
// names, or the spine chain's (spine, chest, upper_chest, neck, head, or their VRM / Mixamo
// names), to BVH joint names (exact, else compared as above), null to leave one unmapped; it
// overrides the built-in guess. Its errors: kUnreadable (cannot read), kBadFormat naming the file and key.
//
// The core joints (shoulders, elbows, wrists 11-16; hips, knees, ankles 23-28) must all be
// mapped, else kBadFormat naming the missing MediaPipe joints and the unrecognised BVH joints,
// and suggesting --map map.json.
Result<BvhMapping> map_bvh_joints(const BvhClip& clip, const std::string& user_map_json_path = "");

// The same for any named skeleton: names[i] a joint's name, eligible[i] whether it may stand for
// a landmark; kind ("BVH", "glTF") and source_name name it in messages.
Result<BvhMapping> map_named_joints(std::span<const std::string> names,
                                    std::span<const std::uint8_t> eligible, std::string_view kind,
                                    const std::string& source_name,
                                    const std::string& user_map_json_path);

// The mapped joints' world positions at frame (file frame and units); nullopt where unmapped.
MappedPositions bvh_landmarks(const BvhClip& clip, const BvhMapping& mapping, int frame);

}  // namespace splatrig::motion
