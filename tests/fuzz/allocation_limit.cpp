// operator new / delete of test_fuzz and fuzz_cli (allocation_limit.h). In a file of their own, so
// that the compiler never sees a delete-expression and this malloc/free pair together.
//
// The whole family is replaced (plain and array, throwing and nothrow, sized and unsized
// deletes), all over malloc/free: replacing only some of them mixes the runtime's operator new
// (or AddressSanitizer's) with this free, which ASan rightly reports as alloc-dealloc-mismatch
// (e.g. the C API's new (std::nothrow), or Draco's new[]). Aligned new/delete are not used by the
// code under test and stay the runtime's own pair. Live bytes are counted with malloc_usable_size
// (the same number at allocation and at release; ASan's gives the requested size).
#include "allocation_limit.h"

#include <malloc.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <new>

std::atomic<size_t> largest_allocation{0};

namespace {

std::atomic<size_t> live_bytes{0};
// The watch: baseline and limit (0: none) on the live bytes, the peak above the baseline.
std::atomic<bool> watching{false};
std::atomic<size_t> watch_baseline{0}, watch_limit{0}, watch_peak{0};
const char* watch_what = "";

[[noreturn]] void over_the_limit(size_t above, size_t size) {
  watching = false;  // libFuzzer's crash handler allocates (to write the input out)
  char message[320];
  const int n = std::snprintf(message, sizeof(message),
                              "PeakMemoryWatch: %s: %zu bytes live (allocating %zu) is over the limit of %zu bytes\n",
                              watch_what, above, size, watch_limit.load());
  if (n > 0) (void)!write(2, message, size_t(n) < sizeof(message) ? size_t(n) : sizeof(message) - 1);
  std::abort();
}

void note_allocation(size_t bytes, size_t requested) {
  const size_t live = live_bytes.fetch_add(bytes, std::memory_order_relaxed) + bytes;
  if (!watching.load(std::memory_order_relaxed)) return;
  const size_t baseline = watch_baseline.load(std::memory_order_relaxed);
  const size_t above = live > baseline ? live - baseline : 0;
  size_t seen = watch_peak.load(std::memory_order_relaxed);
  while (above > seen && !watch_peak.compare_exchange_weak(seen, above)) {
  }
  const size_t limit = watch_limit.load(std::memory_order_relaxed);
  if (limit != 0 && above > limit) over_the_limit(above, requested);
}

void* allocate(size_t size) noexcept {
  if (size > kAllocationLimit) return nullptr;
  size_t seen = largest_allocation.load(std::memory_order_relaxed);
  while (size > seen && !largest_allocation.compare_exchange_weak(seen, size)) {
  }
  void* p = std::malloc(size ? size : 1);
  if (p) note_allocation(malloc_usable_size(p), size);
  return p;
}

void* allocate_or_throw(size_t size) {
  if (void* p = allocate(size)) return p;
  throw std::bad_alloc();
}

void release(void* p) noexcept {
  if (!p) return;
  live_bytes.fetch_sub(malloc_usable_size(p), std::memory_order_relaxed);
  std::free(p);
}

}  // namespace

PeakMemoryWatch::PeakMemoryWatch(size_t limit, const char* what) {
  watch_what = what;
  watch_limit = limit;
  watch_baseline = live_bytes.load();
  watch_peak = 0;
  watching = true;
}

PeakMemoryWatch::~PeakMemoryWatch() { watching = false; }

size_t PeakMemoryWatch::peak() const { return watch_peak.load(); }

void* operator new(size_t size) { return allocate_or_throw(size); }
void* operator new[](size_t size) { return allocate_or_throw(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void* operator new[](size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, size_t) noexcept { release(p); }
void operator delete[](void* p, size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }
