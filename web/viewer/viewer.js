// The strata viewer: opens a STRATA_morph_compression .glb (file picker or ?url=), decodes it with
// the GLTFLoader plugin and plays its animations, showing frame, layers, bytes per layer, decode
// time and vertex-frames per second.
//
// URL parameters:
//   url=FILE.glb          the file to open
//   maxLayer=l            decode layers 1..l only (coarse preview); 0 = all
//   worker=auto|1|0       decode in a Web Worker (auto: for large primitives)
//   stream=S&indices=I&vertices=V   a raw strata stream S over the u32 triangle list I (V vertices):
//                         the decoder without the container (debugging, and the browser test)
//
// window.strataViewer exposes the state for scripts (tests/web/browser_test.mjs):
//   ready (a promise of the summary), summary, error, frame(), framePositions(k) (the decoded frame k
//   of the first compressed primitive, when it was kept), geometryArray(k) (its POSITION for k = 0,
//   else morph target k-1), and the three.js objects.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { StrataPlugin, decodeInWorker } from '../strata-gltf-plugin.js';
import { decodeStream } from '../strata-decoder.js';

const params = new URLSearchParams(location.search);
const view = document.getElementById('view');
const statsTable = document.getElementById('stats');
const errorBox = document.getElementById('error');
const maxLayerInput = document.getElementById('maxLayer');
const playBox = document.getElementById('play');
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
  frame: () => currentFrame(),
  framePositions: (k) => framePositions(k),
  geometryArray: (k) => geometryArray(k),
  renderer, scene, camera,
};
window.strataViewer = state;

function showError(e) {
  state.error = e && e.message ? e.message : String(e);
  errorBox.textContent = state.error;
  console.error(e);
}

// The frame on screen: the morph target with weight 1 (+1), or 0 when all weights are 0.
function currentFrame() {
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

function row(name, value) {
  const tr = document.createElement('tr');
  tr.innerHTML = '<td></td><td></td>';
  tr.children[0].textContent = name;
  tr.children[1].textContent = value;
  statsTable.appendChild(tr);
  return tr.children[1];
}

let frameCell = null;
function showSummary(s) {
  statsTable.textContent = '';
  row('file', `${s.name} (${(s.fileBytes / 1024).toFixed(1)} KiB)`);
  frameCell = row('frame', '0');
  for (const p of s.primitives) {
    row(`primitive ${p.mesh}.${p.primitive}`, `${p.vertexCount} vertices, ${p.frameCount} frames`);
    row('layers', `${p.maxLayer} of ${p.layerCount} decoded`);
    row('bytes per layer', p.layerBytes.map((b, i) => `${i + 1}: ${b}`).join(', ') + ` (header ${p.headerBytes})`);
    row('decode time', `${p.decodeMs.toFixed(1)} ms${p.inWorker ? ' (worker)' : ''}, wasm ${p.wasmDecodeMs.toFixed(1)} ms`);
    const decoded = p.layerVertices.slice(0, p.maxLayer).reduce((a, b) => a + b, 0) * p.frameCount;
    row('vertex-frames/s', `${(decoded / p.wasmDecodeMs / 1e3).toFixed(2)} M (wasm), ${(decoded / p.decodeMs / 1e3).toFixed(2)} M (total)`);
  }
  if (s.primitives.length === 0) row('note', 'no STRATA_morph_compression primitive in this file');
  row('load time', `${s.loadMs.toFixed(1)} ms`);
}

// Frames the camera on the whole animation: the box of every decoded frame when the frames were
// kept (mesh sequences travel far from their frame 0), else the object's bounds.
function frameObject(object) {
  const box = new THREE.Box3();
  if (state.frames) {
    const f = state.frames;
    const min = [Infinity, Infinity, Infinity];
    const max = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < f.length; i += 3) {
      for (let a = 0; a < 3; ++a) {
        const x = f[i + a];
        if (x < min[a]) min[a] = x;
        if (x > max[a]) max[a] = x;
      }
    }
    object.updateMatrixWorld(true);
    box.set(new THREE.Vector3(...min), new THREE.Vector3(...max)).applyMatrix4(state.morphMesh.matrixWorld);
  } else {
    box.setFromObject(object);
  }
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
  });
}

function setRoot(object, animations) {
  if (state.root) scene.remove(state.root);
  state.root = object;
  state.morphMesh = null;
  scene.add(object);
  prepareMaterials(object);
  if (!state.morphMesh) state.frames = null;
  frameObject(object);
  state.mixer = new THREE.AnimationMixer(object);
  for (const clip of animations) state.mixer.clipAction(clip).play();
  timer.reset();
}

async function loadGlb(buffer, name) {
  const t0 = performance.now();
  const maxLayer = Number(maxLayerInput.value) || 0;
  const worker = params.get('worker') === '1' ? true : params.get('worker') === '0' ? false : 'auto';
  const loader = new GLTFLoader();
  const draco = new DRACOLoader().setDecoderPath('/node_modules/three/examples/jsm/libs/draco/gltf/');
  loader.setDRACOLoader(draco);
  let plugin = null;
  loader.register((parser) => (plugin = new StrataPlugin(parser, { maxLayer, worker, keepFrames: true })));
  const gltf = await loader.parseAsync(buffer, '');
  draco.dispose();
  const kept = plugin.stats.find((p) => p.frames);
  state.frames = kept ? kept.frames : null;
  state.vertexCount = kept ? (kept.pointCount ?? kept.vertexCount) : 0;  // the frames are per stream point
  setRoot(gltf.scene, gltf.animations);
  return {
    name, fileBytes: buffer.byteLength, loadMs: performance.now() - t0, animations: gltf.animations.length,
    primitives: plugin.stats.map(({ frames, ...rest }) => rest),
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
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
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
  const file = event.target.files[0];
  if (!file) return;
  const bytes = file.arrayBuffer();
  reload = () => open(bytes.then((buffer) => loadGlb(buffer, file.name)));
  reload();
});
maxLayerInput.addEventListener('change', () => reload && reload());

if (params.get('stream')) {
  reload = () => open(loadRaw(params.get('stream'), params.get('indices'), Number(params.get('vertices'))));
  reload();
} else if (params.get('url')) {
  const url = params.get('url');
  const bytes = fetchBytes(url);
  reload = () => open(bytes.then((buffer) => loadGlb(buffer, url)));
  reload();
} else {
  state.ready = Promise.resolve(null);
}

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

renderer.setAnimationLoop((time) => {
  timer.update(time);
  const dt = timer.getDelta();
  if (state.mixer && playBox.checked) state.mixer.update(dt);
  if (frameCell) frameCell.textContent = String(currentFrame());
  controls.update();
  renderer.render(scene, camera);
});
