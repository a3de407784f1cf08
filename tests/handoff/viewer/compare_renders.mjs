// The page's render against the CLI's, same camera: silhouette IoU (a pixel is covered when any
// channel > 2 of 255, on black) and mean |RGB difference| over the union of both silhouettes.
//   node compare_renders.mjs PAGE.png CLI.png [--min-iou 0.95] [--max-mean 8]
// Prints one line; exit 1 when outside the bounds or the sizes differ.
import { readFileSync } from 'node:fs';
import { decodePng } from '../engines/png.mjs';

const args = process.argv.slice(2);
const files = [];
let minIou = 0.95, maxMean = 8;
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--min-iou') minIou = Number(args[++i]);
  else if (args[i] === '--max-mean') maxMean = Number(args[++i]);
  else files.push(args[i]);
}
const [a, b] = files.map((f) => decodePng(readFileSync(f), f));
if (a.width !== b.width || a.height !== b.height) {
  console.log(`FAIL: sizes differ (${a.width}x${a.height} vs ${b.width}x${b.height})`);
  process.exit(1);
}
let inter = 0, union = 0, diff = 0;
const n = a.width * a.height;
for (let p = 0; p < n; ++p) {
  const pa = p * a.channels, pb = p * b.channels;
  const ca = Math.max(a.data[pa], a.data[pa + 1], a.data[pa + 2]) > 2;
  const cb = Math.max(b.data[pb], b.data[pb + 1], b.data[pb + 2]) > 2;
  if (ca && cb) ++inter;
  if (ca || cb) {
    ++union;
    diff += (Math.abs(a.data[pa] - b.data[pb]) + Math.abs(a.data[pa + 1] - b.data[pb + 1]) +
             Math.abs(a.data[pa + 2] - b.data[pb + 2])) / 3;
  }
}
const iou = union ? inter / union : 1, mean = union ? diff / union : 0;
const ok = iou >= minIou && mean <= maxMean;
console.log(`${ok ? 'ok' : 'FAIL'}: IoU ${iou.toFixed(4)} (>= ${minIou}), mean |d| ${mean.toFixed(2)}/255 ` +
            `(<= ${maxMean}) over ${union} px`);
process.exit(ok ? 0 : 1);
