// Validates a .glb/.gltf with the Khronos glTF-Validator (npm gltf-validator, validateBytes).
//
//   node validate_glb.mjs FILE [--report OUT.json] [--label TEXT] [--no-warnings]
//
// Needs NODE_PATH (or a node_modules above) holding gltf-validator. Prints the numbers of errors,
// warnings, infos and hints, then each issue code with its severity and count. Exit 0 when no
// error is left after the one excused below (and, with --no-warnings, no warning but those
// justified in kJustifiedWarnings), 1 otherwise, 2 when the file cannot be validated.
//
// Excused: MESH_PRIMITIVE_INVALID_ATTRIBUTE (severity 0, error) on attributes named
// "KHR_gaussian_splatting:...". The validator (2.0.0-dev.3.10) accepts only POSITION, NORMAL,
// TANGENT, TEXCOORD_n, COLOR_n, JOINTS_n, WEIGHTS_n and names starting with "_"; extension-
// prefixed semantics ("EXTENSION:NAME", which KHR_gaussian_splatting defines) are not known to
// it yet: glTF-Validator issue 252, "Allow for extension-defined attribute names".
//
// --no-warnings: warnings fail too, except the codes in kJustifiedWarnings, each with the reason
// it is right for our files. None is needed today: splatrig's rigged exports (--mode skin, parts,
// both) have no warning. Infos and hints never fail; what they are for our files:
// UNSUPPORTED_EXTENSION for KHR_gaussian_splatting (and, in --mode both, KHR_node_visibility),
// which this validator does not know, and, in --mode parts and both, NODE_EMPTY for the
// joint nodes that carry no Gaussians and have no children (eyes, ears, mouth corners, fingers,
// heels, toes: 20 on the synthetic humanoid), kept so that the VRM/Mixamo-named joint tree is
// whole for retargeting; in --mode skin they are skin joints, so not empty.
import { createRequire } from 'node:module';
import { readFileSync, writeFileSync } from 'node:fs';
import { basename } from 'node:path';

const require = createRequire(import.meta.url);
const args = process.argv.slice(2);
let file = '', reportPath = '', label = '', noWarnings = false;
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--report') reportPath = args[++i];
  else if (args[i] === '--no-warnings') noWarnings = true;
  else if (args[i] === '--label') label = args[++i];
  else file = args[i];
}
if (!file) {
  console.error('usage: validate_glb.mjs FILE [--report OUT.json] [--label TEXT] [--no-warnings]');
  process.exit(2);
}
const prefix = label ? `${label}: ` : '';

const kExcusedCode = 'MESH_PRIMITIVE_INVALID_ATTRIBUTE';  // glTF-Validator issue 252
const excused = (m) => m.code === kExcusedCode &&
  /\/attributes\/KHR_gaussian_splatting:[A-Z0-9_]+$/.test(m.pointer ?? '');
const kSeverity = ['error', 'warning', 'info', 'hint'];
const kJustifiedWarnings = new Map([
  // [code, 'why it is right for our files'], none today.
]);

let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error(`${prefix}cannot load gltf-validator (${e.message.split('\n')[0]})`);
  process.exit(2);
}

let report;
try {
  report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
    uri: basename(file), maxIssues: 0, writeTimestamp: false,
  });
} catch (e) {
  console.error(`${prefix}gltf-validator could not validate ${file}: ${e}`);
  process.exit(2);
}
if (reportPath) writeFileSync(reportPath, JSON.stringify(report, null, 2));

const issues = report.issues;
const byCode = new Map();
for (const m of issues.messages) {
  const key = `${m.code} (${kSeverity[m.severity] ?? m.severity})`;
  const entry = byCode.get(key) ?? { count: 0, example: m, excused: 0 };
  entry.count++;
  if (excused(m)) entry.excused++;
  byCode.set(key, entry);
}
const left = issues.messages.filter((m) => m.severity === 0 && !excused(m));
const warningsLeft = issues.messages.filter((m) => m.severity === 1 && !kJustifiedWarnings.has(m.code));
console.log(`${prefix}gltf-validator ${report.validatorVersion}: errors=${issues.numErrors} ` +
  `warnings=${issues.numWarnings} infos=${issues.numInfos} hints=${issues.numHints} ` +
  `(errors excused as glTF-Validator#252: ${issues.numErrors - left.length}, left: ${left.length}` +
  (noWarnings ? `; warnings not justified: ${warningsLeft.length})` : ')'));
for (const [key, e] of byCode) {
  const why = kJustifiedWarnings.get(e.example.code);
  console.log(`${prefix}  ${key} x${e.count}${e.excused ? ` (${e.excused} excused)` : ''}: ` +
    `${e.example.message} [${e.example.pointer ?? ''}]` +
    (e.example.severity === 1 && why ? ` (justified: ${why})` : ''));
}
if (report.truncated) console.log(`${prefix}  (report truncated)`);
if (left.length) console.log(`${prefix}FAIL ${left.length} validation errors not excused`);
if (noWarnings && warningsLeft.length) {
  console.log(`${prefix}FAIL ${warningsLeft.length} validation warnings not justified`);
}
if (left.length || (noWarnings && warningsLeft.length)) process.exit(1);
