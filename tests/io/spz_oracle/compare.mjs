// Compares in.ply with the .spz files splat-transform wrote from it, and with the .ply it wrote
// back from them. See README.md in this folder.
//
//   node compare.mjs            (expects in.ply, out_v{2,3,4}.spz, rt_v{2,3,4}.ply here; missing ones are skipped)
import { readFileSync, existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { decodeSpz } from './spz_decode.mjs';
import { readPly } from './ply_io.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const P = (f) => join(here, f);
const f32 = Math.fround;

// ---- reference encoders (nianticlabs/spz src/cc/load-spz.cc packGaussians), float32-emulated ----
const roundHalfAway = (x) => Math.sign(x) * Math.round(Math.abs(x)); // std::round
const toUint8 = (x) => Math.min(255, Math.max(0, roundHalfAway(x)));
const encPos = (v, fb) => {
    let q = roundHalfAway(f32(f32(v) * (1 << fb)));
    q &= 0xffffff;
    return [q & 0xff, (q >> 8) & 0xff, (q >> 16) & 0xff];
};
const encScale = (s) => toUint8(f32(f32(f32(s) + 10) * 16));
const encAlpha = (a) => toUint8(f32(f32(1 / f32(1 + f32(Math.exp(-f32(a))))) * 255));
const COLOR_K = f32(f32(0.15) * 255);
const encColor = (c) => toUint8(f32(f32(f32(c) * COLOR_K) + 127.5));
const encSH = (x, bucket) => {
    let q = Math.trunc(roundHalfAway(f32(f32(x) * 128)) + 128);
    q = Math.trunc((q + Math.trunc(bucket / 2)) / bucket) * bucket;
    return Math.min(255, Math.max(0, q));
};
const encQuatS3 = (xyzw) => {
    const n = f32(Math.sqrt(xyzw.reduce((a, b) => a + b * b, 0)));
    const q = xyzw.map((v) => f32(v / n));
    let il = 0;
    for (let i = 1; i < 4; i++) if (Math.abs(q[i]) > Math.abs(q[il])) il = i;
    const negate = q[il] < 0 ? 1 : 0;
    let comp = il;
    for (let i = 0; i < 4; i++) {
        if (i === il) continue;
        const negbit = (q[i] < 0 ? 1 : 0) ^ negate;
        const mag = Math.trunc(f32(f32(511 * f32(Math.abs(q[i]) / f32(Math.SQRT1_2))) + 0.5));
        comp = ((comp << 10) | (negbit << 9) | mag) >>> 0;
    }
    return [comp & 0xff, (comp >>> 8) & 0xff, (comp >>> 16) & 0xff, comp >>> 24];
};

const encQuatF3 = (xyzw) => {
    const n = f32(Math.sqrt(xyzw.reduce((a, b) => a + b * b, 0)));
    const q = xyzw.map((v) => f32(v / n));
    const s = q[3] < 0 ? -127.5 : 127.5;
    return [0, 1, 2].map((i) => toUint8(f32(f32(q[i] * s) + 127.5)));
};

const ply = readPly(P('in.ply')).elements.vertex;
const N = ply.count;
const col = (name) => ply.cols[name];
const restCount = ply.props.filter((p) => p.startsWith('f_rest_')).length;
const shDim = restCount / 3;

// RDF -> RUB flips from coordinateConverter (include/spz/splat-types.h): flipP = (1,-1,-1),
// flipQ (x,y,z) = (1,-1,-1), flipSh = [-1,-1,1,-1,1,1,-1,1,-1,1,-1,-1,1,-1,1, ...deg4]
const FLIP_SH = [-1, -1, 1, -1, 1, 1, -1, 1, -1, 1, -1, -1, 1, -1, 1, -1, 1, -1, 1, 1, -1, 1, -1, -1];

const eq = (a, b) => a.length === b.length && a.every((v, i) => v === b[i]);

function checkSpz(file) {
    const { header, gaussians } = decodeSpz(readFileSync(P(file)));
    const fb = header.fractionalBits;
    const stats = {};
    const tally = (prop, hyp, ok) => {
        stats[prop] ??= {};
        stats[prop][hyp] ??= [0, 0];
        stats[prop][hyp][ok ? 0 : 1]++;
    };
    for (let i = 0; i < N; i++) {
        const g = gaussians[i].raw;
        const pos = [col('x')[i], col('y')[i], col('z')[i]];
        const flipP = [1, -1, -1];
        tally('positions', 'raw', eq(g.positions, pos.flatMap((v) => encPos(v, fb))));
        tally('positions', 'RDF->RUB', eq(g.positions, pos.flatMap((v, j) => encPos(v * flipP[j], fb))));
        const sc = [0, 1, 2].map((j) => encScale(col(`scale_${j}`)[i]));
        tally('scales', 'raw', eq(g.scales, sc));
        tally('alphas', 'raw', g.alpha === encAlpha(col('opacity')[i]));
        const cc = [0, 1, 2].map((j) => encColor(col(`f_dc_${j}`)[i]));
        tally('colors', 'raw', eq(g.colors, cc));
        const q = [col('rot_1')[i], col('rot_2')[i], col('rot_3')[i], col('rot_0')[i]];
        const encQ = header.version >= 3 ? encQuatS3 : encQuatF3;
        tally('rotations', 'raw', eq(g.rotations, encQ(q)));
        tally('rotations', 'RDF->RUB', eq(g.rotations, encQ([q[0], -q[1], -q[2], q[3]])));
        const sh1 = 1 << (8 - 5);
        const shr = 1 << (8 - 4);
        const shRaw = [];
        const shFlip = [];
        for (let k = 0; k < shDim; k++) {
            for (let c = 0; c < 3; c++) {
                const v = col(`f_rest_${c * shDim + k}`)[i];
                const b = k < 3 ? sh1 : shr;
                shRaw.push(encSH(v, b));
                shFlip.push(encSH(v * FLIP_SH[k], b));
            }
        }
        tally('sh', 'raw (spz[k*3+c] = f_rest[c*D+k])', eq(g.sh, shRaw));
        tally('sh', 'RDF->RUB', eq(g.sh, shFlip));
    }
    return { header, gaussians, stats };
}

const fmtHeader = (h) => {
    const o = { ...h };
    if (o.toc) o.toc = o.toc.map((t) => `${t.stream}:${t.compressedSize}/${t.uncompressedSize}@${t.offset}`).join(' ');
    return JSON.stringify(o);
};

for (const f of ['out_v2.spz', 'out_v3.spz', 'out_v4.spz']) {
    if (!existsSync(P(f))) continue;
    const r = checkSpz(f);
    console.log(`\n=== ${f}\nheader: ${fmtHeader(r.header)}`);
    console.log('byte-exact matches of the stored bytes against the reference encoder, [gaussians matching, not matching]:');
    for (const [prop, hyps] of Object.entries(r.stats)) {
        console.log(`  ${prop.padEnd(10)} ` + Object.entries(hyps).map(([h, v]) => `${h}: [${v}]`).join('   '));
    }
    if (f === 'out_v4.spz') {
        console.log('\nSH placement, probe gaussians 0..2 (only channel c=i is non-zero; f_rest_[c*15+k] = LEVELS[k]):');
        for (let i = 0; i < 3; i++) {
            const sh = r.gaussians[i].sh;
            const cells = [];
            sh.forEach((v, j) => {
                if (v === 0) return;
                const k = Math.floor(j / 3);
                const c = j % 3;
                // find the f_rest index holding this exact value in the input
                const src = [];
                for (let m = 0; m < restCount; m++) if (col(`f_rest_${m}`)[i] === v) src.push(m);
                cells.push(`spz[${j}](k=${k},c=${c})=${v}<-f_rest_${src.join('|')}`);
            });
            console.log(`  g${i}: ${cells.join(' ')}`);
        }
        console.log('\npositions / rotations of probe gaussians (ply vs decoded spz):');
        for (let i = 0; i < 3; i++) {
            const g = r.gaussians[i];
            console.log(`  g${i}: ply xyz=(${['x', 'y', 'z'].map((c) => col(c)[i])})  spz xyz=(${g.position})`);
            const q = [col('rot_1')[i], col('rot_2')[i], col('rot_3')[i], col('rot_0')[i]];
            const n = Math.hypot(...q);
            console.log(`       ply xyzw/|q|=(${q.map((v) => (v / n).toFixed(4))})  spz xyzw=(${g.rotationXYZW.map((v) => v.toFixed(4))})`);
        }
    }
}

// ---- round trip through splat-transform: in.ply -> spz -> ply ----
function sigmoid(x) { return 1 / (1 + Math.exp(-x)); }
for (const f of ['rt_v2.ply', 'rt_v3.ply', 'rt_v4.ply']) {
    if (!existsSync(P(f))) continue;
    const rt = readPly(P(f)).elements.vertex;
    console.log(`\n=== round trip ${f} (props: ${rt.props.join(' ')})`);
    const groups = {
        position: ['x', 'y', 'z'],
        scale: ['scale_0', 'scale_1', 'scale_2'],
        f_dc: ['f_dc_0', 'f_dc_1', 'f_dc_2'],
        'f_rest band1 (k 0..2)': [],
        'f_rest band2 (k 3..7)': [],
        'f_rest band3 (k 8..14)': []
    };
    for (let c = 0; c < 3; c++) {
        for (let k = 0; k < shDim; k++) {
            const key = k < 3 ? 'f_rest band1 (k 0..2)' : k < 8 ? 'f_rest band2 (k 3..7)' : 'f_rest band3 (k 8..14)';
            groups[key].push(`f_rest_${c * shDim + k}`);
        }
    }
    for (const [g, names] of Object.entries(groups)) {
        let m = 0;
        let mi = -1;
        for (const nm of names) for (let i = 0; i < N; i++) {
            const d = Math.abs(rt.cols[nm][i] - col(nm)[i]);
            if (d > m) { m = d; mi = i; }
        }
        console.log(`  ${g.padEnd(24)} max|diff| = ${m.toExponential(4)} (gaussian ${mi})`);
    }
    let mo = 0;
    let ma = 0;
    let mq = 0;
    let mdot = 1;
    for (let i = 0; i < N; i++) {
        if (rt.cols.opacity) {
            mo = Math.max(mo, Math.abs(rt.cols.opacity[i] - col('opacity')[i]));
            ma = Math.max(ma, Math.abs(sigmoid(rt.cols.opacity[i]) - sigmoid(col('opacity')[i])));
        }
        const a = [0, 1, 2, 3].map((j) => col(`rot_${j}`)[i]);
        const b = [0, 1, 2, 3].map((j) => rt.cols[`rot_${j}`][i]);
        const na = Math.hypot(...a);
        const nb = Math.hypot(...b);
        const dot = a.reduce((s, v, j) => s + (v / na) * (b[j] / nb), 0);
        const s = dot < 0 ? -1 : 1;
        for (let j = 0; j < 4; j++) mq = Math.max(mq, Math.abs(a[j] / na - s * b[j] / nb));
        mdot = Math.min(mdot, Math.abs(dot));
    }
    console.log(`  opacity (logit)          max|diff| = ${mo.toExponential(4)}; sigmoid(opacity) max|diff| = ${ma.toExponential(4)}`);
    console.log(`  rotation (normalised, sign-aligned) max|diff| = ${mq.toExponential(4)}; min |dot| = ${mdot.toFixed(7)} (angle ${(2 * Math.acos(Math.min(1, mdot)) * 180 / Math.PI).toFixed(4)} deg)`);
}

// ---- our decoder vs splat-transform's spz reader (its spz -> ply output) ----
for (const v of [2, 3, 4]) {
    if (!existsSync(P(`out_v${v}.spz`)) || !existsSync(P(`rt_v${v}.ply`))) continue;
    const d = decodeSpz(readFileSync(P(`out_v${v}.spz`))).gaussians;
    const rt = readPly(P(`rt_v${v}.ply`)).elements.vertex.cols;
    let m = 0;
    const upd = (a, b) => { m = Math.max(m, Math.abs(a - b)); };
    let mo = 0;
    for (let i = 0; i < N; i++) {
        const g = d[i];
        ['x', 'y', 'z'].forEach((k, j) => upd(g.position[j], rt[k][i]));
        [0, 1, 2].forEach((j) => { upd(g.scale[j], rt[`scale_${j}`][i]); upd(g.color[j], rt[`f_dc_${j}`][i]); });
        const q = g.rotationXYZW;
        upd(q[3], rt.rot_0[i]); upd(q[0], rt.rot_1[i]); upd(q[1], rt.rot_2[i]); upd(q[2], rt.rot_3[i]);
        for (let k = 0; k < shDim; k++) for (let c = 0; c < 3; c++) upd(g.sh[k * 3 + c], rt[`f_rest_${c * shDim + k}`][i]);
        mo = Math.max(mo, Math.abs(g.alphaLogit - rt.opacity[i]));
    }
    console.log(`\nour decoder vs splat-transform reader (v${v}): max|diff| over pos/scale/dc/rot(wxyz, no sign change)/f_rest = ${m.toExponential(3)}, opacity logit ${mo.toExponential(3)}`);
}
