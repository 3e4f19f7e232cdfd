#!/bin/sh
# Builds the decoder library, the loader's tests and the C99 check with clang 14 and -Werror into
# build-clang/ (or $STRATA_CLANG_BUILD_DIR) and runs them: the library builds warning-free with
# both GCC 12 (scripts/test.sh's main build) and clang 14. Called by scripts/test.sh.
set -eu
cd "$(dirname "$0")/.."
BUILD_DIR="${STRATA_CLANG_BUILD_DIR:-build-clang}"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DSTRATA_WERROR=ON -DSTRATA_BENCH=OFF -DSTRATA_SUBBUILDS=OFF "$@" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target strata_decoder strata test_loader test_c99 example_loader
ctest --test-dir "$BUILD_DIR" -L '^(loader|c99)$' --output-on-failure -j"$(nproc)"
