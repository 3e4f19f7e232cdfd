// Round trips of the layered predictive codec: error bound, layered decoding, every frame order
// and predictor, determinism, and corrupt streams.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "codec/codec.h"
#include "codec/quantizer.h"
#include "common/error.h"
#include "layers/layers.h"
#include "synth/synth.h"

using namespace strata;

namespace {

Layers layers_of(const MeshSequence& s, int count) {
  DecomposeOptions o;
  o.layer_count = count;
  return decompose(s.indices.data(), s.indices.size(), s.vertex_count, o);
}

// Every decoded coordinate within step/2 of the original, plus the float rounding of the output.
void expect_within_half_step(const MeshSequence& s, const std::vector<float>& decoded, double step) {
  ASSERT_EQ(decoded.size(), s.positions.size());
  double worst = 0;
  for (size_t i = 0; i < decoded.size(); ++i) {
    // Float rounding of the output is relative to the larger of the two (an original 0 may decode
    // to float(step)).
    const double scale = std::fmax(std::fabs(double(s.positions[i])), std::fabs(double(decoded[i])));
    const double bound = step * 0.5 * (1 + 1e-9) + scale * 1.2e-7;
    const double e = std::fabs(double(decoded[i]) - double(s.positions[i]));
    worst = std::fmax(worst, e / bound);
    ASSERT_LE(e, bound) << "coordinate " << i;
  }
  EXPECT_GT(worst, 0.1) << "suspiciously exact: is the step applied?";
}

struct Case {
  uint32_t group;
  uint32_t key;
  PredictorMode predictor;
};

}  // namespace

TEST(Codec, RoundTripWithinHalfStepForEveryOrderAndPredictor) {
  MeshSequence s = synth::closed_surface(3, 23);
  Layers layers = layers_of(s, 5);
  for (Case c : {Case{1, 0, PredictorMode::linear}, Case{1, 0, PredictorMode::patch}, Case{1, 0, PredictorMode::adaptive},
                 Case{2, 0, PredictorMode::adaptive}, Case{2, 0, PredictorMode::patch}, Case{16, 0, PredictorMode::adaptive},
                 Case{4, 7, PredictorMode::adaptive}, Case{1, 5, PredictorMode::linear}}) {
    EncodeOptions o;
    o.bits = 10;
    o.group_size = c.group;
    o.keyframe_interval = c.key;
    o.predictor = c.predictor;
    Stream stream = encode_sequence(s, layers, o);
    // Through bytes, as a file would.
    std::vector<uint8_t> bytes = serialize(stream);
    Stream parsed = parse_stream(bytes.data(), bytes.size());
    std::vector<float> decoded = decode_sequence(parsed, layers, parsed.header.layer_count);
    SCOPED_TRACE("group " + std::to_string(c.group) + " key " + std::to_string(c.key) + " predictor " +
                 std::to_string(int(c.predictor)));
    // The grid is d/8; the header states the bound d/2 and the decoder keeps it.
    EXPECT_EQ(stream.header.step, step_for_bits(s, 10) / 8);
    EXPECT_EQ(stream.header.error_bound, step_for_bits(s, 10) / 2);
    expect_within_half_step(s, decoded, step_for_bits(s, 10));
  }
}

TEST(Codec, OpenAndMultiComponentMeshes) {
  for (MeshSequence s : {synth::cloth_sheet(12, 9), synth::components(2, 9, true), synth::uv_seam_cylinder(16, 8, 9)}) {
    Layers layers = layers_of(s, 0);
    EncodeOptions o;
    o.bits = 12;
    o.group_size = 4;
    Stream stream = encode_sequence(s, layers, o);
    expect_within_half_step(s, decode_sequence(stream, layers, stream.header.layer_count), step_for_bits(s, 12));
  }
}

TEST(Codec, PlainRoundingAndRdoBothKeepTheBound) {
  MeshSequence s = synth::closed_surface(3, 17);
  Layers layers = layers_of(s, 5);
  EncodeOptions o;
  o.bits = 9;
  o.group_size = 16;
  o.rdo_lambda = 0;
  Stream plain = encode_sequence(s, layers, o);
  // Plain rounding: one residual step of d (8 grid units of d/8) at every level.
  EXPECT_EQ(plain.header.step, step_for_bits(s, 9) / 8);
  EXPECT_EQ(plain.header.level_steps, (std::vector<uint8_t>{8}));
  expect_within_half_step(s, decode_sequence(plain, layers, 5), step_for_bits(s, 9));
  for (double lambda : {0.05, 0.1, 0.5, 5.0}) {
    o.rdo_lambda = lambda;
    Stream rdo = encode_sequence(s, layers, o);
    // RDO: step d/2 at the anchors and shallow B levels, 5d/8 at the two deepest (G = 16).
    EXPECT_EQ(rdo.header.level_steps, (std::vector<uint8_t>{4, 4, 4, 5, 5}));
    EXPECT_EQ(rdo.header.error_bound, step_for_bits(s, 9) / 2);
    expect_within_half_step(s, decode_sequence(rdo, layers, 5), step_for_bits(s, 9));
  }
  // A larger lambda trades error for rate: the stream shrinks (up to a point: beyond it the
  // references get so coarse that prediction suffers).
  o.rdo_lambda = 0.01;
  const size_t small_lambda = serialize(encode_sequence(s, layers, o)).size();
  o.rdo_lambda = 0.2;
  const size_t large_lambda = serialize(encode_sequence(s, layers, o)).size();
  EXPECT_LT(large_lambda, small_lambda);
}

TEST(Codec, AbsoluteStepIsHonoured) {
  MeshSequence s = synth::cloth_sheet(10, 5);
  Layers layers = layers_of(s, 3);
  EncodeOptions o;
  o.step = 0.003;
  o.rdo_lambda = 0;
  Stream stream = encode_sequence(s, layers, o);
  EXPECT_EQ(stream.header.error_bound, 0.0015);
  expect_within_half_step(s, decode_sequence(stream, layers, 3), 0.003);
}

TEST(Quantizer, LevelStepsCascadeOnlyInTheDeepestBLevels) {
  EXPECT_EQ(level_steps_for(1, true), (std::vector<uint8_t>{4}));  // I P P: no B frames
  EXPECT_EQ(level_steps_for(2, true), (std::vector<uint8_t>{4, 5}));
  EXPECT_EQ(level_steps_for(4, true), (std::vector<uint8_t>{4, 5, 5}));
  EXPECT_EQ(level_steps_for(16, true), (std::vector<uint8_t>{4, 4, 4, 5, 5}));
  EXPECT_EQ(level_steps_for(1024, true).size(), 11u);
  EXPECT_EQ(level_steps_for(16, false), (std::vector<uint8_t>{8}));
}

TEST(StreamHeader, LevelStepsBoundAndCopiesRoundTripAndAreChecked) {
  MeshSequence s = synth::uv_seam_cylinder(12, 6, 5);
  Layers layers = layers_of(s, 3);
  EncodeOptions o;
  o.group_size = 4;
  const Stream stream = encode_sequence(s, layers, o);
  ASSERT_FALSE(stream.header.copies.empty()) << "the seam's copies are in the table";
  const std::vector<uint8_t> bytes = serialize(stream);
  const Stream parsed = parse_stream(bytes.data(), bytes.size());
  EXPECT_EQ(parsed.header.level_steps, stream.header.level_steps);
  EXPECT_EQ(parsed.header.error_bound, stream.header.error_bound);
  ASSERT_EQ(parsed.header.copies.size(), stream.header.copies.size());
  for (size_t i = 0; i < parsed.header.copies.size(); ++i) {
    EXPECT_EQ(parsed.header.copies[i].vertex, stream.header.copies[i].vertex);
    EXPECT_EQ(parsed.header.copies[i].source, stream.header.copies[i].source);
  }
  auto refused = [&](auto change) {
    StreamHeader h = stream.header;
    change(h);
    return [h] { check_header(h); };
  };
  EXPECT_THROW(refused([](StreamHeader& h) { h.error_bound = h.step * 2.4; })(), Error);  // below 5 * step / 2
  EXPECT_NO_THROW(refused([](StreamHeader& h) { h.error_bound = h.step * 2.5; })());
  EXPECT_THROW(refused([](StreamHeader& h) { h.level_steps.assign(17, 4); })(), Error);
  EXPECT_THROW(refused([](StreamHeader& h) { h.level_steps = {4, 0}; })(), Error);
  EXPECT_THROW(refused([](StreamHeader& h) { h.copies.push_back({h.vertex_count, 0}); })(), Error);
  EXPECT_THROW(refused([](StreamHeader& h) { std::swap(h.copies.front(), h.copies.back()); h.copies.push_back(h.copies.front()); })(), Error);
  EXPECT_THROW(refused([](StreamHeader& h) { h.copies.push_back({h.vertex_count - 1, h.copies.front().vertex}); })(), Error);
  // A copy whose source is in a finer layer would be shown undecoded in a coarse decode.
  StreamHeader finer = stream.header;
  finer.copies = {{layers.vertices[0].front(), layers.vertices[2].front()}};
  check_header(finer);  // fine on its own
  EXPECT_THROW(check_layers_match(finer, layers), Error);
}

TEST(Codec, LayeredDecodingMatchesFullDecodeOnCoarseVertices) {
  MeshSequence s = synth::closed_surface(3, 12);
  Layers layers = layers_of(s, 5);
  EncodeOptions o;
  o.group_size = 2;
  Stream stream = encode_sequence(s, layers, o);
  std::vector<float> full = decode_sequence(stream, layers, 5);
  for (uint32_t l = 1; l < 5; ++l) {
    // Only the first l chunks are given to the decoder: it must not need the rest.
    std::vector<ChunkView> chunks;
    for (uint32_t i = 0; i < l; ++i) chunks.push_back({stream.layer_chunks[i].data(), stream.layer_chunks[i].size()});
    SequenceDecoder decoder(stream.header, chunks, layers, l);
    std::vector<float> frame(size_t(s.vertex_count) * 3);
    uint32_t index = 0;
    for (uint32_t f = 0; f < 12; ++f) {
      ASSERT_TRUE(decoder.next(frame.data(), &index));
      ASSERT_EQ(index, f);
      for (uint32_t v = 0; v < s.vertex_count; ++v)
        for (int a = 0; a < 3; ++a) {
          const float got = frame[v * 3 + a];
          if (layers.layer_of_vertex[v] <= l)
            ASSERT_EQ(got, full[(size_t(f) * s.vertex_count + v) * 3 + a]);
          else
            ASSERT_EQ(got, 0.0f);
        }
    }
    EXPECT_FALSE(decoder.next(frame.data(), &index));
  }
}

TEST(Codec, StreamIsDeterministicAndThreadCountIndependent) {
  MeshSequence s = synth::closed_surface(2, 30);
  Layers layers = layers_of(s, 4);
  EncodeOptions o;
  o.keyframe_interval = 8;
  o.group_size = 4;
  std::vector<uint8_t> a = serialize(encode_sequence(s, layers, o));
  o.threads = 3;
  std::vector<uint8_t> b = serialize(encode_sequence(s, layers, o));
  EXPECT_EQ(a, b);
}

TEST(Codec, LayerCountMismatchIsAnError) {
  MeshSequence s = synth::closed_surface(2, 4);
  Stream stream = encode_sequence(s, layers_of(s, 4), EncodeOptions{});
  EXPECT_THROW(decode_sequence(stream, layers_of(s, 3), 3), Error);
  EXPECT_THROW(decode_sequence(stream, layers_of(s, 4), 5), Error);
}

TEST(Codec, TruncatedAndCorruptStreamsFailCleanly) {
  MeshSequence s = synth::closed_surface(2, 10);
  Layers layers = layers_of(s, 4);
  EncodeOptions o;
  o.group_size = 2;
  std::vector<uint8_t> bytes = serialize(encode_sequence(s, layers, o));
  // Every truncation is refused (the chunk table no longer matches).
  for (size_t n = 0; n < bytes.size(); n += 7) {
    EXPECT_THROW(parse_stream(bytes.data(), n), Error) << "length " << n;
  }
  // Random byte flips: an Error or a decode, never a crash or a hang (ASan/UBSan build checks
  // memory safety).
  std::mt19937 rng(42);
  int errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> bad = bytes;
    const int flips = 1 + int(rng() % 4);
    for (int k = 0; k < flips; ++k) bad[rng() % bad.size()] ^= uint8_t(1u << (rng() % 8));
    try {
      Stream st = parse_stream(bad.data(), bad.size());
      decode_sequence(st, layers, st.header.layer_count);
    } catch (const Error&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 30);
}

// A flipped byte anywhere in a layer's chunk segment is reported in that layer and segment (its
// checksum fails before anything is decoded): version 3 reported a flip in layer 1 as a later
// layer's chunk ending early.
TEST(Codec, CorruptByteIsAttributedToItsLayerAndSegment) {
  MeshSequence s = synth::closed_surface(2, 12);
  Layers layers = layers_of(s, 4);
  EncodeOptions o;
  o.group_size = 4;
  o.keyframe_interval = 6;  // two segments
  const Stream stream = encode_sequence(s, layers, o);
  for (uint32_t l = 0; l < stream.header.layer_count; ++l) {
    const std::vector<uint8_t>& chunk = stream.layer_chunks[l];
    const std::vector<SegmentView> segments = split_chunk(chunk.data(), chunk.size(), 2);
    for (uint32_t seg = 0; seg < 2; ++seg) {
      const size_t begin = size_t(segments[seg].data - chunk.data());
      for (size_t at = begin; at < begin + segments[seg].size; at += 1 + segments[seg].size / 5) {
        Stream bad = stream;
        bad.layer_chunks[l][at] ^= 0x10;
        try {
          decode_sequence(bad, layers, bad.header.layer_count);
          ADD_FAILURE() << "flip in layer " << l + 1 << " at " << at << " decoded";
        } catch (const Error& e) {
          const std::string expected = "layer " + std::to_string(l + 1) + " chunk, segment " + std::to_string(seg) + " fails its checksum";
          EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
        }
      }
    }
  }
}

TEST(Quantizer, StepForBitsIsDiagonalOverPowerOfTwo) {
  MeshSequence s;
  s.vertex_count = 2;
  s.positions = {0, 0, 0, 3, 4, 0};
  s.times = {0};
  EXPECT_DOUBLE_EQ(step_for_bits(s, 8), 5.0 / 256);
  EXPECT_THROW(step_for_bits(s, 0), Error);
  int32_t grid[6];
  EXPECT_THROW(quantize_frame(s.positions.data(), 2, 1e-12, grid), Error);
}

TEST(Quantizer, DequantizeIsFloatOfGridTimesStepForEveryLength) {
  // dequantize_frame works four coordinates at a time where it can: every length (tails of 0..3
  // coordinates) and extreme values must give exactly float(double(g) * step), the rule of
  // spec/bitstream.md, including products that round to a float subnormal, to infinity or at a
  // rounding tie.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int32_t> any(-(1 << 30), 1 << 30);
  const double steps[] = {1.0 / 4096, 0.1, 3.0, 1e-44, 1e300, 1.0 + std::ldexp(1.0, -29)};
  for (double step : steps)
    for (uint32_t vertices = 0; vertices <= 9; ++vertices) {
      std::vector<int32_t> grid(size_t(vertices) * 3);
      for (size_t i = 0; i < grid.size(); ++i) grid[i] = i % 5 == 0 ? (1 << 30) : i % 5 == 1 ? -(1 << 30) : any(rng);
      std::vector<float> out(grid.size() + 1, -7.0f);
      dequantize_frame(grid.data(), vertices, step, out.data());
      for (size_t i = 0; i < grid.size(); ++i) {
        const float expected = float(double(grid[i]) * step);
        ASSERT_EQ(std::memcmp(&out[i], &expected, sizeof(float)), 0) << "step " << step << " index " << i;
      }
      EXPECT_EQ(out[grid.size()], -7.0f);  // nothing written past the end
    }
}

TEST(Codec, StaticMeshWithManyFramesDecodes) {
  // All-zero residuals are the cheapest possible stream: the decoder's plausibility bound on the
  // frame count must still accept it.
  MeshSequence s = synth::closed_surface(2, 1);
  const size_t frame = s.positions.size();
  for (int f = 1; f < 3000; ++f) {
    s.positions.insert(s.positions.end(), s.positions.begin(), s.positions.begin() + long(frame));
    s.times.push_back(float(f) / 30);
  }
  Layers layers = layers_of(s, 3);
  EncodeOptions o;
  o.group_size = 16;
  Stream stream = encode_sequence(s, layers, o);
  std::vector<uint8_t> bytes = serialize(stream);
  Stream parsed = parse_stream(bytes.data(), bytes.size());
  EXPECT_EQ(decode_sequence(parsed, layers, 3).size(), s.positions.size());
}

TEST(Codec, ImplausibleFrameCountIsRefusedBeforeDecoding) {
  MeshSequence s = synth::closed_surface(2, 3);
  Layers layers = layers_of(s, 3);
  Stream stream = encode_sequence(s, layers, EncodeOptions{});
  stream.header.frame_count = 4000000000u;
  EXPECT_THROW(decode_sequence(stream, layers, 3), Error);
}

TEST(Codec, DecoderRebuildsTheAutomaticDecompositionFromTheLayerCount) {
  // The encoder may choose the layer count automatically; the decoder only learns L from the
  // header and calls decompose() with it. Both must give the same decomposition.
  for (MeshSequence s : {synth::closed_surface(3, 2), synth::cloth_sheet(20, 2), synth::components(2, 2, true)}) {
    Layers automatic = layers_of(s, 0);
    Layers explicit_count = layers_of(s, automatic.layer_count);
    EXPECT_EQ(automatic.layer_of_vertex, explicit_count.layer_of_vertex);
    EXPECT_EQ(automatic.vertices, explicit_count.vertices);
    EXPECT_EQ(automatic.neighbour_offsets, explicit_count.neighbour_offsets);
    EXPECT_EQ(automatic.neighbour_vertices, explicit_count.neighbour_vertices);
  }
}

TEST(Codec, TinyAndDegenerateMeshes) {
  // One triangle; and vertices with no triangle at all (every vertex is a base vertex with an
  // empty neighbourhood, coded from itself in the previous frame).
  for (bool with_triangle : {true, false}) {
    MeshSequence s;
    s.vertex_count = 3;
    if (with_triangle) s.indices = {0, 1, 2};
    for (int f = 0; f < 5; ++f) {
      for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) s.positions.push_back(v + 0.1f * float(f));
      s.times.push_back(float(f) / 30);
    }
    Layers layers = layers_of(s, 0);
    for (uint32_t group : {1u, 2u, 4u}) {
      EncodeOptions o;
      o.bits = 12;
      o.group_size = group;
      Stream stream = encode_sequence(s, layers, o);
      std::vector<uint8_t> bytes = serialize(stream);
      Stream parsed = parse_stream(bytes.data(), bytes.size());
      expect_within_half_step(s, decode_sequence(parsed, layers, parsed.header.layer_count), step_for_bits(s, 12));
    }
  }
}

TEST(Codec, SeamCopiesStayCoincident) {
  // Split vertices of a UV seam share their trajectory; their predictions differ, so their
  // quantized residuals do too: the copy table must keep them together in the output, with and
  // without RDO, in every layered decode that decodes both.
  MeshSequence s = synth::uv_seam_cylinder(24, 10, 12);
  Layers layers = layers_of(s, 0);
  const uint32_t columns = 25;
  for (double lambda : {0.0, 1.0}) {
    EncodeOptions o;
    o.bits = 8;
    o.group_size = 4;
    o.rdo_lambda = lambda;
    Stream stream = encode_sequence(s, layers, o);
    EXPECT_EQ(stream.header.copies.size(), 10u) << "one copy per row";
    for (uint32_t max_layer = 1; max_layer <= stream.header.layer_count; ++max_layer) {
      std::vector<float> decoded = decode_sequence(stream, layers, max_layer);
      for (uint32_t row = 0; row < 10; ++row) {
        const uint32_t first = row * columns, copy = row * columns + 24;
        if (layers.layer_of_vertex[first] > max_layer || layers.layer_of_vertex[copy] > max_layer) continue;
        for (uint32_t f = 0; f < 12; ++f)
          for (int a = 0; a < 3; ++a)
            ASSERT_EQ(decoded[(size_t(f) * s.vertex_count + first) * 3 + a], decoded[(size_t(f) * s.vertex_count + copy) * 3 + a])
                << "lambda " << lambda << " layers " << max_layer << " frame " << f << " row " << row;
      }
    }
    expect_within_half_step(s, decode_sequence(stream, layers, stream.header.layer_count), step_for_bits(s, 8));
  }
}

// seek(k) then next() gives frame k with the bytes of a sequential decode, from a cold decoder
// and in any sequence of jumps (back, forward within a segment, into other segments, repeated),
// for every frame order, with and without key frames, and on a layer prefix.
TEST(Codec, SeekGivesTheSequentialFrames) {
  MeshSequence s = synth::closed_surface(2, 37);
  Layers layers = layers_of(s, 4);
  const size_t n = size_t(s.vertex_count) * 3;
  for (Case c : {Case{1, 0, PredictorMode::adaptive}, Case{2, 0, PredictorMode::adaptive}, Case{16, 0, PredictorMode::adaptive},
                 Case{8, 10, PredictorMode::adaptive}, Case{4, 7, PredictorMode::patch}, Case{1, 5, PredictorMode::linear}}) {
    EncodeOptions o;
    o.bits = 10;
    o.group_size = c.group;
    o.keyframe_interval = c.key;
    o.predictor = c.predictor;
    const Stream stream = encode_sequence(s, layers, o);
    std::vector<ChunkView> chunks;
    for (const auto& chunk : stream.layer_chunks) chunks.push_back({chunk.data(), chunk.size()});
    for (uint32_t max_layer : {4u, 2u}) {
      const std::vector<float> all = decode_sequence(stream, layers, max_layer);
      auto expect_frame = [&](SequenceDecoder& d, uint32_t k, const char* how) {
        std::vector<float> frame(n);
        uint32_t index = 0;
        ASSERT_TRUE(d.next(frame.data(), &index)) << how << " " << k;
        ASSERT_EQ(index, k) << how;
        ASSERT_EQ(0, std::memcmp(frame.data(), all.data() + size_t(k) * n, n * sizeof(float)))
            << how << " frame " << k << " group " << c.group << " key " << c.key << " layers " << max_layer;
      };
      size_t sequential_peak = 0;
      {
        SequenceDecoder d(stream.header, chunks, layers, max_layer);
        std::vector<float> frame(n);
        while (d.next(frame.data(), nullptr)) {
        }
        sequential_peak = d.peak_working_bytes();
      }
      for (uint32_t k = 0; k < 37; ++k) {  // cold: a new decoder, one seek
        SequenceDecoder d(stream.header, chunks, layers, max_layer);
        d.seek(k);
        expect_frame(d, k, "cold seek");
        if (k + 1 < 37) expect_frame(d, k + 1, "next after seek");
        // The frames skipped are released as they are done with, as in a sequential decode.
        EXPECT_LE(d.peak_working_bytes(), sequential_peak) << "seek to " << k;
      }
      // One decoder, a scrub: jumps in every direction, each followed by two frames.
      SequenceDecoder d(stream.header, chunks, layers, max_layer);
      for (uint32_t k : {20u, 3u, 3u, 30u, 31u, 0u, 36u, 12u, 13u, 16u, 9u, 35u}) {
        d.seek(k);
        expect_frame(d, k, "scrub");
        if (k + 1 < 37) expect_frame(d, k + 1, "scrub then next");
      }
      EXPECT_THROW(d.seek(37), Error);
    }
  }
}
