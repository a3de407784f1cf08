// splatrig's rig maths in the browser, written to give the same numbers as the C++ library:
// rotation commands -> per-joint local rotations (rig/pose.cpp apply_command), forward
// kinematics (forward_kinematics), bone transforms (bone_transforms), slerp between poses
// (interpolate_poses), and the pose/motion JSON exactly as `splatrig pose --save-commands`
// writes it (nlohmann-json dump(2)). Quaternions are [w, x, y, z] in double precision.

export const kRigJointCount = 41;

const kIdentity = [1, 0, 0, 0];

function qmul(a, b) {  // Eigen's quaternion product a * b
  return [
    a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
    a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
    a[0] * b[2] + a[2] * b[0] + a[3] * b[1] - a[1] * b[3],
    a[0] * b[3] + a[3] * b[0] + a[1] * b[2] - a[2] * b[1],
  ];
}
const qconj = (q) => [q[0], -q[1], -q[2], -q[3]];
function qnormalize(q) {
  const n = Math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return n > 0 ? [q[0] / n, q[1] / n, q[2] / n, q[3] / n] : q.slice();
}
const isIdentity = (q) => q[0] === 1 && q[1] === 0 && q[2] === 0 && q[3] === 0;

function qmat(q) {  // rotation matrix, row-major 3x3 (Eigen toRotationMatrix)
  const [w, x, y, z] = q;
  const tx = 2 * x, ty = 2 * y, tz = 2 * z;
  const twx = tx * w, twy = ty * w, twz = tz * w, txx = tx * x, txy = ty * x, txz = tz * x;
  const tyy = ty * y, tyz = tz * y, tzz = tz * z;
  return [1 - (tyy + tzz), txy - twz, txz + twy,
          txy + twz, 1 - (txx + tzz), tyz - twx,
          txz - twy, tyz + twx, 1 - (txx + tyy)];
}
const mv = (m, v) => [m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
                      m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
                      m[6] * v[0] + m[7] * v[1] + m[8] * v[2]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];

// The unit axis of a command: 'x' | 'y' | 'z' or [x, y, z], normalised as the CLI's parser does
// (Eigen's stableNormalized: scaled by the largest |component| first).
export function commandAxis(axis) {
  if (axis === 'x' || axis === 'X') return [1, 0, 0];
  if (axis === 'y' || axis === 'Y') return [0, 1, 0];
  if (axis === 'z' || axis === 'Z') return [0, 0, 1];
  if (!Array.isArray(axis) || axis.length !== 3 || !axis.every(Number.isFinite))
    throw new Error(`axis ${JSON.stringify(axis)} must be x, y, z or three finite numbers`);
  const w = Math.max(Math.abs(axis[0]), Math.abs(axis[1]), Math.abs(axis[2]));
  if (w === 0) throw new Error('axis is zero');
  const a = [axis[0] / w, axis[1] / w, axis[2] / w];
  const n = Math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * w;
  return [axis[0] / n, axis[1] / n, axis[2] / n];
}
// Eigen's normalized(): what apply_command does to the parsed axis.
function normalized(v) {
  const n = Math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return [v[0] / n, v[1] / n, v[2] / n];
}

export class RigModel {
  // view: the rig's view.json (splatrig.view/1): joints [{id, name, vrm, mixamo, parent, rest}],
  // order (depth-first joint ids), bones [{a, b, carrier}].
  constructor(view) {
    this.joints = view.joints;
    this.parent = view.joints.map((j) => j.parent);
    this.rest = view.joints.map((j) => j.rest);
    this.order = view.order;
    this.bones = view.bones;
    this.byName = new Map();
    for (const j of view.joints) {
      for (const n of [j.name, j.vrm, j.mixamo, j.mixamo && `mixamorig:${j.mixamo}`])
        if (n) this.byName.set(n.toLowerCase(), j.id);
    }
  }

  jointId(joint) {
    if (typeof joint === 'number' && Number.isInteger(joint) && joint >= 0 && joint < kRigJointCount)
      return joint;
    if (typeof joint === 'string') {
      const id = this.byName.get(joint.toLowerCase());
      if (id !== undefined) return id;
    }
    throw new Error(`unknown joint ${JSON.stringify(joint)}`);
  }

  // A command {joint, axis, angle} with the joint as its id and the axis kept as written.
  normalizeCommand(c) {
    const joint = this.jointId(c.joint);
    if (!Number.isFinite(c.angle)) throw new Error(`angle must be a finite number of degrees`);
    const axis = typeof c.axis === 'string' ? c.axis.toLowerCase() : commandAxis(c.axis);
    commandAxis(axis);
    return { joint, axis, angle: c.angle };
  }

  restPose() {
    return { local: Array.from({ length: kRigJointCount }, () => kIdentity.slice()), root: [0, 0, 0] };
  }

  // apply_command: the subtree below the joint turns about the joint's current position.
  applyCommand(pose, c) {
    const turn = c.angle % 360;  // std::fmod
    if (turn === 0) return;
    const axis = normalized(commandAxis(c.axis));
    const half = 0.5 * (turn * (Math.PI / 180));
    const s = Math.sin(half);
    const d = [Math.cos(half), axis[0] * s, axis[1] * s, axis[2] * s];
    const chain = [];
    for (let p = this.parent[c.joint]; p >= 0; p = this.parent[p]) chain.push(p);
    let parentWorld = kIdentity.slice();
    for (let k = chain.length - 1; k >= 0; --k) parentWorld = qmul(parentWorld, pose.local[chain[k]]);
    const l = pose.local[c.joint];
    pose.local[c.joint] = qnormalize(chain.length === 0 || isIdentity(parentWorld)
      ? qmul(d, l) : qmul(qmul(qmul(qconj(parentWorld), d), parentWorld), l));
  }

  poseFromCommands(commands) {
    const pose = this.restPose();
    for (const c of commands) this.applyCommand(pose, this.normalizeCommand(c));
    return pose;
  }

  // forward_kinematics: per joint {quat, rot (3x3), t, identity} and the posed positions.
  forward(pose) {
    const n = kRigJointCount;
    const g = new Array(n), position = new Array(n);
    const translated = !(pose.root[0] === 0 && pose.root[1] === 0 && pose.root[2] === 0);
    for (const j of this.order) {
      const p = this.parent[j], l = pose.local[j], r = this.rest[j];
      if (p < 0) {
        position[j] = translated ? add(r, pose.root) : r.slice();
        if (isIdentity(l) && !translated) { g[j] = { identity: true, quat: kIdentity, rot: qmat(kIdentity), t: [0, 0, 0] }; continue; }
        if (isIdentity(l)) { g[j] = { identity: false, quat: kIdentity, rot: qmat(kIdentity), t: pose.root.slice() }; continue; }
        const q = qnormalize(l), m = qmat(q);
        g[j] = { identity: false, quat: q, rot: m, t: sub(add(r, pose.root), mv(m, r)) };
        continue;
      }
      const gp = g[p];
      position[j] = gp.identity ? r.slice() : add(mv(gp.rot, r), gp.t);
      if (isIdentity(l)) { g[j] = gp; continue; }
      const ql = qnormalize(l), rl = qmat(ql);
      if (gp.identity) {
        g[j] = { identity: false, quat: ql, rot: rl, t: sub(r, mv(rl, r)) };
      } else {
        const q = qnormalize(qmul(gp.quat, l));
        g[j] = { identity: false, quat: q, rot: qmat(q), t: add(mv(gp.rot, sub(r, mv(rl, r))), gp.t) };
      }
    }
    return { transform: g, position };
  }

  boneTransforms(posed) {
    return this.bones.map((b) => posed.transform[b.carrier]);
  }
}

// Eigen's slerp (shortest arc; linear when nearly parallel).
function qslerp(a, b, t) {
  const kOne = 1 - 1e-15;
  const d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const absD = Math.abs(d);
  let s0, s1;
  if (absD >= kOne) { s0 = 1 - t; s1 = t; } else {
    const theta = Math.acos(absD), sinTheta = Math.sin(theta);
    s0 = Math.sin((1 - t) * theta) / sinTheta;
    s1 = Math.sin(t * theta) / sinTheta;
  }
  if (d < 0) s1 = -s1;
  return [s0 * a[0] + s1 * b[0], s0 * a[1] + s1 * b[1], s0 * a[2] + s1 * b[2], s0 * a[3] + s1 * b[3]];
}

export function interpolatePoses(a, b, t) {
  if (t === 0) return a;
  if (t === 1) return b;
  return { local: a.local.map((q, j) => qslerp(q, b.local[j], t)),
           root: [0, 1, 2].map((k) => (1 - t) * a.root[k] + t * b.root[k]) };
}

// ---- JSON as nlohmann-json's dump(2) writes it ----------------------------------------------

// A double as nlohmann writes it (shortest round trip; "45.0"; exponent "1e-07" outside
// 1e-4 .. 1e15).
export function formatDouble(x) {
  if (!Number.isFinite(x)) return 'null';
  if (x === 0) return Object.is(x, -0) ? '-0.0' : '0.0';
  const neg = x < 0;
  const [mant, expText] = Math.abs(x).toExponential().split('e');
  const digits = mant.replace('.', '');
  const k = digits.length, n = Number(expText) + 1;  // value = 0.d1d2.. * 10^n
  let out;
  if (k <= n && n <= 15) out = digits + '0'.repeat(n - k) + '.0';
  else if (n > 0 && n <= 15) out = digits.slice(0, n) + '.' + digits.slice(n);
  else if (n > -4 && n <= 0) out = '0.' + '0'.repeat(-n) + digits;
  else {
    const e = n - 1;
    out = (k === 1 ? digits : digits[0] + '.' + digits.slice(1)) + 'e' + (e < 0 ? '-' : '+') +
          String(Math.abs(e)).padStart(2, '0');
  }
  return neg ? '-' + out : out;
}

// Values: {int: n} for integers written as integers, numbers are doubles, strings, booleans,
// arrays and plain objects (key order kept).
export function dumpJson(v, indent = 2, level = 0) {
  const pad = (l) => ' '.repeat(indent * l);
  if (v === null) return 'null';
  if (typeof v === 'object' && 'int' in v && Object.keys(v).length === 1) return String(v.int);
  if (typeof v === 'number') return formatDouble(v);
  if (typeof v === 'string') return JSON.stringify(v);
  if (typeof v === 'boolean') return v ? 'true' : 'false';
  if (Array.isArray(v)) {
    if (v.length === 0) return '[]';
    return '[\n' + v.map((e) => pad(level + 1) + dumpJson(e, indent, level + 1)).join(',\n') + '\n' + pad(level) + ']';
  }
  const keys = Object.keys(v);
  if (keys.length === 0) return '{}';
  return '{\n' + keys.map((k) => pad(level + 1) + JSON.stringify(k) + ': ' + dumpJson(v[k], indent, level + 1)).join(',\n') + '\n' + pad(level) + '}';
}

function commandJson(c) {
  return { joint: { int: c.joint }, axis: typeof c.axis === 'string' ? c.axis : commandAxis(c.axis), angle: c.angle };
}

// pose.json (splatrig.pose/1), byte for byte as the CLI writes it.
export function poseJson(commands) {
  return dumpJson({ format: 'splatrig.pose/1', commands: commands.map(commandJson) }) + '\n';
}

// motion.json (splatrig.motion/1): key frames, each a pose from rest.
export function motionJson(frames, fps, source) {
  const m = { format: 'splatrig.motion/1', fps };
  if (source) m.source = source;
  m.frames = frames.map((f) => {
    const o = {};
    if (f.t !== undefined) o.t = f.t;
    o.commands = f.commands.map(commandJson);
    return o;
  });
  return dumpJson(m) + '\n';
}
