// strata-stream-worker.js: decodes one STRATA_morph_compression stream ahead of the playhead, for
// the plugin's streaming mode (strata-stream.js is the page side). A module worker; one per
// streamed primitive.
//
// Messages in:
//   { type: 'open', job, pointOfVertex, vertexOfPoint, vertexIndices, vertexCount, regenerateNormals, depth }
//       job as decodeStream() takes it (over stream points); pointOfVertex / vertexOfPoint: the weld
//       map (null without one); vertexIndices: the glTF triangles; depth: frame slots to decode into.
//   { type: 'seek', frame, epoch, slots }   decode from `frame` on; frames now carry `epoch`
//   { type: 'slots', slots }                slots given back (their frames were shown or dropped)
//   { type: 'close' }
// Messages out:
//   { type: 'opened', info, lodIndices }    lodIndices over glTF vertices, null with all layers
//   { type: 'frame', frame, epoch, slot, ms, seeked }   slot = { positions, normals } (ArrayBuffers,
//       transferred): the glTF vertices' positions (V*3 floats), and with regenerateNormals the
//       NORMAL target n_k - n_0; ms: the worker's time for it, a seek included when `seeked`;
//       heapBytes: the WebAssembly memory (the stream, the decoder's state)
//   { type: 'error', message }
//
// The worker decodes sequentially as long as it has a free slot, one frame per task so that a
// seek is seen between frames; after the last frame it goes on with frame 0 (a looping clip's next
// frames). The page holds the decoded frames: `depth` slots in all, wherever they are.
import { loadStrataDecoder } from './strata-decoder.js';
import { NormalTargets } from './strata-normals.js';

let decoder = null;
let s = null;  // what the open message set up, and the playback position
const tick = new MessageChannel();
let scheduled = false;

function schedule() {
  if (scheduled || !s || s.free.length === 0) return;
  scheduled = true;
  tick.port2.postMessage(0);
}

// The decoder's frame (over stream points) as glTF vertices.
function toVertices(points, out) {
  const map = s.pointOfVertex;
  if (!map) {
    out.set(points);
    return;
  }
  for (let v = 0; v < map.length; ++v) {
    const p = 3 * map[v];
    out[3 * v] = points[p];
    out[3 * v + 1] = points[p + 1];
    out[3 * v + 2] = points[p + 2];
  }
}

function newSlot() {
  const n = s.vertexCount * 3 * 4;
  return { positions: new ArrayBuffer(n), normals: s.normals ? new ArrayBuffer(n) : null };
}

function transferOf(slot) {
  return slot.normals ? [slot.positions, slot.normals] : [slot.positions];
}

// Decodes the next frame into a free slot and posts it.
function pump() {
  scheduled = false;
  if (!s || s.free.length === 0) return;
  const t0 = performance.now();
  if (s.next >= decoder.frameCount) s.next = 0;
  const seeked = s.decoderAt !== s.next;
  if (seeked) decoder.seek(s.next);
  const r = decoder.next();
  const slot = s.free.pop();
  const positions = new Float32Array(slot.positions);
  toVertices(r.positions, positions);
  if (s.normals) s.normals.target(positions, new Float32Array(slot.normals));
  s.decoderAt = r.frame + 1;
  s.next = r.frame + 1;
  self.postMessage({ type: 'frame', frame: r.frame, epoch: s.epoch, slot, ms: performance.now() - t0, seeked, heapBytes: s.heap.byteLength },
                   transferOf(slot));
  schedule();
}

async function open(m) {
  const strata = await loadStrataDecoder();
  decoder = strata.createDecoder(m.job);
  s = {
    pointOfVertex: m.pointOfVertex, vertexCount: m.vertexCount, normals: null, free: [], next: 0, decoderAt: 0, epoch: 0,
    heap: { get byteLength() { return strata.wasm.HEAPU8.byteLength; } },  // the module's memory (it grows, never shrinks)
  };
  let lodIndices = null;
  if (decoder.maxLayer < decoder.layerCount) {
    // The LOD triangles are over points: each drawn as its first glTF vertex.
    lodIndices = decoder.lodIndices();
    if (m.vertexOfPoint) for (let i = 0; i < lodIndices.length; ++i) lodIndices[i] = m.vertexOfPoint[lodIndices[i]];
  }
  if (m.regenerateNormals) {
    // The groups and n_0 come from frame 0: decode it first (then go on with frame 1).
    const frame0 = new Float32Array(m.vertexCount * 3);
    toVertices(decoder.next().positions, frame0);
    s.decoderAt = 1;
    s.normals = new NormalTargets(frame0, m.vertexCount, lodIndices || m.vertexIndices);
  }
  for (let i = 0; i < m.depth; ++i) s.free.push(newSlot());
  const info = {
    vertexCount: decoder.vertexCount, frameCount: decoder.frameCount, layerCount: decoder.layerCount,
    maxLayer: decoder.maxLayer, groupSize: decoder.groupSize, keyframeInterval: decoder.keyframeInterval,
    step: decoder.step, predictor: decoder.predictor, layers: decoder.layers,
  };
  self.postMessage({ type: 'opened', info, lodIndices }, lodIndices ? [lodIndices.buffer] : []);
}

async function receive(m) {
  if (m.type === 'open') {
    await open(m);
  } else if (m.type === 'seek') {
    s.next = m.frame;
    s.epoch = m.epoch;
    s.free.push(...m.slots);
  } else if (m.type === 'slots') {
    s.free.push(...m.slots);
  } else if (m.type === 'close') {
    if (decoder) decoder.free();
    s = null;
    self.close();
  }
}

function fail(e) {
  s = null;  // a failed decoder stays failed
  self.postMessage({ type: 'error', message: e && e.message ? e.message : String(e) });
}

tick.port1.onmessage = () => {
  try {
    pump();
  } catch (e) {
    fail(e);
  }
};

self.onmessage = async (event) => {
  try {
    await receive(event.data);
    schedule();
  } catch (e) {
    fail(e);
  }
};
