// Probes the reference library itself (@adobe/spz 0.3.2 = nianticlabs/spz compiled to wasm, the
// backend splat-transform writes with) for its coordinate conversions:
//   1. loadSpzFromBuffer(out_v4.spz, {to: UNSPECIFIED | RUB | RDF}) -> which signs change
//   2. saveSpzToBuffer(cloud, {from: RDF}) vs {from: UNSPECIFIED}   -> which stored values flip
//
//   node ref_wasm_check.mjs
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { homedir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { decodeSpz } from './spz_decode.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const spzPath = join(homedir(), '.cache/splatrig/npm/node_modules/@adobe/spz/dist/spz.js');
const { default: createModule } = await import(spzPath);
const spz = await createModule();
const CS = spz.CoordinateSystem;
console.log('LATEST_SPZ_HEADER_VERSION =', spz.LATEST_SPZ_HEADER_VERSION);

const bytes = new Uint8Array(readFileSync(join(here, 'out_v4.spz')));
const load = (to) => spz.loadSpzFromBuffer(bytes, { to });
const U = load(CS.UNSPECIFIED);
const sign = (a, b) => Array.from(a, (v, i) => (Math.abs(v) < 1e-9 ? '0' : Math.abs(v - b[i]) < 1e-6 ? '+' : Math.abs(v + b[i]) < 1e-6 ? '-' : '?')).join('');
for (const [name, to] of [['RUB', CS.RUB], ['RDF', CS.RDF]]) {
    const c = load(to);
    console.log(`\nloadSpz to=${name} vs to=UNSPECIFIED (per component: + same, - negated), gaussian 0 and 3:`);
    for (const i of [0, 3]) {
        console.log(`  g${i} positions xyz : ${sign(c.positions.subarray(i * 3, i * 3 + 3), U.positions.subarray(i * 3, i * 3 + 3))}`);
        console.log(`  g${i} rotations xyzw: ${sign(c.rotations.subarray(i * 4, i * 4 + 4), U.rotations.subarray(i * 4, i * 4 + 4))}`);
        console.log(`  g${i} scales/alpha/colors unchanged: ${sign(c.scales.subarray(i * 3, i * 3 + 3), U.scales.subarray(i * 3, i * 3 + 3))} ${sign(c.alphas.subarray(i, i + 1), U.alphas.subarray(i, i + 1))} ${sign(c.colors.subarray(i * 3, i * 3 + 3), U.colors.subarray(i * 3, i * 3 + 3))}`);
        // sh is [coef][channel]; print per coefficient k (channel 0) the sign
        const sh = [];
        for (let k = 0; k < 15; k++) sh.push(sign([c.sh[i * 45 + k * 3]], [U.sh[i * 45 + k * 3]]));
        console.log(`  g${i} sh coef k=0..14 (R channel): ${sh.join('')}`);
    }
}

// Encode one synthetic gaussian with from=RDF and from=UNSPECIFIED, decode both raw with our
// own decoder, and compare the stored bytes.
const mk = () => ({
    numPoints: 1,
    shDegree: 3,
    antialiased: true,
    extensions: [],
    positions: new Float32Array([1.25, -2.5, 3.75]),
    scales: new Float32Array([-3, -2, -1]),
    rotations: new Float32Array([0.1, -0.3, 0.2, 0.9]), // xyzw
    alphas: new Float32Array([0.5]),
    colors: new Float32Array([0.3, -0.4, 0.2]),
    sh: new Float32Array(Array.from({ length: 45 }, (_, j) => (Math.floor(j / 3) < 7 ? 0.125 * (Math.floor(j / 3) + 1) : -0.125 * (Math.floor(j / 3) - 6))))
});
const raw = decodeSpz(spz.saveSpzToBuffer(mk(), { version: 4, from: CS.UNSPECIFIED, sh1Bits: 5, shRestBits: 4 }));
const rdf = decodeSpz(spz.saveSpzToBuffer(mk(), { version: 4, from: CS.RDF, sh1Bits: 5, shRestBits: 4 }));
const v3 = decodeSpz(spz.saveSpzToBuffer(mk(), { version: 3, from: CS.UNSPECIFIED, sh1Bits: 5, shRestBits: 4 }));
console.log('\nsaveSpz header (v4):', JSON.stringify({ ...raw.header, toc: undefined }));
console.log('saveSpz header (v3):', JSON.stringify(v3.header));
const a = raw.gaussians[0];
const b = rdf.gaussians[0];
console.log('\nsaveSpz from=RDF vs from=UNSPECIFIED, stored (decoded raw) values:');
console.log(`  positions xyz : ${sign(b.position, a.position)}   (${a.position} vs ${b.position})`);
const dot = a.rotationXYZW.reduce((s, v, i) => s + v * b.rotationXYZW[i], 0);
const bq = dot < 0 ? b.rotationXYZW.map((v) => -v) : b.rotationXYZW;
console.log(`  rotation xyzw : ${sign(bq.map((v) => +v.toFixed(3)), a.rotationXYZW.map((v) => +v.toFixed(3)))}   (sign-aligned)`);
const shs = [];
for (let k = 0; k < 15; k++) shs.push(sign([b.sh[k * 3]], [a.sh[k * 3]]));
console.log(`  sh coef k=0..14: ${shs.join('')}`);
console.log(`  scales ${sign(b.scale, a.scale)} colors ${sign(b.color, a.color)} alpha ${sign([b.alphaLogit], [a.alphaLogit])}`);
