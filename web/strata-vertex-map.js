// strata-vertex-map.js: maps the points of a decoded Draco mesh back to glTF vertices through
// the vertex map of STRATA_morph_compression (spec/STRATA_morph_compression/README.md, "Vertex
// map"). strata-gltf-plugin.js calls it on the geometry DRACOLoader built; it is a module of its
// own so that it can be tested without WebAssembly or a browser (tests/web/node_vertex_map.mjs).
//
// The map comes from the file, so every value in it is checked before use: a point that maps
// outside the primitive, a vertex no point maps to, points of one vertex that disagree on an
// attribute, or a triangle index outside the points is an Error, never a wrong mesh.
import { BufferAttribute } from 'three';

const EXTENSION_NAME = 'STRATA_morph_compression';

function fail(message) {
  throw new Error(`${EXTENSION_NAME}: ${message}`);
}

// Draco points -> glTF vertices through the `_strata_vertex` attribute: triangles renumbered, each
// attribute gathered (every point of a vertex must carry the same value), the map removed.
export function mapPointsToVertices(geometry, vertexCount) {
  const map = geometry.attributes._strata_vertex;
  if (!map || map.itemSize !== 1) fail('the Draco mesh has no vertex map attribute');
  const points = map.count;
  const pointVertex = map.array;
  const covered = new Uint8Array(vertexCount);
  for (let p = 0; p < points; ++p) {
    const v = pointVertex[p];
    // (Also refuses a fraction or NaN, should the map arrive in a float array.)
    if (!(Number.isInteger(v) && v >= 0 && v < vertexCount)) {
      fail(`Draco point ${p} maps to vertex ${v}, but the primitive has ${vertexCount} vertices`);
    }
    covered[v] = 1;
  }
  const missing = covered.indexOf(0);
  if (missing >= 0) fail(`no Draco point maps to vertex ${missing}`);
  geometry.deleteAttribute('_strata_vertex');
  for (const name of Object.keys(geometry.attributes)) {
    const a = geometry.attributes[name];
    const n = a.itemSize;
    if (a.count !== points) fail(`Draco attribute ${name} has ${a.count} points, the vertex map ${points}`);
    // Raw stored values (getComponent would denormalize): plain or interleaved layout.
    const src = a.isInterleavedBufferAttribute ? a.data.array : a.array;
    const stride = a.isInterleavedBufferAttribute ? a.data.stride : n;
    const offset = a.isInterleavedBufferAttribute ? a.offset : 0;
    const out = new src.constructor(vertexCount * n);
    const set = new Uint8Array(vertexCount);
    for (let p = 0; p < points; ++p) {
      const v = pointVertex[p];
      for (let c = 0; c < n; ++c) {
        const value = src[p * stride + offset + c];
        if (!set[v]) out[v * n + c] = value;
        else if (!Object.is(out[v * n + c], value)) fail(`Draco points of vertex ${v} carry different ${name} values`);
      }
      set[v] = 1;
    }
    geometry.setAttribute(name, new BufferAttribute(out, n, a.normalized));
  }
  if (geometry.index) {
    const index = geometry.index.array;
    const out = new Uint32Array(index.length);
    for (let i = 0; i < index.length; ++i) {
      if (index[i] >= points) fail(`Draco index ${index[i]} out of range`);
      out[i] = pointVertex[index[i]];
    }
    geometry.setIndex(new BufferAttribute(out, 1));
  }
}

// The weld map (spec: "Welded vertices"): `bytes` is the weldMap bufferView, `vertexCount` the
// primitive's glTF vertices, `pointCount` the stream header's vertex count. Returns
// { pointOfVertex (vertexCount entries), vertexOfPoint (each point's first glTF vertex) }; every
// value is checked as the spec says (a malformed map is an Error, never a wrong mesh).
export function parseWeldMap(bytes, vertexCount, pointCount) {
  const maskBytes = Math.ceil(vertexCount / 8);
  if (!Number.isInteger(vertexCount) || vertexCount < 1) fail(`weldMap: bad vertex count ${vertexCount}`);
  if (bytes.length < maskBytes) fail(`weldMap: ${bytes.length} bytes cannot mark ${vertexCount} vertices`);
  const isCopy = (v) => (bytes[v >> 3] >> (v & 7)) & 1;
  let copies = 0;
  for (let v = 0; v < vertexCount; ++v) copies += isCopy(v);
  if (vertexCount % 8 !== 0 && (bytes[maskBytes - 1] >> (vertexCount % 8)) !== 0) fail('weldMap: bits set beyond the last vertex');
  if (vertexCount - copies !== pointCount) {
    fail(`weldMap: ${vertexCount - copies} points (vertices not marked as copies), the stream has ${pointCount}`);
  }
  const pointOfVertex = new Uint32Array(vertexCount);
  const vertexOfPoint = new Uint32Array(pointCount);
  let points = 0;
  let at = maskBytes;
  for (let v = 0; v < vertexCount; ++v) {
    if (!isCopy(v)) {
      vertexOfPoint[points] = v;
      pointOfVertex[v] = points++;
      continue;
    }
    // How far back from the newest point: LEB128 in its shortest form, at most 5 bytes.
    let back = 0;
    for (let k = 0; ; ++k) {
      if (at >= bytes.length) fail(`weldMap: ends inside the entry of vertex ${v}`);
      if (k >= 5) fail(`weldMap: the entry of vertex ${v} is longer than 5 bytes`);
      const byte = bytes[at++];
      if (k > 0 && byte === 0) fail(`weldMap: the entry of vertex ${v} is not in its shortest form`);
      back += (byte & 0x7f) * 2 ** (7 * k);
      if ((byte & 0x80) === 0) break;
    }
    if (back >= points) fail(`weldMap: vertex ${v} is a copy of the point ${back} back, but only ${points} points start before it`);
    pointOfVertex[v] = points - 1 - back;
  }
  if (at !== bytes.length) fail(`weldMap: ${bytes.length - at} bytes after the last copy's entry`);
  return { pointOfVertex, vertexOfPoint };
}
