#!/bin/sh
# Builds the WebAssembly decoder from the library's own sources (lib/common, mesh, layers,
# entropy, codec: the decoder uses a check of encoder.cpp, and the linker keeps only
# what the exported functions reach) into web/dist/strata_wasm.mjs: an ES module factory
# with the wasm embedded (SINGLE_FILE), so that it loads the same way in node, a page and a Web
# Worker, with no second file to locate or serve with the right MIME type.
#
#   web/build.sh [OUTDIR]      (default: web/dist; needs emcc, Debian package "emscripten")
#
# Same flags as the native build where the bytes depend on them: -ffp-contract=off (no fused
# multiply-add) and no -ffast-math. The output depends only on the sources and emcc.
set -eu
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/web/dist}"
mkdir -p "$out"

# Debian's emscripten 3.1.6 runs its JS optimizer (acorn) with the machine's node and finds acorn
# only through NODE_PATH.
export NODE_PATH="${NODE_PATH:-/usr/share/nodejs}"
EMCC="${EMCC:-emcc}"
command -v "$EMCC" >/dev/null 2>&1 || { echo "web/build.sh: $EMCC not found (apt-get install emscripten)" >&2; exit 2; }

srcs="$root/web/wasm/strata_wasm.cpp"
for module in common mesh layers entropy codec; do
  for f in "$root"/lib/$module/*.cpp; do srcs="$srcs $f"; done
done

exports="_strata_wasm_create,_strata_wasm_create_owning,_strata_wasm_free,_strata_wasm_next,_strata_wasm_seek,_strata_wasm_frame,_strata_wasm_vertex_count,\
_strata_wasm_frame_count,_strata_wasm_layer_count,_strata_wasm_max_layer,_strata_wasm_group_size,\
_strata_wasm_keyframe_interval,_strata_wasm_predictor,_strata_wasm_step,_strata_wasm_layer_vertex_count,\
_strata_wasm_layer_bytes,_strata_wasm_layer_of_vertex,_strata_wasm_lod_index_count,_strata_wasm_lod_indices,\
_strata_wasm_last_error,_strata_wasm_alloc,_strata_wasm_dealloc"

tmp="$out/.strata_wasm.$$.mjs"
trap 'rm -f "$tmp"' EXIT
# shellcheck disable=SC2086
"$EMCC" -std=c++17 -O2 -ffp-contract=off -fwasm-exceptions -I"$root/lib" $srcs \
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createStrataWasm -sSINGLE_FILE=1 \
  -sENVIRONMENT=web,worker -sALLOW_MEMORY_GROWTH=1 -sFILESYSTEM=0 -sINITIAL_MEMORY=16777216 \
  -sEXPORTED_FUNCTIONS="$exports" -sEXPORTED_RUNTIME_METHODS=UTF8ToString \
  --no-entry -o "$tmp"
mv "$tmp" "$out/strata_wasm.mjs"
trap - EXIT
echo "web/build.sh: wrote $out/strata_wasm.mjs ($(wc -c < "$out/strata_wasm.mjs") bytes)"
