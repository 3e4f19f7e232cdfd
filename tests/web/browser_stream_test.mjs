// The plugin's streaming mode on a long sequence in headless Chromium (issue 17's target).
//
//   node tests/web/browser_stream_test.mjs DIR
//
// DIR (written by tests/web/web_test.cpp, WebBrowser.StreamsALongSequence) holds stream.json
// ({ name, vertexCount, frameCount, frames, reference, bytes }), the .glb, and the reference:
// `strata decode`'s POSITION and the targets of `frames` (in that order, V*3 floats each).
// The viewer opens the file with its defaults: it must choose the streaming mode and say so. Then:
//   - the frames of `frames`, reached through the mixer in an order that seeks back and forth,
//     equal strata decode's bit for bit;
//   - seeks to frames across the sequence: latency from the request to the frame on show;
//   - 10 s of playback: frames shown per second (the file has 30), renders that showed the frame the
//     clip asked for, the worker's decode time per frame; then 10 s more without drawing (the mixer
//     ticked at 60 Hz by a timer): the stream's own pace, apart from the software rasterizer's;
//   - memory: performance.measureUserAgentSpecificMemory (the page and its workers; the server
//     makes the page cross-origin isolated) plus the worker's WebAssembly memory, which Chromium
//     leaves out of it, against the 100 MB target; and the decoded data the stream holds.
// One line "chromium streaming ..." sums it up (scripts/results.py copies it into results/web.md).
// Exit 0 = all passed, 1 = a check failed, 77 = chromium or playwright-core is missing.
import { readFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { check, checkStreamedFrames, closeBrowser, failures, floatsOf, launchBrowser, openViewer, startServer } from './browser_common.mjs';

const dir = process.argv[2];
if (!dir) {
  console.error('usage: node tests/web/browser_stream_test.mjs DIR');
  process.exit(2);
}
const spec = JSON.parse(readFileSync(path.join(dir, 'stream.json'), 'utf8'));
const reference = floatsOf(path.join(dir, spec.reference));
const n = spec.vertexCount * 3;
const MB = 1024 * 1024;
const PLAY_SECONDS = 10;
const loadAtStart = os.loadavg()[0];

const { child, base } = await startServer(dir);
let context = null;
try {
  let page;
  // Without the switch Chromium answers measureUserAgentSpecificMemory after its next GC only.
  ({ context, page } = await launchBrowser(['--enable-blink-features=ForceEagerMeasureMemory']));
  const summary = await openViewer(page, base, `url=/data/${spec.name}`);
  const p = summary.primitives[0];
  const label = `${spec.name} (${spec.vertexCount} x ${spec.frameCount})`;
  const panel = await page.evaluate(() => ({ mode: window.strataViewer.mode, text: document.getElementById('stats').textContent,
                                             isolated: window.crossOriginIsolated }));
  check(p.mode === 'streaming' && panel.mode === 'streaming' && /streaming: one POSITION/.test(panel.text),
        `${label}: the viewer chose the streaming mode by itself and says so (${p.mode})`);
  check(panel.isolated, `${label}: the page is cross-origin isolated (COOP/COEP from serve.mjs)`);

  // Frames through the mixer, seeking back and forth.
  const at = (k) => spec.frames.indexOf(k);
  await checkStreamedFrames(page, label, [...spec.frames.slice(1), 0, spec.frames[spec.frames.length - 1]],
                            (k) => reference.subarray(at(k) * n, (at(k) + 1) * n));

  // Cold seeks across the sequence (each to another key-frame segment): request -> frame on show.
  const seeks = await page.evaluate(async (F) => {
    const s = window.strataViewer.stream;
    const before = s.stats().seekMs.length;
    for (let i = 1; i <= 12; ++i) await window.strataViewer.seekFrame((i * 7919) % F);
    return s.stats().seekMs.slice(before);
  }, spec.frameCount);
  const seekMean = seeks.reduce((a, b) => a + b, 0) / seeks.length;
  const seekMax = Math.max(...seeks);

  // Playback.
  const play = await page.evaluate(async (seconds) => {
    const v = window.strataViewer;
    v.play(true);
    await new Promise((resolve) => setTimeout(resolve, 1500));  // past the first frames' seek
    const a = v.playback();
    const t0 = performance.now();
    await new Promise((resolve) => setTimeout(resolve, seconds * 1000));
    const b = v.playback();
    const memory = await performance.measureUserAgentSpecificMemory();
    const dt = (performance.now() - t0) / 1000;
    const scopes = {};
    for (const entry of memory.breakdown) {
      const scope = entry.attribution.length ? entry.attribution[0].scope : 'shared';
      scopes[scope] = (scopes[scope] || 0) + entry.bytes;
    }
    return {
      seconds: dt, shown: (b.framesOnScreen - a.framesOnScreen) / dt, renders: (b.renders - a.renders) / dt,
      late: (b.stream.late - a.stream.late) / dt,
      onTime: (b.onTime - a.onTime) / Math.max(b.renders - a.renders, 1), decodeMs: b.stream.meanDecodeMs,
      maxDecodeMs: b.stream.maxDecodeMs, seeks: b.stream.seeks - a.stream.seeks, dropped: b.stream.dropped - a.stream.dropped,
      heldBytes: b.stream.heldBytes,
      depth: b.stream.depth, memory: memory.bytes, scopes, error: v.error, wasmHeap: b.stream.workerHeapBytes,
    };
  }, PLAY_SECONDS);
  // The same playback without drawing (the viewer's render loop stopped, the mixer advanced at
  // 60 Hz by a timer): the stream's own pace, apart from the software rasterizer's.
  const bare = await page.evaluate(async (seconds) => {
    const v = window.strataViewer;
    const s = v.stream;
    v.play(false);
    v.renderer.setAnimationLoop(null);
    const before = s.stats();
    let ticks = 0, onTime = 0, distinct = 0, last = s.shownFrame;
    const t0 = performance.now();
    let t = t0;
    await new Promise((resolve) => {
      const id = setInterval(() => {
        const now = performance.now();
        v.mixer.update((now - t) / 1000);
        t = now;
        ++ticks;
        if (s.shownFrame === s.frame) ++onTime;
        if (s.shownFrame !== last) ++distinct;
        last = s.shownFrame;
        if (now - t0 >= seconds * 1000) {
          clearInterval(id);
          resolve();
        }
      }, 1000 / 60);
    });
    const after = s.stats();
    const dt = (performance.now() - t0) / 1000;
    return { shown: distinct / dt, ticks: ticks / dt, onTime: onTime / Math.max(ticks, 1), seeks: after.seeks - before.seeks,
             decodeMs: (after.decodeMs - before.decodeMs) / Math.max(after.decoded - before.decoded, 1) };
  }, PLAY_SECONDS);
  console.log(`chromium streaming ${spec.name} without drawing: ${bare.shown.toFixed(1)} frames/s shown (mixer at ` +
              `${bare.ticks.toFixed(0)} Hz, ${(100 * bare.onTime).toFixed(0)}% of ticks on time, ${bare.seeks} seeks), ` +
              `worker ${bare.decodeMs.toFixed(1)} ms per frame`);
  const morphBytes = spec.vertexCount * (spec.frameCount - 1) * 12;
  // measureUserAgentSpecificMemory leaves out the worker's WebAssembly memory: added.
  const total = play.memory + play.wasmHeap;
  console.log(`     ${label}: file ${(spec.bytes / MB).toFixed(1)} MB, loaded in ${summary.loadMs.toFixed(0)} ms; ` +
              `memory by scope: ${Object.entries(play.scopes).map(([k, v]) => `${k} ${(v / MB).toFixed(1)} MB`).join(', ')}, ` +
              `the worker's WebAssembly memory ${(play.wasmHeap / MB).toFixed(1)} MB (not in the measurement: added)`);
  console.log(`     ${label}: worker decode ${play.decodeMs.toFixed(1)} ms per frame (max ${play.maxDecodeMs.toFixed(1)}), ` +
              `seeks ${seeks.map((x) => x.toFixed(0)).join(' ')} ms; while playing: ${play.seeks} seeks, ${play.dropped} frames dropped, ${play.late.toFixed(1)} late frames/s shown on the way`);
  console.log(`chromium streaming ${spec.name}: ${spec.vertexCount} vertices x ${spec.frameCount} frames ` +
              `(${(spec.vertexCount * spec.frameCount / 1e6).toFixed(1)} M vertex-frames, keyframe ${p.keyframeInterval}): ` +
              `${play.shown.toFixed(1)} frames/s shown over ${play.seconds.toFixed(0)} s (${play.renders.toFixed(0)} renders/s, ` +
              `${(100 * play.onTime).toFixed(0)}% on time), page + worker memory ${(total / MB).toFixed(1)} MB, ` +
              `decoded data held ${(play.heldBytes / MB).toFixed(2)} MB (${play.depth} frames ahead; morph targets would be ` +
              `${(morphBytes / MB).toFixed(0)} MB), seek latency mean ${seekMean.toFixed(0)} ms / max ${seekMax.toFixed(0)} ms`);
  check(play.error === null, `${label}: no error while playing (${play.error})`);
  check(total < 100 * MB, `${label}: page + worker memory ${(total / MB).toFixed(1)} MB < 100 MB`);
  check(play.heldBytes < 0.05 * morphBytes, `${label}: decoded data held ${(play.heldBytes / MB).toFixed(2)} MB, ` +
        `under 5% of the morph targets' ${(morphBytes / MB).toFixed(0)} MB`);
  // 30 frames per second is the file's rate. The worker must decode faster than that (its time per
  // frame, seeks apart). Every render must then show the frame the clip asks for, and frames reach
  // the screen as fast as the render loop allows up to 30 per second: asserted when the machine is
  // not overloaded (load average below its cores), since a loaded 2-core machine starves the
  // software renderer and the worker alike; printed either way.
  check(play.decodeMs < 1000 / 30, `${label}: the worker decodes a frame in ${play.decodeMs.toFixed(1)} ms (< 33.3 ms: 30 frames/s)`);
  const load = Math.max(loadAtStart, os.loadavg()[0]) / os.cpus().length;
  const wantShown = Math.min(29, 0.9 * play.renders);
  if (load < 1) {
    check(play.onTime >= 0.9, `${label}: ${(100 * play.onTime).toFixed(0)}% of renders showed the frame the clip asked for (>= 90%)`);
    check(bare.onTime >= 0.9 && bare.shown >= 29, `${label}: without drawing, ${bare.shown.toFixed(1)} frames/s shown, ` +
          `${(100 * bare.onTime).toFixed(0)}% of ticks on time (>= 29 and 90%)`);
    check(play.seeks === 0, `${label}: playback from the ring needs no seek (${play.seeks}; looping wraps in the worker)`);
    check(play.shown >= wantShown, `${label}: ${play.shown.toFixed(1)} frames/s shown (>= ${wantShown.toFixed(1)}: 30 or 90% of the renders)`);
  } else {
    console.log(`     ${label}: frame rate not asserted: load average ${(load * os.cpus().length).toFixed(1)} on ${os.cpus().length} cores`);
  }
} catch (e) {
  console.log(`FAIL ${e.stack || e}`);
  check(false, 'the streaming test ran to the end');
} finally {
  await closeBrowser(context);
  child.kill('SIGTERM');
}
console.log(`browser stream test: ${failures ? `${failures} check(s) failed` : 'all checks passed'}`);
process.exit(failures ? 1 : 0);
