#!/usr/bin/env bash
# The demo behind `./run demo [AVATAR]`: the automatic pipeline. With no argument, a procedural
# humanoid (100k Gaussians, A pose; its exact skeleton is kept aside as ground truth) is rigged
# with `splatrig rig` (orientation, 8 views, BlazePose, multi-view triangulation, binding), the
# rig is evaluated against the true skeleton, and the avatar is animated through the paper's
# Fig. 6 pose sequence (rest; right hip 24 -75 deg about x, the leg kicks forward; + right knee
# 26 +45 deg, the knee bends; + left shoulder 11 +45 deg about y, the arm swings forward), then a
# bow and a side lean bending the spine chain (spine, chest, upper_chest 12 deg each about x, then
# 10 deg each about z, by their Mixamo and VRM names) to a GIF and an MP4. With AVATAR (a .ply/.splat of a person, any axes), the same for that file.
# Then a short I/O tour (transform, convert, info, render, turntable). Outputs go to out/ (or
# $SPLATRIG_DEMO_DIR).
set -euo pipefail
bin=$1
shift
user_avatar=${1:-}
out=${SPLATRIG_DEMO_DIR:-out}
mkdir -p "$out"
echo "== splatrig demo: outputs in $out/"

if [[ -z "$user_avatar" ]]; then
  echo
  echo "== synth: a 100k-Gaussian humanoid (A pose); its true skeleton goes to truth_skeleton.json"
  "$bin" synth -o "$out/avatar.ply" --gaussians 100000 --sh-degree 3 \
    --skeleton "$out/truth_skeleton.json"
  avatar=$out/avatar.ply
else
  [[ -f "$user_avatar" ]] || { echo "splatrig demo: error: $user_avatar: no such file" >&2; exit 3; }
  avatar=$user_avatar
fi

echo
echo "== rig: automatic (orientation, 8 views, BlazePose heavy, triangulation, binding)"
rm -rf "$out/rig" "$out/rig.report"
"$bin" rig "$avatar" -o "$out/rig"
if [[ -z "$user_avatar" ]]; then
  echo
  echo "== eval: the rig's joints against the true skeleton"
  "$bin" eval "$out/rig" --gt "$out/truth_skeleton.json" | tail -n 6
fi

echo
echo "== pose and animate: the paper's Fig. 6 sequence, then a bow and a side lean of the spine"
cat > "$out/fig6_motion.json" <<'JSON'
{
  "format": "splatrig.motion/1",
  "fps": 1,
  "frames": [
    {"commands": []},
    {"commands": [{"joint": 24, "axis": "x", "angle": -75}]},
    {"commands": [{"joint": 24, "axis": "x", "angle": -75},
                  {"joint": 26, "axis": "x", "angle": 45}]},
    {"commands": [{"joint": 24, "axis": "x", "angle": -75},
                  {"joint": 26, "axis": "x", "angle": 45},
                  {"joint": 11, "axis": "y", "angle": 45}]},
    {"commands": [{"joint": "spine", "axis": "x", "angle": 12},
                  {"joint": "mixamorig:Spine1", "axis": "x", "angle": 12},
                  {"joint": "upperChest", "axis": "x", "angle": 12}]},
    {"commands": [{"joint": "spine", "axis": "z", "angle": 10},
                  {"joint": "mixamorig:Spine1", "axis": "z", "angle": 10},
                  {"joint": "upperChest", "axis": "z", "angle": 10}]},
    {"commands": []}
  ]
}
JSON
"$bin" pose "$out/rig" --rotate 24:x:-75 --rotate 26:x:45 --rotate 11:y:45 \
  -o "$out/posed.ply" --png "$out/posed.png" --width 384 --height 512 >/dev/null
# Hard binding (left) next to the default smooth weights + DQS (right), seen from the right side
# (the kicked leg: hard binding opens a notch at the knee).
"$bin" pose "$out/rig" --rotate 24:x:-75 --rotate 26:x:45 --rotate 11:y:45 \
  -o "$out/posed_side.ply" --compare-png "$out/hard_vs_smooth.png" --yaw -90 \
  --width 576 --height 768 >/dev/null
"$bin" animate "$out/rig" "$out/fig6_motion.json" -o "$out/demo.gif" --steps 12 \
  --width 384 --height 512
"$bin" animate "$out/rig" "$out/fig6_motion.json" -o "$out/demo.mp4" --steps 12 \
  --width 384 --height 512
"$bin" animate "$out/rig" "$out/fig6_motion.json" -o "$out/demo_three_quarter.gif" --steps 12 \
  --width 384 --height 512 --yaw 55
"$bin" export "$out/rig" -o "$out/demo.glb" --mode both --motion "$out/fig6_motion.json"
"$bin" export "$out/rig" -o "$out/demo_parts.glb" --mode parts --motion "$out/fig6_motion.json"
# The browser player as a static folder (needs npm's three and Spark: scripts/fetch_npm_tools.sh).
player=""
if "$(dirname "$0")/fetch_npm_tools.sh" >/dev/null 2>&1 &&
   "$bin" export "$out/rig" --html "$out/player" --motion "$out/fig6_motion.json"; then
  player="$out/player"
fi

echo
echo "== transform / convert / info"
"$bin" transform "$out/rig/avatar.ply" "$out/turned.ply" --rotate x:-90 --rotate y:30 \
  --scale 0.5 --translate 1,2,3
"$bin" convert "$out/turned.ply" "$out/turned.splat"
"$bin" convert "$out/turned.ply" "$out/turned.compressed.ply"
"$bin" info "$out/turned.compressed.ply"
echo
echo "== render / turntable"
"$bin" render "$out/rig/avatar.ply" -o "$out/front.png" --width 384 --height 512
"$bin" turntable "$out/rig/avatar.ply" -o "$out/spin.gif" --frames 36 --width 256 --height 256
echo
ls -l "$out"
echo "== done:"
echo "   animation:    $out/demo.gif, $out/demo.mp4 (front), $out/demo_three_quarter.gif"
echo "   glTF:         $out/demo.glb (KHR_gaussian_splatting: the skinned splats + the animation, and"
echo "                 the rigid parts hidden under splatrig_parts), $out/demo_parts.glb (the parts"
echo "                 only: plays in any KHR_gaussian_splatting loader; README: Playing an export)"
echo "   skinning:     $out/hard_vs_smooth.png (hard binding | smooth weights + DQS)"
echo "   rig:          $out/rig/ (report: $out/rig/report/report.html), posed still $out/posed.png"
echo "   avatar:       $avatar ($out/front.png), spin $out/spin.gif"
echo "   player:       $bin view $out/rig --motion $out/fig6_motion.json   then open the URL it"
echo "                 prints (http://127.0.0.1:8765/): play the motion, orbit, pose joints, save"
echo "                 pose.json${player:+; the same page as a folder: $player (any web server)}"
