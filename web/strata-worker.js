// strata-worker.js: decodes one STRATA_morph_compression stream off the main thread (a module
// worker started by strata-gltf-plugin.js). Message in: { indices, vertexCount, stream, maxLayer };
// out: { result } as decodeStream() returns it (the frames transferred, not copied), or { error }.
import { decodeStream } from './strata-decoder.js';

self.onmessage = async (event) => {
  try {
    const result = await decodeStream(event.data);
    self.postMessage({ result }, [result.frames.buffer, result.lodIndices.buffer]);
  } catch (e) {
    self.postMessage({ error: e && e.message ? e.message : String(e) });
  }
};
