// splatrig view: the rig in three.js + Spark, posed on the GPU by Spark's SplatSkinning with our
// smooth weights; a player for motions and a pose editor. The page's API is window.splatrig:
//   await splatrig.ready                       resolves when the rig is shown
//   splatrig.info()                            {splats, bones, joints, motions, skinning}
//   splatrig.setPose(commands)                 [{joint, axis, angle}] (rig frame, degrees)
//   splatrig.getPose()                         the current commands
//   splatrig.poseJson() / motionJson()         pose.json / motion.json text, as the CLI writes
//   splatrig.loadMotion(json, name), setMotion(i), setTime(seconds), play(), pause()
//   splatrig.setCamera(cameraJson)             a splatrig.camera/1 object (fixed view)
//   splatrig.renderFrame()                     draws once and returns a PNG data URL
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { SparkRenderer, SplatMesh, SplatSkinning, SplatSkinningMode } from '@sparkjsdev/spark';
import { RigModel, interpolatePoses, motionJson, poseJson } from './rig_math.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
if (params.has('headless')) document.body.classList.add('headless');

let resolveReady, rejectReady;
const ready = new Promise((res, rej) => { resolveReady = res; rejectReady = rej; });

const state = {
  view: null, model: null, mesh: null, skin: null, boneCount: 0,
  commands: [], keys: [], motions: [], motion: -1, time: 0, playing: false, speed: 1, loop: true,
  fixedCamera: null, lastFrameMs: 0, frameMs: [],
};

const canvas = $('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true, alpha: false });
renderer.setPixelRatio(1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0, 0, 0);
const spark = new SparkRenderer({ renderer });
scene.add(spark);
const camera = new THREE.PerspectiveCamera(30, 1, 0.01, 100);
const controls = new OrbitControls(camera, canvas);
const skeletonLines = new THREE.LineSegments(new THREE.BufferGeometry(),
  new THREE.LineBasicMaterial({ color: 0x40ff80, depthTest: false, transparent: true }));
skeletonLines.renderOrder = 10;
const jointPoints = new THREE.Points(new THREE.BufferGeometry(),
  new THREE.PointsMaterial({ color: 0xffd040, size: 7, sizeAttenuation: false, depthTest: false }));
jointPoints.renderOrder = 11;
scene.add(skeletonLines, jointPoints);

function fail(message) {
  $('status').textContent = `error: ${message}`;
  console.error(`splatrig view: ${message}`);
  rejectReady(new Error(message));
}

async function fetchOk(url, kind) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return kind === 'json' ? r.json() : r.arrayBuffer();
}

function resize() {
  const w = state.fixedCamera ? state.fixedCamera.width : canvas.clientWidth || innerWidth;
  const h = state.fixedCamera ? state.fixedCamera.height : canvas.clientHeight || innerHeight;
  if (canvas.width !== w || canvas.height !== h) renderer.setSize(w, h, !state.fixedCamera);
  if (!state.fixedCamera) { camera.aspect = w / h; camera.updateProjectionMatrix(); }
}

// A splatrig.camera/1 (OpenCV pinhole: x right, y down, z forward) as a three.js camera.
function applyCamera(cam) {
  const R = cam.world_to_camera_rotation;  // rows: camera axes in world coordinates
  const fovY = 2 * Math.atan(cam.height / (2 * cam.fy)) * 180 / Math.PI;
  camera.fov = fovY;
  camera.aspect = (cam.width / cam.height) * (cam.fx / cam.fy);
  camera.near = 0.01; camera.far = 100;
  camera.position.set(...cam.camera_position);
  // three's camera looks down -z with +y up: its axes are (x, -y, -z) of the OpenCV camera.
  const m = new THREE.Matrix4().set(
    R[0][0], -R[1][0], -R[2][0], 0,
    R[0][1], -R[1][1], -R[2][1], 0,
    R[0][2], -R[1][2], -R[2][2], 0,
    0, 0, 0, 1);
  camera.quaternion.setFromRotationMatrix(m);
  const dx = cam.cx - cam.width / 2, dy = cam.cy - cam.height / 2;
  if (dx !== 0 || dy !== 0) camera.setViewOffset(cam.width, cam.height, -dx, -dy, cam.width, cam.height);
  else camera.clearViewOffset();
  camera.updateProjectionMatrix();
  camera.updateMatrixWorld(true);
}

function currentPose() {
  const m = state.model;
  if (state.motion >= 0) {
    const mo = state.motions[state.motion];
    const times = mo.times;
    let t = state.time;
    if (t <= times[0]) return mo.poses[0];
    if (t >= times[times.length - 1]) return mo.poses[times.length - 1];
    let k = 0;
    while (k + 1 < times.length && times[k + 1] <= t) ++k;
    return interpolatePoses(mo.poses[k], mo.poses[k + 1], (t - times[k]) / (times[k + 1] - times[k]));
  }
  return m.poseFromCommands(state.commands);
}

const tmpQ = new THREE.Quaternion(), tmpV = new THREE.Vector3();
function applyPose() {
  const m = state.model;
  const posed = m.forward(currentPose());
  const xf = m.boneTransforms(posed);
  xf.forEach((g, b) => {
    tmpQ.set(g.quat[1], g.quat[2], g.quat[3], g.quat[0]);
    tmpV.set(g.t[0], g.t[1], g.t[2]);
    state.skin.setBoneQuatPos(b, tmpQ, tmpV);
  });
  state.skin.updateBones();
  // Skeleton overlay: the bones of the set between posed joints.
  const seg = new Float32Array(m.bones.length * 6);
  m.bones.forEach((b, i) => { seg.set(posed.position[b.a], i * 6); seg.set(posed.position[b.b], i * 6 + 3); });
  skeletonLines.geometry.setAttribute('position', new THREE.BufferAttribute(seg, 3));
  skeletonLines.geometry.computeBoundingSphere();
  const pts = new Float32Array(posed.position.length * 3);
  posed.position.forEach((p, j) => pts.set(p, j * 3));
  jointPoints.geometry.setAttribute('position', new THREE.BufferAttribute(pts, 3));
  jointPoints.geometry.computeBoundingSphere();
  $('commands').textContent = state.commands.map((c) =>
    `${c.joint}:${typeof c.axis === 'string' ? c.axis : c.axis.join(',')}:${c.angle}`).join('\n');
}

function draw() {
  resize();
  renderer.render(scene, camera);
}

function loop(nowMs) {
  const dt = state.lastFrameMs ? (nowMs - state.lastFrameMs) / 1000 : 0;
  if (state.lastFrameMs) {
    state.frameMs.push(nowMs - state.lastFrameMs);
    if (state.frameMs.length > 60) state.frameMs.shift();
    const mean = state.frameMs.reduce((a, b) => a + b, 0) / state.frameMs.length;
    $('fps').textContent = `${(1000 / mean).toFixed(1)} fps`;
  }
  state.lastFrameMs = nowMs;
  if (state.playing && state.motion >= 0) {
    const mo = state.motions[state.motion];
    const end = mo.times[mo.times.length - 1];
    state.time += dt * state.speed;
    if (state.time > end) state.time = state.loop && end > 0 ? state.time % end : end;
    $('time').value = end > 0 ? state.time / end : 0;
    $('clock').textContent = `${state.time.toFixed(2)} s`;
    applyPose();
  }
  if (!state.fixedCamera) controls.update();
  draw();
  requestAnimationFrame(loop);
}

function addMotion(json, name) {
  const m = state.model;
  if (json.format !== 'splatrig.motion/1') throw new Error(`${name}: not a splatrig.motion/1 file`);
  const frames = json.frames;
  if (!Array.isArray(frames) || frames.length === 0) throw new Error(`${name}: no frames`);
  const poses = frames.map((f) => {
    const p = m.poseFromCommands(f.commands || []);
    if (f.root) p.root = f.root.slice();
    return p;
  });
  const times = frames.map((f, k) => (typeof f.t === 'number' ? f.t : k / json.fps));
  state.motions.push({ name, poses, times, json });
  const opt = document.createElement('option');
  opt.value = String(state.motions.length - 1);
  opt.textContent = name;
  $('motion').appendChild(opt);
  return state.motions.length - 1;
}

function setMotion(i) {
  state.motion = i;
  state.time = 0;
  $('motion').value = String(i);
  applyPose();
}

function download(text, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
  a.download = name;
  a.click();
}

function wireUi() {
  const m = state.model;
  const none = document.createElement('option');
  none.value = '-1'; none.textContent = '(editor pose)';
  $('motion').prepend(none);
  $('motion').value = String(state.motion);
  $('motion').onchange = () => setMotion(Number($('motion').value));
  $('play').onclick = () => { state.playing = !state.playing; $('play').textContent = state.playing ? 'pause' : 'play'; };
  $('speed').onchange = () => { state.speed = Number($('speed').value) || 1; };
  $('loop').onchange = () => { state.loop = $('loop').checked; };
  $('time').oninput = () => {
    if (state.motion < 0) return;
    const mo = state.motions[state.motion];
    state.time = Number($('time').value) * mo.times[mo.times.length - 1];
    $('clock').textContent = `${state.time.toFixed(2)} s`;
    applyPose();
  };
  for (const j of m.joints) {
    const o = document.createElement('option');
    o.value = String(j.id);
    o.textContent = `${j.id} ${j.name}${j.vrm ? ` (${j.vrm})` : ''}`;
    $('joint').appendChild(o);
  }
  $('joint').value = '24';
  $('apply').onclick = () => {
    const joint = Number($('joint').value);
    for (const axis of ['x', 'y', 'z']) {
      const angle = Number($(`r${axis}`).value);
      if (angle !== 0) state.commands.push({ joint, axis, angle });
      $(`r${axis}`).value = '0';
    }
    setMotion(-1);
  };
  $('undo').onclick = () => { state.commands.pop(); setMotion(-1); };
  $('reset').onclick = () => { state.commands = []; setMotion(-1); };
  $('key').onclick = () => { state.keys.push({ commands: state.commands.slice() }); $('status').textContent = `${state.keys.length} key frames`; };
  $('save-pose').onclick = () => download(poseJson(state.commands), 'pose.json');
  $('save-motion').onclick = () => download(motionJson(state.keys, 1), 'motion.json');
  $('load').onchange = async () => {
    const f = $('load').files[0];
    if (!f) return;
    const json = JSON.parse(await f.text());
    if (json.format === 'splatrig.pose/1') { state.commands = json.commands.map((c) => m.normalizeCommand(c)); setMotion(-1); }
    else setMotion(addMotion(json, f.name));
  };
  $('bones').onchange = () => { skeletonLines.visible = jointPoints.visible = $('bones').checked; };
  $('bg').oninput = () => { scene.background = new THREE.Color($('bg').value); };
  // Click near a joint (in pixels) to select it in the editor.
  canvas.addEventListener('click', (e) => {
    const posed = m.forward(currentPose());
    let best = -1, bestD = 12;
    const rect = canvas.getBoundingClientRect();
    posed.position.forEach((p, j) => {
      const v = new THREE.Vector3(...p).project(camera);
      const x = (v.x + 1) / 2 * rect.width, y = (1 - v.y) / 2 * rect.height;
      const d = Math.hypot(x - (e.clientX - rect.left), y - (e.clientY - rect.top));
      if (d < bestD) { bestD = d; best = j; }
    });
    if (best >= 0) $('joint').value = String(best);
  });
}

async function main() {
  const view = await fetchOk('rig/view.json', 'json');
  if (view.format !== 'splatrig.view/1') throw new Error('rig/view.json: not splatrig.view/1');
  state.view = view;
  state.model = new RigModel(view);
  const [avatar, skinBytes] = await Promise.all([fetchOk(`rig/${view.avatar}`), fetchOk(`rig/${view.skin}`)]);
  const mesh = new SplatMesh({ fileBytes: new Uint8Array(avatar), fileName: view.avatar });
  await mesh.initialized;
  if (mesh.numSplats !== view.count) throw new Error(`avatar has ${mesh.numSplats} splats, view.json says ${view.count}`);
  // Bone count + 1: the last "bone" is the identity, for Gaussians bound to no bone.
  state.boneCount = view.bones.length;
  const skin = new SplatSkinning({ mesh, numSplats: view.count, numBones: view.bones.length + 1,
    mode: view.skinning === 'lbs' ? SplatSkinningMode.LINEAR_BLEND : SplatSkinningMode.DUAL_QUATERNION });
  const packed = new Uint16Array(skinBytes);
  if (packed.length !== view.count * 4) throw new Error(`rig/${view.skin}: ${packed.length / 4} Gaussians, expected ${view.count}`);
  skin.skinData.set(packed);
  skin.skinTexture.needsUpdate = true;
  const id = new THREE.Quaternion(), zero = new THREE.Vector3();
  for (let b = 0; b <= view.bones.length; ++b) skin.setRestQuatPos(b, id, zero);
  mesh.skinning = skin;
  state.mesh = mesh; state.skin = skin;
  scene.add(mesh);
  for (const mo of view.motions || []) addMotion(await fetchOk(`rig/${mo.file}`, 'json'), mo.name);
  applyCamera(view.camera);
  controls.target.set(...view.target);
  controls.update();
  wireUi();
  if (state.motions.length && !params.has('headless')) { setMotion(0); }
  applyPose();
  draw();
  $('status').textContent = `${view.count.toLocaleString()} Gaussians, ${view.bones.length} bones, ` +
    `${state.motions.length} motions`;
  requestAnimationFrame(loop);
  resolveReady(true);
}

window.splatrig = {
  ready,
  info: () => ({ splats: state.mesh ? state.mesh.numSplats : 0, bones: state.boneCount,
    joints: state.model ? state.model.joints.length : 0, motions: state.motions.map((m) => m.name),
    skinning: state.view && state.view.skinning, fps: state.frameMs.length ? 1000 / (state.frameMs.reduce((a, b) => a + b, 0) / state.frameMs.length) : 0 }),
  setPose(commands) {
    state.commands = commands.map((c) => state.model.normalizeCommand(c));
    state.motion = -1;
    applyPose();
  },
  getPose: () => state.commands.map((c) => ({ ...c })),
  poseJson: () => poseJson(state.commands),
  addKeyFrame() { state.keys.push({ commands: state.commands.slice() }); return state.keys.length; },
  motionJson: (fps = 1) => motionJson(state.keys, fps),
  loadMotion: (json, name = 'motion') => addMotion(json, name),
  setMotion,
  setTime(t) {
    state.time = t;
    if (state.motion >= 0) {
      const mo = state.motions[state.motion], end = mo.times[mo.times.length - 1];
      $('time').value = end > 0 ? t / end : 0;
    }
    $('clock').textContent = `${t.toFixed(2)} s`;
    applyPose();
  },
  play() { state.playing = true; },
  pause() { state.playing = false; },
  setCamera(cam) { state.fixedCamera = cam; applyCamera(cam); resize(); },
  setBackground(rgb) { scene.background = new THREE.Color(rgb[0], rgb[1], rgb[2]); },
  showSkeleton(on) { skeletonLines.visible = jointPoints.visible = on; },
  // Draws until Spark has finished sorting and generating for the current pose and camera (two
  // identical frames in a row, at least minFrames), then returns the image as a PNG data URL.
  async renderFrame(minFrames = 3, maxFrames = 300) {
    let last = '', same = 0;
    for (let i = 0; i < maxFrames; ++i) {
      draw();
      await new Promise((r) => requestAnimationFrame(r));
      draw();
      const busy = spark.sorting || spark.sortDirty || state.mesh.needsUpdate;
      const url = canvas.toDataURL('image/png');
      same = !busy && url === last ? same + 1 : 0;
      last = url;
      if (i + 1 >= minFrames && same >= 1) return url;
    }
    return last;
  },
};

main().catch((e) => fail(e.message));
