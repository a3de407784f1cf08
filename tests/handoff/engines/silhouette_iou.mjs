// Silhouette intersection-over-union of two renders of the same view.
//
//   node silhouette_iou.mjs A.png B.png [--min IOU] [--diff DIFF.png] [--colour A_RGB.png B_RGBA.png]
//
// A pixel is covered when, by the PNG's channels: 1 (grey, e.g. `splatrig render --depth`,
// which is black where alpha < 0.5): value > 0; 2 or 4 (with alpha): alpha >= 128 (alpha > 0.5);
// 3 (RGB on black): any channel > 0. --diff writes white where both cover, red where only A,
// green where only B. --colour: also the mean and 99th percentile of |RGB difference| (0..255)
// over the pixels both cover, of an RGB render against an RGBA one. Prints one line; exit 1
// when the IoU is below --min (default 0: never) or the sizes differ.
import { readFileSync, writeFileSync } from 'node:fs';
import { decodePng, encodePng } from './png.mjs';

const args = process.argv.slice(2);
const files = [];
let min = 0, diff = '', colour = null;
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--min') min = Number(args[++i]);
  else if (args[i] === '--diff') diff = args[++i];
  else if (args[i] === '--colour') colour = [args[++i], args[++i]];
  else files.push(args[i]);
}
if (files.length !== 2) {
  console.error('usage: silhouette_iou.mjs A.png B.png [--min IOU] [--diff DIFF.png]');
  process.exit(2);
}

const mask = (file) => {
  const im = decodePng(readFileSync(file), file);
  const n = im.width * im.height, c = im.channels, m = new Uint8Array(n);
  for (let i = 0; i < n; i++) {
    if (c === 1) m[i] = im.data[i] > 0;
    else if (c === 2 || c === 4) m[i] = im.data[i * c + c - 1] >= 128;
    else m[i] = im.data[i * 3] > 0 || im.data[i * 3 + 1] > 0 || im.data[i * 3 + 2] > 0;
  }
  return { width: im.width, height: im.height, m };
};
const a = mask(files[0]), b = mask(files[1]);
if (a.width !== b.width || a.height !== b.height) {
  console.log(`FAIL silhouette: sizes differ (${a.width}x${a.height} vs ${b.width}x${b.height})`);
  process.exit(1);
}
let inter = 0, onlyA = 0, onlyB = 0;
const out = new Uint8Array(a.m.length * 3);
for (let i = 0; i < a.m.length; i++) {
  if (a.m[i] && b.m[i]) { inter++; out.fill(255, i * 3, i * 3 + 3); }
  else if (a.m[i]) { onlyA++; out[i * 3] = 255; }
  else if (b.m[i]) { onlyB++; out[i * 3 + 1] = 255; }
}
const union = inter + onlyA + onlyB;
const iou = union ? inter / union : 1;
if (diff) writeFileSync(diff, encodePng({ width: a.width, height: a.height, channels: 3, data: out }));

let colourText = '';
if (colour) {
  const ca = decodePng(readFileSync(colour[0]), colour[0]);
  const cb = decodePng(readFileSync(colour[1]), colour[1]);
  const d = [];
  for (let i = 0; i < a.m.length; i++) {
    if (!(a.m[i] && b.m[i])) continue;
    for (let k = 0; k < 3; k++) {
      d.push(Math.abs(ca.data[i * ca.channels + k] - cb.data[i * cb.channels + k]));
    }
  }
  d.sort((x, y) => x - y);
  const mean = d.reduce((s, v) => s + v, 0) / Math.max(1, d.length);
  colourText = ` colour |d| mean=${mean.toFixed(2)} p99=${d[Math.floor(0.99 * (d.length - 1))] ?? 0}`;
}
console.log(`silhouette IoU=${iou.toFixed(4)} (A=${inter + onlyA} px, B=${inter + onlyB} px, ` +
  `both=${inter}, only A=${onlyA}, only B=${onlyB})${colourText}`);
if (iou < min) {
  console.log(`FAIL silhouette IoU ${iou.toFixed(4)} below ${min}`);
  process.exit(1);
}
