// The C API (strata_c.h) over the C++ loader: handles own C++ objects; no exception crosses.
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

int fail(const std::string& message, char* error, size_t error_size) {
  if (error && error_size > 0) {
    size_t n = std::min(message.size(), error_size - 1);
    std::memcpy(error, message.data(), n);
    error[n] = '\0';
  }
  return -1;
}

int report(const strata::Status& s, char* error, size_t error_size) {
  return s.ok ? 0 : fail(s.message, error, error_size);
}

}  // namespace

extern "C" {

strata_file* strata_open(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user, char* error,
                         size_t error_size) {
  return strata_open_with_limit(data, size, callback, user, strata::OpenOptions{}.max_memory, error, error_size);
}

strata_file* strata_open_with_limit(const uint8_t* data, size_t size, strata_buffer_callback callback, void* user,
                                    uint64_t max_memory, char* error, size_t error_size) {
  strata_file* f = new (std::nothrow) strata_file;
  if (!f) {
    fail("out of memory", error, error_size);
    return nullptr;
  }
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
    fail(s.message, error, error_size);
    delete f;
    return nullptr;
  }
  return f;
}

void strata_close(strata_file* file) { delete file; }

size_t strata_primitive_count(const strata_file* file) { return file ? file->file.primitive_count() : 0; }

int strata_get_primitive_info(const strata_file* file, size_t index, strata_primitive_info* info) {
  if (!file || !info || index >= file->file.primitive_count()) return -1;
  const strata::PrimitiveInfo& p = file->file.primitive(index);
  info->mesh = p.mesh;
  info->primitive = p.primitive;
  info->vertex_count = p.vertex_count;
  info->triangle_count = p.triangle_count;
  info->frame_count = p.frame_count;
  info->layer_count = p.layer_count;
  info->step = p.step;
  return 0;
}

uint32_t strata_vertex_count(const strata_file* file, size_t index, uint32_t max_layer) {
  if (!file || index >= file->file.primitive_count()) return 0;
  const strata::PrimitiveInfo& p = file->file.primitive(index);
  if (max_layer == 0 || max_layer > p.layer_count) max_layer = p.layer_count;
  uint32_t n = 0;
  for (uint32_t l = 0; l < max_layer; ++l) n += p.layer_vertex_counts[l];
  return n;
}

int strata_decode_indices(const strata_file* file, size_t index, uint32_t max_layer, uint32_t* indices,
                          size_t capacity, size_t* count, char* error, size_t error_size) {
  if (!file || !count) return fail("no file or count", error, error_size);
  strata::StaticMesh m;
  strata::Status s = file->file.decode_static(index, max_layer, &m);
  if (!s) return report(s, error, error_size);
  *count = m.indices.size();
  if (indices && capacity) std::memcpy(indices, m.indices.data(), std::min(capacity, m.indices.size()) * 4);
  return 0;
}

int strata_decode_attribute(const strata_file* file, size_t index, uint32_t max_layer, const char* name, void* data,
                            size_t capacity, size_t* bytes, int* component_type, int* components, char* error,
                            size_t error_size) {
  if (!file || !name) return fail("no file or name", error, error_size);
  strata::StaticMesh m;
  strata::Status s = file->file.decode_static(index, max_layer, &m);
  if (!s) return report(s, error, error_size);
  for (const strata::Attribute& a : m.attributes) {
    if (a.name != name) continue;
    if (bytes) *bytes = a.data.size();
    if (component_type) *component_type = a.component_type;
    if (components) *components = a.components;
    if (data && capacity) std::memcpy(data, a.data.data(), std::min(capacity, a.data.size()));
    return 0;
  }
  return fail(std::string("no static attribute ") + name, error, error_size);
}

int strata_decode_frame(const strata_file* file, size_t index, uint32_t frame, uint32_t max_layer, int deltas,
                        float* out, char* error, size_t error_size) {
  if (!file) return fail("no file", error, error_size);
  return report(file->file.decode_frame(index, frame, max_layer, deltas != 0, out), error, error_size);
}

int strata_compute_normals(const strata_file* file, size_t index, uint32_t max_layer, const float* positions,
                           float* normals, char* error, size_t error_size) {
  if (!file) return fail("no file", error, error_size);
  return report(file->file.compute_normals(index, max_layer, positions, normals), error, error_size);
}

int strata_decode_target(const strata_file* file, size_t index, uint32_t frame, uint32_t max_layer, const char* name,
                         float* out, char* error, size_t error_size) {
  if (!file || !name) return fail("no file or name", error, error_size);
  return report(file->file.decode_target(index, frame, max_layer, name, out), error, error_size);
}

strata_decoder* strata_decoder_create(const strata_file* file, size_t index, uint32_t max_layer, int deltas,
                                      uint32_t first, uint32_t last, char* error, size_t error_size) {
  if (!file) {
    fail("no file", error, error_size);
    return nullptr;
  }
  strata_decoder* d = new (std::nothrow) strata_decoder;
  if (!d) {
    fail("out of memory", error, error_size);
    return nullptr;
  }
  strata::Status s = d->decoder.open(file->file, index, max_layer, deltas != 0, first, last);
  if (!s) {
    fail(s.message, error, error_size);
    delete d;
    return nullptr;
  }
  return d;
}

int strata_decoder_next(strata_decoder* decoder, float* out, uint32_t* frame, char* error, size_t error_size) {
  if (!decoder) return fail("no decoder", error, error_size);
  bool done = false;
  strata::Status s = decoder->decoder.next(out, frame, &done);
  if (!s) return report(s, error, error_size);
  return done ? 0 : 1;
}

void strata_decoder_destroy(strata_decoder* decoder) { delete decoder; }

}  // extern "C"
