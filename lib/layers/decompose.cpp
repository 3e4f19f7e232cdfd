// Layer decomposition by rounds of patch conquest and patch removal (paper 3.1, algorithm-notes.md).
//
// One round works on the connectivity the previous round left:
//  1. Conquest. Breadth-first over vertices (seed: the lowest-index unvisited vertex; a dequeued
//     vertex enqueues its unvisited 1-ring neighbours in ascending index order). A dequeued vertex v
//     becomes a patch centre when no triangle around it is tagged yet, 3 <= valence(v) <= 6, and its
//     triangles form one consistently oriented fan (closed, or open at a boundary). Its triangles are
//     tagged. Centres are therefore pairwise non-adjacent and their stars are disjoint.
//  2. Removal, in conquest order. The centre's triangles are replaced by the cheapest safe
//     re-triangulation of its ring (layers/retriangulate.h), evaluated on the current valences, so a
//     patch sees the changes earlier patches of the round made at shared ring vertices. When no
//     candidate is safe the centre stays for a coarser round.
// A removed centre's triangles are untouched by earlier removals of its round (no earlier ring
// contains it), so its star and ring are those of the round's input connectivity.
//
// Ring start rule: an interior ring starts at its lowest-index vertex, a boundary ring at r_0, the
// end of the open fan such that v -> r_0 is a boundary edge (triangle v r_0 r_1 exists, no triangle
// v x r_0). Both run counter-clockwise (triangle v r_i r_{i+1} for consecutive ring vertices).
//
// Automatic layer count (options.layer_count == 0): peel rounds while fewer than kAutoMaxLayers
// layers exist, the remaining connectivity has at least kAutoMinVertices vertices, and the round
// removes at least 1/kAutoMinFractionInverse of them; a round that removes fewer is discarded and
// ends the decomposition.
//
// Cost: every round is linear in its triangle count (CSR adjacency rebuilt per round, flat arrays,
// per-patch work bounded by the valences of at most 6 ring vertices), and each round removes a
// constant fraction of the vertices on typical meshes.
#include <algorithm>
#include <memory>
#include <string>

#include "common/error.h"
#include "layers/base_traversal.h"
#include "layers/layers.h"
#include "layers/retriangulate.h"
#include "mesh/topology.h"

namespace strata {

namespace {

constexpr int kAutoMaxLayers = 12;
constexpr size_t kAutoMinVertices = 32;
constexpr size_t kAutoMinFractionInverse = 20;  // a round must remove >= 5% of the vertices
constexpr int kMaxLayers = 255;                 // layer_of_vertex is 8 bits
constexpr uint32_t kNone = ~0u;
// Keeps every per-round count (corners, neighbour entries, new triangles) within 32 bits.
constexpr size_t kMaxTriangles = size_t(1) << 28;

struct RoundResult {
  std::vector<uint32_t> triangles;  // the connectivity after the round
  std::vector<uint32_t> removed;    // removed centres, in conquest order
  std::vector<uint8_t> ring_size;   // per removed centre
  std::vector<uint32_t> rings;      // kMaxPatchDegree slots per removed centre
};

// Per-round scratch arrays, sized once for the vertex count and reused by every round.
class Decomposer {
 public:
  explicit Decomposer(uint32_t vertex_count)
      : vertex_count_(vertex_count),
        visited_(vertex_count),
        valence_(vertex_count),
        queue_(vertex_count),
        stamp_(vertex_count, kNone),
        neighbour_begin_(vertex_count),
        neighbour_end_(vertex_count),
        ring_stamp_(vertex_count, kNone),
        ring_position_(vertex_count),
        new_head_(vertex_count),
        edge_head_(vertex_count) {}

  void run_round(const std::vector<uint32_t>& tris, RoundResult& out);

 private:
  struct Patch {
    uint32_t centre;
    uint8_t degree;
    bool closed;
    uint8_t face_count;
    uint32_t ring[kMaxPatchDegree];
    uint32_t faces[kMaxPatchDegree];
  };

  bool make_patch(const std::vector<uint32_t>& tris, uint32_t v, Patch& patch) const;
  bool remove_patch(const std::vector<uint32_t>& tris, const Patch& patch, uint32_t serial);

  uint32_t vertex_count_;
  VertexFaces vf_;
  std::vector<uint8_t> visited_;
  std::vector<uint32_t> valence_;
  std::vector<uint32_t> queue_;
  // Distinct 1-ring neighbours of every vertex at the start of the round, gathered by the conquest
  // (deduped with stamp_ == pop serial): neighbours_[neighbour_begin_[v] .. neighbour_end_[v]).
  std::vector<uint32_t> stamp_;
  uint32_t pop_serial_ = 0;
  std::vector<uint32_t> neighbour_begin_;
  std::vector<uint32_t> neighbour_end_;
  // Uninitialised on purpose: only the used part is touched (first touches of fresh memory are
  // a large part of the cost on big meshes).
  std::unique_ptr<uint32_t[]> neighbours_;
  size_t neighbours_capacity_ = 0;
  std::vector<uint8_t> tagged_;  // per triangle: belongs to a conquered patch of this round
  std::vector<uint8_t> dead_;    // per triangle: removed this round
  std::vector<Patch> patches_;
  // Removal phase: ring membership of the current patch and the triangles created this round,
  // linked per vertex through their corners (corner = 3 * new triangle + k).
  std::vector<uint32_t> ring_stamp_;
  uint32_t serial_ = 0;
  std::vector<uint8_t> ring_position_;
  std::vector<uint32_t> new_head_;
  std::vector<uint32_t> new_next_;
  std::vector<uint32_t> new_tris_;
  // Edges created this round, linked per vertex: (other end, next entry).
  std::vector<uint32_t> edge_head_;
  std::vector<uint32_t> edge_other_;
  std::vector<uint32_t> edge_next_;
  std::vector<uint32_t> replacement_;  // per old triangle: first new triangle emitted in its place
  std::vector<uint32_t> replacement_count_;
};

// Checks that v's triangles form one consistently oriented fan of 3..6 ring vertices, and returns
// the ring (see the start rule above). v's valence has been checked by the caller.
bool Decomposer::make_patch(const std::vector<uint32_t>& tris, uint32_t v, Patch& patch) const {
  uint32_t k = vf_.count(v);
  if (k > uint32_t(kMaxPatchDegree) || k < 2) return false;
  uint32_t a[kMaxPatchDegree], b[kMaxPatchDegree];
  const uint32_t* faces = vf_.begin(v);
  for (uint32_t i = 0; i < k; ++i) {
    const uint32_t* t = &tris[3 * size_t(faces[i])];
    int c = t[0] == v ? 0 : t[1] == v ? 1 : 2;
    a[i] = t[(c + 1) % 3];
    b[i] = t[(c + 2) % 3];
    patch.faces[i] = faces[i];
  }
  // Each edge v-a must carry at most one triangle per direction: a's distinct and b's distinct.
  for (uint32_t i = 0; i < k; ++i)
    for (uint32_t j = i + 1; j < k; ++j)
      if (a[i] == a[j] || b[i] == b[j]) return false;
  // Open fan: exactly one a that is no b. Closed: none; start at the lowest-index vertex.
  uint32_t start = kNone, starts = 0;
  for (uint32_t i = 0; i < k; ++i) {
    bool pointed = false;
    for (uint32_t j = 0; j < k; ++j) pointed |= b[j] == a[i];
    if (!pointed) start = i, starts++;
  }
  if (starts > 1) return false;
  bool closed = starts == 0;
  if (closed) {
    start = 0;
    for (uint32_t i = 1; i < k; ++i)
      if (a[i] < a[start]) start = i;
  }
  uint32_t degree = closed ? k : k + 1;
  if (degree < uint32_t(kMinPatchDegree) || degree > uint32_t(kMaxPatchDegree)) return false;
  // Walk the fan; it must use every triangle (else v has several fans).
  uint32_t at = start;
  for (uint32_t n = 0; n < k; ++n) {
    patch.ring[n] = a[at];
    uint32_t next = b[at];
    if (n + 1 == k) {
      if (closed && next != a[start]) return false;
      if (!closed) patch.ring[k] = next;
      break;
    }
    uint32_t j = 0;
    while (j < k && a[j] != next) ++j;
    if (j == k || j == start) return false;
    at = j;
  }
  patch.centre = v;
  patch.degree = uint8_t(degree);
  patch.closed = closed;
  patch.face_count = uint8_t(k);
  return true;
}

bool Decomposer::remove_patch(const std::vector<uint32_t>& tris, const Patch& patch, uint32_t serial) {
  const int d = patch.degree;
  const uint32_t v = patch.centre;
  PatchHole hole;
  hole.degree = d;
  hole.closed = patch.closed;
  for (int i = 0; i < d; ++i) {
    ring_stamp_[patch.ring[i]] = serial;
    ring_position_[patch.ring[i]] = uint8_t(i);
    hole.valence[i] = int(valence_[patch.ring[i]]);
  }
  // Which ring vertices are already joined. Edges between ring vertices never disappear during a
  // round (only edges at centres do, and no centre is on another patch's ring), so the round-start
  // neighbours plus the edges earlier patches created are exactly the current edges. Every edge is
  // listed at both ends, so the longest list can be skipped: a hub of huge valence on many rings
  // would otherwise make this quadratic.
  auto join = [&](int i, int j) {
    hole.adjacent[i] |= uint8_t(1u << j);
    hole.adjacent[j] |= uint8_t(1u << i);
  };
  int longest = 0;
  for (int i = 1; i < d; ++i)
    if (valence_[patch.ring[i]] > valence_[patch.ring[longest]]) longest = i;
  for (int i = 0; i < d; ++i) {
    if (i == longest) continue;
    uint32_t r = patch.ring[i];
    for (uint32_t k = neighbour_begin_[r]; k < neighbour_end_[r]; ++k) {
      uint32_t u = neighbours_[k];
      if (ring_stamp_[u] == serial) join(i, ring_position_[u]);
    }
    for (uint32_t e = edge_head_[r]; e != kNone; e = edge_next_[e]) {
      uint32_t u = edge_other_[e];
      if (ring_stamp_[u] == serial) join(i, ring_position_[u]);
    }
  }
  // Interior valence 3: the hole's only candidate is the triangle r_0 r_1 r_2 itself, whose edges
  // all exist; it must not exist as a triangle already (live, or made earlier this round).
  if (d == 3 && patch.closed) {
    auto on_ring = [&](const uint32_t* t) {
      return ring_stamp_[t[0]] == serial && ring_stamp_[t[1]] == serial && ring_stamp_[t[2]] == serial;
    };
    // Any of the three will do; take the one with the fewest triangles.
    uint32_t r = patch.ring[0];
    for (int i = 1; i < 3; ++i)
      if (vf_.count(patch.ring[i]) < vf_.count(r)) r = patch.ring[i];
    for (const uint32_t* f = vf_.begin(r); f != vf_.end(r); ++f)
      if (!dead_[*f] && on_ring(&tris[3 * size_t(*f)])) hole.ring_triangle_exists = true;
    for (uint32_t corner = new_head_[r]; corner != kNone; corner = new_next_[corner])
      if (on_ring(&new_tris_[3 * size_t(corner / 3)])) hole.ring_triangle_exists = true;
  }
  int choice = choose_retriangulation(hole);
  if (choice < 0) return false;

  const Retriangulation& t = retriangulation(d, patch.closed, choice);
  uint32_t first = uint32_t(new_tris_.size() / 3);
  for (int n = 0; n < t.triangle_count; ++n) {
    uint32_t id = uint32_t(new_tris_.size() / 3);
    for (int c = 0; c < 3; ++c) {
      uint32_t u = patch.ring[t.triangles[n][c]];
      new_tris_.push_back(u);
      new_next_.push_back(new_head_[u]);
      new_head_[u] = 3 * id + uint32_t(c);
    }
  }
  for (int j = 0; j < t.new_edge_count; ++j) {
    uint32_t a = patch.ring[t.new_edges[j][0]], b = patch.ring[t.new_edges[j][1]];
    edge_other_.push_back(b);
    edge_next_.push_back(edge_head_[a]);
    edge_head_[a] = uint32_t(edge_other_.size() - 1);
    edge_other_.push_back(a);
    edge_next_.push_back(edge_head_[b]);
    edge_head_[b] = uint32_t(edge_other_.size() - 1);
  }
  for (int i = 0; i < d; ++i) valence_[patch.ring[i]] = uint32_t(hole.valence[i] + t.valence_change[i]);
  valence_[v] = 0;
  // The new triangles take the place of the patch's first triangle, which keeps the triangle list
  // roughly in its original (usually spatially coherent) order.
  for (int n = 0; n < patch.face_count; ++n) dead_[patch.faces[n]] = 1;
  replacement_[patch.faces[0]] = first;
  replacement_count_[patch.faces[0]] = uint32_t(t.triangle_count);
  return true;
}

void Decomposer::run_round(const std::vector<uint32_t>& tris, RoundResult& out) {
  const size_t n = tris.size() / 3;
  build_vertex_faces(tris.data(), n, vertex_count_, vf_);
  std::fill(visited_.begin(), visited_.end(), 0);
  tagged_.assign(n, 0);
  patches_.clear();
  // Stamps restart every round (at most one pop and one patch per vertex), so they cannot wrap.
  std::fill(stamp_.begin(), stamp_.end(), kNone);
  std::fill(ring_stamp_.begin(), ring_stamp_.end(), kNone);
  pop_serial_ = 0;
  serial_ = 0;
  // Two neighbour entries per triangle corner at most.
  if (neighbours_capacity_ < 6 * n) {
    neighbours_capacity_ = 6 * n;
    neighbours_.reset(new uint32_t[neighbours_capacity_]);
  }
  uint32_t used = 0;

  // 1. Conquest.
  for (uint32_t seed = 0; seed < vertex_count_; ++seed) {
    if (visited_[seed]) continue;
    size_t head = 0, tail = 0;
    visited_[seed] = 1;
    queue_[tail++] = seed;
    while (head < tail) {
      uint32_t v = queue_[head++];
      uint32_t* nb = neighbours_.get() + used;
      uint32_t count = 0;
      const uint32_t serial = pop_serial_++;
      stamp_[v] = serial;  // so that v itself is skipped below
      for (const uint32_t* f = vf_.begin(v); f != vf_.end(v); ++f) {
        const uint32_t* t = &tris[3 * size_t(*f)];
        for (int c = 0; c < 3; ++c)
          if (stamp_[t[c]] != serial) {
            stamp_[t[c]] = serial;
            nb[count++] = t[c];
          }
      }
      neighbour_begin_[v] = used;
      neighbour_end_[v] = used + count;
      used += count;
      valence_[v] = count;

      if (valence_[v] >= uint32_t(kMinPatchDegree) && valence_[v] <= uint32_t(kMaxPatchDegree)) {
        bool free = true;
        for (const uint32_t* f = vf_.begin(v); f != vf_.end(v); ++f) free &= !tagged_[*f];
        Patch patch;
        if (free && make_patch(tris, v, patch)) {
          for (int i = 0; i < patch.face_count; ++i) tagged_[patch.faces[i]] = 1;
          patches_.push_back(patch);
        }
      }

      // Enqueue the unvisited neighbours in ascending order, which makes the walk independent of
      // the triangle order. They go to the queue's tail directly and are sorted there: insertion
      // sort for the usual few, std::sort for many (distinct values: any sort gives one result).
      const size_t first = tail;
      for (uint32_t i = 0; i < count; ++i)
        if (!visited_[nb[i]]) {
          visited_[nb[i]] = 1;
          queue_[tail++] = nb[i];
        }
      uint32_t* q = queue_.data() + first;
      const size_t added = tail - first;
      if (added > 16) {
        std::sort(q, q + added);
      } else {
        for (size_t i = 1; i < added; ++i) {
          uint32_t x = q[i];
          size_t j = i;
          for (; j > 0 && q[j - 1] > x; --j) q[j] = q[j - 1];
          q[j] = x;
        }
      }
    }
  }

  // 2. Removal.
  dead_.assign(n, 0);
  replacement_.assign(n, kNone);
  replacement_count_.assign(n, 0);
  std::fill(new_head_.begin(), new_head_.end(), kNone);
  std::fill(edge_head_.begin(), edge_head_.end(), kNone);
  new_next_.clear();
  new_tris_.clear();
  edge_other_.clear();
  edge_next_.clear();
  out.removed.clear();
  out.ring_size.clear();
  out.rings.clear();
  for (const Patch& patch : patches_) {
    if (!remove_patch(tris, patch, serial_++)) continue;
    out.removed.push_back(patch.centre);
    out.ring_size.push_back(patch.degree);
    for (int i = 0; i < kMaxPatchDegree; ++i) out.rings.push_back(i < patch.degree ? patch.ring[i] : kNone);
  }

  // Removing a centre of d triangles adds at most d - 2, so the list only shrinks.
  out.triangles.resize(tris.size());
  uint32_t* w = out.triangles.data();
  for (size_t f = 0; f < n; ++f) {
    if (!dead_[f]) {
      w[0] = tris[3 * f], w[1] = tris[3 * f + 1], w[2] = tris[3 * f + 2];
      w += 3;
    }
    if (replacement_[f] != kNone) {
      const uint32_t* t = &new_tris_[3 * size_t(replacement_[f])];
      for (uint32_t k = 0; k < 3 * replacement_count_[f]; ++k) *w++ = t[k];
    }
  }
  out.triangles.resize(size_t(w - out.triangles.data()));
}

}  // namespace

Layers decompose(const uint32_t* indices, size_t index_count, uint32_t vertex_count,
                 const DecomposeOptions& options) {
  require(options.layer_count >= 0 && options.layer_count <= kMaxLayers,
          "layer count " + std::to_string(options.layer_count) + " is out of range (0 = automatic, 1.." +
              std::to_string(kMaxLayers) + ")");
  check_indices(indices, index_count, vertex_count);
  require(index_count / 3 <= kMaxTriangles, "mesh of " + std::to_string(index_count / 3) +
                                                " triangles is too large for the layer decomposition (limit 2^28)");
  require(vertex_count < kNone, "too many vertices for the layer decomposition");

  // levels[0] is the input, levels[k] the connectivity after round k.
  std::vector<std::vector<uint32_t>> levels;
  levels.push_back(drop_degenerate_triangles(indices, index_count));
  std::vector<RoundResult> rounds;

  size_t remaining = 0;
  {
    std::vector<uint8_t> used(vertex_count, 0);
    for (uint32_t v : levels[0]) used[v] = 1;
    for (uint8_t u : used) remaining += u;
  }

  Decomposer decomposer(vertex_count);
  const bool automatic = options.layer_count == 0;
  const int wanted = automatic ? kAutoMaxLayers : options.layer_count;
  while (int(levels.size()) < wanted) {
    if (automatic && remaining < kAutoMinVertices) break;
    RoundResult round;
    decomposer.run_round(levels.back(), round);
    if (automatic && round.removed.size() * kAutoMinFractionInverse < remaining) break;
    remaining -= round.removed.size();
    levels.push_back(std::move(round.triangles));
    round.triangles = {};
    rounds.push_back(std::move(round));
  }

  Layers layers;
  const int L = int(levels.size());
  layers.layer_count = L;
  layers.layer_of_vertex.assign(vertex_count, 1);
  layers.vertices.resize(L);
  layers.lod_indices.resize(L);
  // Round k (1-based) removed layer L - k + 1 and left LOD L - k.
  for (int k = 1; k < L; ++k) {
    int layer = L - k + 1;
    layers.vertices[layer - 1] = rounds[k - 1].removed;
    for (uint32_t v : rounds[k - 1].removed) layers.layer_of_vertex[v] = uint8_t(layer);
  }
  for (int l = 1; l <= L; ++l) layers.lod_indices[l - 1] = std::move(levels[L - l]);

  std::vector<uint8_t> in_base(vertex_count);
  for (uint32_t v = 0; v < vertex_count; ++v) in_base[v] = layers.layer_of_vertex[v] == 1;
  const std::vector<uint32_t>& base = layers.lod_indices[0];
  BaseTraversal traversal = traverse_base(base.data(), base.size(), vertex_count, in_base.data());
  layers.vertices[0] = traversal.order;

  // Neighbourhood CSR in vertex order: rings of removed vertices, earlier neighbours of base ones.
  std::vector<uint32_t> ring_of(vertex_count, kNone);      // (round, index) packed as slot index
  std::vector<uint32_t> round_of(vertex_count, kNone);
  std::vector<uint32_t> base_slot(vertex_count, kNone);
  for (size_t k = 0; k < rounds.size(); ++k)
    for (size_t i = 0; i < rounds[k].removed.size(); ++i) {
      ring_of[rounds[k].removed[i]] = uint32_t(i);
      round_of[rounds[k].removed[i]] = uint32_t(k);
    }
  for (size_t i = 0; i < traversal.order.size(); ++i) base_slot[traversal.order[i]] = uint32_t(i);
  layers.neighbour_offsets.assign(size_t(vertex_count) + 1, 0);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    if (round_of[v] != kNone) {
      const RoundResult& r = rounds[round_of[v]];
      const uint32_t* ring = &r.rings[size_t(ring_of[v]) * kMaxPatchDegree];
      layers.neighbour_vertices.insert(layers.neighbour_vertices.end(), ring, ring + r.ring_size[ring_of[v]]);
    } else {
      uint32_t s = base_slot[v];
      layers.neighbour_vertices.insert(layers.neighbour_vertices.end(),
                                       traversal.vertices.begin() + traversal.offsets[s],
                                       traversal.vertices.begin() + traversal.offsets[s + 1]);
    }
    layers.neighbour_offsets[v + 1] = uint32_t(layers.neighbour_vertices.size());
  }
  return layers;
}

}  // namespace strata
