// Drives the page of `splatrig view` in Debian's headless Chromium (playwright-core from the npm
// cache; software WebGL through SwiftShader): loads URL, waits for window.splatrig.ready, then
// runs the steps of a JSON job file and writes what they return.
//   node drive_viewer.mjs URL JOBS.json OUT.json [--chromium PATH] [--timeout-ms 180000]
// JOBS.json: {"camera": {...splatrig.camera/1...} (optional), "steps": [
//   {"pose": [commands], "png": "out.png"},  {"poseJson": [commands], "out": "pose.json"},
//   {"motionJson": [[commands], ...], "out": "motion.json"}, {"frameTimeMs": 30}]}
// Exit 77 (a skip) when Chromium or playwright-core is missing; 1 on any page error.
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const opt = { chromium: '/usr/bin/chromium', timeoutMs: 180000 };
const pos = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--chromium') opt.chromium = args[++i];
  else if (args[i] === '--timeout-ms') opt.timeoutMs = Number(args[++i]);
  else pos.push(args[i]);
}
const [url, jobsPath, outPath] = pos;
const skip = (why) => { console.log(`SKIP: ${why}`); process.exit(77); };
if (!existsSync(opt.chromium)) skip(`no Chromium at ${opt.chromium}`);
const modules = join(process.env.SPLATRIG_NPM_DIR || join(process.env.HOME || '/root', '.cache/splatrig/npm'), 'node_modules');
if (!existsSync(join(modules, 'playwright-core/index.mjs'))) skip('playwright-core missing (scripts/fetch_npm_tools.sh)');
const { chromium } = await import(pathToFileURL(join(modules, 'playwright-core/index.mjs')).href);
const jobs = JSON.parse(readFileSync(jobsPath, 'utf8'));
let browser;
try {
  browser = await chromium.launch({ executablePath: opt.chromium, headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--ignore-gpu-blocklist', '--disable-gpu-sandbox'] });
} catch (e) { skip(`Chromium does not start: ${String(e.message).split('\n')[0]}`); }
const cam = jobs.camera;
const page = await browser.newPage({ viewport: { width: cam ? cam.width : 1280, height: cam ? cam.height : 800 } });
page.setDefaultTimeout(opt.timeoutMs);
const problems = [];
page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}`));
page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
const out = { steps: [] };
try {
  const t0 = Date.now();
  await page.goto(url + (url.includes('?') ? '&' : '?') + (jobs.headless === false ? '' : 'headless'),
    { timeout: opt.timeoutMs, waitUntil: 'domcontentloaded' });
  await page.waitForFunction(() => window.splatrig !== undefined, null, { timeout: opt.timeoutMs });
  await page.evaluate(() => window.splatrig.ready);
  out.loadMs = Date.now() - t0;
  out.info = await page.evaluate(() => window.splatrig.info());
  if (cam) await page.evaluate((c) => { window.splatrig.setCamera(c); window.splatrig.showSkeleton(false); }, cam);
  for (const s of jobs.steps || []) {
    if (s.pose) {
      await page.evaluate((c) => window.splatrig.setPose(c), s.pose);
      const png = await page.evaluate(() => window.splatrig.renderFrame(6));
      writeFileSync(s.png, Buffer.from(png.slice(png.indexOf(',') + 1), 'base64'));
      out.steps.push({ png: s.png });
    } else if (s.poseJson) {
      const text = await page.evaluate((c) => { window.splatrig.setPose(c); return window.splatrig.poseJson(); }, s.poseJson);
      writeFileSync(s.out, text);
      out.steps.push({ out: s.out });
    } else if (s.motionJson) {
      const text = await page.evaluate((frames) => {
        for (const f of frames) { window.splatrig.setPose(f); window.splatrig.addKeyFrame(); }
        return window.splatrig.motionJson(2);
      }, s.motionJson);
      writeFileSync(s.out, text);
      out.steps.push({ out: s.out });
    } else if (s.screenshot) {
      await page.evaluate(([c, t]) => {
        window.splatrig.showSkeleton(true);
        if (c) window.splatrig.setPose(c);
        if (t !== null) { window.splatrig.setMotion(0); window.splatrig.setTime(t); }
      }, [s.commands || null, s.time ?? null]);
      await page.waitForTimeout(s.waitMs || 1500);
      await page.screenshot({ path: s.screenshot });
      out.steps.push({ screenshot: s.screenshot });
    } else if (s.frameTimeMs) {
      // Mean time between animation frames while a motion plays (SwiftShader: software GL).
      const ms = await page.evaluate(async (n) => {
        window.splatrig.setMotion(0); window.splatrig.play();
        const t = [];
        for (let i = 0; i < n; ++i) t.push(await new Promise((r) => requestAnimationFrame(r)));
        window.splatrig.pause();
        return (t[t.length - 1] - t[0]) / (t.length - 1);
      }, s.frameTimeMs);
      out.steps.push({ frameMs: ms });
    }
  }
} catch (e) {
  problems.push(`driver: ${String(e.message).split('\n')[0]}`);
}
out.problems = problems;
writeFileSync(outPath, JSON.stringify(out, null, 2));
await browser.close();
if (problems.length) { console.error(problems.slice(0, 20).join('\n')); process.exit(1); }
console.log(`viewer: ${out.info.splats} splats, ${out.info.bones} bones, load ${out.loadMs} ms`);
