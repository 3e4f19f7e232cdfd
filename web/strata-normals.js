// strata-normals.js: the NORMAL morph targets the plugin regenerates from decoded frames (spec:
// "Normals and tangents"), bit for bit the native arithmetic of lib/container/normals.cpp. No
// three.js import, so that the streaming worker (strata-stream-worker.js) runs it too.

// For each vertex the smallest vertex index with exactly the same frame-0 position
// (lib/container/normals.cpp, position_groups).
export function positionGroups(p, vertexCount) {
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
export function vertexNormals(p, vertexCount, indices, groups, out) {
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

// The regenerated NORMAL target of one frame at a time (n_k - n_0), for playback that decodes
// frame by frame: the position groups and n_0 come from frame 0, as for the whole set.
export class NormalTargets {
  constructor(frame0, vertexCount, indices) {
    this.vertexCount = vertexCount;
    this.indices = indices;
    this.groups = positionGroups(frame0, vertexCount);
    this.n0 = new Float32Array(vertexCount * 3);
    vertexNormals(frame0, vertexCount, indices, this.groups, this.n0);
  }

  // Writes frame's target (V*3 floats) into out.
  target(frame, out) {
    vertexNormals(frame, this.vertexCount, this.indices, this.groups, out);
    for (let i = 0; i < out.length; ++i) out[i] -= this.n0[i];  // float32 result of a float32 subtraction
  }
}

// The regenerated NORMAL targets (spec: "Normals and tangents"): n_k - n_0 for frames 1..F-1.
export function regeneratedNormalTargets(frames, vertexCount, frameCount, indices) {
  const n = vertexCount * 3;
  const normals = new NormalTargets(frames.subarray(0, n), vertexCount, indices);
  const targets = [];
  for (let k = 1; k < frameCount; ++k) {
    const nk = new Float32Array(n);
    normals.target(frames.subarray(k * n, (k + 1) * n), nk);
    targets.push(nk);
  }
  return targets;
}
