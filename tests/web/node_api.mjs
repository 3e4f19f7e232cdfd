// The JavaScript wrapper's contract (web/strata-decoder.js) on a case from DIR (written by
// tests/web/web_test.cpp): metadata, views, coarse decoding, and clear StrataErrors for misuse.
//
//   node tests/web/node_api.mjs DIR
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import assert from 'node:assert/strict';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const { loadStrataDecoder, StrataError } = await import(path.join(here, '../../web/strata-decoder.js'));
const dir = process.argv[2];
const strata = await loadStrataDecoder();
assert.equal(await loadStrataDecoder(), strata, 'one module instance per realm');

const name = 'sphere-lopc-auto-k0-rdo';
const b = readFileSync(path.join(dir, name + '.idx'));
const indices = new Uint32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
const stream = new Uint8Array(readFileSync(path.join(dir, name + '.stream')));
const expected = new Float32Array(new Uint8Array(readFileSync(path.join(dir, name + '.f32'))).buffer);
const vertexCount = 642;  // synth::closed_surface(3, 24)

// Stream header length (spec/bitstream.md 3): 45 + 8L + N + 8C bytes.
function headerSize(s) {
  const L = s[5], N = s[40 + 8 * L];
  const C = new DataView(s.buffer, s.byteOffset, s.byteLength).getUint32(41 + 8 * L + N, true);
  return 45 + 8 * L + N + 8 * C;
}

function throwsStrata(fn, pattern) {
  assert.throws(fn, (e) => e instanceof StrataError && pattern.test(e.message), `expected StrataError ${pattern}`);
}

// Metadata and per-frame views.
const d = strata.createDecoder({ indices, vertexCount, stream });
assert.equal(d.vertexCount, vertexCount);
assert.equal(d.frameCount, 24);
assert.ok(d.layerCount > 1);
assert.equal(d.maxLayer, d.layerCount);
assert.equal(d.layers.length, d.layerCount);
assert.equal(d.layers.reduce((s, l) => s + l.vertices, 0), vertexCount);
assert.equal(headerSize(stream) + d.layers.reduce((s, l) => s + l.bytes, 0), stream.length);
assert.equal(d.predictor, 'adaptive');
assert.ok(d.step > 0);
const layerOf = d.layerOfVertex();
for (let l = 1; l <= d.layerCount; ++l) assert.equal(layerOf.filter((x) => x === l).length, d.layers[l - 1].vertices);
assert.equal(d.lodIndices().length, indices.length, 'all layers: the full connectivity');
for (let f = 0; f < d.frameCount; ++f) {
  const r = d.next();
  assert.equal(r.frame, f);
  assert.deepEqual(r.positions, expected.subarray(f * vertexCount * 3, (f + 1) * vertexCount * 3));
}
assert.equal(d.next(), null);
assert.equal(d.next(), null, 'stays at the end');
d.free();
d.free();  // harmless
throwsStrata(() => d.next(), /freed/);

// Random access: seek(k) then next() gives frame k's native bytes, cold (backwards, other segments)
// and forward, on streams with key frames (k7) and without (k0: a cold seek decodes from frame 0).
for (const seekName of ['sphere-lbpc-patch-k7-q', 'sphere-hier8-auto-k7-rdo', name]) {
  const sb = readFileSync(path.join(dir, seekName + '.idx'));
  const seekIndices = new Uint32Array(sb.buffer.slice(sb.byteOffset, sb.byteOffset + sb.byteLength));
  const seekFrames = new Float32Array(new Uint8Array(readFileSync(path.join(dir, seekName + '.f32'))).buffer);
  const s = strata.createDecoder({ indices: seekIndices, vertexCount, stream: new Uint8Array(readFileSync(path.join(dir, seekName + '.stream'))) });
  const n = vertexCount * 3;
  for (const k of [17, 3, 23, 0, 8, 9, 15, 10]) {
    s.seek(k);
    const r = s.next();
    assert.equal(r.frame, k, `${seekName}: seek(${k}) then next()`);
    assert.deepEqual(r.positions, seekFrames.subarray(k * n, (k + 1) * n), `${seekName}: frame ${k} after a seek`);
    const after = s.next();  // sequential decoding goes on from there
    if (k + 1 < s.frameCount) assert.deepEqual(after.positions, seekFrames.subarray((k + 1) * n, (k + 2) * n));
  }
  throwsStrata(() => s.seek(24), /seek to frame 24 of 24/);
  throwsStrata(() => s.seek(-1), /seek to frame -1/);
  s.free();
  throwsStrata(() => s.seek(0), /freed/);
}

// Coarse: the base layer only, from the stream cut after chunk 1.
const cut = headerSize(stream) + d.layers[0].bytes;
const coarse = strata.createDecoder({ indices, vertexCount, stream: stream.subarray(0, cut), maxLayer: 1 });
const lod = coarse.lodIndices();
assert.ok(lod.length > 0 && lod.length < indices.length, 'the base connectivity is smaller');
for (const v of lod) assert.equal(layerOf[v], 1, 'LOD 1 uses base vertices only');
const first = coarse.next().positions;
for (let v = 0; v < vertexCount; ++v) {
  if (layerOf[v] === 1) continue;
  assert.deepEqual([first[3 * v], first[3 * v + 1], first[3 * v + 2]], [0, 0, 0], 'finer vertices are left at 0');
}
coarse.free();

// Misuse and bad input: clear errors, never a crash.
throwsStrata(() => strata.createDecoder({ indices, vertexCount, stream: stream.subarray(0, cut), maxLayer: 2 }), /truncated/);
throwsStrata(() => strata.createDecoder({ indices, vertexCount, stream, maxLayer: 99 }), /max layer 99/);
throwsStrata(() => strata.createDecoder({ indices, vertexCount: vertexCount + 1, stream }), /643|642/);
throwsStrata(() => strata.createDecoder({ indices, vertexCount: 0, stream }), /vertex count/);
throwsStrata(() => strata.createDecoder({ indices, vertexCount, stream: [1, 2, 3] }), /Uint8Array/);
throwsStrata(() => strata.createDecoder({ indices, vertexCount, stream: new Uint8Array(0) }), /truncated|magic/);
throwsStrata(() => strata.createDecoder({ indices: indices.subarray(0, 10), vertexCount, stream }), /multiple of 3/);
const badIndices = indices.slice();
badIndices[5] = vertexCount + 7;
throwsStrata(() => strata.createDecoder({ indices: badIndices, vertexCount, stream }), /range/);
// Another mesh's connectivity: the decomposition does not match the layer table.
const other = indices.slice(0, indices.length - 3);
throwsStrata(() => strata.createDecoder({ indices: other, vertexCount, stream }), /layer|match/);

// A corrupt chunk fails in next() and stays failed.
const corrupt = stream.slice();
for (let i = headerSize(stream); i < corrupt.length; i += 7) corrupt[i] ^= 0x5a;
const bad = strata.createDecoder({ indices, vertexCount, stream: corrupt });
let message = null;
try {
  while (bad.next() !== null);
} catch (e) {
  assert.ok(e instanceof StrataError);
  message = e.message;
}
if (message !== null) throwsStrata(() => bad.next(), new RegExp(message.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')));
bad.free();
console.log('node_api: all checks passed');
