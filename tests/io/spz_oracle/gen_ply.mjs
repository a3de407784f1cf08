// Writes a small, deliberately asymmetric INRIA-layout 3DGS .ply (binary little endian,
// all float32, SH degree 3) used to probe how splat-transform maps ply values to .spz bytes.
//
//   node gen_ply.mjs [out.ply]        (default: in.ply next to this script)
//
// Layout: x y z nx ny nz f_dc_0..2 f_rest_0..44 opacity scale_0..2 rot_0..3 (rot_0 = w).
// f_rest is channel-major as in INRIA ply: f_rest_[c*15 + k] = channel c, coefficient k.
//
// Gaussians 0..2 are "probes": only channel c = index has non-zero f_rest, and coefficient k of
// that channel holds the distinct level LEVELS[k] (exactly representable after SH quantisation
// with shRestBits = 4 and sh1Bits = 5), so the position of every f_rest value in the spz SH block
// and any sign flip can be read back unambiguously. Gaussians 3..7 carry arbitrary values in all
// properties (for round-trip error measurement).
import { writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const outPath = process.argv[2] ?? join(here, 'in.ply');

const NREST = 45;
const LEVELS = [0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, -0.125, -0.25, -0.375, -0.5, -0.625,
    -0.75, -0.875, -1.0];

const rows = [];
const push = (g) => rows.push(g);

// probes
const probePos = [[1.5, -2.25, 3.0], [-0.75, 0.5, -4.125], [2.0, 1.0, -0.5]];
const probeRot = [[0.9, 0.1, -0.3, 0.2], [0.2, -0.85, 0.3, 0.1], [-0.1, 0.2, 0.3, -0.9]];
for (let c = 0; c < 3; c++) {
    const rest = new Array(NREST).fill(0);
    for (let k = 0; k < 15; k++) rest[c * 15 + k] = LEVELS[k];
    push({
        pos: probePos[c],
        dc: [0.3 * (c + 1), -0.2 * (c + 1), 0.1],
        rest,
        opacity: -1 + c,
        scale: [-3 - 0.5 * c, -2 - 0.25 * c, -4.5 + c],
        rot: probeRot[c]
    });
}

// general gaussians: deterministic pseudo-random values
let seed = 12345;
const rnd = () => {
    seed = (seed * 1103515245 + 12345) >>> 0;
    return seed / 4294967296;
};
const general = [
    [0.123456, -7.654321, 11.111111],
    [-100.3779, 42.4242, -0.000123],
    [3.3333333, 0.0001, -2.71828],
    [-0.5, -0.5, -0.5],
    [1000.0, -999.75, 0.015625]
];
for (let g = 0; g < general.length; g++) {
    const rest = [];
    for (let i = 0; i < NREST; i++) rest.push((rnd() * 2 - 1) * 0.9);
    // unnormalised quaternion for g == 1 (ply readers normalise); negative w for g == 2
    const q = [rnd() * 2 - 1, rnd() * 2 - 1, rnd() * 2 - 1, rnd() * 2 - 1];
    if (g === 1) for (let i = 0; i < 4; i++) q[i] *= 3.0;
    if (g === 2) q[0] = -Math.abs(q[0]) - 0.5;
    push({
        pos: general[g],
        dc: [rnd() * 4 - 2, rnd() * 4 - 2, rnd() * 4 - 2],
        rest,
        opacity: rnd() * 10 - 5,
        scale: [rnd() * 8 - 9, rnd() * 8 - 9, rnd() * 8 - 9],
        rot: q
    });
}

const props = ['x', 'y', 'z', 'nx', 'ny', 'nz', 'f_dc_0', 'f_dc_1', 'f_dc_2'];
for (let i = 0; i < NREST; i++) props.push(`f_rest_${i}`);
props.push('opacity', 'scale_0', 'scale_1', 'scale_2', 'rot_0', 'rot_1', 'rot_2', 'rot_3');

let header = `ply\nformat binary_little_endian 1.0\nelement vertex ${rows.length}\n`;
for (const p of props) header += `property float ${p}\n`;
header += 'end_header\n';

const body = new Float32Array(rows.length * props.length);
rows.forEach((r, i) => {
    const v = [...r.pos, 0, 0, 0, ...r.dc, ...r.rest, r.opacity, ...r.scale, ...r.rot];
    if (v.length !== props.length) throw new Error('bad row');
    body.set(v, i * props.length);
});
writeFileSync(outPath, Buffer.concat([Buffer.from(header, 'ascii'), Buffer.from(body.buffer)]));
console.log(`wrote ${outPath}: ${rows.length} gaussians, ${props.length} float properties`);
