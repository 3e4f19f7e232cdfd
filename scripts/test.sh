#!/bin/sh
# Sets up, builds with -Werror and runs the whole test suite.
set -eu
cd "$(dirname "$0")/.."
./scripts/setup.sh
STRATA_BUILD_DIR="${STRATA_BUILD_DIR:-build}" ./scripts/build.sh -DSTRATA_WERROR=ON
ctest --test-dir "${STRATA_BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
