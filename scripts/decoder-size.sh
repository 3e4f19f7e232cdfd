#!/bin/sh
# The decoder library's size beside Draco's decoder (README, "Embedding the decoder"):
#   - libstrata-decoder.a of BUILD_DIR (default build/) with its debug information stripped
#     (strip -g: the code and data an application's link can take from it);
#   - a stripped consumer: tests/install/c/consumer.c linked against it, with libdraco.a
#     statically (so Draco's decoder is inside) and the C++ runtime and libmeshoptimizer shared;
#   - Draco's decoder alone: a program that only calls draco::Decoder::DecodeMeshFromBuffer,
#     linked against Debian's libdraco.a (which holds the encoder too) and stripped, and the
#     libdraco.a members that link takes (Draco's decoder-only library, debug-stripped).
#   scripts/decoder-size.sh [BUILD_DIR]
set -eu
cd "$(dirname "$0")/.."
B="${1:-build}"
CC="${CC:-cc}"
CXX="${CXX:-c++}"
work="$(mktemp -d "${TMPDIR:-/tmp}/strata-size.XXXXXX")"
trap 'rm -rf "$work"' EXIT INT TERM HUP
draco="$($CXX -print-file-name=libdraco.a)"
bytes() { wc -c <"$1" | tr -d ' '; }
# The archive members a link map says were taken from the archive named $2, each once.
members_from() { grep -o "$2([^)]*)" "$1" | sort -u | sed "s/.*(\(.*\))/\1/"; }

cp "$B/lib/libstrata-decoder.a" "$work/strata.a"
strip -g "$work/strata.a"

$CC -O2 -Ilib/include -c tests/install/c/consumer.c -o "$work/consumer.o"
$CXX "$work/consumer.o" -o "$work/consumer" "$work/strata.a" "$draco" -lmeshoptimizer -lm -Wl,-Map="$work/consumer.map"
strip "$work/consumer"

cat >"$work/draco_only.cpp" <<'EOF'
#include <draco/compression/decode.h>
int main(int argc, char** argv) {
  draco::DecoderBuffer buffer;
  buffer.Init(argv[0], size_t(argc));
  draco::Decoder decoder;
  return decoder.DecodeMeshFromBuffer(&buffer).ok() ? 0 : 1;
}
EOF
$CXX -O2 -std=c++17 "$work/draco_only.cpp" -o "$work/draco_only" "$draco" -Wl,-Map="$work/draco.map"
strip "$work/draco_only"
mkdir "$work/draco"
(cd "$work/draco" && ar x "$draco" $(members_from "$work/draco.map" libdraco.a) && strip -g ./*.o)
draco_members=$(cat "$work"/draco/*.o | wc -c | tr -d ' ')

echo "libstrata-decoder.a (strip -g): $(bytes "$work/strata.a") bytes"
echo "stripped C consumer (strata decoder + Draco's decoder, static): $(bytes "$work/consumer") bytes"
echo "Draco's decoder alone: stripped program $(bytes "$work/draco_only") bytes," \
  "$(ls "$work/draco" | wc -l | tr -d ' ') libdraco.a members $draco_members bytes (strip -g)"
echo "strata objects in the consumer: $(members_from "$work/consumer.map" strata.a | tr '\n' ' ')"
