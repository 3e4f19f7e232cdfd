// Decodes every case that tests/web/web_test.cpp wrote into DIR with the WebAssembly decoder and
// requires exactly the native result: the same float bytes for every frame, or the same error
// message. Prints decode throughput (vertex-frames/s) for the larger cases.
//
//   node tests/web/node_equivalence.mjs DIR
import { readFileSync, existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
const { loadStrataDecoder } = await import(path.join(here, '../../web/strata-decoder.js'));

const dir = process.argv[2];
if (!dir) {
  console.error('usage: node node_equivalence.mjs DIR');
  process.exit(2);
}
const strata = await loadStrataDecoder();
const cases = readFileSync(path.join(dir, 'manifest.jsonl'), 'utf8').trim().split('\n').map((l) => JSON.parse(l));

function bytesOf(file) {
  const b = readFileSync(file);
  return new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
}

// All frames, and the vertex-frames actually decoded (the vertices of layers 1..maxLayer).
function decode(c, indices, stream) {
  const decoder = strata.createDecoder({ indices, vertexCount: c.vertexCount, stream, maxLayer: c.maxLayer });
  try {
    let vertices = 0;
    for (let l = 0; l < decoder.maxLayer; ++l) vertices += decoder.layers[l].vertices;
    return { frames: decoder.decodeAll(), vertexFrames: vertices * decoder.frameCount };
  } finally {
    decoder.free();
  }
}

let mismatches = 0;
let errors = 0;
for (const c of cases) {
  const base = path.join(dir, c.name);
  const b = bytesOf(base + '.idx');
  const indices = new Uint32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
  const stream = bytesOf(base + '.stream');
  let out = null;
  let vertexFrames = 0;
  let error = null;
  try {
    ({ frames: out, vertexFrames } = decode(c, indices, stream));
  } catch (e) {
    if (e.name !== 'StrataError') throw e;  // anything else is a bug in the wrapper
    error = e.message;
  }
  if (c.error !== null || error !== null) {
    ++errors;
    if (error !== c.error) {
      ++mismatches;
      console.log(`MISMATCH ${c.name}: native error ${JSON.stringify(c.error)}, wasm ${JSON.stringify(error)}`);
    }
    continue;
  }
  const expected = bytesOf(base + '.f32');
  const got = new Uint8Array(out.buffer, out.byteOffset, out.byteLength);
  let first = -1;
  if (got.length !== expected.length) first = Math.min(got.length, expected.length);
  for (let i = 0; first < 0 && i < got.length; ++i) if (got[i] !== expected[i]) first = i;
  if (first >= 0) {
    ++mismatches;
    console.log(`MISMATCH ${c.name}: ${got.length} vs ${expected.length} bytes, first difference at byte ${first}`);
    continue;
  }
  // Throughput on the big ones, best of 3: creating the decoder (the decomposition) and decoding
  // all frames, timed apart as natively.
  if (vertexFrames >= 500000) {
    let bestCreate = Infinity;
    let bestDecode = Infinity;
    for (let r = 0; r < 3; ++r) {
      const t0 = performance.now();
      const decoder = strata.createDecoder({ indices, vertexCount: c.vertexCount, stream, maxLayer: c.maxLayer });
      const t1 = performance.now();
      while (decoder.next() !== null);
      const t2 = performance.now();
      decoder.free();
      bestCreate = Math.min(bestCreate, t1 - t0);
      bestDecode = Math.min(bestDecode, t2 - t1);
    }
    console.log(`node wasm ${c.name}: decompose ${bestCreate.toFixed(2)} ms, decode ${(vertexFrames / bestDecode / 1e3).toFixed(2)} ` +
                'M vertex-frames/s (best of 3)');
  }
}
console.log(`${cases.length} cases (${errors} expected errors): ${mismatches} mismatches`);
process.exit(mismatches ? 1 : 0);
