// strata-decoder.js: the strata decoder in JavaScript, as an ES module (no bundler needed).
//
// It wraps dist/strata_wasm.mjs, the native C++ decoder compiled to WebAssembly by web/build.sh,
// so browsers and node decode every stream to exactly the bytes the native library produces.
//
//   import { loadStrataDecoder } from './strata-decoder.js';
//   const strata = await loadStrataDecoder();
//   const decoder = strata.createDecoder({ indices, vertexCount, stream, maxLayer: 0 });
//   for (let f; (f = decoder.next()) !== null;) use(f.frame, f.positions);  // positions: V*3 floats
//   decoder.seek(k);  // the next next() gives frame k (random access; streaming playback)
//   decoder.free();
//
// `stream` is the stream header followed by its layer chunks (spec/bitstream.md section 3); only
// chunks 1..maxLayer need to be there. `next().positions` is a view into the decoder's memory,
// valid until the next call: copy it (or use decodeAll()) to keep it.

import createStrataWasm from './dist/strata_wasm.mjs';

export class StrataError extends Error {
  constructor(message) {
    super(message);
    this.name = 'StrataError';
  }
}

let modulePromise = null;

// Instantiates the WebAssembly module once per JS realm (page, worker or node process).
export function loadStrataDecoder() {
  if (!modulePromise) modulePromise = createStrataWasm().then((wasm) => new StrataModule(wasm));
  return modulePromise;
}

const PREDICTORS = ['linear', 'patch', 'adaptive'];

class StrataModule {
  constructor(wasm) {
    this.wasm = wasm;
  }

  lastError() {
    return this.wasm.UTF8ToString(this.wasm._strata_wasm_last_error());
  }

  // Copies a typed array into the wasm heap; returns its address (the caller frees it).
  copyIn(array) {
    const bytes = new Uint8Array(array.buffer, array.byteOffset, array.byteLength);
    const ptr = this.wasm._strata_wasm_alloc(Math.max(bytes.length, 1));
    if (!ptr) throw new StrataError(`out of memory copying ${bytes.length} bytes`);
    this.wasm.HEAPU8.set(bytes, ptr);
    return ptr;
  }

  createDecoder({ indices, vertexCount, stream, maxLayer = 0 }) {
    if (!(indices instanceof Uint32Array)) indices = Uint32Array.from(indices);
    if (!(stream instanceof Uint8Array)) throw new StrataError('stream must be a Uint8Array');
    if (!Number.isInteger(vertexCount) || vertexCount <= 0) throw new StrataError(`bad vertex count ${vertexCount}`);
    const indexPtr = this.copyIn(indices);
    try {
      // The decoder takes the stream's block over (no second copy of a large stream in the heap).
      const streamPtr = this.copyIn(stream);
      const handle = this.wasm._strata_wasm_create_owning(indexPtr, indices.length, vertexCount, streamPtr, stream.length,
                                                          maxLayer >>> 0);
      if (!handle) throw new StrataError(this.lastError());
      return new StrataDecoder(this, handle);
    } finally {
      this.wasm._strata_wasm_dealloc(indexPtr);
    }
  }
}

export class StrataDecoder {
  constructor(module, handle) {
    const w = module.wasm;
    this.module = module;
    this.handle = handle;
    this.vertexCount = w._strata_wasm_vertex_count(handle);
    this.frameCount = w._strata_wasm_frame_count(handle);
    this.layerCount = w._strata_wasm_layer_count(handle);
    this.maxLayer = w._strata_wasm_max_layer(handle);
    this.groupSize = w._strata_wasm_group_size(handle);
    this.keyframeInterval = w._strata_wasm_keyframe_interval(handle);
    this.predictor = PREDICTORS[w._strata_wasm_predictor(handle)] ?? 'unknown';
    this.step = w._strata_wasm_step(handle);
    this.layers = [];
    for (let l = 1; l <= this.layerCount; ++l) {
      this.layers.push({ vertices: w._strata_wasm_layer_vertex_count(handle, l), bytes: w._strata_wasm_layer_bytes(handle, l) });
    }
    this.framePtr = w._strata_wasm_frame(handle);
  }

  checkOpen() {
    if (!this.handle) throw new StrataError('decoder already freed');
  }

  // The next frame in display order: { frame, positions } with positions a Float32Array view of
  // V*3 floats valid until the next call, or null after the last frame. Throws StrataError on a
  // corrupt stream.
  next() {
    this.checkOpen();
    const w = this.module.wasm;
    const frame = w._strata_wasm_next(this.handle);
    if (frame === -1) return null;
    if (frame < 0) throw new StrataError(this.module.lastError());
    // A fresh view every time: the heap's ArrayBuffer changes when memory grows.
    return { frame, positions: new Float32Array(w.HEAPU8.buffer, this.framePtr, this.vertexCount * 3) };
  }

  // Makes the next next() return frame `frame`, the same bytes a sequential decode gives it. A cold
  // seek decodes the frames of frame's segment coded before it (the whole sequence up to it when the
  // stream has no key frames: keyframeInterval 0); forward within the segment it continues.
  // Throws StrataError for a frame out of range.
  seek(frame) {
    this.checkOpen();
    if (!Number.isInteger(frame) || frame < 0 || frame >= this.frameCount) {
      throw new StrataError(`seek to frame ${frame} of ${this.frameCount} frames`);
    }
    if (this.module.wasm._strata_wasm_seek(this.handle, frame) !== 0) throw new StrataError(this.module.lastError());
  }

  // All remaining frames, frame-major (F*V*3 floats), in a new array.
  decodeAll() {
    const size = this.vertexCount * 3;
    const out = new Float32Array(size * this.frameCount);
    for (let f; (f = this.next()) !== null;) out.set(f.positions, f.frame * size);
    return out;
  }

  // The triangles of the connectivity of layers 1..maxLayer (what to draw in a coarse preview;
  // the positions of finer vertices are 0). A copy.
  lodIndices() {
    this.checkOpen();
    const w = this.module.wasm;
    const n = w._strata_wasm_lod_index_count(this.handle);
    const ptr = w._strata_wasm_lod_indices(this.handle);
    return new Uint32Array(w.HEAPU8.buffer, ptr, n).slice();
  }

  // The layer (1-based) of every vertex, a copy.
  layerOfVertex() {
    this.checkOpen();
    const out = new Uint8Array(this.vertexCount);
    for (let v = 0; v < this.vertexCount; ++v) out[v] = this.module.wasm._strata_wasm_layer_of_vertex(this.handle, v);
    return out;
  }

  free() {
    if (this.handle) this.module.wasm._strata_wasm_free(this.handle);
    this.handle = 0;
  }
}

// Decodes all frames of a stream in one call: { frames (F*V*3 floats), lodIndices, info, wasmMs }.
// What strata-gltf-plugin.js runs, in the page or in strata-worker.js.
export async function decodeStream({ indices, vertexCount, stream, maxLayer }) {
  const strata = await loadStrataDecoder();
  const t0 = performance.now();
  const decoder = strata.createDecoder({ indices, vertexCount, stream, maxLayer });
  try {
    const frames = decoder.decodeAll();
    const lodIndices = decoder.lodIndices();
    const info = {
      vertexCount: decoder.vertexCount, frameCount: decoder.frameCount, layerCount: decoder.layerCount,
      maxLayer: decoder.maxLayer, groupSize: decoder.groupSize, keyframeInterval: decoder.keyframeInterval,
      step: decoder.step, predictor: decoder.predictor, layers: decoder.layers,
    };
    return { frames, lodIndices, info, wasmMs: performance.now() - t0 };
  } finally {
    decoder.free();
  }
}
