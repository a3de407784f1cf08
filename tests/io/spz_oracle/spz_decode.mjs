// Independent, minimal .spz decoder (versions 1-4) written from the format notes in SPZ_NOTES.md.
// It does NOT use splat-transform or @adobe/spz code: gzip via node:zlib, zstd via the `zstd` CLI.
//
//   node spz_decode.mjs file.spz            prints header + per-gaussian raw bytes and decoded values (JSON)
//   import { decodeSpz } from './spz_decode.mjs'
//
// Decoded values are "raw" (no coordinate conversion), in the GaussianCloud conventions of the
// reference library: positions xyz, log scales, quaternion xyzw, alpha as logit (pre-sigmoid),
// colors as SH DC, sh[coef*3 + channel] (channel fastest).
import { readFileSync } from 'node:fs';
import { gunzipSync } from 'node:zlib';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const NGSP_MAGIC = 0x5053474e;
const SH_DIM = [0, 3, 8, 15, 24];

const unzstd = (buf) => execFileSync('zstd', ['-d', '-c', '-q'], { input: buf, maxBuffer: 1 << 30 });

export function decodeSpz(fileBytes) {
    let buf = Buffer.from(fileBytes);
    const container = buf[0] === 0x1f && buf[1] === 0x8b ? 'gzip' : 'ngsp';
    if (container === 'gzip') buf = gunzipSync(buf);
    const magic = buf.readUInt32LE(0);
    if (magic !== NGSP_MAGIC) throw new Error(`bad magic 0x${magic.toString(16)}`);
    const h = {
        container,
        magic,
        version: buf.readUInt32LE(4),
        numPoints: buf.readUInt32LE(8),
        shDegree: buf[12],
        fractionalBits: buf[13],
        flags: buf[14],
        byte15: buf[15]
    };
    const n = h.numPoints;
    const shDim = SH_DIM[h.shDegree];
    const posBytes = h.version === 1 ? 6 : 9;
    const rotBytes = h.version >= 3 ? 4 : 3;
    const sizes = [n * posBytes, n, n * 3, n * 3, n * rotBytes, n * shDim * 3];
    const names = ['positions', 'alphas', 'colors', 'scales', 'rotations', 'sh'];
    const streams = {};
    if (container === 'gzip') {
        if (h.version >= 4) throw new Error('gzip container with version >= 4');
        let off = 16;
        names.forEach((nm, i) => {
            streams[nm] = buf.subarray(off, off + sizes[i]);
            off += sizes[i];
        });
        h.trailingBytes = buf.length - off; // extension records if flags & 2
    } else {
        if (h.version < 4) throw new Error('plain NGSP header with version < 4');
        h.numStreams = buf[15];
        h.tocByteOffset = buf.readUInt32LE(16);
        h.reserved = [...buf.subarray(20, 32)];
        h.toc = [];
        let off = h.tocByteOffset + h.numStreams * 16;
        for (let i = 0; i < h.numStreams; i++) {
            const e = h.tocByteOffset + i * 16;
            const cs = Number(buf.readBigUInt64LE(e));
            const us = Number(buf.readBigUInt64LE(e + 8));
            h.toc.push({ stream: names[i], compressedSize: cs, uncompressedSize: us, offset: off });
            const d = unzstd(buf.subarray(off, off + cs));
            if (d.length !== us || us !== sizes[i]) throw new Error(`stream ${i} size mismatch`);
            streams[names[i]] = d;
            off += cs;
        }
        if (!streams.sh) streams.sh = Buffer.alloc(0);
        h.endOffset = off;
        h.fileSize = buf.length;
    }

    const g = [];
    const fscale = 1 / (1 << h.fractionalBits);
    for (let i = 0; i < n; i++) {
        const raw = {};
        const out = {};
        // positions: 3 x int24 LE two's complement, value = fixed / 2^fractionalBits
        const p = streams.positions.subarray(i * 9, i * 9 + 9);
        raw.positions = [...p];
        out.position = [0, 1, 2].map((j) => {
            let v = p[j * 3] | (p[j * 3 + 1] << 8) | (p[j * 3 + 2] << 16);
            if (v & 0x800000) v |= 0xff000000; // sign extend (JS bit ops are int32)
            return v * fscale;
        });
        raw.alpha = streams.alphas[i];
        out.alphaLinear = raw.alpha / 255;
        out.alphaLogit = Math.log(out.alphaLinear / (1 - out.alphaLinear));
        raw.colors = [...streams.colors.subarray(i * 3, i * 3 + 3)];
        out.color = raw.colors.map((c) => (c / 255 - 0.5) / 0.15);
        raw.scales = [...streams.scales.subarray(i * 3, i * 3 + 3)];
        out.scale = raw.scales.map((s) => s / 16 - 10);
        const r = streams.rotations.subarray(i * rotBytes, (i + 1) * rotBytes);
        raw.rotations = [...r];
        if (rotBytes === 3) {
            const xyz = [...r].map((b) => b / 127.5 - 1);
            const w = Math.sqrt(Math.max(0, 1 - xyz.reduce((a, b) => a + b * b, 0)));
            out.rotationXYZW = [...xyz, w];
        } else {
            let comp = r.readUInt32LE(0);
            raw.rotationLargest = comp >>> 30;
            const q = [0, 0, 0, 0];
            let ss = 0;
            for (let j = 3; j >= 0; j--) {
                if (j === raw.rotationLargest) continue;
                const mag = comp & 511;
                const neg = (comp >>> 9) & 1;
                comp >>>= 10;
                q[j] = (Math.SQRT1_2 * mag) / 511 * (neg ? -1 : 1);
                ss += q[j] * q[j];
            }
            q[raw.rotationLargest] = Math.sqrt(Math.max(0, 1 - ss));
            out.rotationXYZW = q;
        }
        const shN = shDim * 3;
        raw.sh = [...streams.sh.subarray(i * shN, (i + 1) * shN)];
        out.sh = raw.sh.map((b) => (b - 128) / 128); // index = coef*3 + channel
        g.push({ raw, ...out });
    }
    return { header: h, gaussians: g };
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
    const res = decodeSpz(readFileSync(process.argv[2]));
    console.log(JSON.stringify(res, null, 1));
}
