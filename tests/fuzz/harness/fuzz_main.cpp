// libFuzzer harness: one of the entry points of entry_points.h, chosen at build time
// (STRATA_FUZZ_ENTRY, see CMakeLists.txt). The return value is ignored: refusals and successes
// are both fine, anything else aborts the run (libFuzzer reports it).
#include <cstddef>
#include <cstdint>

#include "entry_points.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  strata_fuzz::STRATA_FUZZ_ENTRY(data, size);
  return 0;
}
