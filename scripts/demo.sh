#!/bin/sh
# The README's first command: sets up, builds, and runs strata on a bundled sample: encode it,
# decode it, and print the sizes and the error.
# Usage: ./scripts/demo.sh [SAMPLE.glb]   (default samples/closed-deform.glb)
set -eu
cd "$(dirname "$0")/.."
BUILD_DIR="${STRATA_BUILD_DIR:-build}"
SAMPLE="${1:-samples/closed-deform.glb}"

./scripts/setup.sh
STRATA_BUILD_DIR="$BUILD_DIR" ./scripts/build.sh
STRATA="$BUILD_DIR/bin/strata"

WORK="$(mktemp -d "${TMPDIR:-/tmp}/strata-demo.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT INT TERM

echo
echo "== $SAMPLE"
"$STRATA" info "$SAMPLE"
echo
echo "== encode (layered predictive coding in STRATA_morph_compression), then decode"
"$STRATA" encode "$SAMPLE" -o "$WORK/compressed.glb" -q 12
"$STRATA" decode "$WORK/compressed.glb" -o "$WORK/decoded.glb"
"$STRATA" info "$WORK/compressed.glb"
echo
echo "== sizes"
echo "original glTF:   $(wc -c < "$SAMPLE") bytes"
echo "compressed glTF: $(wc -c < "$WORK/compressed.glb") bytes"
echo "decoded glTF:    $(wc -c < "$WORK/decoded.glb") bytes"
echo
echo "== error of the decoded animation against the original (KG in percent)"
"$STRATA" compare "$SAMPLE" "$WORK/decoded.glb"
