// Tiny binary_little_endian / ascii PLY reader for the vertex element (enough for 3DGS plys).
import { readFileSync } from 'node:fs';

const TYPES = {
    char: ['getInt8', 1], int8: ['getInt8', 1], uchar: ['getUint8', 1], uint8: ['getUint8', 1],
    short: ['getInt16', 2], int16: ['getInt16', 2], ushort: ['getUint16', 2], uint16: ['getUint16', 2],
    int: ['getInt32', 4], int32: ['getInt32', 4], uint: ['getUint32', 4], uint32: ['getUint32', 4],
    float: ['getFloat32', 4], float32: ['getFloat32', 4], double: ['getFloat64', 8], float64: ['getFloat64', 8]
};

export function readPly(path) {
    const buf = readFileSync(path);
    const end = buf.indexOf('end_header\n');
    if (end < 0) throw new Error('no end_header');
    const headerText = buf.subarray(0, end).toString('ascii');
    const lines = headerText.split('\n').map((l) => l.trim()).filter(Boolean);
    let format = null;
    const elements = [];
    for (const l of lines) {
        const t = l.split(/\s+/);
        if (t[0] === 'format') format = t[1];
        else if (t[0] === 'element') elements.push({ name: t[1], count: +t[2], props: [] });
        else if (t[0] === 'property') {
            if (t[1] === 'list') throw new Error('list properties unsupported');
            elements[elements.length - 1].props.push({ type: t[1], name: t[2] });
        }
    }
    let off = end + 'end_header\n'.length;
    const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
    const result = { format, header: headerText, elements: {} };
    if (format === 'ascii') {
        const toks = buf.subarray(off).toString('ascii').trim().split(/\s+/).map(Number);
        let ti = 0;
        for (const el of elements) {
            const cols = Object.fromEntries(el.props.map((p) => [p.name, new Float64Array(el.count)]));
            for (let i = 0; i < el.count; i++) for (const p of el.props) cols[p.name][i] = toks[ti++];
            result.elements[el.name] = { count: el.count, props: el.props.map((p) => p.name), cols };
        }
        return result;
    }
    if (format !== 'binary_little_endian') throw new Error(`format ${format}`);
    for (const el of elements) {
        const cols = Object.fromEntries(el.props.map((p) => [p.name, new Float64Array(el.count)]));
        for (let i = 0; i < el.count; i++) {
            for (const p of el.props) {
                const [fn, sz] = TYPES[p.type];
                cols[p.name][i] = dv[fn](off, true);
                off += sz;
            }
        }
        result.elements[el.name] = { count: el.count, props: el.props.map((p) => p.name), cols };
    }
    return result;
}
