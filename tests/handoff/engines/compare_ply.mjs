// Compares two Gaussian-splat PLY files value by value.
//
//   node compare_ply.mjs EXPECTED.ply ACTUAL.ply [--frame identity|rz180] [--tol 1e-6]
//                        [--opacity logit|linear] [--label TEXT]
//
// --frame rz180: ACTUAL is expected to be EXPECTED turned 180 degrees about +z (what
// splat-transform does between glTF space and its "PLY space"): x, y negated; the quaternion
// (w,x,y,z) becomes (-z,-y,x,w) (up to sign); each SH coefficient of order m is multiplied by
// (-1)^m (the exact rotation of real SH about z by pi); f_dc, scales and opacity unchanged.
// The mapping is exact (sign changes and swaps), so any difference is the tools' arithmetic.
//
// Fields (grouped in the report): position x y z; rotation rot_0..3 (compared up to the sign of
// the whole quaternion); scale_0..2 (log); opacity (logit; opacity_linear is turned into a
// logit; --opacity linear compares sigmoid(opacity) instead: after a trip through a format that
// stores linear float32 opacity, as glTF does, a logit of 7 is only good to ~1e-5, its linear
// value to float32 rounding); f_dc_0..2; f_rest_*. A value passes when |a - b| <= tol * max(1, |a|, |b|): relative
// above 1, absolute below (a logit near 0, or an SH coefficient near 0, has no useful relative
// error). Printed per group: max |a-b|, max relative |a-b|/max(|a|,|b|) (over values of magnitude
// at least 1e-6: 0 against 1e-16 is not a relative error of 1), max float32 ulps apart
// (ulps of max(1, |a|, |b|)), and how many values fail. Exit 0 when all pass, 1 otherwise (counts or fields that differ too).
import { readPly } from './ply.mjs';

const args = process.argv.slice(2);
const positional = [];
let frame = 'identity';
let tol = 1e-6;
let label = '';
let opacityDomain = 'logit';
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--frame') frame = args[++i];
  else if (args[i] === '--tol') tol = Number(args[++i]);
  else if (args[i] === '--label') label = args[++i];
  else if (args[i] === '--opacity') opacityDomain = args[++i];
  else positional.push(args[i]);
}
if (positional.length !== 2 || !['identity', 'rz180'].includes(frame) || !(tol >= 0) ||
    !['logit', 'linear'].includes(opacityDomain)) {
  console.error('usage: compare_ply.mjs EXPECTED.ply ACTUAL.ply [--frame identity|rz180] [--tol T]');
  process.exit(2);
}
const prefix = label ? `${label}: ` : '';

const a = readPly(positional[0]);
const b = readPly(positional[1]);

const logit = (p) => Math.log(p / (1 - p));
const sigmoid = (v) => 1 / (1 + Math.exp(-v));
for (const ply of [a, b]) {
  if (!ply.columns.opacity && ply.columns.opacity_linear) {
    ply.columns.opacity = ply.columns.opacity_linear.map(logit);
  }
  if (opacityDomain === 'linear' && ply.columns.opacity) {
    ply.columns.opacity = ply.columns.opacity.map(sigmoid);
  }
}

const restCount = (ply) => ply.names.filter((n) => /^f_rest_\d+$/.test(n)).length;
const problems = [];
if (a.count !== b.count) problems.push(`Gaussian count ${a.count} vs ${b.count}`);
if (restCount(a) !== restCount(b)) problems.push(`f_rest count ${restCount(a)} vs ${restCount(b)}`);
const needed = ['x', 'y', 'z', 'rot_0', 'rot_1', 'rot_2', 'rot_3', 'scale_0', 'scale_1', 'scale_2',
  'opacity', 'f_dc_0', 'f_dc_1', 'f_dc_2'];
for (let k = 0; k < restCount(a); k++) needed.push(`f_rest_${k}`);
for (const n of needed) {
  if (!a.columns[n]) problems.push(`${positional[0]} lacks '${n}'`);
  if (!b.columns[n]) problems.push(`${positional[1]} lacks '${n}'`);
}
const extraA = a.names.filter((n) => !b.columns[n]);
const extraB = b.names.filter((n) => !a.columns[n] && n !== 'opacity_linear');
if (extraA.length || extraB.length) {
  console.log(`${prefix}fields only in expected: [${extraA.join(' ')}]; only in actual: [${extraB.join(' ')}]`);
}
if (problems.length) {
  for (const p of problems) console.log(`${prefix}FAIL ${p}`);
  process.exit(1);
}

// Expected value of ACTUAL's field `name` at row i, from EXPECTED (after the frame change).
const perChannel = restCount(a) / 3;
const shSign = (k) => {
  const coef = k % perChannel;           // channel-major f_rest: [R coefs][G coefs][B coefs]
  const l = Math.floor(Math.sqrt(coef + 1));
  const m = coef + 1 - l * l - l;
  return m % 2 === 0 ? 1 : -1;
};
const ca = a.columns;
const expected = (name, i) => {
  if (frame === 'identity') return ca[name][i];
  switch (name) {
    case 'x': return -ca.x[i];
    case 'y': return -ca.y[i];
    case 'rot_0': return -ca.rot_3[i];
    case 'rot_1': return -ca.rot_2[i];
    case 'rot_2': return ca.rot_1[i];
    case 'rot_3': return ca.rot_0[i];
    default:
      if (name.startsWith('f_rest_')) return shSign(Number(name.slice(7))) * ca[name][i];
      return ca[name][i];
  }
};

// Distance in float32 ulps of the larger magnitude, that magnitude taken as at least 1 (so
// below 1 it is absolute, in units of 2^-23, as the tolerance is): 0 vs 1e-16 is 0 ulps, not the
// billions a bit-pattern distance would say.
const ulps = (x, y) => {
  const m = Math.max(1, Math.abs(x), Math.abs(y));
  return Math.abs(x - y) / 2 ** (Math.floor(Math.log2(m)) - 23);
};

const groups = [
  ['position', ['x', 'y', 'z']],
  ['rotation', ['rot_0', 'rot_1', 'rot_2', 'rot_3']],
  ['scale(log)', ['scale_0', 'scale_1', 'scale_2']],
  [`opacity(${opacityDomain})`, ['opacity']],
  ['f_dc', ['f_dc_0', 'f_dc_1', 'f_dc_2']],
  ['f_rest', needed.filter((n) => n.startsWith('f_rest_'))],
];
let failed = 0;
for (const [group, names] of groups) {
  let maxAbs = 0, maxRel = 0, maxUlps = 0, bad = 0, worst = '';
  for (let i = 0; i < a.count; i++) {
    // A quaternion and its negation are the same rotation: take the sign that matches.
    let sign = 1;
    if (group === 'rotation') {
      let dot = 0;
      for (const n of names) dot += expected(n, i) * b.columns[n][i];
      sign = dot < 0 ? -1 : 1;
    }
    for (const n of names) {
      const e = sign * expected(n, i);
      const v = b.columns[n][i];
      const d = Math.abs(e - v);
      const scale = Math.max(Math.abs(e), Math.abs(v));
      const rel = scale >= 1e-6 ? d / scale : 0;  // tiny values: their absolute error says it
      const u = ulps(e, v);
      if (d > maxAbs || Number.isNaN(d)) { maxAbs = d; worst = `${n}[${i}]: ${e} vs ${v}`; }
      if (rel > maxRel) maxRel = rel;
      if (u > maxUlps) maxUlps = u;
      if (!(d <= tol * Math.max(1, scale))) bad++;
    }
  }
  failed += bad;
  console.log(`${prefix}${group.padEnd(15)} n=${String(a.count * names.length).padEnd(7)} ` +
    `max|d|=${maxAbs.toExponential(3)} max rel=${maxRel.toExponential(3)} ` +
    `max ulps=${Number(maxUlps.toPrecision(3))} fail=${bad}${bad ? `  worst ${worst}` : ''}`);
}
if (failed) {
  console.log(`${prefix}FAIL ${failed} values beyond ${tol} (relative, absolute below 1)`);
  process.exit(1);
}
console.log(`${prefix}ok: ${a.count} Gaussians, frame ${frame}, all within ${tol}`);
