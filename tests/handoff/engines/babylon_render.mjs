// Loads glTF/GLB files in Babylon.js (its own glTF loader, KHR_gaussian_splatting and
// KHR_node_visibility included) inside a headless Chromium driven by playwright-core, reports what
// Babylon made of each, and saves a PNG of each seen from a given camera, on a transparent black
// background.
//
//   node babylon_render.mjs MODEL.glb --camera CAM.json --out OUT.png [--report OUT.json]
//        [--alpha-mode combine|accumulate] [--clear R,G,B,A] [--animation NAME|INDEX [--at SECONDS]]
//        [--chromium PATH] [--timeout-ms 30000]
//   node babylon_render.mjs --jobs JOBS.json [--chromium PATH] [--timeout-ms 30000]
//
// --jobs: several renders in one Chromium and one page (Babylon's modules load once, which is most
// of the time of a run): JOBS.json is an array of {"model", "camera", "out", "report"?,
// "animation"?, "at"?, "alphaMode"?, "clear"?, "label"?}, the options below by those names (paths
// relative to the current directory). Each job gets a fresh canvas, engine and scene.
//
// CAM.json, either form:
//  - splatrig's camera ("splatrig.camera/1", what `splatrig render --save-camera` writes):
//    width, height, fx, fy, cx, cy (pixels), world_to_camera_rotation (3 rows, OpenCV axes: x
//    right, y down, z forward), camera_position (world). Converted to Babylon's: eye =
//    camera_position, target = eye + row 2, up = -row 1, vertical fov = 2 atan(height / (2 fy)).
//    fx must equal fy and (cx, cy) be the image centre (a warning otherwise: Babylon's camera
//    has square pixels and a centred principal point);
//  - {"position": [x,y,z], "target": [x,y,z], "up": [x,y,z] (default +y), "fov_y_deg": F,
//    "width": W, "height": H}.
// The scene is right-handed (scene.useRightHandedSystem), so glTF coordinates are used as they
// are (Babylon's default, left-handed, would put the model under a __root__ node turned 180
// degrees about y and mirrored in z).
//
// --animation: show that glTF animation (Babylon AnimationGroup) paused at --at seconds (default:
// its end); without it every animation is stopped (the file's rest pose).
// --clear: the background, 0..1 (default 0,0,0,0: transparent black).
// --alpha-mode: the alpha blending of Babylon's splat material. combine (Babylon's default,
// ALPHA_COMBINE: colour over, alpha summed: a = min(1, sum of alphas)) or accumulate (the
// default here, ALPHA_LAYER_ACCUMULATE: colour the same, alpha over: a = 1 - prod(1 - alpha),
// the coverage splatrig's renderer has), so that alpha > 0.5 silhouettes compare.
//
// The report (--report) has, besides the camera and timings: splatMeshes and splatCount (every
// GaussianSplattingMesh, hidden or not, and the splats it renders when shown:
// renderedSplatCount), visibleSplatMeshes and visibleSplatCount (those whose effective
// isVisible is true and that are enabled: Babylon's isVisible follows the parents when
// inheritVisibility is set, which its KHR_node_visibility does for every node), skeletons,
// animationGroups, and per mesh: name, class, parent, skeleton, splatCount, visible, enabled and
// the world matrix.
//
// Babylon's ES modules are served from the npm cache ($SPLATRIG_NPM_DIR, default
// ~/.cache/splatrig/npm; scripts/fetch_npm_tools.sh) by a small HTTP server on 127.0.0.1 with an
// import map; Chromium is Debian's /usr/bin/chromium, software WebGL (SwiftShader via ANGLE).
// Prints one line of facts per render; exit 0 when all rendered, 77 when Chromium or the packages
// are missing (or Chromium does not start), 1 when any render failed.
import { createServer } from 'node:http';
import { readFileSync, writeFileSync, existsSync, statSync, createReadStream } from 'node:fs';
import { join, normalize, extname } from 'node:path';
import { homedir } from 'node:os';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const opt = { alphaMode: 'accumulate', chromium: '/usr/bin/chromium', timeoutMs: 30000 };
const positional = [];
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--camera') opt.camera = args[++i];
  else if (a === '--out') opt.out = args[++i];
  else if (a === '--report') opt.report = args[++i];
  else if (a === '--alpha-mode') opt.alphaMode = args[++i];
  else if (a === '--chromium') opt.chromium = args[++i];
  else if (a === '--timeout-ms') opt.timeoutMs = Number(args[++i]);
  else if (a === '--clear') opt.clear = args[++i].split(',').map(Number);
  else if (a === '--animation') opt.animation = args[++i];
  else if (a === '--at') opt.at = Number(args[++i]);
  else if (a === '--jobs') opt.jobs = args[++i];
  else positional.push(a);
}
const usage = () => {
  console.error('usage: babylon_render.mjs MODEL.glb --camera CAM.json --out OUT.png ' +
    '[--report R.json] [--alpha-mode combine|accumulate] [--animation A [--at S]] [--chromium PATH]\n' +
    '       babylon_render.mjs --jobs JOBS.json [--chromium PATH]');
  process.exit(2);
};
const skip = (why) => { console.log(`SKIP babylon_render: ${why}`); process.exit(77); };
const fail = (why) => { console.error(`babylon_render: ${why}`); process.exit(1); };

let jobs;
if (opt.jobs) {
  if (positional.length) usage();
  try {
    jobs = JSON.parse(readFileSync(opt.jobs, 'utf8'));
  } catch (e) {
    fail(`${opt.jobs}: ${e.message}`);
  }
  if (!Array.isArray(jobs) || !jobs.length) fail(`${opt.jobs}: not a non-empty array of jobs`);
} else {
  if (positional.length !== 1 || !opt.camera || !opt.out) usage();
  jobs = [{ model: positional[0], camera: opt.camera, out: opt.out, report: opt.report,
    animation: opt.animation, at: opt.at, alphaMode: opt.alphaMode, clear: opt.clear }];
}
for (const [i, j] of jobs.entries()) {
  if (!j.model || !j.camera || !j.out) fail(`job ${i}: needs model, camera and out`);
  j.alphaMode ??= 'accumulate';
  if (!['combine', 'accumulate'].includes(j.alphaMode)) fail(`job ${i}: bad alphaMode '${j.alphaMode}'`);
  if (!existsSync(j.model)) fail(`job ${i}: no model ${j.model}`);
  j.label ??= j.model;
}

const npmDir = process.env.SPLATRIG_NPM_DIR || join(homedir(), '.cache/splatrig/npm');
const modules = join(npmDir, 'node_modules');
for (const p of ['playwright-core', '@babylonjs/core', '@babylonjs/loaders']) {
  if (!existsSync(join(modules, p, 'package.json'))) {
    skip(`${p} not in ${modules} (run scripts/fetch_npm_tools.sh)`);
  }
}
if (!existsSync(opt.chromium)) {
  skip(`no Chromium at ${opt.chromium} (apt-get install chromium)`);
}

// --- camera ---------------------------------------------------------------------------------
// splatrig's camera JSON (or the simple look-at form) as Babylon's: {view, warnings}.
function babylonView(file) {
  const warnings = [];
  const cam = JSON.parse(readFileSync(file, 'utf8'));
  let view;
  if (cam.world_to_camera_rotation) {
    const R = cam.world_to_camera_rotation;
    const eye = cam.camera_position;
    const fwd = R[2], up = R[1].map((v) => -v);
    view = {
      width: cam.width, height: cam.height,
      position: eye, target: eye.map((v, i) => v + fwd[i]), up,
      fovY: 2 * Math.atan(cam.height / (2 * cam.fy)),
    };
    if (Math.abs(cam.fx - cam.fy) > 1e-9 * cam.fy) warnings.push(`fx ${cam.fx} != fy ${cam.fy}`);
    if (Math.abs(cam.cx - cam.width / 2) > 1e-6 || Math.abs(cam.cy - cam.height / 2) > 1e-6) {
      warnings.push(`principal point (${cam.cx}, ${cam.cy}) is not the image centre`);
    }
  } else if (cam.position && cam.target && cam.fov_y_deg) {
    view = {
      width: cam.width, height: cam.height, position: cam.position, target: cam.target,
      up: cam.up ?? [0, 1, 0], fovY: (cam.fov_y_deg * Math.PI) / 180,
    };
  } else {
    fail(`${file}: neither splatrig's camera nor {position, target, fov_y_deg, width, height}`);
  }
  if (!(view.width >= 1 && view.height >= 1)) fail(`${file}: bad width/height`);
  return { view, warnings };
}
for (const j of jobs) Object.assign(j, babylonView(j.camera));

// --- page -----------------------------------------------------------------------------------
const page = `<!doctype html><html><head><meta charset="utf-8">
<style>html,body{margin:0;padding:0;background:transparent}canvas{display:block}</style>
<script type="importmap">{"imports":{"@babylonjs/core/":"/core/","@babylonjs/loaders/":"/loaders/"}}</script>
</head><body>
<script type="module">
import { Engine } from '@babylonjs/core/Engines/engine.js';
import { Scene } from '@babylonjs/core/scene.js';
import { TargetCamera } from '@babylonjs/core/Cameras/targetCamera.js';
import { Vector3 } from '@babylonjs/core/Maths/math.vector.js';
import { Color4 } from '@babylonjs/core/Maths/math.color.js';
import { ImportMeshAsync } from '@babylonjs/core/Loading/sceneLoader.js';
import '@babylonjs/core/Meshes/GaussianSplatting/gaussianSplattingMesh.js';
import '@babylonjs/core/Animations/animatable.js';
import '@babylonjs/loaders/glTF/index.js';
window.splatrigRender = async (v) => {
  document.querySelector('canvas')?.remove();  // a fresh canvas (and WebGL context) per job
  const canvas = document.createElement('canvas');
  canvas.width = v.width; canvas.height = v.height;
  canvas.style.width = v.width + 'px'; canvas.style.height = v.height + 'px';
  document.body.appendChild(canvas);
  const engine = new Engine(canvas, false, { preserveDrawingBuffer: true, premultipliedAlpha: false,
    alpha: true, stencil: false, antialias: false }, false);
  try {
    const scene = new Scene(engine);
    scene.useRightHandedSystem = true;
    scene.clearColor = new Color4(...v.clear);
    const camera = new TargetCamera('splatrig', Vector3.FromArray(v.position), scene);
    camera.upVector = Vector3.FromArray(v.up);
    camera.setTarget(Vector3.FromArray(v.target));
    camera.fov = v.fovY;
    camera.fovMode = 0;  // Camera.FOVMODE_VERTICAL_FIXED
    camera.minZ = 0.01;
    camera.maxZ = 1e4;
    const t0 = performance.now();
    const result = await ImportMeshAsync(v.url, scene, { pluginExtension: '.glb' });
    const tLoad = performance.now() - t0;
    for (const g of scene.animationGroups) g.stop();  // the rest pose (no animation playing)
    let shown = null;
    if (v.animation !== undefined && v.animation !== null) {
      const groups = scene.animationGroups;
      const g = groups.find((x) => x.name === String(v.animation)) ?? groups[Number(v.animation)];
      if (!g) throw new Error(\`no animation '\${v.animation}' (have: \${groups.map((x) => x.name).join(', ')})\`);
      const fps = g.targetedAnimations[0]?.animation.framePerSecond ?? 60;
      const frame = v.at === undefined || v.at === null ? g.to : Math.min(g.to, g.from + v.at * fps);
      g.start(false, 1, frame, frame);
      g.goToFrame(frame);
      g.pause();
      shown = { name: g.name, frame, from: g.from, to: g.to, fps, seconds: frame / fps };
    }
    const splats = scene.meshes.filter((m) => m.getClassName() === 'GaussianSplattingMesh');
    for (const m of splats) if (v.alphaMode === 'accumulate' && m.material) m.material.alphaMode = 17;
    await scene.whenReadyAsync();
    let frames = 0;
    const settled = () => splats.every((m) => m._isDepthSortSettled !== false);
    const deadline = performance.now() + v.timeoutMs;
    do {
      scene.render();
      frames++;
      await new Promise((r) => setTimeout(r, 16));
    } while ((!settled() || frames < v.minFrames) && performance.now() < deadline);
    scene.render();
    const png = canvas.toDataURL('image/png');
    const gl = engine._gl;
    const shownMesh = (m) => m.isVisible && m.isEnabled();
    const visible = splats.filter(shownMesh);
    const info = {
      loadMs: Math.round(tLoad), frames, settled: settled(),
      webgl: engine.webGLVersion, renderer: gl ? gl.getParameter(gl.RENDERER) : '',
      meshes: result.meshes.map((m) => ({ name: m.name, cls: m.getClassName(),
        parent: m.parent ? m.parent.name : null, skeleton: m.skeleton ? m.skeleton.name : null,
        splatCount: m.renderedSplatCount, paddedCount: m.splatCount,
        visible: m.isVisible, enabled: m.isEnabled(),
        world: Array.from(m.computeWorldMatrix(true).m) })),
      splatMeshes: splats.length,
      splatCount: splats.reduce((s, m) => s + (m.renderedSplatCount ?? 0), 0),
      visibleSplatMeshes: visible.length,
      visibleSplatCount: visible.reduce((s, m) => s + (m.renderedSplatCount ?? 0), 0),
      skeletons: scene.skeletons.length, animationGroups: scene.animationGroups.map((g) => g.name),
      alphaMode: splats.map((m) => m.material ? m.material.alphaMode : null),
      animation: shown,
    };
    scene.dispose();
    return { png, info };
  } finally {
    engine.dispose();
  }
};
window.splatrigReady = true;
</script></body></html>`;

const kMime = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.json': 'application/json',
  '.map': 'application/json', '.wasm': 'application/wasm', '.glb': 'model/gltf-binary' };
const roots = { '/core/': join(modules, '@babylonjs/core'), '/loaders/': join(modules, '@babylonjs/loaders') };
const notFound = [];
const server = createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  let file = null;
  if (url === '/' || url === '/index.html') {
    res.writeHead(200, { 'content-type': 'text/html' });
    res.end(page);
    return;
  }
  const m = /^\/model\/(\d+)\.glb$/.exec(url);
  if (m && jobs[Number(m[1])]) file = jobs[Number(m[1])].model;
  for (const [prefix, root] of Object.entries(roots)) {
    if (url.startsWith(prefix)) {
      const p = normalize(join(root, url.slice(prefix.length)));
      if (p.startsWith(root)) file = p;
    }
  }
  if (!file || !existsSync(file) || !statSync(file).isFile()) {
    notFound.push(url);
    res.writeHead(404);
    res.end();
    return;
  }
  res.writeHead(200, { 'content-type': kMime[extname(file)] ?? 'application/octet-stream' });
  createReadStream(file).pipe(res);
});
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const origin = `http://127.0.0.1:${server.address().port}`;

const { chromium } = await import(pathToFileURL(join(modules, 'playwright-core/index.mjs')).href);
let browser;
try {
  browser = await chromium.launch({
    executablePath: opt.chromium, headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--ignore-gpu-blocklist', '--disable-gpu-sandbox'],
  });
} catch (e) {
  server.close();
  skip(`Chromium at ${opt.chromium} does not start: ${String(e.message).split('\n')[0]}`);
}
const consoleLines = [];
let failed = 0;
try {
  const maxW = Math.max(...jobs.map((j) => j.view.width));
  const maxH = Math.max(...jobs.map((j) => j.view.height));
  const tab = await browser.newPage({ viewport: { width: maxW, height: maxH } });
  tab.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') consoleLines.push(`${m.type()}: ${m.text()}`); });
  tab.on('pageerror', (e) => consoleLines.push(`pageerror: ${e.message}`));
  await tab.goto(`${origin}/`);
  await tab.waitForFunction(() => window.splatrigReady === true, null, { timeout: opt.timeoutMs });
  for (const [i, j] of jobs.entries()) {
    const seen = consoleLines.length;
    const t0 = Date.now();
    let out;
    try {
      out = await tab.evaluate((v) => window.splatrigRender(v), {
        ...j.view, url: `/model/${i}.glb`, alphaMode: j.alphaMode, timeoutMs: opt.timeoutMs,
        animation: j.animation, at: j.at, minFrames: Number(process.env.BABYLON_MIN_FRAMES ?? 5),
        clear: j.clear ?? [0, 0, 0, 0],
      });
    } catch (e) {
      for (const l of consoleLines.slice(seen, seen + 20)) console.error(`  page ${l}`);
      console.error(`babylon_render: rendering ${j.model} failed: ${String(e.message).split('\n')[0]}`);
      failed++;
      continue;
    }
    writeFileSync(j.out, Buffer.from(out.png.slice(out.png.indexOf(',') + 1), 'base64'));
    const info = { model: j.model, camera: j.view, warnings: j.warnings,
      console: consoleLines.slice(seen), notFound, ms: Date.now() - t0, ...out.info };
    if (j.report) writeFileSync(j.report, JSON.stringify(info, null, 2));
    const a = info.animation;
    console.log(`babylon ${j.label}: splat meshes=${info.splatMeshes} splats=${info.splatCount} ` +
      `(shown: ${info.visibleSplatMeshes} meshes, ${info.visibleSplatCount} splats) ` +
      `skeletons=${info.skeletons} animations=${info.animationGroups.length}` +
      (a ? ` at ${a.name}@${a.seconds}s` : '') + ` load=${info.loadMs}ms ` +
      `frames=${info.frames} sorted=${info.settled} ${info.ms}ms webgl${info.webgl}` +
      (j.warnings.length ? ` warnings: ${j.warnings.join('; ')}` : ''));
  }
} catch (e) {
  for (const l of consoleLines.slice(0, 20)) console.error(`  page ${l}`);
  await browser.close();
  server.close();
  fail(`Babylon page failed: ${String(e.message).split('\n')[0]}`);
}
await browser.close();
server.close();
if (failed) process.exit(1);
