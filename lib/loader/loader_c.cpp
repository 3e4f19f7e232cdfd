// The C API (strata_c.h) over the C++ loader: handles own C++ objects; no exception crosses.
#include <algorithm>
#include <cstring>
#include <new>

#include "strata/strata.h"
#include "strata/strata_c.h"

struct strata_file {
  strata::File file;
};

struct strata_decoder {
  strata::FrameDecoder decoder;
};

namespace {

static_assert(-int(strata::ErrorCode::corrupt) == STRATA_ERROR_CORRUPT &&
                  -int(strata::ErrorCode::unsupported) == STRATA_ERROR_UNSUPPORTED &&
                  -int(strata::ErrorCode::memory_limit) == STRATA_ERROR_MEMORY_LIMIT &&
                  -int(strata::ErrorCode::invalid_argument) == STRATA_ERROR_INVALID_ARGUMENT &&
                  -int(strata::ErrorCode::io) == STRATA_ERROR_IO,
              "the C codes are the C++ ones negated");

// Copies the message to the caller's buffer and returns the C code of s (0 when ok).
int report(const strata::Status& s, char* error, size_t error_size) {
  if (s.ok) return STRATA_OK;
  if (error && error_size > 0) {
    size_t n = std::min(s.message.size(), error_size - 1);
    std::memcpy(error, s.message.data(), n);
    error[n] = '\0';
  }
  return -int(s.code);
}

int invalid(const char* message, char* error, size_t error_size) {
  return report(strata::Status::failure(message, strata::ErrorCode::invalid_argument), error, error_size);
}

const strata::PrimitiveInfo* primitive(const strata_file* file, size_t index) {
  return file && index < file->file.primitive_count() ? &file->file.primitive(index) : nullptr;
}

// Copies up to capacity of `values` to out (when not NULL) and their number to *count.
template <class T>
int copy_out(const std::vector<T>& values, T* out, size_t capacity, size_t* count) {
  if (count) *count = values.size();
  if (out) std::copy_n(values.begin(), std::min(capacity, values.size()), out);
  return STRATA_OK;
}

// A next() of the decoder as C returns it: 1 (a frame written), 0 (after the last frame) or the
// error's code. next(FrameDecoder&, bool* done) makes the call.
template <class Next>
int next_frame(strata_decoder* decoder, char* error, size_t error_size, Next next) {
  if (!decoder) return invalid("no decoder", error, error_size);
  bool done = false;
  const strata::Status s = next(decoder->decoder, &done);
  if (!s) return report(s, error, error_size);
  return done ? 0 : 1;
}

}  // namespace

extern "C" {

strata_file* strata_open(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user, char* error,
                         size_t error_size) {
  return strata_open_with_limit(data, size, callback, user, strata::OpenOptions{}.max_memory, error, error_size);
}

strata_file* strata_open_with_limit(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user,
                                    uint64_t max_memory, char* error, size_t error_size) {
  strata_file* f = nullptr;
  strata_open_status(data, size, callback, user, max_memory, &f, error, error_size);
  return f;
}

int strata_open_status(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user,
                       uint64_t max_memory, strata_file** out, char* error, size_t error_size) {
  if (!out) return invalid("no output pointer", error, error_size);
  *out = nullptr;
  strata_file* f = new (std::nothrow) strata_file;
  if (!f) return report(strata::Status::failure("out of memory", strata::ErrorCode::memory_limit), error, error_size);
  strata::BufferLoader loader;
  if (callback)
    loader = [callback, user](const std::string& uri, std::vector<uint8_t>* bytes) {
      const uint8_t* p = nullptr;
      size_t n = 0;
      if (callback(user, uri.c_str(), &p, &n) != 0 || (!p && n)) return false;
      bytes->assign(p, p + n);
      return true;
    };
  strata::OpenOptions options;
  options.max_memory = max_memory;
  strata::Status s = strata::File::open(data, size, loader, &f->file, options);
  if (!s) {
    delete f;
    return report(s, error, error_size);
  }
  *out = f;
  return STRATA_OK;
}

void strata_close(strata_file* file) { delete file; }

int strata_version(void) { return STRATA_VERSION; }

size_t strata_primitive_count(const strata_file* file) { return file ? file->file.primitive_count() : 0; }

int strata_get_primitive_info(const strata_file* file, size_t index, strata_primitive_info* info) {
  const strata::PrimitiveInfo* p = primitive(file, index);
  if (!p || !info) return STRATA_ERROR_INVALID_ARGUMENT;
  info->mesh = p->mesh;
  info->primitive = p->primitive;
  info->vertex_count = p->vertex_count;
  info->triangle_count = p->triangle_count;
  info->frame_count = p->frame_count;
  info->layer_count = p->layer_count;
  info->step = p->step;
  info->error_bound = p->error_bound;
  info->name = p->name.c_str();
  return STRATA_OK;
}

int strata_get_frame_times(const strata_file* file, size_t index, float* times, size_t capacity, size_t* count) {
  const strata::PrimitiveInfo* p = primitive(file, index);
  if (!p) return STRATA_ERROR_INVALID_ARGUMENT;
  return copy_out(p->times, times, capacity, count);
}

int strata_get_layers(const strata_file* file, size_t index, uint32_t* vertex_counts, uint64_t* bytes,
                      size_t capacity, size_t* count) {
  const strata::PrimitiveInfo* p = primitive(file, index);
  if (!p) return STRATA_ERROR_INVALID_ARGUMENT;
  std::vector<uint32_t> vertices;
  const strata::Status s = file->file.layer_vertex_counts(index, &vertices);
  if (!s) return -int(s.code);
  copy_out(vertices, vertex_counts, capacity, count);
  return copy_out(p->layer_bytes, bytes, capacity, nullptr);
}

uint32_t strata_vertex_count(const strata_file* file, size_t index, uint32_t max_layer) {
  std::vector<uint32_t> vertices;
  if (!file || !file->file.layer_vertex_counts(index, &vertices)) return 0;
  if (max_layer == 0 || max_layer > vertices.size()) max_layer = uint32_t(vertices.size());
  uint32_t n = 0;
  for (uint32_t l = 0; l < max_layer; ++l) n += vertices[l];
  return n;
}

int strata_decode_indices(const strata_file* file, size_t index, uint32_t max_layer, uint32_t* indices,
                          size_t capacity, size_t* count, char* error, size_t error_size) {
  if (!file || !count) return invalid("no file or count", error, error_size);
  return report(file->file.decode_indices(index, max_layer, indices, capacity, count), error, error_size);
}

int strata_decode_attribute(const strata_file* file, size_t index, uint32_t max_layer, const char* name, void* data,
                            size_t capacity, size_t* bytes, int* component_type, int* components, char* error,
                            size_t error_size) {
  if (!file || !name) return invalid("no file or name", error, error_size);
  strata::Attribute layout;
  size_t size = 0;
  const strata::Status s = file->file.decode_attribute(index, max_layer, name, data, capacity, &size, &layout);
  if (!s) return report(s, error, error_size);
  if (bytes) *bytes = size;
  if (component_type) *component_type = layout.component_type;
  if (components) *components = layout.components;
  return STRATA_OK;
}

int strata_decode_frame(const strata_file* file, size_t index, uint32_t frame, uint32_t max_layer, int deltas,
                        float* out, char* error, size_t error_size) {
  if (!file) return invalid("no file", error, error_size);
  return report(file->file.decode_frame(index, frame, max_layer, deltas != 0, out), error, error_size);
}

int strata_compute_normals(const strata_file* file, size_t index, uint32_t max_layer, const float* positions,
                           float* normals, char* error, size_t error_size) {
  if (!file) return invalid("no file", error, error_size);
  return report(file->file.compute_normals(index, max_layer, positions, normals), error, error_size);
}

int strata_decode_target(const strata_file* file, size_t index, uint32_t frame, uint32_t max_layer, const char* name,
                         float* out, char* error, size_t error_size) {
  if (!file || !name) return invalid("no file or name", error, error_size);
  return report(file->file.decode_target(index, frame, max_layer, name, out), error, error_size);
}

strata_decoder* strata_decoder_create(const strata_file* file, size_t index, uint32_t max_layer, int deltas,
                                      uint32_t first, uint32_t last, char* error, size_t error_size) {
  strata_decoder* d = nullptr;
  strata_decoder_create_status(file, index, max_layer, deltas, first, last, &d, error, error_size);
  return d;
}

int strata_decoder_create_status(const strata_file* file, size_t index, uint32_t max_layer, int deltas, uint32_t first,
                                 uint32_t last, strata_decoder** out, char* error, size_t error_size) {
  if (!out) return invalid("no output pointer", error, error_size);
  *out = nullptr;
  if (!file) return invalid("no file", error, error_size);
  strata_decoder* d = new (std::nothrow) strata_decoder;
  if (!d) return report(strata::Status::failure("out of memory", strata::ErrorCode::memory_limit), error, error_size);
  strata::Status s = d->decoder.open(file->file, index, max_layer, deltas != 0, first, last);
  if (!s) {
    delete d;
    return report(s, error, error_size);
  }
  *out = d;
  return STRATA_OK;
}

int strata_decoder_next(strata_decoder* decoder, float* out, uint32_t* frame, char* error, size_t error_size) {
  return strata_decoder_next_strided(decoder, out, 0, frame, error, error_size);
}

int strata_decoder_next_strided(strata_decoder* decoder, float* out, size_t stride, uint32_t* frame, char* error,
                                size_t error_size) {
  return next_frame(decoder, error, error_size,
                    [&](strata::FrameDecoder& d, bool* done) { return d.next(out, frame, done, stride); });
}

int strata_decoder_next_grid(strata_decoder* decoder, int32_t* out, size_t stride, uint32_t* frame, char* error,
                             size_t error_size) {
  return next_frame(decoder, error, error_size,
                    [&](strata::FrameDecoder& d, bool* done) { return d.next_grid(out, frame, done, stride); });
}

int strata_decoder_seek(strata_decoder* decoder, uint32_t frame, char* error, size_t error_size) {
  if (!decoder) return invalid("no decoder", error, error_size);
  return report(decoder->decoder.seek(frame), error, error_size);
}

void strata_decoder_destroy(strata_decoder* decoder) { delete decoder; }

}  // extern "C"
