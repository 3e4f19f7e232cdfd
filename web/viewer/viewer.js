// The strata viewer: opens a STRATA_morph_compression .glb (file picker or ?url=), decodes it with
// the GLTFLoader plugin and plays its animations, showing frame, layers, bytes per layer, decode
// time and vertex-frames per second.
//
// URL parameters:
//   url=FILE.glb|.gltf    the file to open (a .gltf's buffers and images resolve against its URL)
//   clip=NAME|INDEX       the animation to play first (the panel's picker switches; default: the first)
//   maxLayer=l            decode layers 1..l only (coarse preview); 0 = all
//   worker=auto|1|0       decode in a Web Worker (auto: for large primitives)
//   streaming=auto|1|0    play from one POSITION attribute decoded ahead by a worker instead of a
//                         morph target per frame (auto: large files; the panel shows the mode)
//   stream=S&indices=I&vertices=V   a raw strata stream S over the u32 triangle list I (V vertices):
//                         the decoder without the container (debugging, and the browser test)
//
// The file picker takes a .glb, or a .gltf together with the files it references (select them all).
//
// window.strataViewer exposes the state for scripts (tests/web/browser_test.mjs):
//   ready (a promise of the summary), summary, error, frame(), framePositions(k) (the decoded frame k
//   of the first compressed primitive, when it was kept), geometryArray(k) (its POSITION for k = 0,
//   else morph target k-1), clips (names), playClip(i), playing() (names of the running actions),
//   normalArray(k) (geometryArray for NORMAL),
//   viewBox (the world box the camera frames), and the three.js objects.
//   Streaming: mode ('morph' or 'streaming'), stream (the first streamed primitive's StrataStream),
//   seekFrame(k) (pauses, moves the clip to frame k's time through the mixer, resolves when the
//   mesh shows it: { frame, positions, normals }), play(on), playback() ({ renders, onTime: renders
//   that showed the frame the clip asked for, framesOnScreen: renders that showed another frame
//   than the render before, stream: its stats }).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { StrataPlugin, decodeInWorker } from '../strata-gltf-plugin.js';
import { decodeStream } from '../strata-decoder.js';

const params = new URLSearchParams(location.search);
const view = document.getElementById('view');
const statsTable = document.getElementById('stats');
const errorBox = document.getElementById('error');
const maxLayerInput = document.getElementById('maxLayer');
const playBox = document.getElementById('play');
const clipSelect = document.getElementById('clip');
maxLayerInput.value = params.get('maxLayer') || '0';

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20232a);
scene.add(new THREE.HemisphereLight(0xffffff, 0x445566, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(1, 2, 1.5);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.01, 1000);
const controls = new OrbitControls(camera, renderer.domElement);
const timer = new THREE.Timer();

const state = {
  ready: null, summary: null, error: null, root: null, mixer: null, morphMesh: null, frames: null, vertexCount: 0,
  mode: null, stream: null, streamMesh: null,
  seekFrame: (k) => seekFrame(k),
  play: (on) => { playBox.checked = on; },
  playback: () => ({ renders, onTime, framesOnScreen, stream: state.stream ? state.stream.stats() : null }),
  frame: () => currentFrame(),
  framePositions: (k) => framePositions(k),
  geometryArray: (k) => geometryArray(k),
  normalArray: (k) => normalArray(k),
  clips: [], playClip: (i) => playClip(i), playing: () => playingClips(), viewBox: null,
  renderer, scene, camera,
};
window.strataViewer = state;

function showError(e) {
  state.error = e && e.message ? e.message : String(e);
  statsTable.textContent = '';
  errorBox.textContent = state.error;
  console.error(e);
}

// The frame on screen: the streamed frame, or the morph target with weight 1 (+1), or 0 when all
// weights are 0.
function currentFrame() {
  if (state.stream) return Math.max(state.stream.shownFrame, 0);
  const m = state.morphMesh;
  if (!m || !m.morphTargetInfluences) return 0;
  let best = -1;
  let bestWeight = 0.5;
  m.morphTargetInfluences.forEach((w, i) => {
    if (w > bestWeight) {
      best = i;
      bestWeight = w;
    }
  });
  return best + 1;
}

// Streaming: the clip's time of frame k (its strataFrame track), the mixer moved there, and the
// mesh's attributes once it shows the frame.
async function seekFrame(k) {
  const s = state.stream;
  if (!s) throw new Error('seekFrame: no streamed mesh');
  playBox.checked = false;
  const action = clipActions.find((a) => a.isRunning()) || clipActions[0];
  const track = action && action.getClip().tracks.find((t) => t.name.endsWith('.strataFrame'));
  if (!track) throw new Error('seekFrame: the clip has no strataFrame track');
  const key = Array.prototype.indexOf.call(track.values, k);
  if (key < 0) throw new Error(`seekFrame: no keyframe shows frame ${k}`);
  action.time = track.times[key];
  state.mixer.update(0);
  while (s.shownFrame !== k) {
    if (s.error) throw s.error;
    await new Promise((resolve) => setTimeout(resolve, 5));
  }
  const g = state.streamMesh.geometry;
  return { frame: k, positions: Array.from(g.attributes.position.array), normals: g.attributes.normal ? Array.from(g.attributes.normal.array) : null };
}

function framePositions(k) {
  if (!state.frames) return null;
  const n = state.vertexCount * 3;
  return Array.from(state.frames.subarray(k * n, (k + 1) * n));
}

// What the renderer holds for the first morph mesh: POSITION (k = 0) or morph target k-1.
function geometryArray(k) {
  const g = state.morphMesh && state.morphMesh.geometry;
  if (!g) return null;
  const a = k === 0 ? g.attributes.position : (g.morphAttributes.position || [])[k - 1];
  return a ? Array.from(a.array) : null;
}

// Its NORMAL for k = 0, else NORMAL morph target k-1, as floats (normalized integers
// dequantized as three.js does); null when there is none.
function normalArray(k) {
  const g = state.morphMesh && state.morphMesh.geometry;
  if (!g) return null;
  const a = k === 0 ? g.attributes.normal : (g.morphAttributes.normal || [])[k - 1];
  if (!a) return null;
  const out = [];
  for (let i = 0; i < a.count; ++i) out.push(a.getX(i), a.getY(i), a.getZ(i));
  return out;
}

function row(name, value) {
  const tr = document.createElement('tr');
  tr.innerHTML = '<td></td><td></td>';
  tr.children[0].textContent = name;
  tr.children[1].textContent = value;
  statsTable.appendChild(tr);
  return tr.children[1];
}

let frameCell = null;
let streamCell = null;
function showSummary(s) {
  statsTable.textContent = '';
  streamCell = null;
  row('file', `${s.name} (${(s.fileBytes / 1024).toFixed(1)} KiB)`);
  frameCell = row('frame', '0');
  for (const p of s.primitives) {
    row(`primitive ${p.mesh}.${p.primitive}`, `${p.vertexCount} vertices, ${p.frameCount} frames`);
    row('layers', `${p.maxLayer} of ${p.layerCount} decoded`);
    row('bytes per layer', p.layerBytes.map((b, i) => `${i + 1}: ${b}`).join(', ') + ` (header ${p.headerBytes})`);
    row('decode time', `${p.decodeMs.toFixed(1)} ms${p.inWorker ? ' (worker)' : ''}, wasm ${p.wasmDecodeMs.toFixed(1)} ms`);
    const decoded = p.layerVertices.slice(0, p.maxLayer).reduce((a, b) => a + b, 0) * p.frameCount;
    if (p.mode === 'streaming') {
      row('playback', `streaming: one POSITION attribute, ${p.streamDepth} frames decoded ahead in a worker` +
          (p.keyframeInterval ? `, key frame every ${p.keyframeInterval}` : ', no key frames (a seek decodes from frame 0)'));
      if (!streamCell) streamCell = row('stream', '');
    } else {
      row('playback', `morph targets: ${p.frameCount - 1} targets in memory`);
      row('vertex-frames/s', `${(decoded / p.wasmDecodeMs / 1e3).toFixed(2)} M (wasm), ${(decoded / p.decodeMs / 1e3).toFixed(2)} M (total)`);
    }
  }
  if (s.primitives.length === 0) row('note', 'no STRATA_morph_compression primitive in this file');
  row('load time', `${s.loadMs.toFixed(1)} ms`);
}

// The local box of a flat xyz array, optionally offset by a base array (relative morph targets).
function boxOf(values, base) {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < values.length; i += 3) {
    for (let a = 0; a < 3; ++a) {
      const x = values[i + a] + (base ? base[i + a] : 0);
      if (x < min[a]) min[a] = x;
      if (x > max[a]) max[a] = x;
    }
  }
  return new THREE.Box3(new THREE.Vector3(...min), new THREE.Vector3(...max));
}

// Frames the camera on the whole animation, not frame 0 (a walking chicken leaves the view of its
// first frame): every mesh's base and each of its morph targets at full weight, in world space;
// the decoded frames themselves when they were kept. Skinned motion is not followed (its bounds
// need the clip sampled), the bind pose is.
function frameObject(object) {
  const box = new THREE.Box3();
  object.updateMatrixWorld(true);
  object.traverse((o) => {
    if (!o.isMesh || !o.geometry.attributes.position) return;
    const g = o.geometry;
    const base = g.attributes.position.array;
    const parts = [boxOf(base, null)];
    if (o.strataStream) {
      parts[0] = g.boundingBox.clone();  // every frame's box, from the file's accessors
    } else if (o === state.morphMesh && state.frames) {
      parts.push(boxOf(state.frames, null));
    } else {
      for (const t of g.morphAttributes.position || []) parts.push(boxOf(t.array, g.morphTargetsRelative ? base : null));
    }
    for (const b of parts) if (!b.isEmpty()) box.union(b.applyMatrix4(o.matrixWorld));
  });
  if (box.isEmpty()) box.setFromObject(object);
  state.viewBox = box.isEmpty() ? null : { min: box.min.toArray(), max: box.max.toArray() };
  const size = box.getSize(new THREE.Vector3()).length() || 1;
  const center = box.getCenter(new THREE.Vector3());
  controls.target.copy(center);
  camera.near = size / 100;
  camera.far = size * 100;
  camera.position.copy(center).add(new THREE.Vector3(0.6, 0.35, 1).normalize().multiplyScalar(size * 1.1));
  camera.updateProjectionMatrix();
  controls.update();
}

// Meshes without normals (the container stores none unless the input had them) get flat shading.
function prepareMaterials(object) {
  object.traverse((o) => {
    if (!o.isMesh) return;
    if (!o.geometry.attributes.normal) {
      const mats = Array.isArray(o.material) ? o.material : [o.material];
      for (const m of mats) {
        m.flatShading = true;
        m.needsUpdate = true;
      }
    }
    if (o.morphTargetInfluences && !state.morphMesh) state.morphMesh = o;
    if (o.strataStream && !state.streamMesh) state.streamMesh = o;
  });
}

// One clip plays at a time (a character's walk, run and idle clips played together are noise);
// the picker switches.
let clipActions = [];
function playClip(i) {
  clipActions.forEach((action, j) => {
    if (j === i) action.reset().play();
    else action.stop();
  });
  clipSelect.value = String(i);
}

function playingClips() {
  return clipActions.filter((a) => a.isRunning()).map((a) => a.getClip().name);
}

function setRoot(object, animations) {
  if (state.root) {
    scene.remove(state.root);
    state.root.traverse((o) => { if (o.strataStream) o.strataStream.dispose(); });
  }
  state.root = object;
  state.morphMesh = null;
  state.streamMesh = null;
  scene.add(object);
  prepareMaterials(object);
  if (!state.morphMesh) state.frames = null;
  state.stream = state.streamMesh ? state.streamMesh.strataStream : null;
  state.mode = state.stream ? 'streaming' : state.morphMesh ? 'morph' : null;
  if (state.stream) state.stream.onError = showError;
  frameObject(object);
  state.mixer = new THREE.AnimationMixer(object);
  clipActions = animations.map((clip) => state.mixer.clipAction(clip));
  state.clips = animations.map((clip, i) => clip.name || `animation ${i}`);
  clipSelect.textContent = '';
  state.clips.forEach((name, i) => clipSelect.add(new Option(name, String(i))));
  clipSelect.parentElement.style.display = animations.length > 1 ? '' : 'none';
  const wanted = params.get('clip');
  const byName = wanted === null ? -1 : state.clips.indexOf(wanted);
  const first = byName >= 0 ? byName : Math.min(Math.max(Number(wanted) || 0, 0), Math.max(animations.length - 1, 0));
  if (animations.length) playClip(first);
  timer.reset();
}

// Says what is wrong with a file the way a person reads it, before three.js reports a typed-array
// length: not glTF at all, a GLB cut short, a GLB whose JSON chunk is damaged.
function glbProblem(buffer, name) {
  const bytes = new Uint8Array(buffer);
  const view = new DataView(buffer);
  const isGlb = bytes.length >= 4 && view.getUint32(0, true) === 0x46546c67;  // 'glTF'
  if (!isGlb) {
    const text = new TextDecoder().decode(bytes.subarray(0, 64)).trimStart();
    if (text.startsWith('{')) return null;  // .gltf JSON: the loader reports its own problems
    return `${name} is not a glTF file: it is neither a binary glTF (.glb starts with "glTF") nor glTF JSON`;
  }
  if (bytes.length < 20) return `${name} is cut short: ${bytes.length} bytes, a GLB header alone is 20`;
  const version = view.getUint32(4, true);
  if (version !== 2) return `${name} is glTF version ${version}; this viewer reads glTF 2.0`;
  const declared = view.getUint32(8, true);
  if (declared > bytes.length) return `${name} is cut short: its header says ${declared} bytes, the file has ${bytes.length} (an incomplete download?)`;
  const jsonLength = view.getUint32(12, true);
  if (view.getUint32(16, true) !== 0x4e4f534a) return `${name} is damaged: its first chunk is not the JSON chunk`;
  if (20 + jsonLength > bytes.length) return `${name} is cut short inside its JSON chunk (${jsonLength} bytes declared, ${bytes.length - 20} present)`;
  try {
    JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  } catch (e) {
    return `${name} is damaged: its JSON chunk does not parse (${e.message})`;
  }
  return null;
}

// An error of the loader or the decoder, in words: which file, what kind of problem, the details.
function friendlyError(e, name) {
  const message = e && e.message ? e.message : String(e);
  if (e && e.name === 'StrataError') return new Error(`${name}: its STRATA_morph_compression data is damaged or unsupported: ${message}`);
  if (/typed array|offset is out of bounds|out of range|Invalid|Unexpected/i.test(message)) {
    return new Error(`${name} could not be read: the file is damaged or refers to data it does not contain (${message})`);
  }
  return new Error(`${name}: ${message}`);
}

// `base`: the URL that the file's relative URIs (a .gltf's .bin and images) resolve against;
// `files`: picked files by name, for a .gltf opened from the file picker with its resources.
async function loadGlb(buffer, name, base = '', files = null) {
  const t0 = performance.now();
  const problem = glbProblem(buffer, name);
  if (problem) throw new Error(problem);
  const maxLayer = Number(maxLayerInput.value) || 0;
  const worker = params.get('worker') === '1' ? true : params.get('worker') === '0' ? false : 'auto';
  const streaming = params.get('streaming') === '1' ? true : params.get('streaming') === '0' ? false : 'auto';
  const manager = new THREE.LoadingManager();
  const blobs = [];
  if (files) {
    manager.setURLModifier((url) => {
      const file = files.get(decodeURIComponent(url.split('/').pop()));
      if (!file) return url;
      const blob = URL.createObjectURL(file);
      blobs.push(blob);
      return blob;
    });
  }
  const loader = new GLTFLoader(manager);
  const draco = new DRACOLoader().setDecoderPath('/node_modules/three/examples/jsm/libs/draco/gltf/');
  loader.setDRACOLoader(draco);
  loader.setMeshoptDecoder(MeshoptDecoder);  // strata encode compresses keyframes and skins this way
  let plugin = null;
  loader.register((parser) => (plugin = new StrataPlugin(parser, { maxLayer, worker, streaming, keepFrames: true })));
  let gltf;
  try {
    gltf = await loader.parseAsync(buffer, base);
  } catch (e) {
    throw friendlyError(e, name);
  } finally {
    draco.dispose();
    for (const b of blobs) URL.revokeObjectURL(b);
  }
  const kept = plugin.stats.find((p) => p.frames);
  state.frames = kept ? kept.frames : null;
  state.vertexCount = kept ? (kept.pointCount ?? kept.vertexCount) : 0;  // the frames are per stream point
  setRoot(gltf.scene, gltf.animations);
  return {
    name, fileBytes: buffer.byteLength, loadMs: performance.now() - t0, animations: gltf.animations.length,
    primitives: plugin.stats.map(({ frames, stream, ...rest }) => ({ ...rest, streamDepth: stream ? stream.depth : undefined })),
  };
}

// A raw stream: decode, then the same morph-target mesh and one-hot STEP clip a glTF file has.
async function loadRaw(streamUrl, indicesUrl, vertexCount) {
  const t0 = performance.now();
  const [streamBuf, indexBuf] = await Promise.all([fetchBytes(streamUrl), fetchBytes(indicesUrl)]);
  const indices = new Uint32Array(indexBuf);
  const maxLayer = Number(maxLayerInput.value) || 0;
  const t1 = performance.now();
  const job = { indices, vertexCount, stream: new Uint8Array(streamBuf), maxLayer };
  const inWorker = params.get('worker') === '1';
  const r = inWorker ? await decodeInWorker(job) : await decodeStream(job);
  const decodeMs = performance.now() - t1;
  const F = r.info.frameCount;
  const n = vertexCount * 3;
  const geometry = new THREE.BufferGeometry();
  const base = r.frames.slice(0, n);
  geometry.setAttribute('position', new THREE.BufferAttribute(base, 3));
  geometry.setIndex(new THREE.BufferAttribute(r.info.maxLayer < r.info.layerCount ? r.lodIndices : indices, 1));
  geometry.morphTargetsRelative = true;
  geometry.morphAttributes.position = [];
  for (let k = 1; k < F; ++k) {
    const d = new Float32Array(n);
    const frame = r.frames.subarray(k * n, (k + 1) * n);
    for (let i = 0; i < n; ++i) d[i] = frame[i] - base[i];
    geometry.morphAttributes.position.push(new THREE.BufferAttribute(d, 3));
  }
  geometry.computeBoundingBox();
  geometry.computeBoundingSphere();
  const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: 0xd0c0a0, flatShading: true, side: THREE.DoubleSide }));
  mesh.updateMorphTargets();
  const times = [];
  const values = [];
  for (let k = 0; k < F; ++k) {
    times.push(k / 30);
    for (let t = 0; t < F - 1; ++t) values.push(t === k - 1 ? 1 : 0);
  }
  const clips = F > 1 ? [new THREE.AnimationClip('frames', -1, [
    new THREE.NumberKeyframeTrack('.morphTargetInfluences', times, values, THREE.InterpolateDiscrete)])] : [];
  state.frames = r.frames;
  state.vertexCount = vertexCount;
  setRoot(mesh, clips);
  return {
    name: streamUrl, fileBytes: streamBuf.byteLength, loadMs: performance.now() - t0, animations: clips.length,
    primitives: [{
      mesh: 0, primitive: 0, vertexCount, frameCount: F, layerCount: r.info.layerCount, maxLayer: r.info.maxLayer,
      layerBytes: r.info.layers.map((l) => l.bytes), layerVertices: r.info.layers.map((l) => l.vertices),
      headerBytes: streamHeaderBytes(new Uint8Array(streamBuf)), decodeMs, wasmDecodeMs: r.wasmMs, inWorker,
    }],
  };
}

// Stream header length (spec/bitstream.md 3): 45 + 8L + N + 8C bytes.
function streamHeaderBytes(s) {
  const L = s[5], N = s[40 + 8 * L];
  return 45 + 8 * L + N + 8 * new DataView(s.buffer, s.byteOffset, s.byteLength).getUint32(41 + 8 * L + N, true);
}

async function fetchBytes(url) {
  let response;
  try {
    response = await fetch(url);
  } catch (e) {
    throw new Error(`${url} could not be fetched (${e.message}): is the address right, and does the server allow it?`);
  }
  if (!response.ok) throw new Error(`${url} could not be fetched: the server answered HTTP ${response.status}${response.status === 404 ? ' (not found)' : ''}`);
  return response.arrayBuffer();
}

function open(loading) {
  errorBox.textContent = '';
  state.error = null;
  state.ready = loading.then((summary) => {
    state.summary = summary;
    showSummary(summary);
    return summary;
  }, (e) => {
    showError(e);
    throw e;
  });
  state.ready.catch(() => {});
  return state.ready;
}

// The current file, so that changing "max layer" decodes it again.
let reload = null;

document.getElementById('file').addEventListener('change', (event) => {
  const picked = Array.from(event.target.files);
  const file = picked.find((f) => /\.(glb|gltf)$/i.test(f.name)) || picked[0];
  if (!file) return;
  const others = new Map(picked.filter((f) => f !== file).map((f) => [f.name, f]));
  // Read again on each reload: the page keeps no copy of the file (a streamed one is large).
  reload = () => open(file.arrayBuffer().then((buffer) => loadGlb(buffer, file.name, '', others)));
  reload();
});
maxLayerInput.addEventListener('change', () => reload && reload());
clipSelect.addEventListener('change', () => playClip(Number(clipSelect.value)));

if (params.get('stream')) {
  reload = () => open(loadRaw(params.get('stream'), params.get('indices'), Number(params.get('vertices'))));
  reload();
} else if (params.get('url')) {
  const url = params.get('url');
  const base = THREE.LoaderUtils.extractUrlBase(new URL(url, location.href).href);
  reload = () => open(fetchBytes(url).then((buffer) => loadGlb(buffer, url, base)));
  reload();
} else {
  state.ready = Promise.resolve(null);
}

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

// Renders, those whose streamed mesh showed the frame the clip asked for, and those that showed a
// new frame (playback()).
let renders = 0;
let onTime = 0;
let framesOnScreen = 0;
let lastShown = -1;
renderer.setAnimationLoop((time) => {
  timer.update(time);
  const dt = timer.getDelta();
  if (state.mixer && playBox.checked) state.mixer.update(dt);
  if (frameCell) frameCell.textContent = String(currentFrame());
  ++renders;
  if (state.stream) {
    const st = state.stream.stats();
    if (st.shown === st.frame) ++onTime;
    if (st.shown !== lastShown) ++framesOnScreen;
    lastShown = st.shown;
    if (streamCell && renders % 15 === 0) {
      streamCell.textContent = `frame ${st.shown} (asked ${st.frame}), ${st.ring} ready ahead, ${st.seeks} seeks, ` +
        `decode ${st.meanDecodeMs.toFixed(1)} ms/frame, ${(st.heldBytes / 1048576).toFixed(1)} MB held`;
    }
  }
  controls.update();
  renderer.render(scene, camera);
});
