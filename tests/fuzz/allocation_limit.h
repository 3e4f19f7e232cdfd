// The replaced operator new of test_fuzz and of the cli fuzz harness (allocation_limit.cpp): any
// single allocation above kAllocationLimit throws std::bad_alloc, and the largest one is recorded,
// so tests can check that an input was refused without allocating what it declared.
//
// It also counts the bytes live at once (operator new only: the library and its dependencies
// allocate through it; direct malloc calls are not seen), so a harness can hold a memory cap to its
// word: while a PeakMemoryWatch with a limit exists, an allocation that takes the live bytes more
// than `limit` above where they were when the watch started aborts the process (a finding in the
// fuzzer, with the allocation's stack; a failed test in the replay), naming the limit and what it
// guards.
#pragma once

#include <atomic>
#include <cstddef>

constexpr size_t kAllocationLimit = size_t(1) << 28;  // 256 MiB
extern std::atomic<size_t> largest_allocation;        // since the last reset to 0

// One at a time (not nested), process-wide.
class PeakMemoryWatch {
 public:
  // limit 0: only measure.
  PeakMemoryWatch(size_t limit, const char* what);
  ~PeakMemoryWatch();
  PeakMemoryWatch(const PeakMemoryWatch&) = delete;
  PeakMemoryWatch& operator=(const PeakMemoryWatch&) = delete;
  // The most bytes live at once since the watch started, above what was live then.
  size_t peak() const;
};
