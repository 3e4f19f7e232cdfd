// strata-gltf-plugin.js: a three.js GLTFLoader plugin for STRATA_morph_compression
// (spec/STRATA_morph_compression/README.md).
//
//   import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
//   import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
//   import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
//   import { StrataPlugin } from './strata-gltf-plugin.js';
//   const loader = new GLTFLoader();
//   loader.setDRACOLoader(new DRACOLoader().setDecoderPath('.../three/examples/jsm/libs/draco/gltf/'));
//   loader.setMeshoptDecoder(MeshoptDecoder);  // keyframes, skins and other data (EXT_meshopt_compression)
//   loader.register((parser) => new StrataPlugin(parser, { maxLayer: 0 }));
//   const gltf = await loader.loadAsync(url);  // gltf.animations play through AnimationMixer as usual
//
// How it works: GLTFLoader itself decodes the primitive's KHR_draco_mesh_compression (through the
// DRACOLoader, in its worker) and creates the geometry with the accessors the extension leaves
// without bufferView: a zero POSITION and zero morph targets, with the file's exact min/max as
// bounds. This plugin wraps loadMesh: once the default mesh is built it decodes the layered stream
// (header + layer bufferViews) over the Draco triangle list with the WebAssembly decoder - in a Web
// Worker when the primitive is large - and writes frame 0 into POSITION and frame k - frame 0 into
// morph target k-1. Normals as the native decoder gives them (spec: "Normals and tangents"): a
// primitive whose extension says "normals": "stored" has ordinary NORMAL (and TANGENT) targets,
// which GLTFLoader loads itself; otherwise, when it has a NORMAL attribute, the plugin regenerates
// its NORMAL targets from the decoded frames, bit for bit as `strata decode` does.
// Everything else (materials, skins, the weights animation) is GLTFLoader's.
// A primitive whose Draco mesh is coded with edgebreaker carries a vertex map (`dracoVertexMap`,
// the glTF vertex of every Draco point): the plugin has GLTFLoader's KHR_draco extension decode
// that attribute too and maps the points back to the glTF vertices before the geometry is built.
//
// Options:
//   maxLayer        decode layers 1..maxLayer only (0 = all): a coarser preview on the LOD
//                   connectivity of those layers (the index is replaced; finer vertices stay at 0
//                   and are not drawn). Only the header and those layers' bufferViews are read.
//   worker          'auto' (default: a worker when vertexCount * frameCount >= workerThreshold),
//                   true or false.
//   workerThreshold vertex-frames above which 'auto' uses a worker (default 1e6).
//   keepFrames      keep the decoded frames (F*P*3 floats, P the stream's points: pointCount in the
//                   stats with a weld map, else vertexCount) in the stats entry, as `frames`
//                   (default false: the geometry holds base + deltas only).
//   onStats(stats)  called per decoded primitive with { mesh, primitive, vertexCount, frameCount,
//                   layerCount, maxLayer, layerBytes[], layerVertices[], decodeMs, inWorker }.

import { BufferAttribute } from 'three';
import { decodeStream } from './strata-decoder.js';
import { mapPointsToVertices, parseWeldMap } from './strata-vertex-map.js';

export const EXTENSION_NAME = 'STRATA_morph_compression';
const DRACO = 'KHR_draco_mesh_compression';
const MESHOPT = 'EXT_meshopt_compression';

// Extensions GLTFLoader implements itself or through its bundled plugins (three r150+), for the
// extensionsRequired check. A required extension outside this list and the registered plugins
// makes the file unreadable as its author meant it, so loading fails instead of only warning.
const BUILT_IN = new Set([
  'KHR_draco_mesh_compression', 'KHR_materials_unlit', 'KHR_texture_transform', 'KHR_mesh_quantization',
  'KHR_lights_punctual', 'KHR_materials_clearcoat', 'KHR_materials_dispersion', 'KHR_materials_ior',
  'KHR_materials_sheen', 'KHR_materials_specular', 'KHR_materials_transmission', 'KHR_materials_iridescence',
  'KHR_materials_anisotropy', 'KHR_materials_emissive_strength', 'KHR_materials_volume', 'KHR_texture_basisu',
  'KHR_materials_pbrSpecularGlossiness', 'KHR_animation_pointer', 'EXT_texture_webp', 'EXT_texture_avif',
  'EXT_meshopt_compression', 'EXT_mesh_gpu_instancing', 'KHR_materials_bump',
]);

function fail(message) {
  throw new Error(`${EXTENSION_NAME}: ${message}`);
}

export class StrataPlugin {
  constructor(parser, options = {}) {
    this.name = EXTENSION_NAME;
    this.parser = parser;
    this.options = { maxLayer: 0, worker: 'auto', workerThreshold: 1e6, keepFrames: false, onStats: null, ...options };
    this.stats = [];  // one entry per decoded primitive
  }

  // extensionsRequired, enforced here: GLTFLoader only warns about unknown required extensions.
  beforeRoot() {
    const json = this.parser.json;
    const used = json.extensionsUsed || [];
    const required = json.extensionsRequired || [];
    for (const name of required) {
      if (!used.includes(name)) fail(`extensionsRequired lists ${name}, which extensionsUsed does not`);
      if (name === EXTENSION_NAME) continue;
      const known = BUILT_IN.has(name) || this.parser.plugins[name] !== undefined;
      if (!known) fail(`the file requires the glTF extension ${name}, which this loader does not support`);
      if (name === DRACO && !this.parser.extensions[DRACO]) {
        fail('the file requires KHR_draco_mesh_compression: call GLTFLoader.setDRACOLoader() first');
      }
      if (name === MESHOPT && !this.parser.options.meshoptDecoder) {
        fail('the file requires EXT_meshopt_compression: call GLTFLoader.setMeshoptDecoder() first');
      }
    }
    if (used.includes(EXTENSION_NAME) && !required.includes(EXTENSION_NAME)) {
      // Without it a viewer would show zero positions: the spec makes it required.
      fail('STRATA_morph_compression is used but not in extensionsRequired');
    }
    this.wrapDracoExtension();
    return null;
  }

  // GLTFLoader's KHR_draco extension, for primitives with a vertex map: the same decoding (its
  // attribute names, types and normalization) with one more attribute, the map, requested from
  // the DRACOLoader, and the points mapped back to glTF vertices (spec: "Vertex map").
  wrapDracoExtension() {
    const draco = this.parser.extensions[DRACO];
    if (!draco || draco.strataVertexMap) return;
    const decode = draco.decodePrimitive;
    const json = this.parser.json;
    draco.decodePrimitive = function (primitive, parser) {
      const ext = primitive.extensions && primitive.extensions[EXTENSION_NAME];
      if (!ext || ext.dracoVertexMap === undefined) return decode.call(this, primitive, parser);
      const id = ext.dracoVertexMap;
      if (!Number.isInteger(id) || id < 0) fail('dracoVertexMap must be a Draco attribute id');
      const position = json.accessors && json.accessors[primitive.attributes.POSITION];
      if (!position || !Number.isInteger(position.count)) fail('a primitive with a vertex map needs a POSITION accessor');
      const loader = this.dracoLoader;
      const mapped = {
        decodeDracoFile(buffer, done, ids, types, colorSpace, reject) {
          const withMap = { ...ids, _strata_vertex: id };
          const typesWithMap = { ...types, _strata_vertex: 'Uint32Array' };
          loader.decodeDracoFile(buffer, (geometry) => {
            try {
              mapPointsToVertices(geometry, position.count);
            } catch (e) {
              reject(e);
              return;
            }
            done(geometry);
          }, withMap, typesWithMap, colorSpace, reject);
        },
      };
      return decode.call({ json: this.json, name: this.name, dracoLoader: mapped }, primitive, parser);
    };
    draco.strataVertexMap = true;
  }

  // The Draco bufferViews of compressed primitives, padded with zeros: Draco decoders up to 1.5.6
  // refuse sequential compressed connectivity unless 3 bytes per face follow it (draco #1013,
  // fixed in 1.5.7), and the Draco builds that ship with three.js and browsers are older. A valid
  // Draco stream never reads the padding.
  loadBufferView(index) {
    if (!this.dracoViews) {
      this.dracoViews = new Map();  // bufferView -> face count
      const json = this.parser.json;
      for (const mesh of json.meshes || []) {
        for (const p of mesh.primitives || []) {
          const draco = p.extensions && p.extensions[DRACO];
          if (!draco || !p.extensions[EXTENSION_NAME] || !Number.isInteger(draco.bufferView)) continue;
          const indices = json.accessors && json.accessors[p.indices];
          const faces = indices && Number.isInteger(indices.count) ? Math.floor(indices.count / 3) : 0;
          this.dracoViews.set(draco.bufferView, Math.max(faces, this.dracoViews.get(draco.bufferView) || 0));
        }
      }
    }
    if (!this.dracoViews.has(index)) return null;  // GLTFLoader's own loadBufferView
    return this.parser.loadBufferView(index).then((buffer) => {
      // Bounded like the native reader: no Draco mesh codes more than 64 indices per byte.
      const faces = Math.min(this.dracoViews.get(index), 64 * buffer.byteLength);
      const padded = new Uint8Array(buffer.byteLength + 3 * faces + 64);
      padded.set(new Uint8Array(buffer));
      return padded.buffer;
    });
  }

  loadMesh(meshIndex) {
    const meshDef = this.parser.json.meshes[meshIndex];
    const compressed = meshDef.primitives.some((p) => p.extensions && p.extensions[EXTENSION_NAME]);
    if (!compressed) return null;  // GLTFLoader's own loadMesh
    return this.parser.loadMesh(meshIndex).then(async (object) => {
      const meshes = object.isGroup ? object.children : [object];
      const jobs = [];
      for (const mesh of meshes) {
        const a = this.parser.associations.get(mesh);
        if (!a || a.meshes !== meshIndex || a.primitives === undefined) continue;
        const primitive = meshDef.primitives[a.primitives];
        if (!primitive.extensions || !primitive.extensions[EXTENSION_NAME]) continue;
        jobs.push(this.decodePrimitive(meshIndex, a.primitives, primitive, mesh.geometry));
      }
      await Promise.all(jobs);
      return object;
    });
  }

  // Checks the primitive against the spec's Conformance section, decodes it and fills the geometry.
  async decodePrimitive(meshIndex, primitiveIndex, primitive, geometry) {
    const json = this.parser.json;
    const ext = primitive.extensions[EXTENSION_NAME];
    const where = `mesh ${meshIndex} primitive ${primitiveIndex}`;
    if (!primitive.extensions[DRACO]) fail(`${where} has no KHR_draco_mesh_compression`);
    if (primitive.mode !== undefined && primitive.mode !== 4) fail(`${where} is not a triangle list`);
    const views = json.bufferViews || [];
    const isView = (i) => Number.isInteger(i) && i >= 0 && i < views.length;
    if (!isView(ext.header)) fail(`${where}: header is not a bufferView index`);
    if (!Array.isArray(ext.layers) || ext.layers.length < 1 || ext.layers.length > 32 || !ext.layers.every(isView)) {
      fail(`${where}: layers must be 1..32 bufferView indices`);
    }
    const positionAccessor = json.accessors[primitive.attributes.POSITION];
    if (!positionAccessor) fail(`${where} has no POSITION accessor`);
    const vertexCount = positionAccessor.count;
    const targets = primitive.targets || [];
    if (!targets.every((t) => t.POSITION !== undefined)) fail(`${where}: a morph target has no POSITION`);

    const position = geometry.attributes.position;
    const morph = geometry.morphAttributes.position || [];
    if (!position || position.count !== vertexCount || position.itemSize !== 3) fail(`${where}: bad POSITION attribute`);
    for (const name in geometry.attributes) {
      if (geometry.attributes[name].count !== vertexCount) {
        fail(`${where}: the Draco mesh has ${geometry.attributes[name].count} points, POSITION says ${vertexCount}`);
      }
    }
    if (!geometry.index) fail(`${where}: the Draco mesh has no triangles`);

    // The header, then only the layers to decode: a client never needs the finer bufferViews.
    const header = await this.parser.getDependency('bufferView', ext.header);
    const headerBytes = new Uint8Array(header);
    if (headerBytes.length < 8) fail(`${where}: the header bufferView is too short`);
    const layerCount = headerBytes[5];
    if (ext.layers.length !== layerCount) fail(`${where}: ${ext.layers.length} layer bufferViews, the header says ${layerCount}`);
    // Header layout (spec/bitstream.md 3): 32 bytes, L layer vertex counts, L chunk sizes (u32),
    // the error bound (f64), N level steps (u8 N, then N bytes), C copies (u32 C, then 8C bytes).
    const dv = new DataView(headerBytes.buffer, headerBytes.byteOffset, headerBytes.byteLength);
    const levelsAt = 40 + 8 * layerCount;
    if (headerBytes.length < levelsAt + 1) fail(`${where}: the header bufferView is too short`);
    const copiesAt = levelsAt + 1 + headerBytes[levelsAt];
    if (headerBytes.length < copiesAt + 4) fail(`${where}: the header bufferView is too short`);
    const headerSize = copiesAt + 4 + 8 * dv.getUint32(copiesAt, true);
    if (headerBytes.length !== headerSize) fail(`${where}: the header bufferView has ${headerBytes.length} bytes, the header ${headerSize}`);
    for (let l = 0; l < layerCount; ++l) {
      const length = views[ext.layers[l]].byteLength;
      const chunk = dv.getUint32(32 + 4 * layerCount + 4 * l, true);
      if (length !== chunk) fail(`${where}: layer ${l + 1} bufferView has ${length} bytes, the header says ${chunk}`);
    }
    const maxLayer = this.options.maxLayer > 0 ? Math.min(this.options.maxLayer, layerCount) : layerCount;
    const chunks = await Promise.all(ext.layers.slice(0, maxLayer).map((v) => this.parser.getDependency('bufferView', v)));
    let size = headerBytes.length;
    for (const c of chunks) size += c.byteLength;
    const stream = new Uint8Array(size);
    stream.set(headerBytes, 0);
    let at = headerBytes.length;
    for (const c of chunks) {
      stream.set(new Uint8Array(c), at);
      at += c.byteLength;
    }

    // Welded vertices (spec): the stream codes points, each glTF vertex shows its point.
    const pointCount = dv.getUint32(8, true);
    let weld = null;
    if (ext.weldMap !== undefined) {
      if (!isView(ext.weldMap)) fail(`${where}: weldMap is not a bufferView index`);
      weld = parseWeldMap(new Uint8Array(await this.parser.getDependency('bufferView', ext.weldMap)), vertexCount, pointCount);
    }
    const vertexIndices = geometry.index.array;
    const indices = new Uint32Array(vertexIndices.length);
    for (let i = 0; i < indices.length; ++i) {
      const v = vertexIndices[i];
      if (v >= vertexCount) fail(`${where}: index ${v} out of range`);
      indices[i] = weld ? weld.pointOfVertex[v] : v;
    }
    const streamVertices = weld ? pointCount : vertexCount;
    const inWorker = this.options.worker === true ||
      (this.options.worker === 'auto' && typeof Worker !== 'undefined' && vertexCount * (targets.length + 1) >= this.options.workerThreshold);
    const t0 = performance.now();
    const job = { indices, vertexCount: streamVertices, stream, maxLayer };
    const result = inWorker ? await decodeInWorker(job) : await decodeHere(job);
    const decodeMs = performance.now() - t0;

    // The header against the JSON: sizes of every bufferView, the informative copies, the targets.
    const info = result.info;
    for (const [key, value] of [['vertexCount', info.vertexCount], ['frameCount', info.frameCount], ['layerCount', info.layerCount],
      ['groupSize', info.groupSize], ['keyframeInterval', info.keyframeInterval]]) {
      if (ext[key] !== undefined && ext[key] !== value) fail(`${where}: ${key} ${ext[key]} differs from the header's ${value}`);
    }
    if (ext.step !== undefined && ext.step !== info.step) fail(`${where}: step ${ext.step} differs from the header's ${info.step}`);
    if (targets.length !== info.frameCount - 1 || morph.length !== targets.length) {
      fail(`${where}: ${targets.length} morph targets for ${info.frameCount} frames (want frames - 1)`);
    }

    // POSITION = frame 0, target k-1 = frame k - frame 0 (binary32: the double difference of two
    // floats rounds to the same float as a float subtraction would).
    // (Each glTF vertex reads its point's coordinates: pointAt[v] is where they start in a frame.)
    const frames = result.frames;
    const n = streamVertices * 3;
    const pointAt = new Uint32Array(vertexCount);
    for (let v = 0; v < vertexCount; ++v) pointAt[v] = 3 * (weld ? weld.pointOfVertex[v] : v);
    const base = frames.subarray(0, n);
    for (let v = 0; v < vertexCount; ++v) for (let c = 0; c < 3; ++c) position.array[3 * v + c] = base[pointAt[v] + c];
    position.needsUpdate = true;
    for (let k = 1; k < info.frameCount; ++k) {
      const target = morph[k - 1];
      if (target.count !== vertexCount || target.itemSize !== 3) fail(`${where}: morph target ${k - 1} has the wrong size`);
      const dst = target.array;
      const frame = frames.subarray(k * n, (k + 1) * n);
      for (let v = 0; v < vertexCount; ++v) for (let c = 0; c < 3; ++c) dst[3 * v + c] = frame[pointAt[v] + c] - base[pointAt[v] + c];
      target.needsUpdate = true;
    }
    if (maxLayer < layerCount) {
      // The LOD triangles are over points: each drawn as its first glTF vertex.
      const lod = result.lodIndices;
      if (weld) for (let i = 0; i < lod.length; ++i) lod[i] = weld.vertexOfPoint[lod[i]];
      geometry.setIndex(new BufferAttribute(lod, 1));
    }
    if (ext.normals !== undefined && ext.normals !== 'stored' && ext.normals !== 'regenerated') {
      fail(`${where}: normals must be "stored" or "regenerated"`);
    }
    if (ext.normals !== 'stored' && geometry.attributes.normal) {
      if (targets.some((t) => t.NORMAL !== undefined)) fail(`${where}: a morph target has NORMAL, but normals is not "stored"`);
      // Regenerated over the glTF vertices and triangles, as strata decode does.
      const triangles = maxLayer < layerCount ? result.lodIndices : vertexIndices;
      let vertexFrames = frames;
      if (weld) {
        vertexFrames = new Float32Array(info.frameCount * vertexCount * 3);
        for (let k = 0; k < info.frameCount; ++k) {
          for (let v = 0; v < vertexCount; ++v) {
            for (let c = 0; c < 3; ++c) vertexFrames[(k * vertexCount + v) * 3 + c] = frames[k * n + pointAt[v] + c];
          }
        }
      }
      const normals = regeneratedNormalTargets(vertexFrames, vertexCount, info.frameCount, triangles);
      geometry.morphAttributes.normal = normals.map((a) => new BufferAttribute(a, 3));
    }
    geometry.userData.strata = { frames: info.frameCount, maxLayer, layerCount };

    const stats = {
      mesh: meshIndex, primitive: primitiveIndex, vertexCount, frameCount: info.frameCount, layerCount, maxLayer,
      layerBytes: info.layers.map((l) => l.bytes), layerVertices: info.layers.map((l) => l.vertices),
      headerBytes: headerBytes.length, decodeMs, wasmDecodeMs: result.wasmMs, inWorker,
    };
    if (weld) stats.pointCount = pointCount;
    if (this.options.keepFrames) stats.frames = frames;
    this.stats.push(stats);
    if (this.options.onStats) this.options.onStats(stats);
  }
}

// For each vertex the smallest vertex index with exactly the same frame-0 position
// (lib/container/normals.cpp, position_groups).
function positionGroups(p, vertexCount) {
  const order = Array.from({ length: vertexCount }, (_, i) => i);
  order.sort((a, b) => {
    for (let k = 0; k < 3; ++k) {
      const x = p[a * 3 + k], y = p[b * 3 + k];
      if (x !== y) return x < y ? -1 : 1;
    }
    return a - b;
  });
  const groups = new Uint32Array(vertexCount);
  for (let i = 0; i < order.length;) {
    let j = i;
    const r = order[i] * 3;
    while (j < order.length) {
      const q = order[j] * 3;
      if (p[q] !== p[r] || p[q + 1] !== p[r + 1] || p[q + 2] !== p[r + 2]) break;
      groups[order[j]] = order[i];
      ++j;
    }
    i = j;
  }
  return groups;
}

// Area-weighted vertex normals of one frame, summed in doubles per position group in triangle
// order and rounded to float as lib/container/normals.cpp does (vertex_normals).
function vertexNormals(p, vertexCount, indices, groups, out) {
  const sum = new Float64Array(vertexCount * 3);
  for (let t = 0; t + 2 < indices.length; t += 3) {
    const a = indices[t] * 3, b = indices[t + 1] * 3, c = indices[t + 2] * 3;
    const u0 = p[b] - p[a], u1 = p[b + 1] - p[a + 1], u2 = p[b + 2] - p[a + 2];
    const w0 = p[c] - p[a], w1 = p[c + 1] - p[a + 1], w2 = p[c + 2] - p[a + 2];
    const n0 = u1 * w2 - u2 * w1, n1 = u2 * w0 - u0 * w2, n2 = u0 * w1 - u1 * w0;
    for (let k = 0; k < 3; ++k) {
      const g = groups[indices[t + k]] * 3;
      sum[g] += n0;
      sum[g + 1] += n1;
      sum[g + 2] += n2;
    }
  }
  for (let v = 0; v < vertexCount; ++v) {
    const g = groups[v] * 3;
    const len = Math.sqrt(sum[g] * sum[g] + sum[g + 1] * sum[g + 1] + sum[g + 2] * sum[g + 2]);
    if (len > 0) {
      out[v * 3] = sum[g] / len;
      out[v * 3 + 1] = sum[g + 1] / len;
      out[v * 3 + 2] = sum[g + 2] / len;
    } else {
      out[v * 3] = 0;
      out[v * 3 + 1] = 0;
      out[v * 3 + 2] = 1;
    }
  }
}

// The regenerated NORMAL targets (spec: "Normals and tangents"): n_k - n_0 for frames 1..F-1.
export function regeneratedNormalTargets(frames, vertexCount, frameCount, indices) {
  const n = vertexCount * 3;
  const groups = positionGroups(frames.subarray(0, n), vertexCount);
  const n0 = new Float32Array(n);
  vertexNormals(frames.subarray(0, n), vertexCount, indices, groups, n0);
  const targets = [];
  for (let k = 1; k < frameCount; ++k) {
    const nk = new Float32Array(n);
    vertexNormals(frames.subarray(k * n, (k + 1) * n), vertexCount, indices, groups, nk);
    for (let i = 0; i < n; ++i) nk[i] -= n0[i];  // float32 result of a float32 subtraction
    targets.push(nk);
  }
  return targets;
}

function decodeHere(job) {
  return decodeStream(job);
}

// One module worker per decode: primitives decode in parallel, and the page stays responsive.
export function decodeInWorker(job) {
  return new Promise((resolve, reject) => {
    const worker = new Worker(new URL('./strata-worker.js', import.meta.url), { type: 'module' });
    worker.onmessage = (event) => {
      worker.terminate();
      if (event.data.error) reject(new Error(`${EXTENSION_NAME}: ${event.data.error}`));
      else resolve(event.data.result);
    };
    worker.onerror = (event) => {
      worker.terminate();
      reject(new Error(`${EXTENSION_NAME}: worker failed: ${event.message || 'unknown error'}`));
    };
    // Copies (not transfers) the inputs: the index array still belongs to the geometry.
    worker.postMessage(job);
  });
}
