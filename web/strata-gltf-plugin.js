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
//   streaming       'auto' (default: from streamingThreshold vertex-frames on), true or false:
//                   play a mesh sequence from one POSITION (and NORMAL) attribute that a worker
//                   decodes ahead of the playhead, instead of a morph target per frame
//                   (strata-stream.js). The clip then animates the mesh's `strataFrame` (a discrete
//                   track of frame indices at the file's keyframe times), so AnimationMixer plays,
//                   loops and seeks it as usual; `mesh.strataStream` has its stats. Needs a one-hot
//                   weights animation (a mesh sequence; 'auto' keeps morph targets otherwise).
//                   Seeking costs up to one segment: encode with --keyframe N for random access.
//   streamingThreshold vertex-frames from which 'auto' streams (default STREAMING_THRESHOLD, 4e6).
//   streamDepth     frames the worker decodes ahead of the playhead (default 8).
//   onStats(stats)  called per decoded primitive with { mesh, primitive, vertexCount, frameCount,
//                   layerCount, maxLayer, layerBytes[], layerVertices[], decodeMs, inWorker, mode
//                   ('morph' or 'streaming'), stream (the StrataStream when streaming) }.

import { Box3, BufferAttribute, DynamicDrawUsage, InterpolateDiscrete, InterpolateLinear, NumberKeyframeTrack, Sphere, Vector3 } from 'three';
import { decodeStream } from './strata-decoder.js';
import { mapPointsToVertices, parseWeldMap } from './strata-vertex-map.js';
import { regeneratedNormalTargets } from './strata-normals.js';
import { openStream } from './strata-stream.js';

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

// Vertex-frames from which streaming: 'auto' streams a mesh: 4 M vertex-frames are 48 MB of float
// morph targets in the page and as much again (64 MB: RGBA) in the GPU's morph texture, beside
// the decode of the whole sequence up front. Below it morph targets cost less than a worker and
// give free random access; above it the streaming mode's few frames (V x 3 floats each) win.
export const STREAMING_THRESHOLD = 4e6;

function fail(message) {
  throw new Error(`${EXTENSION_NAME}: ${message}`);
}

export class StrataPlugin {
  constructor(parser, options = {}) {
    this.name = EXTENSION_NAME;
    this.parser = parser;
    this.options = {
      maxLayer: 0, worker: 'auto', workerThreshold: 1e6, keepFrames: false, onStats: null,
      streaming: 'auto', streamingThreshold: STREAMING_THRESHOLD, streamDepth: 8, ...options,
    };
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

  // Morph targets or streaming for a mesh (a promise, one per mesh): 'streaming' when the option
  // asks for it (or, with 'auto', from streamingThreshold vertex-frames on), every primitive with
  // targets is compressed and every weights animation of the mesh's nodes is one-hot (a mesh
  // sequence: one frame at a time). With streaming: true a mesh that cannot stream fails the load.
  meshMode(meshIndex) {
    if (!this.modes) this.modes = new Map();
    if (!this.modes.has(meshIndex)) this.modes.set(meshIndex, this.chooseMode(meshIndex));
    return this.modes.get(meshIndex);
  }

  async chooseMode(meshIndex) {
    const option = this.options.streaming;
    if (option === false) return 'morph';
    const json = this.parser.json;
    const meshDef = json.meshes[meshIndex];
    let vertexFrames = 0;
    for (const p of meshDef.primitives) {
      const ext = p.extensions && p.extensions[EXTENSION_NAME];
      const position = json.accessors && json.accessors[p.attributes && p.attributes.POSITION];
      if (ext && position) vertexFrames += position.count * ((p.targets || []).length + 1);
    }
    if (option === 'auto' && vertexFrames < this.options.streamingThreshold) return 'morph';
    const why = await this.whyNotStreamed(meshIndex);
    if (why === null) return 'streaming';
    if (option === true) fail(`mesh ${meshIndex} cannot stream: ${why}`);
    return 'morph';
  }

  // Null when the mesh can stream, else the reason. Keeps each weights channel's frame keys.
  async whyNotStreamed(meshIndex) {
    if (typeof Worker === 'undefined') return 'no Web Worker here';
    const json = this.parser.json;
    if (json.meshes[meshIndex].primitives.some((p) => p.targets && !(p.extensions && p.extensions[EXTENSION_NAME]))) {
      return 'it has morph targets outside STRATA_morph_compression';
    }
    const targetCount = streamedTargetCount(json, meshIndex);
    for (const { sampler } of this.weightsChannels(meshIndex)) {
      if (sampler.interpolation === 'CUBICSPLINE') return 'its weights animation is CUBICSPLINE';
      const keys = await this.frameKeys(sampler, targetCount);
      if (!keys) return 'its weights animation is not one-hot (a blend of several targets)';
    }
    return null;
  }

  // The weights channels of the nodes that instance mesh meshIndex: [{ animation, channel, sampler }].
  weightsChannels(meshIndex) {
    const json = this.parser.json;
    const out = [];
    (json.animations || []).forEach((animation, a) => {
      for (const channel of animation.channels || []) {
        const node = channel.target && json.nodes && json.nodes[channel.target.node];
        if (!node || node.mesh !== meshIndex || channel.target.path !== 'weights') continue;
        const sampler = animation.samplers && animation.samplers[channel.sampler];
        if (!sampler) fail(`animation ${a}: a channel's sampler does not exist`);
        out.push({ animation: a, channel, sampler });
      }
    });
    return out;
  }

  // A one-hot weights sampler as frame keys: { times, frames } (frame k when target k-1 has weight
  // 1, frame 0 when all are 0), or null when it is not one-hot. The usual sparse output (spec:
  // "Weights animations") is read as it is stored, without the F x (F-1) dense array.
  frameKeys(sampler, targetCount) {
    if (!this.keys) this.keys = new Map();
    if (!this.keys.has(sampler)) this.keys.set(sampler, this.readFrameKeys(sampler, targetCount));
    return this.keys.get(sampler);
  }

  async readFrameKeys(sampler, targetCount) {
    const json = this.parser.json;
    const input = await this.parser.getDependency('accessor', sampler.input);
    const times = input.array;
    const keyCount = input.count;
    const output = json.accessors[sampler.output];
    if (!output || output.count !== keyCount * targetCount) fail('a weights animation has the wrong number of outputs');
    const frames = new Float32Array(keyCount);
    const hot = (element, value) => {
      if (value === 0) return true;
      if (value !== 1) return false;
      const key = Math.floor(element / targetCount);
      if (frames[key] !== 0) return false;  // two targets at 1
      frames[key] = (element % targetCount) + 1;
      return true;
    };
    if (output.sparse && output.bufferView === undefined && output.componentType === 5126) {
      const sparse = output.sparse;
      const count = sparse.count;
      const indexSize = { 5121: 1, 5123: 2, 5125: 4 }[sparse.indices && sparse.indices.componentType];
      if (!Number.isInteger(count) || count < 1 || count > output.count || !indexSize) fail('a weights animation has a malformed sparse accessor');
      const [indexView, valueView] = await Promise.all([sparse.indices.bufferView, sparse.values.bufferView]
        .map((v) => this.parser.getDependency('bufferView', v)));
      const indexAt = sparse.indices.byteOffset || 0;
      const valueAt = sparse.values.byteOffset || 0;
      if (indexAt + count * indexSize > indexView.byteLength || valueAt + 4 * count > valueView.byteLength) {
        fail('a weights animation\'s sparse accessor is larger than its bufferViews');
      }
      const indices = new DataView(indexView, indexAt);
      const values = new DataView(valueView, valueAt);
      for (let i = 0; i < count; ++i) {
        const element = indexSize === 1 ? indices.getUint8(i) : indexSize === 2 ? indices.getUint16(2 * i, true) : indices.getUint32(4 * i, true);
        if (element >= output.count) fail(`a weights animation's sparse index ${element} is out of range`);
        if (!hot(element, values.getFloat32(4 * i, true))) return null;
      }
    } else {
      const weights = (await this.parser.getDependency('accessor', sampler.output)).array;
      for (let i = 0; i < weights.length; ++i) if (!hot(i, weights[i])) return null;
    }
    return { times, frames };
  }

  loadMesh(meshIndex) {
    const json = this.parser.json;
    const meshDef = json.meshes[meshIndex];
    const compressed = meshDef.primitives.some((p) => p.extensions && p.extensions[EXTENSION_NAME]);
    if (!compressed) return null;  // GLTFLoader's own loadMesh
    return this.meshMode(meshIndex).then((mode) => {
      // Streaming: GLTFLoader builds the mesh without the morph targets (it would allocate F
      // zero targets), so that it reads a copy of the mesh without them.
      let loading;
      if (mode === 'streaming') {
        json.meshes[meshIndex] = { ...meshDef, primitives: meshDef.primitives.map(({ targets, ...p }) => p) };
        try {
          loading = this.parser.loadMesh(meshIndex);
        } finally {
          json.meshes[meshIndex] = meshDef;
        }
      } else {
        loading = this.parser.loadMesh(meshIndex);
      }
      return loading.then(async (object) => {
        const meshes = object.isGroup ? object.children : [object];
        const jobs = [];
        for (const mesh of meshes) {
          const a = this.parser.associations.get(mesh);
          if (!a || a.meshes !== meshIndex || a.primitives === undefined) continue;
          const primitive = meshDef.primitives[a.primitives];
          if (!primitive.extensions || !primitive.extensions[EXTENSION_NAME]) continue;
          jobs.push(this.decodePrimitive(meshIndex, a.primitives, primitive, mesh, mode));
        }
        await Promise.all(jobs);
        return object;
      });
    });
  }

  // The clip of an animation that has weights channels on streamed meshes: GLTFLoader's clip of
  // the other channels, plus a discrete track per streamed mesh on its `strataFrame` (the frame
  // index at each keyframe time).
  loadAnimation(animationIndex) {
    const json = this.parser.json;
    const animationDef = json.animations[animationIndex];
    const meshesOf = (channel) => {
      const node = channel.target && json.nodes && json.nodes[channel.target.node];
      return node && channel.target.path === 'weights' && Number.isInteger(node.mesh) &&
        json.meshes[node.mesh].primitives.some((p) => p.extensions && p.extensions[EXTENSION_NAME]) ? node.mesh : undefined;
    };
    const candidates = (animationDef.channels || []).filter((c) => meshesOf(c) !== undefined);
    if (candidates.length === 0) return null;  // GLTFLoader's own loadAnimation
    return Promise.all(candidates.map((c) => this.meshMode(meshesOf(c)))).then(async (modes) => {
      const streamed = candidates.filter((c, i) => modes[i] === 'streaming');
      let clip;
      json.animations[animationIndex] = { ...animationDef, channels: animationDef.channels.filter((c) => !streamed.includes(c)) };
      try {
        clip = this.parser.loadAnimation(animationIndex);
      } finally {
        json.animations[animationIndex] = animationDef;
      }
      clip = await clip;
      for (const channel of streamed) {
        const meshIndex = meshesOf(channel);
        const keys = await this.frameKeys(animationDef.samplers[channel.sampler], streamedTargetCount(json, meshIndex));
        const node = await this.parser.getDependency('node', channel.target.node);
        const interpolation = animationDef.samplers[channel.sampler].interpolation === 'LINEAR' ? InterpolateLinear : InterpolateDiscrete;
        const objects = node.isGroup ? [node, ...node.children] : [node];
        for (const o of objects) {
          if (!o.strataStream) continue;
          clip.tracks.push(new NumberKeyframeTrack(`${o.name ? o.name : o.uuid}.strataFrame`, keys.times, keys.frames, interpolation));
        }
      }
      clip.resetDuration();
      return clip;
    });
  }

  // Checks the primitive against the spec's Conformance section, decodes it and fills the geometry
  // (mode 'morph': POSITION = frame 0 and a morph target per frame; 'streaming': a StrataStream
  // that rewrites POSITION, see strata-stream.js).
  async decodePrimitive(meshIndex, primitiveIndex, primitive, mesh, mode) {
    const geometry = mesh.geometry;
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
    if (!position || position.count !== vertexCount || position.itemSize !== 3) fail(`${where}: bad POSITION attribute`);
    for (const name in geometry.attributes) {
      if (geometry.attributes[name].count !== vertexCount) {
        fail(`${where}: the Draco mesh has ${geometry.attributes[name].count} points, POSITION says ${vertexCount}`);
      }
    }
    if (!geometry.index) fail(`${where}: the Draco mesh has no triangles`);
    if (ext.normals !== undefined && ext.normals !== 'stored' && ext.normals !== 'regenerated') {
      fail(`${where}: normals must be "stored" or "regenerated"`);
    }
    if (ext.normals !== 'stored' && geometry.attributes.normal && targets.some((t) => t.NORMAL !== undefined)) {
      fail(`${where}: a morph target has NORMAL, but normals is not "stored"`);
    }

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
    const job = { indices, vertexCount: streamVertices, stream, maxLayer };
    const p = { meshIndex, primitiveIndex, where, ext, targets, vertexCount, weld, vertexIndices, job, layerCount, maxLayer };
    const t0 = performance.now();
    const filled = mode === 'streaming' ? await this.streamPrimitive(p, mesh) : await this.fillMorphTargets(p, geometry);
    geometry.userData.strata = { frames: filled.info.frameCount, maxLayer, layerCount, mode };

    const info = filled.info;
    const stats = {
      mesh: meshIndex, primitive: primitiveIndex, vertexCount, frameCount: info.frameCount, layerCount, maxLayer,
      layerBytes: info.layers.map((l) => l.bytes), layerVertices: info.layers.map((l) => l.vertices),
      headerBytes: headerBytes.length, decodeMs: performance.now() - t0, wasmDecodeMs: filled.wasmMs, inWorker: filled.inWorker,
      mode, keyframeInterval: info.keyframeInterval,
    };
    if (weld) stats.pointCount = pointCount;
    if (filled.frames) stats.frames = filled.frames;
    if (filled.stream) stats.stream = filled.stream;
    this.stats.push(stats);
    if (this.options.onStats) this.options.onStats(stats);
  }

  // The header against the JSON: the informative copies, and the targets against the frames.
  checkInfo(p, info) {
    const { ext, where, targets } = p;
    for (const [key, value] of [['vertexCount', info.vertexCount], ['frameCount', info.frameCount], ['layerCount', info.layerCount],
      ['groupSize', info.groupSize], ['keyframeInterval', info.keyframeInterval]]) {
      if (ext[key] !== undefined && ext[key] !== value) fail(`${where}: ${key} ${ext[key]} differs from the header's ${value}`);
    }
    if (ext.step !== undefined && ext.step !== info.step) fail(`${where}: step ${ext.step} differs from the header's ${info.step}`);
    if (targets.length !== info.frameCount - 1) fail(`${where}: ${targets.length} morph targets for ${info.frameCount} frames (want frames - 1)`);
  }

  // Morph-target mode: the whole stream decoded at once; POSITION = frame 0, target k-1 = frame k
  // - frame 0.
  async fillMorphTargets(p, geometry) {
    const { where, weld, vertexCount, vertexIndices, targets, layerCount, maxLayer } = p;
    const inWorker = this.options.worker === true ||
      (this.options.worker === 'auto' && typeof Worker !== 'undefined' && vertexCount * (targets.length + 1) >= this.options.workerThreshold);
    const result = inWorker ? await decodeInWorker(p.job) : await decodeHere(p.job);
    const info = result.info;
    this.checkInfo(p, info);
    const position = geometry.attributes.position;
    const morph = geometry.morphAttributes.position || [];
    if (morph.length !== targets.length) fail(`${where}: ${morph.length} morph attributes for ${targets.length} targets`);

    // POSITION = frame 0, target k-1 = frame k - frame 0 (binary32: the double difference of two
    // floats rounds to the same float as a float subtraction would).
    // (Each glTF vertex reads its point's coordinates: pointAt[v] is where they start in a frame.)
    const frames = result.frames;
    const n = p.job.vertexCount * 3;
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
    if (p.ext.normals !== 'stored' && geometry.attributes.normal) {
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
    return { info, wasmMs: result.wasmMs, inWorker, frames: this.options.keepFrames ? frames : null };
  }

  // Streaming mode: a worker decodes ahead of the playhead into a ring of streamDepth frames; the
  // mesh's `strataFrame` (animated by the clip, see loadAnimation) picks the frame POSITION shows.
  async streamPrimitive(p, mesh) {
    const { where, weld, vertexCount, vertexIndices, targets, ext } = p;
    const geometry = mesh.geometry;
    const t0 = performance.now();
    // NORMAL as a float attribute that the frame's normal target is added to: the file's stored
    // targets (as GLTFLoader loads them), or targets the worker regenerates.
    let normal = null, normalBase = null, storedNormals = null;
    const regenerate = geometry.attributes.normal !== undefined && ext.normals !== 'stored';
    const stored = geometry.attributes.normal !== undefined && ext.normals === 'stored' && targets.some((t) => t.NORMAL !== undefined);
    if (regenerate || stored) {
      const source = geometry.attributes.normal;
      normalBase = new Float32Array(vertexCount * 3);
      for (let v = 0; v < vertexCount; ++v) {
        normalBase[3 * v] = source.getX(v);
        normalBase[3 * v + 1] = source.getY(v);
        normalBase[3 * v + 2] = source.getZ(v);
      }
      normal = new BufferAttribute(normalBase.slice(), 3);
      geometry.setAttribute('normal', normal);
      if (stored) {
        storedNormals = await Promise.all(targets.map((t) => {
          if (t.NORMAL === undefined) fail(`${where}: with stored normals every morph target needs NORMAL`);
          return this.parser.getDependency('accessor', t.NORMAL);
        }));
      }
    }
    const position = new BufferAttribute(new Float32Array(vertexCount * 3), 3);
    position.setUsage(DynamicDrawUsage);
    geometry.setAttribute('position', position);
    if (normal) normal.setUsage(DynamicDrawUsage);
    const { stream, lodIndices } = await openStream({
      job: p.job, pointOfVertex: weld ? weld.pointOfVertex : null, vertexOfPoint: weld ? weld.vertexOfPoint : null,
      vertexIndices: Uint32Array.from(vertexIndices), vertexCount, regenerateNormals: regenerate,
      depth: this.options.streamDepth,
    }, { position, normal, normalBase, storedNormals });
    try {
      this.checkInfo(p, stream.info);
      if (storedNormals && storedNormals.some((a) => a.count !== vertexCount || a.itemSize !== 3)) fail(`${where}: a NORMAL target has the wrong size`);
    } catch (e) {
      stream.dispose();
      throw e;
    }
    if (lodIndices) geometry.setIndex(new BufferAttribute(lodIndices, 1));
    // Bounds of the whole animation from the accessors' min/max (as GLTFLoader bounds morph
    // targets), so that frustum culling and framing cover every frame.
    geometry.boundingBox = animationBox(this.parser.json, positionAccessorOf(this.parser.json, p), targets);
    geometry.boundingSphere = geometry.boundingBox.getBoundingSphere(new Sphere());
    attachStream(mesh, stream);
    await stream.firstFrame;
    return { info: stream.info, wasmMs: performance.now() - t0, inWorker: true, stream };
  }
}

// mesh.strataStream and the strataFrame property the clip animates. Outside the plugin: the
// accessors must not keep the plugin (and through it the parser, which holds the file) alive.
function attachStream(mesh, stream) {
  mesh.strataStream = stream;
  Object.defineProperty(mesh, 'strataFrame', { get: () => stream.frame, set: (k) => { stream.frame = k; }, configurable: true });
  stream.frame = 0;
}

// The morph target count of a mesh's (first) compressed primitive: its weights have one per target.
function streamedTargetCount(json, meshIndex) {
  return (json.meshes[meshIndex].primitives.find((p) => p.extensions && p.extensions[EXTENSION_NAME]).targets || []).length;
}

function positionAccessorOf(json, p) {
  return json.accessors[json.meshes[p.meshIndex].primitives[p.primitiveIndex].attributes.POSITION];
}

// The box of every frame from the accessors: frame k lies in POSITION's box moved by target k-1's
// min/max (a target is a displacement), so the union of those boxes holds them all.
function animationBox(json, position, targets) {
  const min = new Vector3().fromArray(position.min || [0, 0, 0]);
  const max = new Vector3().fromArray(position.max || [0, 0, 0]);
  const box = new Box3(min.clone(), max.clone());
  for (const t of targets) {
    const a = json.accessors[t.POSITION];
    if (!a || !a.min || !a.max) continue;
    box.expandByPoint(new Vector3().fromArray(a.min).add(min));
    box.expandByPoint(new Vector3().fromArray(a.max).add(max));
  }
  return box;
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
