// Other coders of mesh animations, run on a MeshSequence at a matched max error, so that strata's
// rate and speed can be put beside them in one run (bench/peers/bench_peers.cpp):
//
//   draco_keyframe  Draco's keyframe animation coder (draco/animation/keyframe_animation_*.h): each
//                   frame is one point, the positions are keyframe attributes of at most 255
//                   components (85 vertices) each, quantized per attribute.
//   draco_mesh      Draco's mesh coder per frame: every frame's mesh (connectivity included, as a
//                   glTF with one KHR_draco_mesh_compression primitive per frame would carry it),
//                   edgebreaker, POSITION quantized per frame.
//   meshopt         What gltfpack 0.18 -cc writes for a morph animation (EXT_meshopt_compression):
//                   vertices reordered as gltfpack does (meshopt_optimizeVertexCacheStrip, then
//                   meshopt_optimizeVertexFetchRemap), frame 0 as the base POSITION (uint16 on a
//                   grid of 2^bits over the largest axis of the bounds padded by the largest
//                   delta), every other frame as a morph target delta on the same grid (int8 where
//                   every component fits, else int16), each stream meshopt_encodeVertexBuffer'd
//                   with gltfpack's strides. gltfpack applies no filter to positions or morph
//                   targets (its -cc filters are for normals, tangents and animation paths).
//
// Each coder's bytes are what it writes for the positions of every frame; the few numbers its
// container would carry in JSON (part sizes, meshopt's dequantization) are kept beside them and
// not counted. Decoding yields float positions, frame-major, in the coder's own vertex order
// (which a renderer uses as is, with the coder's index buffer); in_original_order() maps them back
// for the error measure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/mesh_sequence.h"

namespace strata::peers {

enum class Coder { draco_keyframe, draco_mesh, meshopt };
const std::vector<Coder>& all_coders();
const char* coder_name(Coder coder);

struct Coded {
  Coder coder = Coder::draco_keyframe;
  std::vector<uint8_t> bytes;
  std::vector<size_t> part_ends;  // end offset in bytes of each part decoded on its own
  uint32_t vertex_count = 0;      // of the original sequence
  uint32_t frame_count = 0;
  // Decoded vertex i is original vertex vertex_order[i] (empty: the original order). Vertices
  // no decoded vertex maps to (unreferenced by any triangle) are dropped by the coder.
  std::vector<uint32_t> vertex_order;
  // meshopt: position = (base + delta) * grid + offset; bits of its grid; 4 or 8 bytes per target vertex.
  float grid = 0;
  float offset[3] = {0, 0, 0};
  std::vector<uint8_t> target_strides;
  bool finest = false;  // every grid at the coder's most bits: a smaller goal changes nothing
  // The quantization, for people: "bits 9..13 over 36 attributes", "-vp 12".
  std::string setting;
};

// Encodes with the quantization this coder would pick for a max error of `error_goal` per
// coordinate (Draco: per attribute/frame, the fewest bits whose half step is within it; meshopt:
// the fewest bits whose step is within it, at most 16 as in gltfpack -vp).
Coded encode(Coder coder, const MeshSequence& sequence, double error_goal);

// Float positions, frame-major, in the coder's vertex order. Throws Error on a failed decode.
std::vector<float> decode(const Coded& coded);

// Decoded positions in the original vertex order; vertices the coder dropped get their original
// positions (they are not drawn, so they are not counted as error).
std::vector<float> in_original_order(const Coded& coded, const std::vector<float>& decoded, const MeshSequence& original);

// The coarsest quantization whose measured max error (on this coder's decode, against the
// original) is at most max_error: encodes at goals max_error, 0.8 max_error, ... until it holds.
// `matched` is false when the finest quantization the coder has (meshopt: 16 bits), or 16 tries,
// still miss it; the result is then the last one tried.
struct Matched {
  Coded coded;
  double goal = 0;  // the error goal encode() was given for it
  double max_abs = 0;
  double kg = 0;
  bool matched = false;
};
Matched encode_matched(Coder coder, const MeshSequence& sequence, double max_error);

}  // namespace strata::peers
