// operator new / delete of test_fuzz (allocation_limit.h). In a file of their own, so that the
// compiler never sees a delete-expression and this malloc/free pair together.
//
// The whole family is replaced (plain and array, throwing and nothrow, sized and unsized
// deletes), all over malloc/free: replacing only some of them mixes the runtime's operator new
// (or AddressSanitizer's) with this free, which ASan rightly reports as alloc-dealloc-mismatch
// (e.g. the C API's new (std::nothrow), or Draco's new[]). Aligned new/delete are not used by the
// code under test and stay the runtime's own pair.
#include "allocation_limit.h"

#include <cstdlib>
#include <new>

std::atomic<size_t> largest_allocation{0};

namespace {

void* allocate(size_t size) noexcept {
  if (size > kAllocationLimit) return nullptr;
  size_t seen = largest_allocation.load(std::memory_order_relaxed);
  while (size > seen && !largest_allocation.compare_exchange_weak(seen, size)) {
  }
  return std::malloc(size ? size : 1);
}

void* allocate_or_throw(size_t size) {
  if (void* p = allocate(size)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(size_t size) { return allocate_or_throw(size); }
void* operator new[](size_t size) { return allocate_or_throw(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void* operator new[](size_t size, const std::nothrow_t&) noexcept { return allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
