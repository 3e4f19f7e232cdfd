// The STRATA_morph_compression container (spec/STRATA_morph_compression/README.md): a glTF
// document whose POSITION morph targets are coded as a layered stream, with the primitive's
// connectivity and static attributes in KHR_draco_mesh_compression.
//
// encode_document turns a plain document (as gltf::read_document returns it) into a compressed
// one; decode_document turns a compressed document (Draco already decoded by the gltf reader)
// back into standard glTF with float morph targets. Everything else (materials, skins, other
// animations, extras, unknown extensions) passes through, its data compressed as gltfpack -cc
// compresses it (ContainerOptions::meshopt) unless switched off.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "codec/codec.h"
#include "codec/stream.h"
#include "gltf/compact.h"
#include "gltf/document.h"
#include "gltf/sequence.h"
#include "layers/layers.h"

namespace strata::container {

constexpr const char* kExtensionName = "STRATA_morph_compression";
constexpr const char* kDracoName = "KHR_draco_mesh_compression";

// What encode_document does with the NORMAL morph targets of a compressed primitive (spec:
// "Normals and tangents"). kKeep stores the authored targets (int8 normalized deltas, else
// float), kRegenerate lets decoders compute them from the decoded positions, kAuto regenerates
// only where that is measured to match the authored normals (kRegenerateToleranceDegrees).
enum class NormalsMode { kAuto, kKeep, kRegenerate };

// kAuto regenerates a primitive's normals when the 99th percentile of the angle between the
// regenerated and the authored normals (every vertex of frames 1..F-1) is at most this.
constexpr double kRegenerateToleranceDegrees = 1.0;

struct ContainerOptions {
  EncodeOptions codec;        // step/bits, frame order, predictor, threads, RDO
  DecomposeOptions layers;    // layer count (0 = automatic)
  // > 0: ignore codec.step/bits and search, per compressed primitive, the coarsest step whose
  // KG error (metrics.h, percent) is at most this value, running the real encoder and decoder.
  double target_kg = 0;
  // Code animated primitives' connectivity with Draco edgebreaker plus a vertex map where that
  // gives the primitive back exactly and is smaller than sequential (spec: "Vertex order").
  bool edgebreaker = true;
  // Code the glTF vertices whose positions are bit-equal in every frame (split copies of a seam
  // or a triangle soup) as one point of the stream, with a weld map back to the vertices (spec:
  // "Welded vertices"). Off: every vertex is coded (the copies through the stream's copy table).
  bool weld = true;
  // Also code primitives without morph targets with KHR_draco_mesh_compression.
  bool compress_static = true;
  // Store a weights animation output that is exactly one-hot (the mesh-sequence pattern: one
  // target at weight 1 per keyframe) as a standard sparse accessor: 1 index + 1 value per keyframe
  // instead of one float per target and keyframe. Lossless.
  bool compact_weights = true;
  NormalsMode normals = NormalsMode::kAuto;
  // Everything else a file carries (animation keyframes, skins, attributes and indices not in
  // Draco) made small as gltfpack -cc does: gltf::compact_document, then EXT_meshopt_compression
  // on write. Keyframes are quantized (options and errors in EncodeResult::compact).
  bool meshopt = true;
  gltf::CompactOptions compact;
  // Called with a short progress message (which primitive, which search step); may be empty.
  std::function<void(const std::string&)> progress;
  // Cap on the memory the encode takes (bytes): the input document and its copy, and the frames
  // of every animated primitive with the encoder's working copies of them (kEncodeFrameCopies
  // times their 12 bytes per vertex-frame). Checked from the declared counts before any frame is
  // materialised; a file that needs more is refused with an Error naming both numbers.
  uint64_t max_memory = kDefaultMaxMemory;
};

// How many times the frames of the primitives are held while encoding (all sequences, plus the
// primitive being coded: its copy with Draco's connectivity, its decoded frames, what a viewer
// shows of them, and the encoder's own tables), for the memory check of encode_document.
constexpr uint64_t kEncodeFrameCopies = 5;

// What encode_document did with one compressed primitive's normals and tangents. Angles are in
// degrees, between the normals a viewer shows (base + target, normalised) and the authored ones,
// over every vertex of frames 1..F-1 (frame 0 is the primitive's own NORMAL either way).
struct NormalsReport {
  // "kept" (authored NORMAL targets stored), "regenerated" (decoders compute them), "static"
  // (kept, but the input has no NORMAL targets: the normals do not move) or "none" (no NORMAL).
  std::string action = "none";
  bool authored_targets = false;  // the input has NORMAL targets
  double regenerated_p99 = 0, regenerated_max = 0;  // regenerated normals against the authored
  double shown_p99 = 0, shown_max = 0;              // the output's normals against the authored
  int tangent_targets = 0;                          // TANGENT targets kept (always, when present)
  uint64_t float_bytes = 0;        // the kept NORMAL + TANGENT targets as float VEC3
  uint64_t stored_bytes = 0;       // as written (int8 normalized where every value is in [-1, 1])
  uint64_t meshopt_bytes = 0;      // measured: the written int8 targets through meshopt's vertex codec
  // measured: int8 residuals of the authored NORMAL targets against the regenerated ones (what
  // predicting from the regenerated normal would code) through the same codec
  uint64_t meshopt_residual_bytes = 0;
};

// What encode_document did to one compressed (animated) primitive.
struct PrimitiveReport {
  int mesh = -1;
  int primitive = -1;
  uint32_t vertices = 0;
  uint32_t points = 0;       // distinct trajectories the stream codes (vertices when none is welded)
  uint32_t frames = 0;
  uint32_t layers = 0;
  double step = 0;           // the quantization step d (codec::quantization_step: 2 x the stream's bound)
  double error_bound = 0;    // every coordinate a viewer shows is within this of the original
  double stream_error_bound = 0;  // the stream header's bound (d/2), before the binary32 rounding
  double kg = 0;             // measured on the real decode
  double max_abs = 0;        // measured on the real decode
  uint64_t draco_bytes = 0;  // connectivity + static attributes
  uint64_t draco_sequential_bytes = 0;  // what sequential coding needed (0: it failed)
  bool edgebreaker = false;  // edgebreaker + vertex map (else sequential)
  uint64_t header_bytes = 0;
  uint64_t weld_map_bytes = 0;  // the weldMap bufferView (0: no vertex welded)
  std::vector<uint64_t> layer_bytes;
  int search_steps = 0;      // encoder runs of the target_kg search (0 without it)
  NormalsReport normals;
};

// A primitive without morph targets that encode_document gave KHR_draco_mesh_compression. Its
// float POSITION is quantized by Draco: lossy, within error_bound per coordinate (NORMAL,
// TEXCOORD_n and COLOR_n are quantized as on animated primitives).
struct StaticPrimitiveReport {
  int mesh = -1;
  int primitive = -1;
  int position_bits = 0;   // Draco's POSITION quantization (0: not quantized, e.g. integer positions)
  double error_bound = 0;  // half of Draco's grid step, largest axis range / (2^bits - 1)
  double max_abs = 0;      // largest coordinate error, measured on Draco's own decoding
};

struct EncodeResult {
  gltf::Document document;
  std::vector<PrimitiveReport> primitives;
  std::vector<StaticPrimitiveReport> static_primitives;
  int compacted_weight_accessors = 0;
  uint64_t weights_bytes_before = 0;  // dense output bytes of the compacted accessors
  uint64_t weights_bytes_after = 0;   // their sparse indices + values
  gltf::CompactReport compact;        // with ContainerOptions::meshopt
};

// Compresses every triangle primitive with POSITION morph targets. Throws Error on input it
// cannot code (targets that are not VEC3 POSITION-compatible, a Draco-incompatible attribute,
// more than 3x as many vertices as triangles, ...). Needs no file system.
EncodeResult encode_document(const gltf::Document& document, const ContainerOptions& options);

// The search options.target_kg makes encode_document run, on one sequence and its layers: the
// codec options (options.codec with EncodeOptions::step set) of the coarsest step found whose KG
// is at most options.target_kg. `runs` gets the encoder runs; progress is reported under `label`.
// Throws Error when no step reaches the target. For strata bench.
EncodeOptions search_target_kg(const MeshSequence& sequence, const Layers& layers, const ContainerOptions& options,
                               const std::string& label, int* runs);

struct DecodeOptions {
  uint32_t max_layer = 0;  // 0: all layers; else layers 1..max_layer (coarser mesh, own connectivity)
  // Regenerate NORMAL targets where the extension asks for it (a NORMAL attribute and no
  // "normals": "stored"); stored NORMAL and TANGENT targets pass through either way.
  bool normals = true;
  // Cap on the memory the decode takes (bytes): the input document's buffers, every primitive's
  // decoded frames, the targets written into the output and the stream decoder's working memory.
  // Checked from the declared counts before anything is allocated; a file that needs more is
  // refused with an Error naming both numbers.
  uint64_t max_memory = kDefaultMaxMemory;
};

// Standard glTF with float morph targets from a compressed document (one that
// gltf::parse_document/read_document returned: Draco is already decoded there). A document
// without the extension is returned unchanged. Throws Error on inconsistent extension data.
// Takes the document by value: callers that no longer need theirs move it in (no copy).
// The cap covers the whole file: every primitive's need is checked before any is decoded.
gltf::Document decode_document(gltf::Document document, const DecodeOptions& options = {});

// The animated primitives of a plain or a compressed document alike (extract_sequences on the
// decoded document), so compare and info work on compressed files.
// max_memory caps the document given, its decoded copy and the frames together.
std::vector<gltf::SequencePrimitive> read_sequences(const gltf::Document& document,
                                                    uint64_t max_memory = kDefaultMaxMemory);

// True when the document uses STRATA_morph_compression.
bool is_compressed(const gltf::Document& document);

// Write options that keep the extension's bufferViews (header and layers) in the repack.
gltf::WriteOptions write_options();

// The extension's numbers for one compressed primitive (for strata info).
struct CompressedInfo {
  int mesh = -1;
  int primitive = -1;
  StreamHeader header;
  uint64_t header_bytes = 0;
  std::vector<uint64_t> layer_bytes;
  uint64_t weld_map_bytes = 0;  // 0: no weldMap (every glTF vertex is a point of the stream)
  uint64_t vertex_count = 0;    // glTF vertices (the header's vertex count is the stream's points)
};
// Every compressed primitive, each extension checked (parse_extension). Throws Error when the
// streams (header and layer bufferViews) of two primitives share bytes: each stream belongs to one
// primitive, so the work of decoding a file is bounded by its bytes (spec, "Conformance").
std::vector<CompressedInfo> list_compressed(const gltf::Document& document);

// Area-weighted vertex normals of one frame (V*3 floats out). Vertices at the same position
// (split vertices of a UV or material seam) share the sum of their face normals, so seams stay
// invisible; `groups[v]` is the representative of v's position class (see position_groups).
void vertex_normals(const float* positions, uint32_t vertex_count, const uint32_t* indices, size_t index_count,
                    const std::vector<uint32_t>& groups, float* normals);

// The NORMAL targets a decoder regenerates (spec: "Normals and tangents"): for each frame
// k = 1..F-1 of `frames` (F * V * 3 floats, frame-major) the change n_k - n_0 of the area-weighted
// vertex normal from frame 0, seams grouped by frame-0 position. (F - 1) * V * 3 floats.
std::vector<float> regenerated_normal_targets(const float* frames, uint32_t vertex_count, size_t frame_count,
                                              const std::vector<uint32_t>& indices);

// For each vertex the smallest vertex index with exactly the same position (a total order, so
// the result is deterministic).
std::vector<uint32_t> position_groups(const float* positions, uint32_t vertex_count);

}  // namespace strata::container
