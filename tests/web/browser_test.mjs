// The viewer in headless Chromium (Debian's /usr/bin/chromium, driven by playwright-core; nothing
// is downloaded and no network is used: the page is served by web/serve.mjs on 127.0.0.1).
//
//   node tests/web/browser_test.mjs DIR [SCREENSHOT.png]
//
// DIR holds cases written by tests/web/web_test.cpp (manifest.jsonl; NAME.stream, NAME.idx,
// NAME.f32 = the native decoder's frames) and optionally NAME.glb files listed in glb.jsonl
// ({ "name", "vertexCount", "frameCount", "reference" }: the reference holds what `strata decode`
// wrote for the first primitive: base POSITION, then every target's POSITION).
// For each selected case the viewer loads it, and the test checks that the decoded positions of a
// few frames are the native bytes, that the animation advances, and that a screenshot is not
// blank. Exit 0 = all passed, 1 = a check failed, 77 = chromium or playwright-core is missing.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../..');
const dir = process.argv[2];
const screenshotPath = process.argv[3];
const CHROMIUM = '/usr/bin/chromium';

if (!dir) {
  console.error('usage: node tests/web/browser_test.mjs DIR [SCREENSHOT.png]');
  process.exit(2);
}
if (!existsSync(CHROMIUM)) {
  console.log(`SKIP: ${CHROMIUM} is not installed (scripts/setup.sh installs Debian's chromium)`);
  process.exit(77);
}
let chromium;
try {
  chromium = createRequire(path.join(repo, 'package.json'))('playwright-core').chromium;
} catch {
  console.log('SKIP: playwright-core is not installed in node_modules (scripts/setup.sh runs npm ci)');
  process.exit(77);
}

let failures = 0;
function check(ok, message) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${message}`);
  if (!ok) ++failures;
}

// The server, on a free port, with DIR under /data/.
function startServer() {
  const child = spawn(process.execPath, [path.join(repo, 'web/serve.mjs'), '--port', '0', '--mount', `/data=${dir}`],
                      { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error('serve.mjs did not start within 10 s')), 10000);
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const m = out.match(/serving (http:\/\/[^\s]+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ child, base: m[1] });
      }
    });
    child.on('exit', (code) => reject(new Error(`serve.mjs exited with ${code}`)));
  });
}

function floatsOf(file) {
  const b = readFileSync(file);
  return new Float32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
}

// Frames 0, 1, the middle and the last: equal bits to the native frames.
async function checkFrames(page, label, expected, vertexCount, frameCount) {
  const n = vertexCount * 3;
  for (const k of [...new Set([0, 1, frameCount >> 1, frameCount - 1])].filter((k) => k < frameCount)) {
    const got = await page.evaluate((f) => window.strataViewer.framePositions(f), k);
    const a = new Uint32Array(Float32Array.from(got || []).buffer);
    const b = new Uint32Array(expected.slice(k * n, (k + 1) * n).buffer);
    let same = a.length === b.length;
    for (let i = 0; same && i < a.length; ++i) same = a[i] === b[i];
    check(same, `${label}: frame ${k} decoded in Chromium equals the native frame (${n} floats)`);
  }
}

// The glTF geometry the plugin filled equals the native `strata decode` output: POSITION (frame 0)
// and the deltas of a few targets.
async function checkGeometry(page, label, reference, vertexCount, frameCount) {
  const n = vertexCount * 3;
  for (const k of [...new Set([0, 1, frameCount >> 1, frameCount - 1])].filter((k) => k < frameCount)) {
    const got = await page.evaluate((f) => window.strataViewer.geometryArray(f), k);
    const a = new Uint32Array(Float32Array.from(got || []).buffer);
    const b = new Uint32Array(reference.slice(k * n, (k + 1) * n).buffer);
    let same = a.length === b.length;
    for (let i = 0; same && i < a.length; ++i) same = a[i] === b[i];
    check(same, `${label}: ${k ? `morph target ${k - 1}` : 'POSITION'} equals the native strata decode output (${n} floats)`);
  }
}

// The mixer advances: the frame shown changes over 0.6 s of playing.
async function checkAdvances(page, label) {
  const first = await page.evaluate(() => window.strataViewer.frame());
  await page.waitForTimeout(600);
  const later = await page.evaluate(() => window.strataViewer.frame());
  check(later !== first, `${label}: the animation advances (frame ${first} -> ${later})`);
}

// A screenshot of the canvas (panel hidden) decoded by the browser's own PNG decoder: it must not
// be one flat colour - the lit mesh covers part of it with several shades.
async function checkScreenshot(page, label, file) {
  await page.evaluate(() => { document.getElementById('panel').style.display = 'none'; });
  const png = await page.screenshot({ type: 'png' });
  await page.evaluate(() => { document.getElementById('panel').style.display = ''; });
  if (file) writeFileSync(file, png);
  const r = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const bg = [d[0], d[1], d[2]];
    let differing = 0;
    const shades = new Set();
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 24) {
        ++differing;
        shades.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
      }
    }
    return { fraction: differing / (d.length / 4), shades: shades.size, width: c.width, height: c.height };
  }, png.toString('base64'));
  check(r.fraction > 0.002 && r.shades >= 8,
        `${label}: screenshot ${r.width}x${r.height} not blank (${(100 * r.fraction).toFixed(1)}% mesh pixels, ${r.shades} shades)`);
}

async function openViewer(page, base, query) {
  const errors = [];
  page.removeAllListeners('pageerror');
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${base}web/viewer/?${query}`, { waitUntil: 'load' });
  const summary = await page.evaluate(async () => {
    try {
      return { ok: true, summary: await window.strataViewer.ready };
    } catch (e) {
      return { ok: false, error: String(e && e.message ? e.message : e) };
    }
  });
  if (!summary.ok) throw new Error(`viewer failed: ${summary.error}`);
  if (errors.length) throw new Error(`page errors: ${errors.join('; ')}`);
  return summary.summary;
}

// Opens a file that must fail; returns the viewer's error message (null when it opened).
async function openViewerError(page, base, query) {
  await page.goto(`${base}web/viewer/?${query}`, { waitUntil: 'load' });
  return page.evaluate(async () => {
    try {
      await window.strataViewer.ready;
      return null;
    } catch {
      return window.strataViewer.error;
    }
  });
}

// Every vertex of frames 0, the middle and the last projects inside the camera's view: the camera
// frames the animation, not frame 0 only. Frame k is POSITION + morph target k-1 (relative).
async function checkFramesInView(page, label, frameCount) {
  const r = await page.evaluate((F) => {
    const s = window.strataViewer;
    const m = s.morphMesh;
    if (!m) return { ok: false, why: 'no morph mesh' };
    const V3 = s.camera.position.constructor;
    const base = s.geometryArray(0);
    m.updateMatrixWorld(true);
    s.camera.updateMatrixWorld(true);
    let worst = 0;
    for (const k of [...new Set([0, F >> 1, F - 1])]) {
      const delta = k ? s.geometryArray(k) : null;
      for (let i = 0; i < base.length; i += 3) {
        const v = new V3(base[i], base[i + 1], base[i + 2]);
        if (delta) v.add(new V3(delta[i], delta[i + 1], delta[i + 2]));
        v.applyMatrix4(m.matrixWorld).project(s.camera);
        worst = Math.max(worst, Math.abs(v.x), Math.abs(v.y));
      }
    }
    return { ok: worst <= 1, why: `largest |NDC| ${worst.toFixed(3)}` };
  }, frameCount);
  check(r.ok, `${label}: frames 0, middle and last are all inside the view (${r.why})`);
}

function speed(label, p) {
  const decoded = p.layerVertices.slice(0, p.maxLayer).reduce((a, b) => a + b, 0) * p.frameCount;
  console.log(`chromium wasm ${label}: decode ${(decoded / p.wasmDecodeMs / 1e3).toFixed(2)} M vertex-frames/s ` +
              `(${p.wasmDecodeMs.toFixed(1)} ms incl. decomposition${p.inWorker ? ', in a worker' : ''})`);
}

const manifest = readFileSync(path.join(dir, 'manifest.jsonl'), 'utf8').trim().split('\n').map((l) => JSON.parse(l));
const glbPath = path.join(dir, 'glb.jsonl');
const glbs = existsSync(glbPath) ? readFileSync(glbPath, 'utf8').trim().split('\n').filter(Boolean).map((l) => JSON.parse(l)) : [];
// Raw streams: a synthetic one (in a worker) and, when the real data was there, chicken.
const raw = manifest.filter((c) => c.error === null && c.maxLayer === 0 &&
                                   (c.name === 'sphere-hier8-auto-k7-rdo' || c.name === 'chicken'));

const { child, base } = await startServer();
const profile = mkdtempSync(path.join(tmpdir(), 'strata-chromium-'));
let context = null;
try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
           '--disable-sync', '--no-first-run', '--enable-unsafe-swiftshader'],
    viewport: { width: 640, height: 480 },
    timeout: 30000,
  });
  const page = context.pages()[0] || await context.newPage();
  page.setDefaultTimeout(30000);
  const shot = screenshotPath;
  for (const c of raw) {
    const frames = floatsOf(path.join(dir, c.name + '.f32'));
    const frameCount = frames.length / (c.vertexCount * 3);
    const worker = c.name === 'chicken' ? '0' : '1';
    const label = `raw ${c.name}${worker === '1' ? ' (worker)' : ''}`;
    const summary = await openViewer(page, base,
      `stream=/data/${c.name}.stream&indices=/data/${c.name}.idx&vertices=${c.vertexCount}&worker=${worker}`);
    check(summary.primitives.length === 1 && summary.primitives[0].frameCount === frameCount, `${label}: ${frameCount} frames`);
    speed(label, summary.primitives[0]);
    await checkFrames(page, label, frames, c.vertexCount, frameCount);
    await checkAdvances(page, label);
    await checkScreenshot(page, label, c.name === 'chicken' ? shot : null);
  }
  for (const g of glbs) {
    const reference = floatsOf(path.join(dir, g.reference));
    for (const worker of ['0', '1']) {
      const label = `${g.name}${worker === '1' ? ' (worker)' : ''}`;
      const summary = await openViewer(page, base, `url=/data/${g.name}&worker=${worker}`);
      check(summary.primitives.length >= 1, `${label}: ${summary.primitives.length} compressed primitive(s)`);
      check(summary.animations >= 1, `${label}: ${summary.animations} animation(s) for AnimationMixer`);
      if (summary.primitives.length === 0) continue;
      speed(label, summary.primitives[0]);
      const points = summary.primitives[0].pointCount;
      if (points !== undefined) console.log(`     ${label}: welded, ${g.vertexCount} vertices show ${points} stream points`);
      await checkGeometry(page, label, reference, g.vertexCount, g.frameCount);
      if (worker === '0') await checkFramesInView(page, label, g.frameCount);
      await checkAdvances(page, label);
      if (worker === '0') await checkScreenshot(page, label, null);
    }
    // A coarse preview: layer 1 only, on its own connectivity.
    const summary = await openViewer(page, base, `url=/data/${g.name}&maxLayer=1`);
    check(summary.primitives[0] && summary.primitives[0].maxLayer === 1, `${g.name}: maxLayer=1 decodes the base layer only`);
  }
  check(raw.length + glbs.length > 0, `${raw.length} raw stream(s) and ${glbs.length} glTF file(s) tested`);

  // The viewer's manners (cases from web_test.cpp's write_viewer_cases).
  const viewerPath = path.join(dir, 'viewer.json');
  if (existsSync(viewerPath)) {
    const v = JSON.parse(readFileSync(viewerPath, 'utf8'));
    const cloth = glbs.find((g) => g.name === 'cloth.glb');
    // A .gltf in a subfolder: its .bin resolves against the file's URL, not the page's.
    let summary = await openViewer(page, base, `url=/data/${v.gltf}`);
    check(summary.primitives.length === 1, `${v.gltf}: opened with its .bin from its own folder`);
    if (cloth) await checkGeometry(page, v.gltf, floatsOf(path.join(dir, cloth.reference)), cloth.vertexCount, cloth.frameCount);
    // Two animations: a picker, one clip at a time, the URL or the picker choose which.
    summary = await openViewer(page, base, `url=/data/${v.twoClips}`);
    let clips = await page.evaluate(() => ({ names: window.strataViewer.clips, playing: window.strataViewer.playing(),
      picker: document.getElementById('clip').options.length }));
    check(summary.animations === 2 && clips.picker === 2, `${v.twoClips}: a picker with ${clips.picker} animations`);
    check(JSON.stringify(clips.playing) === '["first"]', `${v.twoClips}: only the first clip plays (${clips.playing})`);
    await page.evaluate(() => window.strataViewer.playClip(1));
    clips = await page.evaluate(() => ({ playing: window.strataViewer.playing() }));
    check(JSON.stringify(clips.playing) === '["second"]', `${v.twoClips}: the picker switches to the second clip (${clips.playing})`);
    await openViewer(page, base, `url=/data/${v.twoClips}&clip=second`);
    clips = await page.evaluate(() => ({ playing: window.strataViewer.playing() }));
    check(JSON.stringify(clips.playing) === '["second"]', `${v.twoClips}: clip=second in the URL plays it (${clips.playing})`);
    // A plain morph-target file (no extension): the camera frames its targets too.
    if (cloth) {
      await openViewer(page, base, `url=/data/${v.plain}`);
      await checkFramesInView(page, v.plain, cloth.frameCount);
    }
    // Broken files: a message that names the file and says what is wrong, not a typed-array error.
    for (const name of v.broken) {
      const message = await openViewerError(page, base, `url=/data/${name}`);
      check(message !== null && message.includes(name) && /cut short|not a glTF file/.test(message) && !/typed array/i.test(message),
            `${name}: "${message}"`);
    }
    const missing = await openViewerError(page, base, 'url=/data/no-such-file.glb');
    check(missing !== null && /not found/.test(missing), `a missing file: "${missing}"`);
  }
} catch (e) {
  console.log(`FAIL ${e.stack || e}`);
  ++failures;
} finally {
  if (context) await context.close();
  child.kill('SIGTERM');
  rmSync(profile, { recursive: true, force: true });
}
console.log(`browser test: ${failures ? `${failures} check(s) failed` : 'all checks passed'}`);
process.exit(failures ? 1 : 0);
