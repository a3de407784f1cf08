// libFuzzer: motion JSON (splatrig.motion/1). A motion that parses must survive write -> parse,
// and interpolating it (both modes, bounded size) must give finite poses.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "splatrig/motion/motion.h"

namespace {

namespace motion = splatrig::motion;
namespace rig = splatrig::rig;

// A vector axis is normalised on every parse (an ulp or two of drift); the rest is exact.
bool same(const rig::RotationCommand& a, const rig::RotationCommand& b) {
  return a.joint == b.joint && a.angle_deg == b.angle_deg && a.axis_name == b.axis_name &&
         (a.axis - b.axis).lpNorm<Eigen::Infinity>() <= 1e-15;
}

bool finite(const rig::Pose& p) {
  for (const Eigen::Quaterniond& q : p.local)
    if (!q.coeffs().allFinite()) return false;
  return p.root_translation.allFinite();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = motion::parse_motion_json(text, "fuzz.json");
  if (!r) return 0;
  if (!(r->fps > 0) || !std::isfinite(r->fps) || r->frames.empty()) __builtin_trap();
  auto again = motion::parse_motion_json(motion::motion_to_json(*r), "fuzz.json");
  if (!again || again->fps != r->fps || again->frames.size() != r->frames.size()) __builtin_trap();
  std::size_t commands = 0;
  for (std::size_t f = 0; f < r->frames.size(); ++f) {
    const auto& a = r->frames[f].commands;
    const auto& b = again->frames[f].commands;
    if (a.size() != b.size()) __builtin_trap();
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!same(a[i], b[i])) __builtin_trap();
    commands += a.size();
  }
  if (r->frames.size() > 16 || commands > 256) return 0;  // keep each run fast
  for (motion::Interpolation mode :
       {motion::Interpolation::kSlerp, motion::Interpolation::kAngular}) {
    auto poses = motion::interpolate_motion(*r, 3, mode);
    if (!poses || poses->size() != (r->frames.size() - 1) * 3 + 1) __builtin_trap();
    for (const rig::Pose& p : *poses)
      if (!finite(p)) __builtin_trap();
  }
  return 0;
}
