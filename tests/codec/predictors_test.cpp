// The layer predictors (lib/codec/predictors.cpp: predict_layer, with the local frames it keeps in
// the frame memos) held bit for bit to the formulas of spec/bitstream.md 7, written out again
// below straight from the spec's text. The implementation is organised for speed (ring sums and
// local frames memoized per frame, one division per vertex); this transcription is organised like
// the spec, so a rewrite of the fast path (SIMD, another memo layout) is checked against the text
// itself, beyond the golden stream's one sequence.
//
// The rings are built to reach every branch: 0..6 members, degenerate rings (coincident,
// collinear, nearly collinear at a large scale) and coordinates at the grid limit.
// Local frames are compared bit for bit. Predictions are compared after rounding, as the stream
// sees them, so a change in the last bits of an unrounded direction (another association of its
// sums, say) shows only where it moves a rounding: rarely. The golden stream and the cross-build
// determinism test guard those bits over whole sequences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "codec/predictors.h"

using namespace strata;

namespace {

// A local frame as 12 doubles: m, X, Y, Z.
constexpr int kLocalM = 0, kLocalX = 3, kLocalY = 6, kLocalZ = 9;
constexpr int kLocalFrameValues = 12;

void flatten(const LocalFrame& f, double out[kLocalFrameValues]) {
  for (int a = 0; a < 3; ++a) {
    out[kLocalM + a] = f.m[a];
    out[kLocalX + a] = f.x[a];
    out[kLocalY + a] = f.y[a];
    out[kLocalZ + a] = f.z[a];
  }
}

// ---- spec/bitstream.md 7, one vertex at a time ----

bool spec_local_frame(const int32_t* g, const uint32_t* ring, uint32_t n, const int64_t* s, double out[kLocalFrameValues]) {
  if (n < 3) return false;
  const double inv = 1.0 / double(n);
  double m[3];
  for (int a = 0; a < 3; ++a) m[a] = double(s[a]) * inv;
  auto q = [&](uint32_t i, int a) { return double(g[size_t(ring[i]) * 3 + size_t(a)]) - m[a]; };
  double nx = 0, ny = 0, nz = 0, spread = 0;
  double p[3] = {q(n - 1, 0), q(n - 1, 1), q(n - 1, 2)};
  for (uint32_t i = 0; i < n; ++i) {
    const double qi[3] = {q(i, 0), q(i, 1), q(i, 2)};
    nx = nx + (p[1] * qi[2] - p[2] * qi[1]);
    ny = ny + (p[2] * qi[0] - p[0] * qi[2]);
    nz = nz + (p[0] * qi[1] - p[1] * qi[0]);
    spread = spread + (qi[0] * qi[0] + qi[1] * qi[1] + qi[2] * qi[2]);
    std::memcpy(p, qi, sizeof p);
  }
  const double nn = nx * nx + ny * ny + nz * nz;
  if (!(nn > 1e-12 * spread * spread)) return false;
  double sc = 1.0 / std::sqrt(nn);
  const double Z[3] = {nx * sc, ny * sc, nz * sc};
  const double q0[3] = {q(0, 0), q(0, 1), q(0, 2)};
  const double w = q0[0] * Z[0] + q0[1] * Z[1] + q0[2] * Z[2];
  const double T[3] = {q0[0] - w * Z[0], q0[1] - w * Z[1], q0[2] - w * Z[2]};
  const double tt = T[0] * T[0] + T[1] * T[1] + T[2] * T[2];
  if (!(tt > 1e-12 * spread)) return false;
  sc = 1.0 / std::sqrt(tt);
  const double X[3] = {T[0] * sc, T[1] * sc, T[2] * sc};
  const double Y[3] = {Z[1] * X[2] - Z[2] * X[1], Z[2] * X[0] - Z[0] * X[2], Z[0] * X[1] - Z[1] * X[0]};
  for (int a = 0; a < 3; ++a) {
    out[kLocalM + a] = m[a];
    out[kLocalX + a] = X[a];
    out[kLocalY + a] = Y[a];
    out[kLocalZ + a] = Z[a];
  }
  return true;
}

struct SpecFrame {
  const int32_t* g;
  const FrameMemo* memo;  // its ring sums
};

// lin(ref) or pat(ref) of the vertex v at coding position k, unrounded.
void spec_direction(bool patch, const Layers& layers, uint32_t v, size_t k, SpecFrame cur, SpecFrame ref, double out[3]) {
  const uint32_t n = layers.neighbour_count(v);
  const int32_t* gv = ref.g + size_t(v) * 3;
  const int64_t* sc = cur.memo->ring_sum(k);
  const int64_t* sr = ref.memo->ring_sum(k);
  for (int a = 0; a < 3; ++a) out[a] = n == 0 ? double(gv[a]) : double(gv[a]) + double(sc[a] - sr[a]) * (1.0 / double(n));
  double c[kLocalFrameValues], r[kLocalFrameValues];
  if (!patch || !spec_local_frame(cur.g, layers.neighbours_begin(v), n, sc, c) ||
      !spec_local_frame(ref.g, layers.neighbours_begin(v), n, sr, r))
    return;
  const double inv = 1.0 / double(n);
  double o[3];
  for (int a = 0; a < 3; ++a) o[a] = double(gv[a]) - double(sr[a]) * inv;
  const double A = o[0] * r[kLocalX] + o[1] * r[kLocalX + 1] + o[2] * r[kLocalX + 2];
  const double B = o[0] * r[kLocalY] + o[1] * r[kLocalY + 1] + o[2] * r[kLocalY + 2];
  const double D = o[0] * r[kLocalZ] + o[1] * r[kLocalZ + 1] + o[2] * r[kLocalZ + 2];
  for (int a = 0; a < 3; ++a) out[a] = double(sc[a]) * inv + A * c[kLocalX + a] + B * c[kLocalY + a] + D * c[kLocalZ + a];
}

// ---- test scenes: a base layer of ring vertices and one ring layer ----

enum class RingShape { random, coincident, collinear, nearly_collinear, at_limit, count };

struct Scene {
  Layers layers;
  std::vector<int32_t> grid[3];  // past, cur, future
  uint32_t base_count = 0;
};

int32_t clamp_grid(int64_t x) { return int32_t(x < -kGridLimit ? -kGridLimit : x > kGridLimit ? kGridLimit : x); }

// ring_vertices layer-2 vertices, each with its own fresh ring members (so that a ring's shape can
// be chosen per frame without touching other rings).
Scene make_scene(uint32_t seed, uint32_t ring_vertices) {
  std::mt19937 rng(seed);
  Scene s;
  std::vector<uint32_t> sizes(ring_vertices);
  for (uint32_t& n : sizes) n = rng() % 8 == 0 ? rng() % 3 : 3 + rng() % 4;  // mostly 3..6, some 0..2
  for (uint32_t n : sizes) s.base_count += n;
  const uint32_t vertex_count = s.base_count + ring_vertices;
  s.layers.layer_count = 2;
  s.layers.layer_of_vertex.assign(vertex_count, 1);
  s.layers.vertices.resize(2);
  s.layers.neighbour_offsets.assign(size_t(vertex_count) + 1, 0);
  for (uint32_t v = 0; v < s.base_count; ++v) s.layers.vertices[0].push_back(v);
  uint32_t next_member = 0;
  for (uint32_t i = 0; i < ring_vertices; ++i) {
    const uint32_t v = s.base_count + i;
    s.layers.layer_of_vertex[v] = 2;
    s.layers.vertices[1].push_back(v);
    for (uint32_t j = 0; j < sizes[i]; ++j) s.layers.neighbour_vertices.push_back(next_member++);
    s.layers.neighbour_offsets[size_t(v) + 1] = sizes[i];
  }
  for (size_t v = 0; v < vertex_count; ++v) s.layers.neighbour_offsets[v + 1] += s.layers.neighbour_offsets[v];

  for (auto& g : s.grid) {
    g.assign(size_t(vertex_count) * 3, 0);
    for (uint32_t i = 0; i < ring_vertices; ++i) {
      const uint32_t v = s.base_count + i;
      const RingShape shape = RingShape(rng() % uint32_t(RingShape::count));
      const int64_t scale = shape == RingShape::at_limit ? kGridLimit : shape == RingShape::nearly_collinear ? 1 << 24 : 1000;
      auto coord = [&] { return int64_t(rng() % uint32_t(2 * scale + 1)) - scale; };
      int64_t origin[3], dir[3];
      for (int a = 0; a < 3; ++a) {
        origin[a] = coord();
        dir[a] = int64_t(rng() % 2001) - 1000;
        g[size_t(v) * 3 + size_t(a)] = clamp_grid(coord());
      }
      const uint32_t* ring = s.layers.neighbours_begin(v);
      for (uint32_t j = 0; j < s.layers.neighbour_count(v); ++j) {
        int32_t* p = &g[size_t(ring[j]) * 3];
        const int64_t t = int64_t(rng() % 2001) - 1000;
        for (int a = 0; a < 3; ++a) {
          switch (shape) {
            case RingShape::coincident: p[a] = clamp_grid(origin[a]); break;
            case RingShape::collinear: p[a] = clamp_grid(origin[a] + t * dir[a]); break;
            case RingShape::nearly_collinear: p[a] = clamp_grid(origin[a] + t * dir[a] * 64 + (a == 2 && j == 1 ? 1 : 0)); break;
            default: p[a] = clamp_grid(coord()); break;
          }
        }
      }
    }
  }
  return s;
}

struct Frames {
  FrameMemo memo[3];
};

// Memos with the layer's ring sums in each of the three frames (what the traversal has computed
// before predict_layer runs).
Frames ring_sums(Scene& s, LayerSpan span) {
  Frames fr;
  for (int t = 0; t < 3; ++t) {
    fr.memo[t].reset(uint32_t(s.layers.layer_of_vertex.size()), 2);
    compute_ring_sums(s.layers, span, FrameRefs{s.grid[t].data(), &fr.memo[t], {}, {}});
  }
  return fr;
}

FrameRefs refs(Scene& s, Frames& fr, bool bidirectional) {
  FrameRefs f{s.grid[1].data(), &fr.memo[1], {s.grid[0].data(), &fr.memo[0]}, {}};
  if (bidirectional) f.future = FrameData{s.grid[2].data(), &fr.memo[2]};
  return f;
}

LayerSpan ring_layer(const Scene& s) {
  return LayerSpan{s.layers.vertices[1].data(), uint32_t(s.layers.vertices[1].size()), s.base_count};
}

}  // namespace

TEST(Predictors, LayerPredictionsMatchTheSpecFormulas) {
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    Scene s = make_scene(seed, 600 + seed);
    const LayerSpan span = ring_layer(s);
    for (int mode : {kPredictLinear, kPredictPatch}) {
      for (bool bidirectional : {false, true}) {
        Frames fr = ring_sums(s, span);
        const FrameRefs f = refs(s, fr, bidirectional);
        std::vector<int32_t> out(size_t(span.count) * 3);
        predict_layer(mode, s.layers, 1, span, f, out.data());
        const SpecFrame past{s.grid[0].data(), &fr.memo[0]};
        const SpecFrame cur{s.grid[1].data(), &fr.memo[1]};
        const SpecFrame future{s.grid[2].data(), &fr.memo[2]};
        for (uint32_t i = 0; i < span.count; ++i) {
          const uint32_t v = span.vertices[i];
          const size_t k = span.first + i;
          double p0[3], p1[3];
          spec_direction(mode == kPredictPatch, s.layers, v, k, cur, past, p0);
          spec_direction(mode == kPredictPatch, s.layers, v, k, cur, future, p1);
          for (int a = 0; a < 3; ++a) {
            const int32_t expected = bidirectional ? round_to_grid((p0[a] + p1[a]) * 0.5) : round_to_grid(p0[a]);
            ASSERT_EQ(out[3 * i + size_t(a)], expected)
                << "seed " << seed << " mode " << mode << " B " << bidirectional << " vertex " << i << " axis " << a;
          }
        }
      }
    }
  }
}

TEST(Predictors, LocalFramesAndTheirDegeneracyAreTheSpecsBitForBit) {
  // The scenes above must reach both branches, or the comparison proves little.
  Scene s = make_scene(11, 4 * 200);
  const LayerSpan span = ring_layer(s);
  Frames fr = ring_sums(s, span);
  size_t valid = 0, degenerate = 0, short_ring = 0;
  for (uint32_t i = 0; i < span.count; ++i) {
    const uint32_t v = span.vertices[i];
    const uint32_t n = s.layers.neighbour_count(v);
    double frame[kLocalFrameValues];
    if (n < 3)
      ++short_ring;
    else if (spec_local_frame(s.grid[1].data(), s.layers.neighbours_begin(v), n, fr.memo[1].ring_sum(span.first + i), frame))
      ++valid;
    else
      ++degenerate;
  }
  EXPECT_GT(valid, 200u);
  EXPECT_GT(degenerate, 100u);
  EXPECT_GT(short_ring, 20u);
  // And predict_layer's local frames are valid exactly there, and equal to the spec's.
  std::vector<int32_t> out(size_t(span.count) * 3);
  predict_layer(kPredictPatch, s.layers, 1, span, refs(s, fr, false), out.data());
  for (uint32_t i = 0; i < span.count; ++i) {
    const uint32_t v = span.vertices[i];
    const uint32_t n = s.layers.neighbour_count(v);
    double frame[kLocalFrameValues];
    const bool expected = spec_local_frame(s.grid[1].data(), s.layers.neighbours_begin(v), n, fr.memo[1].ring_sum(span.first + i), frame);
    ASSERT_EQ(fr.memo[1].valid()[span.first + i] != 0, expected) << "vertex " << i;
    if (!expected) continue;
    double got[kLocalFrameValues];
    flatten(fr.memo[1].local()[span.first + i], got);
    for (int c = 0; c < kLocalFrameValues; ++c)
      ASSERT_EQ(std::memcmp(&got[c], &frame[c], sizeof(double)), 0) << "vertex " << i << " component " << c;
  }
}

TEST(Predictors, BlockRoundingIsRoundToGridForEveryInput) {
  // round_to_grid_n rounds two values per SSE2 step: it must give round_to_grid's value for
  // halves (up, also negative ones), values just beside them, both saturations, NaN, infinities
  // and signed zeros, at every position and tail length.
  const double limit = double(kGridLimit);
  std::vector<double> values = {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994, -0.49999999999999994,
                                std::nextafter(0.5, 1.0), std::nextafter(-0.5, -1.0), limit - 0.5, limit - 0.6,
                                limit, limit + 7, -limit, -limit - 0.5, -limit + 0.4, -limit - 1e9, 1e300, -1e300,
                                std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN(), 123456.5, -123456.5, -7.25, 7.75, 1e-300};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> any(-2.0 * limit, 2.0 * limit);
  for (int i = 0; i < 2000; ++i) values.push_back(i % 2 ? any(rng) : std::floor(any(rng)) + 0.5);
  for (size_t offset = 0; offset < 3; ++offset)
    for (size_t count : {size_t(0), size_t(1), size_t(2), size_t(3), values.size() - offset}) {
      std::vector<int32_t> out(count + 1, 77);
      round_to_grid_n(values.data() + offset, count, out.data());
      for (size_t i = 0; i < count; ++i) ASSERT_EQ(out[i], round_to_grid(values[offset + i])) << "value " << values[offset + i];
      EXPECT_EQ(out[count], 77);  // nothing written past the end
    }
}
