// Checks the counts in a babylon_render.mjs report.
//
//   node babylon_expect.mjs REPORT.json [--label TEXT] [--splats N] [--shown N] [--shown-meshes M]
//
// --splats: the splats of every GaussianSplattingMesh Babylon made, shown or hidden
// (splatCount); --shown: those of the meshes it shows (visibleSplatCount: effective isVisible
// and enabled, so KHR_node_visibility's visible: false on a parent hides them);
// --shown-meshes: how many splat meshes are shown. Prints one line: the counts, and the names of
// the shown and hidden splat meshes when few. Exit 1 when a count differs.
import { readFileSync } from 'node:fs';

const args = process.argv.slice(2);
const want = {};
let file = '', label = '';
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--splats') want.splatCount = Number(args[++i]);
  else if (args[i] === '--shown') want.visibleSplatCount = Number(args[++i]);
  else if (args[i] === '--shown-meshes') want.visibleSplatMeshes = Number(args[++i]);
  else if (args[i] === '--label') label = args[++i];
  else file = args[i];
}
if (!file) {
  console.error('usage: babylon_expect.mjs REPORT.json [--splats N] [--shown N] [--shown-meshes M]');
  process.exit(2);
}
const r = JSON.parse(readFileSync(file, 'utf8'));
const splats = r.meshes.filter((m) => m.cls === 'GaussianSplattingMesh');
const names = (list) => (list.length <= 3 ? list.map((m) => m.name).join(', ') : `${list.length} meshes`);
const shown = splats.filter((m) => m.visible && m.enabled), hidden = splats.filter((m) => !(m.visible && m.enabled));
const bad = Object.entries(want).filter(([k, v]) => r[k] !== v).map(([k, v]) => `${k} ${r[k]}, not ${v}`);
console.log(`${label ? `${label}: ` : ''}Babylon made ${r.splatMeshes} splat meshes, ${r.splatCount} splats; ` +
  `shows ${r.visibleSplatMeshes} (${names(shown) || 'none'}) with ${r.visibleSplatCount} splats` +
  (hidden.length ? `; hides ${names(hidden)} (${r.splatCount - r.visibleSplatCount} splats)` : '') +
  `; skeletons ${r.skeletons}` + (bad.length ? `  FAIL ${bad.join('; ')}` : ''));
if (bad.length) process.exit(1);
