// The vertex map of STRATA_morph_compression in the browser plugin (web/strata-vertex-map.js):
// Draco points mapped back to glTF vertices, and a clear Error for every malformed map.
//
//   node tests/web/node_vertex_map.mjs      exit 0 = passed, 77 = three is not installed
import assert from 'node:assert/strict';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
let THREE, mapPointsToVertices, parseWeldMap;
try {
  THREE = await import('three');
  ({ mapPointsToVertices, parseWeldMap } = await import(path.join(here, '../../web/strata-vertex-map.js')));
} catch (e) {
  console.log(`SKIP: three is not installed in node_modules (scripts/setup.sh runs npm ci): ${e.message}`);
  process.exit(77);
}
const { BufferAttribute, BufferGeometry, InterleavedBuffer, InterleavedBufferAttribute } = THREE;

// A quad of 4 glTF vertices, as a Draco decoder returns it with a seam: 6 points (vertices 1 and
// 2 split in two), 2 triangles over the points, positions and a normalized uint16 UV per point.
function quadPoints({ map = [0, 1, 2, 1, 3, 2], index = [0, 1, 2, 3, 4, 5], positions, interleaved = false } = {}) {
  const vertexPos = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]];
  const g = new BufferGeometry();
  const pos = positions || Array.from(map, (v) => vertexPos[v] || [9, 9, 9]).flat();
  if (interleaved) {
    // position xyz + one padding float per point
    const data = new Float32Array(map.length * 4);
    for (let p = 0; p < map.length; ++p) data.set(pos.slice(3 * p, 3 * p + 3), 4 * p);
    g.setAttribute('position', new InterleavedBufferAttribute(new InterleavedBuffer(data, 4), 3, 0));
  } else {
    g.setAttribute('position', new BufferAttribute(new Float32Array(pos), 3));
  }
  g.setAttribute('uv', new BufferAttribute(new Uint16Array(Array.from(map).flatMap((v) => [v * 1000, 65535 - v])), 2, true));
  g.setAttribute('_strata_vertex', new BufferAttribute(map instanceof Float32Array ? map : new Uint32Array(map), 1));
  g.setIndex(new BufferAttribute(new Uint32Array(index), 1));
  return g;
}

function refuses(geometry, vertexCount, pattern) {
  assert.throws(() => mapPointsToVertices(geometry, vertexCount),
                (e) => e instanceof Error && e.message.startsWith('STRATA_morph_compression: ') && pattern.test(e.message),
                `expected an Error matching ${pattern}`);
}

let passed = 0;
function test(name, fn) {
  fn();
  ++passed;
  console.log(`ok   ${name}`);
}

test('a valid map gives one value per vertex and renumbered triangles', () => {
  for (const interleaved of [false, true]) {
    const g = quadPoints({ interleaved });
    mapPointsToVertices(g, 4);
    assert.equal(g.attributes._strata_vertex, undefined, 'the map attribute is removed');
    assert.deepEqual(Array.from(g.attributes.position.array), [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0]);
    assert.equal(g.attributes.position.count, 4);
    assert.ok(g.attributes.uv.array instanceof Uint16Array, 'stored type kept');
    assert.equal(g.attributes.uv.normalized, true, 'normalization kept');
    assert.deepEqual(Array.from(g.attributes.uv.array), [0, 65535, 1000, 65534, 2000, 65533, 3000, 65532]);
    assert.deepEqual(Array.from(g.index.array), [0, 1, 2, 1, 3, 2]);
  }
});

test('no vertex map attribute', () => {
  const g = quadPoints();
  g.deleteAttribute('_strata_vertex');
  refuses(g, 4, /no vertex map attribute/);
  const h = quadPoints();
  h.setAttribute('_strata_vertex', new BufferAttribute(new Uint32Array(12), 2));
  refuses(h, 4, /no vertex map attribute/);
});

test('a point mapped outside the primitive', () => {
  refuses(quadPoints({ map: [0, 1, 2, 1, 4, 2] }), 4, /point 4 maps to vertex 4, but the primitive has 4 vertices/);
  refuses(quadPoints({ map: [0, 1, 2, 1, 0xFFFFFFFF, 2] }), 4, /maps to vertex 4294967295/);
});

test('a fractional or NaN vertex in a float map', () => {
  refuses(quadPoints({ map: new Float32Array([0, 1, 2, 1.5, 3, 2]) }), 4, /point 3 maps to vertex 1.5/);
  refuses(quadPoints({ map: new Float32Array([0, 1, 2, NaN, 3, 2]) }), 4, /point 3 maps to vertex NaN/);
  refuses(quadPoints({ map: new Float32Array([0, 1, 2, -1, 3, 2]) }), 4, /point 3 maps to vertex -1/);
});

test('a vertex no point maps to', () => {
  refuses(quadPoints({ map: [0, 1, 1, 1, 3, 1] }), 4, /no Draco point maps to vertex 2/);
  refuses(quadPoints(), 5, /no Draco point maps to vertex 4/);
});

test('points of one vertex that disagree', () => {
  const pos = [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0.5, 1, 1, 0, 0, 1, 0];  // point 3 (vertex 1) moved
  refuses(quadPoints({ positions: pos }), 4, /points of vertex 1 carry different position values/);
  const negZero = [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, -0, 1, 1, 0, 0, 1, 0];  // -0 is not +0 either
  refuses(quadPoints({ positions: negZero }), 4, /points of vertex 1 carry different position values/);
});

test('an attribute with another point count than the map', () => {
  const g = quadPoints();
  g.setAttribute('uv', new BufferAttribute(new Uint16Array(10), 2, true));
  refuses(g, 4, /attribute uv has 5 points, the vertex map 6/);
});

test('a triangle index outside the points', () => {
  refuses(quadPoints({ index: [0, 1, 2, 3, 4, 6] }), 4, /Draco index 6 out of range/);
});

// The weld map (spec: "Welded vertices"): 10 vertices, of which 3, 4 and 9 are copies of points
// 0, 2 and 6, stored as how far back from the newest point (2, 0, 0); the bytes are what the
// native encoder writes for it (tests/container/weld_test.cpp).
const weldBytes = () => new Uint8Array([0b00011000, 0b10, 2, 0, 0]);
function refusesWeld(bytes, vertexCount, pointCount, pattern) {
  assert.throws(() => parseWeldMap(bytes, vertexCount, pointCount),
                (e) => e instanceof Error && e.message.startsWith('STRATA_morph_compression: weldMap: ') && pattern.test(e.message),
                `expected an Error matching ${pattern}`);
}

test('a weld map gives every vertex its point and every point its first vertex', () => {
  const { pointOfVertex, vertexOfPoint } = parseWeldMap(weldBytes(), 10, 7);
  assert.deepEqual(Array.from(pointOfVertex), [0, 1, 2, 0, 2, 3, 4, 5, 6, 6]);
  assert.deepEqual(Array.from(vertexOfPoint), [0, 1, 2, 5, 6, 7, 8]);
});

test('a copy 128 or more points back takes two bytes', () => {
  // 300 vertices, 298 points: vertex 298 copies point 5 (292 back), vertex 299 point 297 (0 back).
  const bytes = new Uint8Array(38 + 3);
  bytes[37] = 0b1100;
  bytes.set([0xa4, 0x02, 0x00], 38);
  const w = parseWeldMap(bytes, 300, 298);
  assert.equal(w.pointOfVertex[298], 5);
  assert.equal(w.pointOfVertex[299], 297);
  bytes.set([0xaa, 0x02], 38);  // 298 back: before point 0
  refusesWeld(bytes, 300, 298, /vertex 298 is a copy of the point 298 back, but only 298 points start before it/);
});

test('malformed weld maps are refused', () => {
  refusesWeld(new Uint8Array([0]), 10, 10, /1 bytes cannot mark 10 vertices/);
  refusesWeld(weldBytes(), 10, 8, /7 points \(vertices not marked as copies\), the stream has 8/);
  refusesWeld(weldBytes().subarray(0, 4), 10, 7, /ends inside the entry of vertex 9/);
  refusesWeld(new Uint8Array([...weldBytes(), 0]), 10, 7, /1 bytes after the last copy's entry/);
  refusesWeld(new Uint8Array([0b00011000, 0b10, 0x82, 0x00, 0, 0]), 10, 7, /entry of vertex 3 is not in its shortest form/);
  refusesWeld(new Uint8Array([0b00011000, 0b10, 0x80, 0x80, 0x80, 0x80, 0x80, 0x01, 0, 0]), 10, 7, /longer than 5 bytes/);
  const beyond = weldBytes();
  beyond[1] |= 0b100;  // vertex 10 of 10
  refusesWeld(beyond, 10, 6, /bits set beyond the last vertex/);
  const forward = weldBytes();
  forward[2] = 3;  // vertex 3: 3 back from point 2 is before point 0
  refusesWeld(forward, 10, 7, /vertex 3 is a copy of the point 3 back, but only 3 points start before it/);
  refusesWeld(new Uint8Array([1, 0]), 1, 0, /vertex 0 is a copy of the point 0 back, but only 0 points start before it/);
});

console.log(`${passed} passed`);
