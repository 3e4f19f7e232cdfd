// The test program's replaced operator new (allocation_limit.cpp): any single allocation above
// kAllocationLimit throws std::bad_alloc, and the largest one is recorded, so tests can check that
// an input was refused without allocating what it declared.
#pragma once

#include <atomic>
#include <cstddef>

constexpr size_t kAllocationLimit = size_t(1) << 28;  // 256 MiB
extern std::atomic<size_t> largest_allocation;        // since the last reset to 0
