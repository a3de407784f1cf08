// Re-encodes in.ply's gaussians as a version-2 .spz (3-byte "first three" quaternions, gzip) with
// the reference library (@adobe/spz wasm, from = UNSPECIFIED, i.e. no axis flip, like
// splat-transform's writer), since splat-transform itself only writes versions 3 and 4.
// Also probes two edge cases of the reference encoder/decoder (printed, no files written):
// position overflow past +-2^(23-fractionalBits) and alpha bytes 0/255.
//
//   node make_v2.mjs     -> out_v2.spz
import { writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { homedir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { readPly } from './ply_io.mjs';
import { decodeSpz } from './spz_decode.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const { default: createModule } = await import(join(homedir(), '.cache/splatrig/npm/node_modules/@adobe/spz/dist/spz.js'));
const spz = await createModule();
const U = spz.CoordinateSystem.UNSPECIFIED;

const v = readPly(join(here, 'in.ply')).elements.vertex;
const n = v.count;
const c = (k) => v.cols[k];
const D = 15;
const cloud = {
    numPoints: n, shDegree: 3, antialiased: false, extensions: [],
    positions: new Float32Array(n * 3), scales: new Float32Array(n * 3), rotations: new Float32Array(n * 4),
    alphas: new Float32Array(n), colors: new Float32Array(n * 3), sh: new Float32Array(n * 45)
};
for (let i = 0; i < n; i++) {
    ['x', 'y', 'z'].forEach((k, j) => { cloud.positions[i * 3 + j] = c(k)[i]; });
    [0, 1, 2].forEach((j) => {
        cloud.scales[i * 3 + j] = c(`scale_${j}`)[i];
        cloud.colors[i * 3 + j] = c(`f_dc_${j}`)[i];
    });
    cloud.rotations.set([c('rot_1')[i], c('rot_2')[i], c('rot_3')[i], c('rot_0')[i]], i * 4);
    cloud.alphas[i] = c('opacity')[i];
    for (let k = 0; k < D; k++) for (let ch = 0; ch < 3; ch++) cloud.sh[i * 45 + k * 3 + ch] = c(`f_rest_${ch * D + k}`)[i];
}
const bytes = spz.saveSpzToBuffer(cloud, { version: 2, from: U, sh1Bits: 5, shRestBits: 4 });
writeFileSync(join(here, 'out_v2.spz'), bytes);
console.log('out_v2.spz header:', JSON.stringify(decodeSpz(bytes).header), `${bytes.length} bytes`);

// edge cases
const one = (pos, alpha) => ({
    numPoints: 1, shDegree: 0, antialiased: false, extensions: [],
    positions: new Float32Array(pos), scales: new Float32Array([-20, 0, 8]), rotations: new Float32Array([0, 0, 0, 1]),
    alphas: new Float32Array([alpha]), colors: new Float32Array([5, -5, 0]), sh: new Float32Array(0)
});
for (const [pos, a] of [[[2047.9, -2048, 3000.5], 20], [[0.00006, -0.00006, 0.0001220703125], -20]]) {
    const b = spz.saveSpzToBuffer(one(pos, a), { version: 4, from: U, sh1Bits: 5, shRestBits: 4 });
    const d = decodeSpz(b);
    const back = spz.loadSpzFromBuffer(b, { to: U });
    console.log(`in pos=(${pos}) alpha=${a} scales=(-20,0,8) colors=(5,-5,0) -> header numStreams=${d.header.numStreams}`);
    console.log(`   stored: pos=(${d.gaussians[0].position}) alphaByte=${d.gaussians[0].raw.alpha} scaleBytes=(${d.gaussians[0].raw.scales}) colorBytes=(${d.gaussians[0].raw.colors})`);
    console.log(`   reference loadSpz: pos=(${Array.from(back.positions)}) alpha=${back.alphas[0]} scales=(${Array.from(back.scales)}) colors=(${Array.from(back.colors).map((x) => x.toFixed(4))})`);
}
