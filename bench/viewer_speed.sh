#!/usr/bin/env bash
# The browser player's figures (issue 17): for synthetic SH3 rigs of 100k and 1M Gaussians,
# the rig data sent (bytes per Gaussian), the page's load time (navigation to the rig shown) and
# the mean frame time while a motion plays, in Debian's headless Chromium with software WebGL
# (SwiftShader: this machine has no GPU, so frame times are the CPU's, not a GPU's). Also writes
# screenshots of the player and the editor (OUT/player.png, OUT/editor.png) at 1280 x 800.
# usage: bench/viewer_speed.sh [OUT_DIR] [BUILD_DIR] [COUNTS...]
set -euo pipefail
out=${1:-/tmp/splatrig_viewer_speed}
build=${2:-build}
shift 2 2>/dev/null || shift $# 
counts=(${@:-100000 1000000})
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/$build/bin/splatrig
drive=$root/tests/handoff/viewer/drive_viewer.mjs
"$root/scripts/fetch_npm_tools.sh" >/dev/null
mkdir -p "$out"
cat > "$out/motion.json" <<'JSON'
{"format": "splatrig.motion/1", "fps": 2, "frames": [{"commands": []},
 {"commands": [{"joint": 11, "axis": "z", "angle": 80}, {"joint": 12, "axis": "z", "angle": -80}]},
 {"commands": [{"joint": 24, "axis": "x", "angle": -60}, {"joint": 26, "axis": "x", "angle": 50}]}]}
JSON
for n in "${counts[@]}"; do
  d=$out/n$n
  mkdir -p "$d"
  if [[ ! -f $d/rig/rig.json ]]; then
    "$bin" synth -o "$d/avatar.ply" --gaussians "$n" --sh-degree 3 --skeleton "$d/skeleton.json" >/dev/null 2>&1
    "$bin" bind "$d/avatar.ply" "$d/skeleton.json" -o "$d/rig" --no-align --seg-size 64 >/dev/null 2>&1
  fi
  "$bin" view "$d/rig" --port 0 --motion "$out/motion.json" > "$d/view.out" 2>&1 &
  pid=$!
  for _ in $(seq 300); do grep -q 'http://' "$d/view.out" 2>/dev/null && break; sleep 0.1; done
  url=$(grep -o 'http://[^ ]*' "$d/view.out" | head -1)
  echo '{"steps": [{"frameTimeMs": 10}]}' > "$d/jobs.json"
  node "$drive" "$url" "$d/jobs.json" "$d/page.json" --timeout-ms 600000 >/dev/null
  if [[ $n == "${counts[0]}" ]]; then
    cat > "$d/shots.json" <<JSON
{"headless": false, "steps": [{"screenshot": "$out/player.png", "time": 0.75, "waitMs": 3000},
  {"screenshot": "$out/editor.png", "commands": [{"joint": 24, "axis": "x", "angle": -75}, {"joint": 26, "axis": "x", "angle": 45}, {"joint": 11, "axis": "y", "angle": 45}], "waitMs": 3000}]}
JSON
    node "$drive" "$url" "$d/shots.json" "$d/shots.out.json" --timeout-ms 600000 >/dev/null ||
      echo "bench/viewer_speed.sh: the screenshots failed (see $d/shots.out.json)" >&2
  fi
  kill $pid; wait $pid || true
  node -e '
    const o = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
    const line = require("fs").readFileSync(process.argv[2], "utf8");
    const bpg = /([0-9.]+) bytes per Gaussian/.exec(line)[1], mb = /([0-9.]+) MB of rig data/.exec(line)[1];
    console.log(`${process.argv[3]} Gaussians (SH3): rig data ${mb} MB (${bpg} B/Gaussian), load ${(o.loadMs / 1000).toFixed(1)} s, ` +
                `frame ${o.steps[0].frameMs.toFixed(0)} ms while playing (SwiftShader, CPU), problems: ${o.problems.length}`);
  ' "$d/page.json" "$d/view.out" "$n"
done
