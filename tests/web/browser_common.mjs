// Shared by the browser tests (browser_test.mjs, browser_stream_test.mjs): Debian's headless
// chromium driven by playwright-core (nothing is downloaded, no network: web/serve.mjs serves the
// repository and the test's directory on 127.0.0.1), the viewer page, and checks that print
// "ok"/"FAIL" lines. A script that finds no chromium or playwright-core exits 77 (skip).
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../..');
const CHROMIUM = '/usr/bin/chromium';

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

export let failures = 0;
export function check(ok, message) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${message}`);
  if (!ok) ++failures;
}

// The server, on a free port, with DIR under /data/.
export function startServer(dir) {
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

export function floatsOf(file) {
  const b = readFileSync(file);
  return new Float32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
}

// The frames a check looks at: 0, 1, the middle and the last.
export function sampleFrames(frameCount) {
  return [...new Set([0, 1, frameCount >> 1, frameCount - 1])].filter((k) => k < frameCount);
}

// Equal bits: the floats the page returned (an array or null) and frame k of a reference.
export function sameBits(got, reference, k, n) {
  const a = new Uint32Array(Float32Array.from(got || []).buffer);
  const b = new Uint32Array(reference.slice(k * n, (k + 1) * n).buffer);
  let same = a.length === b.length;
  for (let i = 0; same && i < a.length; ++i) same = a[i] === b[i];
  return same;
}

// The mixer advances: the frame shown changes while playing. Polled (every 20 ms, up to 10 s)
// rather than sampled twice: two samples a fixed time apart can land on the same frame of a short
// looping clip (17 frames loop in 0.53 s), more so when a loaded machine stretches the wait.
export async function checkAdvances(page, label) {
  const r = await page.evaluate(async () => {
    const first = window.strataViewer.frame();
    const t0 = performance.now();
    while (performance.now() - t0 < 10000) {
      await new Promise((resolve) => setTimeout(resolve, 20));
      const now = window.strataViewer.frame();
      if (now !== first) return { first, later: now, ms: performance.now() - t0 };
    }
    return { first, later: first, ms: performance.now() - t0 };
  });
  check(r.later !== r.first, `${label}: the animation advances (frame ${r.first} -> ${r.later} after ${r.ms.toFixed(0)} ms)`);
}

// Streaming mode: frames reached through the mixer (seekFrame moves the clip's time), in `order`
// (back and forth: seeks). POSITION shows frame k exactly as decoded natively: frame 0 equal to
// strata decode's POSITION, and frame k - frame 0 (float32) equal to its target k-1 (how both
// sides make targets). reference(k) / normals(k): strata decode's POSITION (k = 0) or target k-1,
// and the same for NORMAL (null: none), which the streamed NORMAL must equal plus the file's
// NORMAL, in float32 (as the GPU adds a morph target of weight 1). Returns the seek latencies (ms).
export async function checkStreamedFrames(page, label, order, reference, normals = null) {
  let frame0 = null;
  const latencies = [];
  for (const k of [0, ...order]) {
    const t0 = Date.now();
    const got = await page.evaluate((f) => window.strataViewer.seekFrame(f), k);
    latencies.push(Date.now() - t0);
    if (frame0 === null) {
      frame0 = got.positions;
      continue;
    }
    const ref = reference(k);
    const delta = k === 0 ? got.positions : got.positions.map((x, i) => Math.fround(x - frame0[i]));
    check(sameBits(delta, ref, 0, ref.length), `${label}: streamed frame ${k} equals the native strata decode output (${ref.length} floats)`);
    if (normals) {
      const base = normals(0);
      const target = normals(k);
      const expected = k === 0 ? base : base.map((x, i) => Math.fround(x + target[i]));
      check(sameBits(got.normals, expected, 0, base.length), `${label}: streamed NORMAL of frame ${k} is the file's NORMAL + target ${k - 1}`);
    }
  }
  return latencies.slice(1);
}

// A screenshot of the canvas (panel hidden) decoded by the browser's own PNG decoder: it must not
// be one flat colour - the lit mesh covers part of it with several shades.
export async function checkScreenshot(page, label, file) {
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

export async function openViewer(page, base, query) {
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

// A headless chromium (software WebGL) with a fresh profile; `args`: more command-line switches.
let profile = null;
export async function launchBrowser(args = [], viewport = { width: 640, height: 480 }) {
  profile = mkdtempSync(path.join(tmpdir(), 'strata-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
           '--disable-sync', '--no-first-run', '--enable-unsafe-swiftshader', ...args],
    viewport,
    timeout: 30000,
  });
  const page = context.pages()[0] || await context.newPage();
  page.setDefaultTimeout(30000);
  return { context, page };
}

export async function closeBrowser(context) {
  if (context) await context.close();
  if (profile) rmSync(profile, { recursive: true, force: true });
}
