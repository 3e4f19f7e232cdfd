// strata_open_bench FILE [REPEAT]: what opening a compressed file costs an engine, through the
// public loader API only. Prints one JSON object: the best wall time of REPEAT opens, the heap the
// open takes at its peak and holds afterwards (beyond the caller's copy of the file's bytes), the
// same for the first use of primitive 0 (its static mesh and its first frame), and the time and
// heap of one strata_decode_indices / strata_decode_attribute call. Heap bytes are counted by the
// replaced operator new / delete below (every C++ allocation of the library, Draco's included).
#include <malloc.h>
#include <strata/strata.h>
#include <strata/strata_c.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <new>
#include <string>
#include <vector>

namespace {

std::atomic<size_t> live_bytes{0}, peak_bytes{0};

void* counted(void* p) {
  if (!p) throw std::bad_alloc();
  const size_t now = live_bytes += malloc_usable_size(p);
  size_t peak = peak_bytes;
  while (now > peak && !peak_bytes.compare_exchange_weak(peak, now)) {
  }
  return p;
}

void uncounted(void* p) {
  if (!p) return;
  live_bytes -= malloc_usable_size(p);
  std::free(p);
}

}  // namespace

void* operator new(size_t n) { return counted(std::malloc(n ? n : 1)); }
void* operator new[](size_t n) { return counted(std::malloc(n ? n : 1)); }
void* operator new(size_t n, std::align_val_t a) {
  return counted(std::aligned_alloc(size_t(a), (std::max<size_t>(n, 1) + size_t(a) - 1) / size_t(a) * size_t(a)));
}
void* operator new[](size_t n, std::align_val_t a) { return operator new(n, a); }
void* operator new(size_t n, const std::nothrow_t&) noexcept {
  void* p = std::malloc(n ? n : 1);
  return p ? counted(p) : nullptr;
}
void* operator new[](size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { uncounted(p); }
void operator delete[](void* p) noexcept { uncounted(p); }
void operator delete(void* p, size_t) noexcept { uncounted(p); }
void operator delete[](void* p, size_t) noexcept { uncounted(p); }
void operator delete(void* p, std::align_val_t) noexcept { uncounted(p); }
void operator delete[](void* p, std::align_val_t) noexcept { uncounted(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { uncounted(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { uncounted(p); }

namespace {

// Heap and time of one run of f: the peak above the heap before it, and what it leaves allocated.
struct Cost {
  double seconds = 0;
  size_t peak = 0, held = 0;
};

Cost measure(const std::function<void()>& f) {
  const size_t before = live_bytes;
  peak_bytes = before;
  const auto t0 = std::chrono::steady_clock::now();
  f();
  Cost c;
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.peak = peak_bytes - before;
  c.held = live_bytes - before;
  return c;
}

[[noreturn]] void fail(const std::string& what, const strata::Status& s) {
  std::fprintf(stderr, "strata_open_bench: %s: %s\n", what.c_str(), s.message.c_str());
  std::exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: strata_open_bench FILE.glb [REPEAT]\n");
    return 2;
  }
  const int repeat = argc > 2 ? std::max(1, std::atoi(argv[2])) : 10;
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    std::fprintf(stderr, "strata_open_bench: cannot read %s\n", argv[1]);
    return 1;
  }
  // The open: best time of `repeat`, heap of the last (every open makes the same allocations).
  Cost open;
  open.seconds = 1e30;
  for (int r = 0; r < repeat; ++r) {
    strata::File file;
    strata::Status s;
    Cost c = measure([&] { s = strata::File::open(bytes.data(), bytes.size(), strata::BufferLoader(), &file); });
    if (!s) fail("open", s);
    c.seconds = std::min(c.seconds, open.seconds);
    open = c;
  }
  strata::File file;
  strata::Status s = strata::File::open(bytes.data(), bytes.size(), strata::BufferLoader(), &file);
  if (!s || file.primitive_count() == 0) fail("open", s);
  const strata::PrimitiveInfo info = file.primitive(0);
  // First use of primitive 0: its connectivity and attributes, and its first frame.
  strata::StaticMesh mesh;
  std::vector<float> frame(size_t(info.vertex_count) * 3);
  const Cost first_use = measure([&] {
    if (!(s = file.decode_static(0, 0, &mesh))) fail("decode_static", s);
    strata::FrameDecoder decoder;
    uint32_t index = 0;
    bool done = false;
    if (!(s = decoder.open(file, 0)) || !(s = decoder.next(frame.data(), &index, &done))) fail("first frame", s);
  });
  // One call of the C API's index and attribute fetch (the file's first attribute), into caller memory.
  char error[256] = "";
  strata_file* c = strata_open(bytes.data(), bytes.size(), nullptr, nullptr, error, sizeof error);
  if (!c) fail("strata_open", strata::Status::failure(error, strata::ErrorCode::corrupt));
  std::vector<uint32_t> indices(size_t(info.triangle_count) * 3);
  size_t count = 0;
  strata_decode_indices(c, 0, 0, indices.data(), indices.size(), &count, error, sizeof error);  // builds it
  const Cost indices_call = measure([&] {
    if (strata_decode_indices(c, 0, 0, indices.data(), indices.size(), &count, error, sizeof error) != STRATA_OK)
      fail("strata_decode_indices", strata::Status::failure(error, strata::ErrorCode::corrupt));
  });
  Cost attribute_call;
  std::string attribute = mesh.attributes.empty() ? std::string() : mesh.attributes[0].name;
  if (!attribute.empty()) {
    std::vector<uint8_t> data(mesh.attributes[0].data.size());
    attribute_call = measure([&] {
      if (strata_decode_attribute(c, 0, 0, attribute.c_str(), data.data(), data.size(), &count, nullptr, nullptr, error,
                                  sizeof error) != STRATA_OK)
        fail("strata_decode_attribute", strata::Status::failure(error, strata::ErrorCode::corrupt));
    });
  }
  strata_close(c);
  std::printf(
      "{\"file\": \"%s\", \"file_bytes\": %zu, \"vertices\": %u, \"triangles\": %u, \"frames\": %u, \"repeat\": %d, "
      "\"open_seconds\": %.6f, \"open_peak_bytes\": %zu, \"open_held_bytes\": %zu, "
      "\"first_use_seconds\": %.6f, \"first_use_peak_bytes\": %zu, "
      "\"indices_call_seconds\": %.6f, \"indices_call_peak_bytes\": %zu, "
      "\"attribute\": \"%s\", \"attribute_call_seconds\": %.6f, \"attribute_call_peak_bytes\": %zu}\n",
      argv[1], bytes.size(), info.vertex_count, info.triangle_count, info.frame_count, repeat, open.seconds, open.peak,
      open.held, first_use.seconds, first_use.peak, indices_call.seconds, indices_call.peak, attribute.c_str(),
      attribute_call.seconds, attribute_call.peak);
  return 0;
}
