#!/bin/sh
# Installs the built library (build/ or $STRATA_BUILD_DIR) into a temporary prefix and builds two
# applications against it, out of the tree: a C program with pkg-config (tests/install/c) and a
# C++ one with find_package(strata CONFIG) (tests/install/cxx). Both decode a sample compressed
# by the built CLI and must print the same counts and frame hashes. Called by scripts/test.sh.
set -eu
cd "$(dirname "$0")/.."
BUILD_DIR="${STRATA_BUILD_DIR:-build}"
work="$(mktemp -d "${TMPDIR:-/tmp}/strata-install.XXXXXX")"
trap 'rm -rf "$work"' EXIT INT TERM HUP

cmake --install "$BUILD_DIR" --prefix "$work/prefix" >/dev/null
libdir="$(cd "$work/prefix" && ls -d lib/*/pkgconfig lib/pkgconfig 2>/dev/null | head -n 1)"
export PKG_CONFIG_PATH="$work/prefix/$libdir${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"

# C, C99 -pedantic, with nothing but pkg-config's flags.
cc -std=c99 -pedantic-errors -Wall -Wextra -Werror $(pkg-config --cflags strata-decoder) \
  tests/install/c/consumer.c -o "$work/consumer_c" $(pkg-config --libs strata-decoder)
# The full library's flags resolve too.
pkg-config --exists --print-errors "strata >= 0.1"

# C++ with find_package.
cmake -S tests/install/cxx -B "$work/cxx" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="-Wall -Wextra -Werror" >/dev/null
cmake --build "$work/cxx" >/dev/null

"$BUILD_DIR/bin/strata" encode samples/cloth.glb -o "$work/cloth.glb" --error 0.5 >/dev/null
"$work/consumer_c" "$work/cloth.glb" >"$work/c.txt"
"$work/cxx/consumer" "$work/cloth.glb" >"$work/cxx.txt"
if ! cmp -s "$work/c.txt" "$work/cxx.txt"; then
  echo "test-install: the C and C++ consumers disagree" >&2
  diff "$work/c.txt" "$work/cxx.txt" >&2 || true
  exit 1
fi
grep -q "60 frames" "$work/c.txt" && grep -q "last frame 59" "$work/c.txt" || {
  echo "test-install: unexpected consumer output:" >&2
  cat "$work/c.txt" >&2
  exit 1
}
echo "test-install: C (pkg-config) and C++ (find_package) consumers agree on $(grep -c '^primitive' "$work/c.txt") primitive(s)"
