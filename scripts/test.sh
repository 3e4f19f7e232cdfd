#!/bin/sh
# Sets up, builds with -Werror and runs the whole test suite.
set -eu
cd "$(dirname "$0")/.."
./scripts/setup.sh
STRATA_BUILD_DIR="${STRATA_BUILD_DIR:-build}" ./scripts/build.sh -DSTRATA_WERROR=ON
ctest --test-dir "${STRATA_BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
# The installed library, used by applications built outside the tree (C with pkg-config, C++ with find_package).
STRATA_BUILD_DIR="${STRATA_BUILD_DIR:-build}" ./scripts/test-install.sh
# The decoder and its tests built with clang 14 as well (-Werror).
./scripts/test-clang.sh
