// splatrig/handoff/web_viewer.h — the browser player and pose editor (`splatrig view`,
// `splatrig export --html`): a static folder that any web server can host.
//
//   index.html, viewer.js, rig_math.js, viewer.css   the page (web/viewer/, built in)
//   vendor/three/, vendor/spark/                      three.js and Spark (npm `three`,
//                                                     `@sparkjsdev/spark`), copied from the npm
//                                                     cache (scripts/fetch_npm_tools.sh)
//   rig/view.json        splatrig.view/1: counts, joints (id, names, parent, rest position),
//                        depth-first order, bones (joint pair, carrier), camera, motions
//   rig/avatar.spz       the rest avatar (rig frame; .spz version 3, which Spark reads: about
//                        64 bytes per Gaussian at SH degree 3, 20 at degree 0)
//   rig/skin.bin         per Gaussian 4 x uint16, Spark's SplatSkinning layout: weight in
//                        1/255 (low byte) + bone index << 8; the weights of a Gaussian sum to
//                        255; unbound Gaussians point at bone `bones` (the identity)
//   rig/motion_<k>.json  the motions given (splatrig.motion/1)
// The page poses on the GPU with Spark's dual-quaternion skinning; its FK is the library's
// (web/viewer/rig_math.js mirrors rig/pose.cpp). Posed Gaussians keep their rest SH above band
// 0 in the page (the CLI rotates them); the page says so.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "splatrig/core/status.h"
#include "splatrig/handoff/gltf_avatar.h"
#include "splatrig/rig/rig_dir.h"

namespace splatrig::handoff {

struct ViewerOptions {
  // Where the npm packages are: its node_modules/ holds three and @sparkjsdev/spark. Empty:
  // $SPLATRIG_NPM_DIR, else ~/.cache/splatrig/npm.
  std::string npm_dir;
  int camera_width = 768, camera_height = 1024;  // the default view's size, pixels
};

// The directory whose node_modules/ the viewer's vendor files come from.
std::string viewer_npm_dir(const ViewerOptions& options);

// rig/skin.bin's contents for a rig: its smooth weights quantised to 1/255 (largest remainder,
// sum 255), or its hard binding (weight 255) when it has none. kUsage for more than 255 bones.
Result<std::vector<std::uint16_t>> viewer_skin(const rig::RigData& rig);

// rig/view.json's text.
std::string viewer_json(const rig::RigData& rig, const std::vector<NamedMotion>& motions,
                        const ViewerOptions& options);

// One file of the folder: its path relative to the folder ("rig/view.json") and its bytes.
struct ViewerFile {
  std::string path;
  std::string bytes;
  bool rig_data = false;  // rig/: what is sent per rig (the rest is the page and its libraries)
};

// Every file of the folder, in memory (what `splatrig view` serves). kUsage naming what is
// missing when three or Spark is not in the npm cache; the writers' errors otherwise.
Result<std::vector<ViewerFile>> viewer_files(const rig::RigData& rig,
                                             const std::vector<NamedMotion>& motions,
                                             const ViewerOptions& options = {});

// Writes the folder into dir (created; files replaced; each written atomically). kWriteFailed
// naming the file. Returns the number of bytes of rig data written (view.json, avatar, skin,
// motions).
Result<std::uint64_t> write_viewer(const rig::RigData& rig, const std::vector<NamedMotion>& motions,
                                   const std::string& dir, const ViewerOptions& options = {});

}  // namespace splatrig::handoff
