// The C ABI of the WebAssembly decoder (implemented in strata_wasm.cpp, wrapped for JavaScript by
// web/strata-decoder.js). The same file also builds natively: tests/web compiles it into the
// native test so that both sides run the very same entry points.
//
// No exception crosses it: a failing call returns 0 / -2 and strata_wasm_last_error() says why.
#pragma once

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct strata_wasm_decoder strata_wasm_decoder;

// A decoder for `bytes` (the stream header followed by its layer chunks; only chunks 1..max_layer
// must be present) over the triangle list `indices` (index_count u32, each < vertex_count).
// max_layer 0 = all layers. Copies what it needs. Returns 0 on failure.
strata_wasm_decoder* strata_wasm_create(const uint32_t* indices, uint32_t index_count, uint32_t vertex_count,
                                        const uint8_t* bytes, uint32_t size, uint32_t max_layer);
// The same without copying the stream: `bytes` is a block from strata_wasm_alloc that the decoder
// takes over (freed with it, or at once when creating fails), so a large stream is in memory once.
strata_wasm_decoder* strata_wasm_create_owning(const uint32_t* indices, uint32_t index_count, uint32_t vertex_count,
                                               uint8_t* bytes, uint32_t size, uint32_t max_layer);
void strata_wasm_free(strata_wasm_decoder* d);

// Decodes the next frame (display order) into the frame buffer; returns its index, -1 when all
// frames are out, -2 on error.
int32_t strata_wasm_next(strata_wasm_decoder* d);
// The frame buffer (V*3 floats) next() writes; stable for the decoder's lifetime.
float* strata_wasm_frame(strata_wasm_decoder* d);
// Makes the next next() return frame `frame` (< frame count), the same bytes a sequential decode
// gives it (SequenceDecoder::seek: a cold seek decodes at most the frames of one segment coded
// before it). Clears a failure of next(). Returns 0, or -2 on error (a frame out of range).
int32_t strata_wasm_seek(strata_wasm_decoder* d, uint32_t frame);

uint32_t strata_wasm_vertex_count(const strata_wasm_decoder* d);
uint32_t strata_wasm_frame_count(const strata_wasm_decoder* d);
uint32_t strata_wasm_layer_count(const strata_wasm_decoder* d);
uint32_t strata_wasm_max_layer(const strata_wasm_decoder* d);
uint32_t strata_wasm_group_size(const strata_wasm_decoder* d);
uint32_t strata_wasm_keyframe_interval(const strata_wasm_decoder* d);
uint32_t strata_wasm_predictor(const strata_wasm_decoder* d);  // 0 linear, 1 patch, 2 adaptive
double strata_wasm_step(const strata_wasm_decoder* d);  // quantization step d: every coordinate within d/2

// Layer l (1-based): its vertex count and chunk bytes; 0 for l out of range.
uint32_t strata_wasm_layer_vertex_count(const strata_wasm_decoder* d, uint32_t l);
uint32_t strata_wasm_layer_bytes(const strata_wasm_decoder* d, uint32_t l);
// The layer (1-based) of vertex v, 0 for v out of range.
uint32_t strata_wasm_layer_of_vertex(const strata_wasm_decoder* d, uint32_t v);

// The triangles of the connectivity of layers 1..max_layer (LOD max_layer): what to draw when
// decoding stops early (finer vertices are left at 0).
uint32_t strata_wasm_lod_index_count(const strata_wasm_decoder* d);
const uint32_t* strata_wasm_lod_indices(const strata_wasm_decoder* d);

// The message of the last failed call in this module instance.
const char* strata_wasm_last_error(void);

// Heap blocks for JavaScript to pass arrays in (0 when out of memory).
void* strata_wasm_alloc(uint32_t size);
void strata_wasm_dealloc(void* p);

#ifdef __cplusplus
}
#endif
