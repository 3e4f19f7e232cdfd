#!/bin/sh
# The whole test suite built with AddressSanitizer + UndefinedBehaviorSanitizer (g++, no
# recovery: the first report fails the test), in build-sanitize/ (or $STRATA_SANITIZE_BUILD_DIR),
# then a determinism check against the release build (build/ or $STRATA_BUILD_DIR, made by
# scripts/test.sh): the sanitized build must write and decode exactly the release build's bytes.
#
# Left out here: the cross-build determinism subbuilds (-O0/-O3/clang/ASan copies of stream_tool,
# STRATA_SUBBUILDS=OFF; the whole build is sanitized already) with their test (CrossBuild.*), and
# the WebAssembly module (tests/web skip). Everything else runs, the libFuzzer regression corpus
# (tests/fuzz/regressions) included.
set -eu
cd "$(dirname "$0")/.."
./scripts/setup.sh
B="${STRATA_SANITIZE_BUILD_DIR:-build-sanitize}"
R="${STRATA_BUILD_DIR:-build}"
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTRATA_WERROR=ON -DSTRATA_SANITIZE=ON -DSTRATA_SUBBUILDS=OFF \
  -DSTRATA_BENCH=OFF -DSTRATA_EMCC=STRATA_EMCC-NOTFOUND >/dev/null
cmake --build "$B" -j"$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
ctest --test-dir "$B" --output-on-failure -j"$(nproc)" -E '^CrossBuild\.'

# Determinism under the sanitizers: encode with both builds (same stream bytes), decode the
# release stream with both (same floats), and decode a compressed sample through the container
# with both CLIs (same .glb bytes).
if [ ! -x "$R/bin/stream_tool" ] || [ ! -x "$R/bin/strata" ]; then
  echo "test-sanitize: no release build in $R (run scripts/test.sh first): determinism check skipped" >&2
  exit 1
fi
W="$B/determinism-check"
rm -rf "$W" && mkdir -p "$W/release" "$W/sanitized" "$W/f32-release" "$W/f32-sanitized"
CONFIGS="lbpc-auto-k7-rdo-L0 hier8-patch-k0-q-L0 lopc-linear-k0-rdo-L3"
for input in synth:closed_surface synth:cloth synth:components; do
  name=${input#synth:}
  mkdir -p "$W/release/$name" "$W/sanitized/$name" "$W/f32-release/$name" "$W/f32-sanitized/$name"
  "$R/bin/stream_tool" encode "$input" "$W/release/$name" $CONFIGS >/dev/null
  "$B/bin/stream_tool" encode "$input" "$W/sanitized/$name" $CONFIGS >/dev/null
  for c in $CONFIGS; do
    cmp "$W/release/$name/$c.stream" "$W/sanitized/$name/$c.stream"
  done
  "$R/bin/stream_tool" decode "$input" "$W/release/$name" "$W/f32-release/$name" $CONFIGS >/dev/null
  "$B/bin/stream_tool" decode "$input" "$W/release/$name" "$W/f32-sanitized/$name" $CONFIGS >/dev/null
  for c in $CONFIGS; do
    cmp "$W/f32-release/$name/$c.f32" "$W/f32-sanitized/$name/$c.f32"
  done
done
"$R/bin/strata" encode samples/uv-seam.glb -o "$W/uv-seam.glb" --error 0.15 >/dev/null
"$R/bin/strata" decode "$W/uv-seam.glb" -o "$W/release.glb"
"$B/bin/strata" decode "$W/uv-seam.glb" -o "$W/sanitized.glb"
cmp "$W/release.glb" "$W/sanitized.glb"
echo "test-sanitize: sanitized build encodes and decodes the same bytes as the release build"
