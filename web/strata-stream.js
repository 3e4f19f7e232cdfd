// strata-stream.js: streaming playback of one STRATA_morph_compression primitive (the plugin's
// `streaming` mode). Instead of one morph target per frame (F x V x 3 floats in memory and on the
// GPU), the mesh keeps one POSITION (and NORMAL) attribute that is rewritten with the frame the
// animation asks for, decoded ahead of the playhead by a worker (strata-stream-worker.js).
//
// The animation drives it: the plugin gives the mesh a number property `strataFrame` and the
// file's clip a discrete track on it (`<mesh>.strataFrame`: the frame index at each keyframe time),
// so AnimationMixer plays, pauses, loops and seeks it as usual. Setting strataFrame (the mixer does,
// or the application) shows that frame as soon as it is decoded: at once when it is in the ring of
// frames decoded ahead, else the mesh keeps the frame it shows until the worker delivers it (it
// seeks when the frame is neither among the next `depth` frames the worker decodes nor a short way
// ahead of them: then the worker decodes on and the frames on the way are shown as they come).
//
// Memory: `depth` frame slots (V x 3 floats, twice with normals) plus the attributes, whatever
// the frame count; the worker holds the compressed stream and the decoder's O(V) state.

// The page side of one streamed primitive. `position` (and `normal`) are the geometry's attributes
// (Float32, V x 3) that show the frame; `normalBase` the NORMAL of frame 0 (float) that a frame's
// normal target adds to; `storedNormals` the file's NORMAL targets (frame k - 1's) when the file
// stores them, else the worker regenerates them.
export class StrataStream {
  constructor({ worker, info, depth, position, normal = null, normalBase = null, storedNormals = null }) {
    this.worker = worker;
    this.info = info;
    this.frameCount = info.frameCount;
    this.depth = depth;
    this.position = position;
    this.normal = normal;
    this.normalBase = normalBase;
    this.storedNormals = storedNormals;
    this.ring = new Map();  // frame -> slot decoded ahead, not shown yet
    this.epoch = 0;         // seeks so far: frames of an older epoch are dropped
    this.expected = 0;      // the next frame the worker sends
    this.wanted = 0;
    this.shown = -1;
    this.seekStart = null;  // performance.now() of the seek being waited for
    // decoded / decodeMs: frames the worker decoded in sequence (no seek before them) and their time.
    // workerHeapBytes: the worker's WebAssembly memory (the compressed stream and the decoder).
    // late: frames shown on the way to the one asked for, while the worker caught up.
    this.counts = { presented: 0, late: 0, seeks: 0, decoded: 0, decodeMs: 0, maxDecodeMs: 0, dropped: 0, workerHeapBytes: 0 };
    this.seekMs = [];  // per seek: from the request to the frame on show
    this.error = null;
    this.onError = null;
    this.firstFrame = new Promise((resolve) => { this.resolveFirst = resolve; });
    worker.onmessage = (event) => this.receive(event.data);
  }

  // The frame the animation asks for (rounded; clamped to 0..F-1).
  get frame() {
    return this.wanted;
  }

  set frame(value) {
    const k = Math.min(Math.max(Math.round(Number(value) || 0), 0), this.frameCount - 1);
    if (k === this.wanted && this.shown >= 0) return;
    this.wanted = k;
    this.dropBehind(k);
    if (this.ring.has(k)) this.show(k, this.ring.get(k));
    else if (!this.coming(k) && !this.catchingUp(k)) this.seek(k);
  }

  // The frame on show (-1 before the first).
  get shownFrame() {
    return this.shown;
  }

  // Counters for a viewer or a test: frames presented, seeks and their latency, the worker's
  // decode time per frame, and the decoded bytes the page holds.
  stats() {
    return {
      mode: 'streaming', depth: this.depth, frame: this.wanted, shown: this.shown, ring: this.ring.size, ...this.counts,
      meanDecodeMs: this.counts.decoded ? this.counts.decodeMs / this.counts.decoded : 0,
      seekMs: this.seekMs.slice(), heldBytes: this.heldBytes(),
    };
  }

  // Decoded data the page holds for this primitive: the depth slots (wherever they are: in the
  // ring, in flight or in the worker), the attributes, and the file's NORMAL targets when stored.
  heldBytes() {
    const frame = this.position.array.byteLength;
    const regenerated = this.normal && !this.storedNormals;
    let bytes = this.depth * frame * (regenerated ? 2 : 1) + frame;
    if (this.normal) bytes += this.normal.array.byteLength + this.normalBase.byteLength;
    for (const t of this.storedNormals || []) bytes += t.array.byteLength;
    return bytes;
  }

  dispose() {
    this.worker.postMessage({ type: 'close' });
    this.ring.clear();
  }

  // Whether the worker will send k among its next `depth` frames (it wraps after the last).
  coming(k) {
    return (k - this.expected + this.frameCount) % this.frameCount < this.depth;
  }

  // Whether decoding on from where the worker is reaches k about as soon as a seek would: k is
  // ahead by at most a key-frame interval (a cold seek decodes up to one), or ahead at all
  // without key frames (a seek forward there decodes every frame before k anyway). The frames on
  // the way are shown as they come (late, instead of a frozen mesh while the worker catches up).
  catchingUp(k) {
    const ahead = (k - this.expected + this.frameCount) % this.frameCount;
    const interval = this.info.keyframeInterval;
    return ahead <= (interval > 0 ? Math.max(interval, this.depth) : this.frameCount >> 1);
  }

  // Gives back the slots of frames the playhead has passed (not among the next depth from k).
  dropBehind(k) {
    const stale = [];
    for (const [f, slot] of this.ring) {
      if ((f - k + this.frameCount) % this.frameCount >= this.depth) {
        this.ring.delete(f);
        stale.push(slot);
      }
    }
    if (stale.length) this.giveBack(stale);
  }

  giveBack(slots) {
    this.worker.postMessage({ type: 'slots', slots }, slots.flatMap(transferOf));
  }

  seek(k) {
    const slots = [...this.ring.values()];
    this.ring.clear();
    this.epoch += 1;
    this.expected = k;
    this.counts.seeks += 1;
    this.seekStart = performance.now();
    this.worker.postMessage({ type: 'seek', frame: k, epoch: this.epoch, slots }, slots.flatMap(transferOf));
  }

  receive(m) {
    if (m.type === 'error') {
      this.error = new Error(`STRATA_morph_compression: streaming decoder: ${m.message}`);
      if (this.onError) this.onError(this.error);
      return;
    }
    if (m.type !== 'frame') return;
    this.counts.workerHeapBytes = m.heapBytes;
    if (!m.seeked) {
      this.counts.decoded += 1;
      this.counts.decodeMs += m.ms;
      this.counts.maxDecodeMs = Math.max(this.counts.maxDecodeMs, m.ms);
    }
    if (m.epoch !== this.epoch) {
      this.counts.dropped += 1;
      this.giveBack([m.slot]);
      return;
    }
    this.expected = (m.frame + 1) % this.frameCount;
    const behind = (this.wanted - m.frame + this.frameCount) % this.frameCount;
    if (behind === 0 || (behind < this.frameCount >> 1 && this.catchingUp(this.wanted))) {
      this.show(m.frame, m.slot);  // the frame asked for, or one on the way to it
    } else {
      this.ring.set(m.frame, m.slot);
      this.dropBehind(this.wanted);
    }
  }

  // Writes frame k (its slot from the ring or the worker) into the attributes and gives the slot
  // back. A frame other than the wanted one is a late frame on the way to it.
  show(k, slot) {
    this.ring.delete(k);
    this.position.array.set(new Float32Array(slot.positions));
    this.position.needsUpdate = true;
    if (this.normal) {
      const out = this.normal.array;
      const base = this.normalBase;
      if (this.storedNormals) {
        // The file's target k-1 (GLTFLoader's attribute, maybe int8 normalized: getX dequantizes;
        // rounded to float32 as the GPU reads it).
        const t = k > 0 ? this.storedNormals[k - 1] : null;
        for (let v = 0, i = 0; v < out.length / 3; ++v, i += 3) {
          out[i] = t ? base[i] + Math.fround(t.getX(v)) : base[i];
          out[i + 1] = t ? base[i + 1] + Math.fround(t.getY(v)) : base[i + 1];
          out[i + 2] = t ? base[i + 2] + Math.fround(t.getZ(v)) : base[i + 2];
        }
      } else {
        const target = new Float32Array(slot.normals);
        for (let i = 0; i < out.length; ++i) out[i] = base[i] + target[i];
      }
      this.normal.needsUpdate = true;
    }
    this.giveBack([slot]);
    this.shown = k;
    this.counts.presented += 1;
    if (k !== this.wanted) {
      this.counts.late += 1;
      return;
    }
    if (this.seekStart !== null) {
      this.seekMs.push(performance.now() - this.seekStart);
      this.seekStart = null;
    }
    if (this.resolveFirst) {
      this.resolveFirst();
      this.resolveFirst = null;
    }
  }
}

function transferOf(slot) {
  return slot.normals ? [slot.positions, slot.normals] : [slot.positions];
}

// Starts the worker for one primitive and waits until it opened the stream: a StrataStream.
// `open`: the worker's open message without its type (see strata-stream-worker.js).
export function openStream(open, attributes) {
  return new Promise((resolve, reject) => {
    const worker = new Worker(new URL('./strata-stream-worker.js', import.meta.url), { type: 'module' });
    worker.onmessage = (event) => {
      const m = event.data;
      if (m.type === 'error') {
        worker.terminate();
        reject(new Error(`STRATA_morph_compression: ${m.message}`));
      } else if (m.type === 'opened') {
        resolve({ stream: new StrataStream({ worker, info: m.info, depth: open.depth, ...attributes }), lodIndices: m.lodIndices });
      }
    };
    worker.onerror = (event) => {
      worker.terminate();
      reject(new Error(`STRATA_morph_compression: stream worker failed: ${event.message || 'unknown error'}`));
    };
    worker.postMessage({ type: 'open', ...open }, [open.job.stream.buffer]);  // the stream moves to the worker
  });
}
