// The fuzz entry points: one function per part of strata that reads untrusted bytes.
//
// Each libFuzzer harness (fuzz_<name>: fuzz_main.cpp, built by a clang build: scripts/fuzz.sh)
// calls one of these, and the normal test suite replays tests/fuzz/regressions/<name>/* through
// the same function (tests/fuzz/regression_test.cpp), so a fixed finding stays fixed in every build.
//
// Contract: an entry point returns true when the input decoded, false when strata refused it
// with a strata::Error. Anything else is a finding: another exception escaping (std::exception
// from a library call that should have been checked first), a crash, a sanitizer report, a leak,
// an allocation beyond the harness's limits (cli: more bytes live at once than a cap plus a fixed
// margin) or a run beyond its time limit.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/error.h"

namespace strata_fuzz {

// Memory cap the entry points give the decoders (the library's own --max-memory mechanism): far
// below libFuzzer's -rss_limit_mb, so "too big" is an error the library reports, not an OOM.
constexpr uint64_t kMaxMemory = uint64_t(256) << 20;
// Work budget: inputs whose decoded vertex-frames would exceed this are refused by the entry
// point before decoding (legitimate streams reach ~2000 vertex-frames per byte, so a 64 KB input
// could otherwise decode for minutes under the sanitizers).
constexpr uint64_t kMaxVertexFrames = uint64_t(1) << 21;

// glTF / GLB reader: parse_document from memory (no file system), incl. KHR_draco_mesh_compression
// and EXT_meshopt_compression decoding, then extract_sequences (accessors, morph targets, times).
bool gltf(const uint8_t* data, size_t size);

// OBJ / OFF text: the first byte picks the format (even: OBJ, odd: OFF), the rest is the file.
bool mesh_text(const uint8_t* data, size_t size);

// PC2 / MDD point caches: the first byte picks the format (bit 0: PC2 or MDD) and PC2's frame rate
// (bits 1-2: 30, 24, 1 or 1e-30 fps), the rest is the file; parsed, checked against what the parser promises, put on a base mesh of that many
// vertices (as `strata import --mesh` does), written back in both formats and read again, which
// must give the same positions.
bool point_cache(const uint8_t* data, size_t size);

// Stream decoder: byte 0 picks one of the built-in connectivities (stream_meshes.h), byte 1 the
// decoding (layer limit, streaming or whole-sequence), the rest is a serialized stream.
bool stream(const uint8_t* data, size_t size);

// STRATA_morph_compression: a compressed .glb/.gltf through container::decode_document (extension
// JSON, header, chunks, Draco connectivity, decomposition, decode, normals), full or layer-limited
// (chosen by the input size), then the decoded document's sequences and a repack (what
// `strata decode` writes).
bool container(const uint8_t* data, size_t size);

// The public C API (strata_c.h): strata_open, every primitive's info, indices, attributes,
// sequential decoding, one random-access frame and normals.
bool c_api(const uint8_t* data, size_t size);

// The CLI's paths in memory (cli_path.cpp): `strata decode` (even-sized inputs) or `strata info`
// (odd) on the input as given, then `strata encode` with cheap settings, its output written as GLB
// bytes, read back and decoded. The peak of the bytes live at once is held to each cap the library
// gets plus a fixed margin inside the harness (allocation_limit.h), so only fuzz_cli and test_fuzz
// (which count allocations) link it.
bool cli(const uint8_t* data, size_t size);

// Runs body; a strata::Error is a refusal (false), anything else propagates to the harness.
template <class F>
bool refused_or(F&& body) {
  try {
    body();
    return true;
  } catch (const strata::Error&) {
    return false;
  }
}

}  // namespace strata_fuzz
