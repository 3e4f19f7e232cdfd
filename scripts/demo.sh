#!/bin/sh
# The README's first command: sets up, builds, and runs strata on a bundled sample, printing the
# sizes and the error of a round trip. Until the codec is wired in here, the round trip goes
# through the I/O layer only: glTF -> OBJ frames -> glTF, then `strata compare`.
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
"$STRATA" info "$SAMPLE" || true
echo
echo "== export to OBJ frames, import back"
"$STRATA" export "$SAMPLE" -o "$WORK/frames"
"$STRATA" import "$WORK/frames" -o "$WORK/roundtrip.glb"
echo
echo "== sizes"
echo "original glTF:   $(wc -c < "$SAMPLE") bytes"
echo "OBJ frames:      $(cat "$WORK"/frames/*.obj | wc -c) bytes"
echo "round-trip glTF: $(wc -c < "$WORK/roundtrip.glb") bytes"
echo
echo "== error of the round trip (KG in percent; 0 = identical)"
"$STRATA" compare "$SAMPLE" "$WORK/roundtrip.glb"
