/* strata loader: the plain C API over strata.h, for bindings from other languages (C99).
 *
 * Every function that can fail returns 0 (STRATA_OK) on success and a negative STRATA_ERROR_* code
 * on failure, with a message in the caller's `error` buffer (NUL-terminated, truncated to
 * error_size; may be NULL). The functions that return a handle (strata_open, ...) return NULL on
 * failure; their *_status variants return the code. Nothing is printed, there is no global
 * state; a strata_file may be shared by threads, a strata_decoder belongs to one thread at a
 * time. */
#ifndef STRATA_C_H
#define STRATA_C_H

#include <stddef.h>
#include <stdint.h>

#include "strata/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The failure codes (strata::ErrorCode negated). */
#define STRATA_OK 0
#define STRATA_ERROR_CORRUPT (-1)          /* corrupt or truncated data */
#define STRATA_ERROR_UNSUPPORTED (-2)      /* a feature, extension or stream version not implemented */
#define STRATA_ERROR_MEMORY_LIMIT (-3)     /* the memory cap would be exceeded, or out of memory */
#define STRATA_ERROR_INVALID_ARGUMENT (-4) /* bad index, frame, layer, range, name or null pointer */
#define STRATA_ERROR_IO (-5)               /* an external buffer could not be read (the callback failed) */

typedef struct strata_file strata_file;
typedef struct strata_decoder strata_decoder;

/* Supplies the bytes of an external buffer of a .gltf: set *data / *size to memory that stays
 * valid until strata_open returns; return 0 on success, non-zero when unavailable. uri is the
 * buffer's URI percent-decoded, and always a relative name that stays beside the document: a URI
 * with a scheme ("file:", "http:"), an empty one, an absolute path, a ".." segment or a NUL byte
 * (also percent-encoded, as "%2e%2e/" or "%00") makes strata_open fail before the callback is
 * called. A callback that maps names to files should still keep them inside the document's
 * folder (symbolic links). */
typedef int (*strata_buffer_callback)(void* user, const char* uri, const uint8_t** data, size_t* size);

typedef struct strata_primitive_info {
  int mesh;
  int primitive;
  uint32_t vertex_count;   /* all layers */
  uint32_t triangle_count;
  uint32_t frame_count;
  uint32_t layer_count;
  double step;        /* quantization step: position = (float)(grid * step) */
  double error_bound; /* max |decoded - original| per coordinate the encoder guaranteed */
  const char* name;   /* the mesh's name ("" if none); valid until strata_close */
} strata_primitive_info;

/* Opens a .glb/.gltf in memory (copied). callback may be NULL for self-contained files.
 * Returns NULL on failure. As strata::File::open, a primitive's connectivity, decomposition and
 * frame 0 are built on its first use (every call with its index but strata_get_primitive_info and
 * strata_get_frame_times), where an inconsistent primitive fails with its code. */
strata_file* strata_open(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user, char* error,
                         size_t error_size);
/* Same with a cap on memory (bytes; see strata::OpenOptions): a file whose declared counts need
 * more, to open or to decode with one decoder, is refused. strata_open uses 1 GiB. */
strata_file* strata_open_with_limit(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user,
                                    uint64_t max_memory, char* error, size_t error_size);
/* Same, returning the status code and the file in *out (NULL on failure). */
int strata_open_status(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user,
                       uint64_t max_memory, strata_file** out, char* error, size_t error_size);
void strata_close(strata_file* file);

/* STRATA_VERSION of the library linked (the header's may differ). */
int strata_version(void);

size_t strata_primitive_count(const strata_file* file);
int strata_get_primitive_info(const strata_file* file, size_t index, strata_primitive_info* info);
/* Presentation time (seconds) of every frame: writes up to capacity values and sets *count to
 * frame_count. */
int strata_get_frame_times(const strata_file* file, size_t index, float* times, size_t capacity, size_t* count);
/* Per layer 1..L: its vertex count and the bytes a client fetches for it (either array may be
 * NULL): writes up to capacity entries and sets *count to layer_count. The vertex counts need the
 * primitive built (see strata_open): the code of its failure, if it fails. */
int strata_get_layers(const strata_file* file, size_t index, uint32_t* vertex_counts, uint64_t* bytes,
                      size_t capacity, size_t* count);
/* Vertices of layers 1..max_layer (0 or more than layer_count: all); 0 for a bad index or a
 * primitive that fails to build. */
uint32_t strata_vertex_count(const strata_file* file, size_t index, uint32_t max_layer);

/* Triangle list of layers 1..max_layer over their vertices: writes up to capacity indices and
 * sets *count to the number needed (call with capacity 0 to ask). */
int strata_decode_indices(const strata_file* file, size_t index, uint32_t max_layer, uint32_t* indices,
                          size_t capacity, size_t* count, char* error, size_t error_size);

/* One static attribute by name ("NORMAL", "TEXCOORD_0", ...) of layers 1..max_layer, tightly
 * packed in its glTF component type: writes up to capacity bytes, sets *bytes to the size needed
 * and the layout to *component_type / *components (any of them may be NULL). */
int strata_decode_attribute(const strata_file* file, size_t index, uint32_t max_layer, const char* name, void* data,
                            size_t capacity, size_t* bytes, int* component_type, int* components, char* error,
                            size_t error_size);

/* Frame `frame` (positions, or deltas to frame 0 when deltas != 0) of layers 1..max_layer into
 * out (3 floats per vertex). The file keeps one decoder per primitive between calls: asking for
 * the frame after the previous call's (same max_layer) continues from there, so frames k, k+1, ...
 * cost one frame each; any other frame seeks that decoder (strata_decoder_seek), another max_layer
 * starts a new one. */
int strata_decode_frame(const strata_file* file, size_t index, uint32_t frame, uint32_t max_layer, int deltas,
                        float* out, char* error, size_t error_size);

/* Area-weighted vertex normals of positions (3 floats per vertex of layers 1..max_layer). */
int strata_compute_normals(const strata_file* file, size_t index, uint32_t max_layer, const float* positions,
                           float* normals, char* error, size_t error_size);

/* The NORMAL or TANGENT morph target of frame `frame` (3 floats per vertex of layers
 * 1..max_layer) as strata decode writes it: stored, or regenerated NORMAL (strata.h). */
int strata_decode_target(const strata_file* file, size_t index, uint32_t frame, uint32_t max_layer, const char* name,
                         float* out, char* error, size_t error_size);

/* Sequential decoding of frames [first, last) (last = 0: to the end) in display order with O(V)
 * memory. The file must outlive the decoder. */
strata_decoder* strata_decoder_create(const strata_file* file, size_t index, uint32_t max_layer, int deltas,
                                      uint32_t first, uint32_t last, char* error, size_t error_size);
/* Same, returning the status code and the decoder in *out (NULL on failure). */
int strata_decoder_create_status(const strata_file* file, size_t index, uint32_t max_layer, int deltas, uint32_t first,
                                 uint32_t last, strata_decoder** out, char* error, size_t error_size);
/* Returns 1 and writes a frame (and its index), 0 when all frames are out, a negative
 * STRATA_ERROR_* code on error; after an error the decoder stays failed (every later call returns
 * the same code and message). */
int strata_decoder_next(strata_decoder* decoder, float* out, uint32_t* frame, char* error, size_t error_size);
/* Same, vertex i at (char*)out + i * stride bytes (stride 0: 12, tightly packed; else >= 12), for
 * an interleaved vertex buffer. */
int strata_decoder_next_strided(strata_decoder* decoder, float* out, size_t stride, uint32_t* frame, char* error,
                                size_t error_size);
/* Same, as the stream's integer grid coordinates (position = (float)(grid * step)); not for a
 * decoder created with deltas. */
int strata_decoder_next_grid(strata_decoder* decoder, int32_t* out, size_t stride, uint32_t* frame, char* error,
                             size_t error_size);
/* Makes the next strata_decoder_next* call give frame `frame` (in the decoder's [first, last)),
 * the same bytes as a sequential decode; later frames follow. Backwards and forwards: a stream
 * with key frames restarts at the segment holding the frame (at most one segment decoded), one
 * without key frames decodes from its start when seeking backwards. Returns 0, or
 * STRATA_ERROR_INVALID_ARGUMENT for a frame out of range (the decoder carries on as before), or
 * the error of a decoder that failed (it stays failed). */
int strata_decoder_seek(strata_decoder* decoder, uint32_t frame, char* error, size_t error_size);
void strata_decoder_destroy(strata_decoder* decoder);

#ifdef __cplusplus
}
#endif

#endif /* STRATA_C_H */
