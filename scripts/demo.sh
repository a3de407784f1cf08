#!/usr/bin/env bash
# The demo behind `./run demo`: a procedural humanoid avatar with its exact skeleton is rigged
# (bound to its bones) and animated through the paper's Fig. 6 pose sequence (rest; right hip 24
# -75 deg about x, the leg kicks forward; + right knee 26 +45 deg, the knee bends; + left shoulder
# 11 +45 deg about y, the arm swings forward), interpolated, to a GIF and an MP4. Then the I/O
# tour: the avatar transformed exactly (SH rotated with it), written in every format we write,
# `info`, a front render and a turntable. Outputs go to out/ (or $SPLATRIG_DEMO_DIR).
set -euo pipefail
bin=$1
out=${SPLATRIG_DEMO_DIR:-out}
mkdir -p "$out"
echo "== splatrig demo: outputs in $out/"

echo
echo "== synth: a 100k-Gaussian humanoid (A pose) and its 33-joint skeleton"
"$bin" synth -o "$out/avatar.ply" --gaussians 100000 --sh-degree 3 --skeleton "$out/skeleton.json"
"$bin" render "$out/avatar.ply" -o "$out/avatar_front.png" --width 384 --height 512

echo
echo "== bind (no alignment: the skeleton is exact)"
rm -rf "$out/rig"
"$bin" bind "$out/avatar.ply" "$out/skeleton.json" -o "$out/rig" --no-align | tail -n 1

echo
echo "== pose and animate: the paper's Fig. 6 sequence"
cat > "$out/fig6_motion.json" <<'EOF'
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
                  {"joint": 11, "axis": "y", "angle": 45}]}
  ]
}
EOF
"$bin" pose "$out/rig" --rotate 24:x:-75 --rotate 26:x:45 --rotate 11:y:45 \
  -o "$out/posed.ply" --png "$out/posed.png" --width 384 --height 512 >/dev/null
"$bin" animate "$out/rig" "$out/fig6_motion.json" -o "$out/demo.gif" --steps 12 \
  --width 384 --height 512
"$bin" animate "$out/rig" "$out/fig6_motion.json" -o "$out/demo.mp4" --steps 12 \
  --width 384 --height 512
"$bin" animate "$out/rig" "$out/fig6_motion.json" -o "$out/demo_three_quarter.gif" --steps 12 \
  --width 384 --height 512 --yaw 55

echo
echo "== transform / convert / info"
"$bin" synth "$out/synthetic.ply" --count 20000 --sh-degree 3 --seed 7
"$bin" transform "$out/synthetic.ply" "$out/turned.ply" --center --rotate y:90 --rotate x:-15 \
  --scale 0.5 --translate 0,0.85,0
"$bin" convert "$out/turned.ply" "$out/turned.splat"
"$bin" convert "$out/turned.ply" "$out/turned.compressed.ply"
"$bin" info "$out/turned.compressed.ply"
echo
echo "== render / turntable"
"$bin" render "$out/turned.ply" -o "$out/front.png" --width 512 --height 512
"$bin" turntable "$out/avatar.ply" -o "$out/spin.gif" --frames 36 --width 256 --height 256
echo
ls -l "$out"
echo "== done:"
echo "   animation:    $out/demo.gif, $out/demo.mp4 (front), $out/demo_three_quarter.gif"
echo "   rig:          $out/rig/ (segmentation.png shows the bones), posed still $out/posed.png"
echo "   avatar:       $out/avatar.ply ($out/avatar_front.png), spin $out/spin.gif"
