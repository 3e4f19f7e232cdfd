// operator new / delete of test_fuzz (allocation_limit.h). In a file of their own, so that the
// compiler never sees a delete-expression and this malloc/free pair together.
#include "allocation_limit.h"

#include <cstdlib>
#include <new>

std::atomic<size_t> largest_allocation{0};

void* operator new(size_t size) {
  if (size > kAllocationLimit) throw std::bad_alloc();
  size_t seen = largest_allocation.load(std::memory_order_relaxed);
  while (size > seen && !largest_allocation.compare_exchange_weak(seen, size)) {
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
