// Puts renders of the same view side by side in one PNG, for people to look at, each with a
// one-line label strip above it (a built-in 5x7 pixel font: A-Z, 0-9 and . , - = : ( ) / | % and
// space; lower case is shown as upper case, anything else as a blank).
//
//   node side_by_side.mjs OUT.png A.png B.png [C.png ...] [--label TEXT]...
//
// The n-th --label goes over the n-th picture. Pictures are grey, grey+alpha, RGB or RGBA
// 8-bit PNGs of one height (widths may differ), each shown as its RGB on black: for splatrig's
// renders (RGB on --background 0,0,0) and Babylon's (babylon_render.mjs: its splat blending
// composites colour "over" onto the transparent black clear, so its RGB already is the picture
// on black, premultiplied) that is the picture; alpha is dropped. A 2-pixel grey rule separates
// the panels. Prints nothing; exit 1 on a bad input.
import { readFileSync, writeFileSync } from 'node:fs';
import { decodePng, encodePng } from './png.mjs';

// 5x7 glyphs, one number per row, bit 4 = leftmost pixel.
const kFont = {
  A: [14, 17, 17, 31, 17, 17, 17], B: [30, 17, 17, 30, 17, 17, 30], C: [14, 17, 16, 16, 16, 17, 14],
  D: [28, 18, 17, 17, 17, 18, 28], E: [31, 16, 16, 30, 16, 16, 31], F: [31, 16, 16, 30, 16, 16, 16],
  G: [14, 17, 16, 23, 17, 17, 15], H: [17, 17, 17, 31, 17, 17, 17], I: [14, 4, 4, 4, 4, 4, 14],
  J: [7, 2, 2, 2, 2, 18, 12], K: [17, 18, 20, 24, 20, 18, 17], L: [16, 16, 16, 16, 16, 16, 31],
  M: [17, 27, 21, 21, 17, 17, 17], N: [17, 17, 25, 21, 19, 17, 17], O: [14, 17, 17, 17, 17, 17, 14],
  P: [30, 17, 17, 30, 16, 16, 16], Q: [14, 17, 17, 17, 21, 18, 13], R: [30, 17, 17, 30, 20, 18, 17],
  S: [15, 16, 16, 14, 1, 1, 30], T: [31, 4, 4, 4, 4, 4, 4], U: [17, 17, 17, 17, 17, 17, 14],
  V: [17, 17, 17, 17, 17, 10, 4], W: [17, 17, 17, 21, 21, 21, 10], X: [17, 17, 10, 4, 10, 17, 17],
  Y: [17, 17, 17, 10, 4, 4, 4], Z: [31, 1, 2, 4, 8, 16, 31],
  0: [14, 17, 19, 21, 25, 17, 14], 1: [4, 12, 4, 4, 4, 4, 14], 2: [14, 17, 1, 2, 4, 8, 31],
  3: [31, 2, 4, 2, 1, 17, 14], 4: [2, 6, 10, 18, 31, 2, 2], 5: [31, 16, 30, 1, 1, 17, 14],
  6: [6, 8, 16, 30, 17, 17, 14], 7: [31, 1, 2, 4, 8, 8, 8], 8: [14, 17, 17, 14, 17, 17, 14],
  9: [14, 17, 17, 15, 1, 2, 12],
  '.': [0, 0, 0, 0, 0, 12, 12], ',': [0, 0, 0, 0, 12, 4, 8], '-': [0, 0, 0, 31, 0, 0, 0],
  '=': [0, 0, 31, 0, 31, 0, 0], ':': [0, 12, 12, 0, 12, 12, 0], '(': [2, 4, 8, 8, 8, 4, 2],
  ')': [8, 4, 2, 2, 2, 4, 8], '/': [0, 1, 2, 4, 8, 16, 0], '|': [4, 4, 4, 4, 4, 4, 4],
  '%': [24, 25, 2, 4, 8, 19, 3],
};
const kSep = 2, kSepGrey = 96, kStripGrey = 24, kTextGrey = 230;

const args = process.argv.slice(2);
const files = [], labels = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--label') labels.push(args[++i] ?? '');
  else files.push(args[i]);
}
if (files.length < 3) {
  console.error('usage: side_by_side.mjs OUT.png A.png B.png [C.png ...] [--label TEXT]...');
  process.exit(2);
}
const out = files.shift();
let pics;
try {
  pics = files.map((f) => decodePng(readFileSync(f), f));
} catch (e) {
  console.error(`side_by_side: ${e.message}`);
  process.exit(1);
}
const height = pics[0].height;
if (pics.some((p) => p.height !== height)) {
  console.error(`side_by_side: heights differ (${pics.map((p) => p.height).join(', ')})`);
  process.exit(1);
}

// The label strip: text at scale 2 where every label fits its panel so, else 1.
const fits = (s) => pics.every((p, i) => (labels[i] ?? '').length * 6 * s + 4 <= p.width);
const scale = labels.length ? (fits(2) ? 2 : 1) : 0;
const strip = labels.length ? 7 * scale + 6 : 0;
const width = pics.reduce((s, p) => s + p.width, 0) + kSep * (pics.length - 1);
const H = strip + height;
const img = new Uint8Array(width * H * 3).fill(kStripGrey);
const put = (x, y, v) => { img.fill(v, (y * width + x) * 3, (y * width + x) * 3 + 3); };

let x0 = 0;
for (const [n, p] of pics.entries()) {
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < p.width; x++) {
      const s = (y * p.width + x) * p.channels, d = ((strip + y) * width + x0 + x) * 3;
      for (let k = 0; k < 3; k++) img[d + k] = p.data[s + (p.channels >= 3 ? k : 0)];
    }
  }
  const text = (labels[n] ?? '').toUpperCase();
  for (let c = 0; c < text.length; c++) {
    const glyph = kFont[text[c]];
    if (!glyph) continue;
    for (let gy = 0; gy < 7; gy++) {
      for (let gx = 0; gx < 5; gx++) {
        if (!(glyph[gy] & (16 >> gx))) continue;
        for (let sy = 0; sy < scale; sy++) {
          for (let sx = 0; sx < scale; sx++) {
            const x = x0 + 3 + (c * 6 + gx) * scale + sx;
            if (x < x0 + p.width) put(x, 3 + gy * scale + sy, kTextGrey);
          }
        }
      }
    }
  }
  x0 += p.width;
  if (n + 1 < pics.length) {
    for (let y = 0; y < H; y++) for (let k = 0; k < kSep; k++) put(x0 + k, y, kSepGrey);
    x0 += kSep;
  }
}
writeFileSync(out, encodePng({ width, height: H, channels: 3, data: img }));
