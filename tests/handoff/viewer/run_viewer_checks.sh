#!/usr/bin/env bash
# The browser player's checks (issue 17), on a small synthetic rig:
#   - the server (`splatrig view`): its own files only, traversal/unknown/other methods/oversized
#     -> 4xx, 1,000 requests from a loop, SIGTERM stops it (exit 0), nothing written;
#   - the page in Debian's headless Chromium (software WebGL): loads with no console errors and
#     the right splat count; 3 poses through window.splatrig against `splatrig pose --png`, same
#     camera: silhouette IoU >= 0.95 and mean |d| <= 8/255; pose.json from the page byte-identical
#     to the CLI's; a motion saved by the page animates with `splatrig animate`;
#   - `export --html` writes the same files the server serves.
# usage: run_viewer_checks.sh SPLATRIG WORK_DIR
# Exit 77 (a skip) without node or the npm packages, or (after the server checks) without
# Chromium.
set -euo pipefail
bin=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
command -v node >/dev/null || { echo "SKIP: node not found"; exit 77; }
"$root/scripts/fetch_npm_tools.sh" >/dev/null 2>&1 || true
"$root/scripts/fetch_npm_tools.sh" --check >/dev/null 2>&1 ||
  { echo "SKIP: npm packages missing (scripts/fetch_npm_tools.sh)"; exit 77; }
rm -rf "$work"
mkdir -p "$work/cwd"
cd "$work"
"$bin" synth -o avatar.ply --gaussians 20000 --sh-degree 0 --skeleton skeleton.json >/dev/null 2>&1
"$bin" bind avatar.ply skeleton.json -o rig --no-align --seg-size 64 >/dev/null 2>&1
cat > motion.json <<'JSON'
{"format": "splatrig.motion/1", "fps": 2, "frames": [{"commands": []},
 {"commands": [{"joint": 11, "axis": "z", "angle": 80}]},
 {"commands": [{"joint": 24, "axis": "x", "angle": -60}, {"joint": 26, "axis": "x", "angle": 50}]}]}
JSON
rig_sum=$(cd rig && cat $(ls) | sha256sum)

# The server, from an empty working directory that must stay empty.
(cd cwd && exec "$bin" view ../rig --port 0 --motion ../motion.json) > view.out 2> view.err &
pid=$!
for _ in $(seq 100); do grep -q 'http://' view.out 2>/dev/null && break; sleep 0.1; done
url=$(grep -o 'http://[^ ]*' view.out | head -1)
[[ -n $url ]] || { echo "FAIL: view printed no URL"; cat view.out view.err; kill $pid; exit 1; }
echo "$(cat view.out)"
[[ $url == http://127.0.0.1:* ]] || { echo "FAIL: not bound to 127.0.0.1 by default: $url"; kill $pid; exit 1; }
status=0
node "$here/check_server.mjs" "${url%/}" || status=1

page_status=0
if [[ ! -x /usr/bin/chromium ]]; then
  echo "SKIP (page checks): no /usr/bin/chromium"
  page_status=77
else
  # The page's camera: view.json's rest camera at a quarter of its size (192 x 256: software GL
  # is slow), which is the CLI's framing at that size.
  node -e '
    const v = JSON.parse(require("fs").readFileSync("/dev/stdin", "utf8"));
    const c = { ...v.camera };
    for (const k of ["fx", "fy", "cx", "cy"]) c[k] /= 4;
    c.width /= 4; c.height /= 4;
    const poses = [
      [{ joint: 24, axis: "x", angle: -75 }, { joint: 26, axis: "x", angle: 45 }],
      [{ joint: "left_shoulder", axis: "z", angle: 70 }, { joint: 13, axis: [0, 1, 0.3], angle: 40 }],
      [{ joint: "spine", axis: "x", angle: 15 }, { joint: "mixamorig:Spine1", axis: "y", angle: 20 },
       { joint: 12, axis: "z", angle: -100 }]];
    const steps = [];
    poses.forEach((p, i) => {
      require("fs").writeFileSync(`pose${i}.commands.json`, JSON.stringify(p));
      steps.push({ pose: p, png: `page${i}.png` }, { poseJson: p, out: `page${i}.pose.json` });
    });
    steps.push({ motionJson: poses, out: "page.motion.json" }, { frameTimeMs: 5 });
    require("fs").writeFileSync("jobs.json", JSON.stringify({ camera: c, steps }));
    require("fs").writeFileSync("camera_size", `${c.width} ${c.height}\n`);
  ' < <(node -e "fetch('${url}rig/view.json').then(r => r.text()).then(t => process.stdout.write(t))")
  read -r w h < camera_size
  if node "$here/drive_viewer.mjs" "$url" jobs.json page.json; then
    node -e '
      const o = JSON.parse(require("fs").readFileSync("page.json", "utf8"));
      if (o.info.splats !== 20000) { console.log(`FAIL: the page shows ${o.info.splats} splats, not 20000`); process.exit(1); }
      console.log(`ok   page: ${o.info.splats} splats, ${o.info.bones} bones, motions ${o.info.motions}, load ${o.loadMs} ms, ` +
                  `frame ${o.steps.find((s) => s.frameMs).frameMs.toFixed(1)} ms (SwiftShader, no GPU)`);
    ' || page_status=1
    for i in 0 1 2; do
      "$bin" pose rig --commands pose$i.commands.json -o posed$i.ply --png cli$i.png --width "$w" \
        --height "$h" --save-commands cli$i.pose.json >/dev/null 2>&1
      node "$here/compare_renders.mjs" page$i.png cli$i.png --min-iou 0.95 --max-mean 8 || page_status=1
      if cmp -s page$i.pose.json cli$i.pose.json; then echo "ok   pose $i: the page's pose.json is the CLI's, byte for byte"
      else echo "FAIL: pose $i: the page's pose.json differs from the CLI's"; diff page$i.pose.json cli$i.pose.json | head; page_status=1; fi
    done
    if "$bin" animate rig page.motion.json -o page_motion_frames/ --width 96 --height 128 >/dev/null 2>anim.err &&
       [[ $(ls page_motion_frames | wc -l) -ge 3 ]]; then
      echo "ok   the page's motion.json animates ($(ls page_motion_frames | wc -l) frames)"
    else echo "FAIL: the page's motion.json does not animate: $(cat anim.err)"; page_status=1; fi
  else
    page_status=1
  fi
fi

# export --html writes what the server serves.
"$bin" export rig --html site --motion motion.json >/dev/null 2>&1
for f in index.html viewer.js rig_math.js rig/view.json rig/skin.bin rig/avatar.spz rig/motion_0.json; do
  node -e "fetch('${url}$f').then(r => r.arrayBuffer()).then(b => process.stdout.write(Buffer.from(b)))" > served.bin
  cmp -s served.bin "site/$f" || { echo "FAIL: site/$f differs from what view serves"; status=1; }
done
echo "ok   export --html: the files view serves"

kill -TERM $pid
rc=0; wait $pid || rc=$?
[[ $rc == 0 ]] && echo "ok   SIGTERM stops the server (exit 0)" || { echo "FAIL: view exited $rc"; status=1; }
[[ -z $(ls -A cwd) ]] && echo "ok   nothing written in its working directory" || { echo "FAIL: view wrote $(ls -A cwd)"; status=1; }
[[ $(cd rig && cat $(ls) | sha256sum) == "$rig_sum" ]] || { echo "FAIL: the rig changed"; status=1; }
(( status == 0 )) || exit 1
(( page_status == 0 )) || exit $page_status
echo PASS
