// Minimal reader for binary little-endian PLY files of Gaussian splats (the 3DGS layout: one
// "vertex" element of scalar properties x, y, z, f_dc_*, f_rest_*, opacity, scale_*, rot_*).
// Every property comes back as a Float64Array column keyed by its name; other elements are
// skipped. Written for these checks only: list properties are refused.
import { readFileSync } from 'node:fs';

const kTypes = {
  char: ['getInt8', 1], int8: ['getInt8', 1],
  uchar: ['getUint8', 1], uint8: ['getUint8', 1],
  short: ['getInt16', 2], int16: ['getInt16', 2],
  ushort: ['getUint16', 2], uint16: ['getUint16', 2],
  int: ['getInt32', 4], int32: ['getInt32', 4],
  uint: ['getUint32', 4], uint32: ['getUint32', 4],
  float: ['getFloat32', 4], float32: ['getFloat32', 4],
  double: ['getFloat64', 8], float64: ['getFloat64', 8],
};

export function readPly(path) {
  const bytes = readFileSync(path);
  const marker = Buffer.from('end_header\n');
  const end = bytes.indexOf(marker);
  if (bytes.subarray(0, 4).toString('latin1') !== 'ply\n' || end < 0) {
    throw new Error(`${path}: not a PLY file (no 'ply' magic or no end_header)`);
  }
  const header = bytes.subarray(0, end).toString('latin1').split('\n');
  const elements = [];
  let format = '';
  for (const line of header) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'format') format = w[1];
    else if (w[0] === 'element') elements.push({ name: w[1], count: Number(w[2]), props: [] });
    else if (w[0] === 'property') {
      if (w[1] === 'list') throw new Error(`${path}: list property '${w[4]}' not supported`);
      const type = kTypes[w[1]];
      if (!type) throw new Error(`${path}: unknown property type '${w[1]}'`);
      elements.at(-1).props.push({ name: w[2], getter: type[0], size: type[1], type: w[1] });
    }
  }
  if (format !== 'binary_little_endian') {
    throw new Error(`${path}: format '${format}', only binary_little_endian is read here`);
  }
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let offset = end + marker.length;
  let result = null;
  for (const el of elements) {
    const stride = el.props.reduce((s, p) => s + p.size, 0);
    if (offset + stride * el.count > bytes.byteLength) {
      throw new Error(`${path}: element '${el.name}' runs past the end of the file`);
    }
    if (el.name === 'vertex') {
      const columns = {};
      const types = {};
      let po = 0;
      for (const p of el.props) {
        const col = new Float64Array(el.count);
        const get = view[p.getter].bind(view);
        for (let i = 0, o = offset + po; i < el.count; i++, o += stride) col[i] = get(o, true);
        columns[p.name] = col;
        types[p.name] = p.type;
        po += p.size;
      }
      result = { count: el.count, columns, types, names: el.props.map((p) => p.name) };
    }
    offset += stride * el.count;
  }
  if (!result) throw new Error(`${path}: no 'vertex' element`);
  return result;
}
