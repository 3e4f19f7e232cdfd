// Trajectory matching: a k-d tree over the vertices' trajectories (3F coordinates each), searched
// exactly (a subtree is skipped only when its splitting plane is farther than the best so far).
#include "metrics/vertex_match.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "common/error.h"

namespace strata {
namespace {

// Trajectories stored vertex-major (the 3F coordinates of one vertex together) for the search.
struct Trajectories {
  size_t dims = 0;
  std::vector<float> data;
  const float* of(size_t v) const { return data.data() + v * dims; }
};

Trajectories trajectories(const MeshSequence& s) {
  Trajectories t;
  const size_t frames = s.frame_count(), v_count = s.vertex_count;
  t.dims = frames * 3;
  t.data.resize(v_count * t.dims);
  for (size_t f = 0; f < frames; ++f)
    for (size_t v = 0; v < v_count; ++v)
      for (size_t k = 0; k < 3; ++k) t.data[v * t.dims + f * 3 + k] = s.frame(f)[v * 3 + k];
  return t;
}

// Squared distance, or a partial sum > limit as soon as the sum passes it (equal sums stay exact,
// for the tie rule).
double distance_sq(const float* a, const float* b, size_t dims, double limit) {
  double sum = 0;
  for (size_t i = 0; i < dims; ++i) {
    const double d = double(a[i]) - double(b[i]);
    sum += d * d;
    if (sum > limit) return sum;
  }
  return sum;
}

class KdTree {
 public:
  explicit KdTree(const Trajectories& points) : points_(points), order_(points.data.size() / points.dims) {
    std::iota(order_.begin(), order_.end(), uint32_t(0));
    nodes_.reserve(2 * order_.size() / kLeaf + 2);
    build(0, order_.size());
  }

  // The point nearest to q (the lowest index among equally near ones).
  uint32_t nearest(const float* q) const {
    Best best;
    search(0, q, best);
    return best.index;
  }

 private:
  static constexpr size_t kLeaf = 8;
  struct Node {
    size_t begin, end;  // range of order_
    size_t dim = 0;
    float split = 0;
    int64_t left = -1, right = -1;
  };
  struct Best {
    double distance = INFINITY;
    uint32_t index = UINT32_MAX;
  };

  size_t build(size_t begin, size_t end) {
    const size_t id = nodes_.size();
    nodes_.push_back({begin, end});
    if (end - begin <= kLeaf) return id;
    // Split at the median of the coordinate with the widest spread, estimated on about 64 points
    // (the spread only steers the search's speed, not its result); on all when those are equal.
    auto widest_dimension = [&](size_t stride, float& widest) {
      size_t dim = 0;
      widest = -1;
      for (size_t d = 0; d < points_.dims; ++d) {
        float lo = INFINITY, hi = -INFINITY;
        for (size_t i = begin; i < end; i += stride) {
          const float x = points_.of(order_[i])[d];
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        if (hi - lo > widest) {
          widest = hi - lo;
          dim = d;
        }
      }
      return dim;
    };
    float widest = 0;
    size_t dim = widest_dimension(std::max<size_t>(1, (end - begin) / 64), widest);
    if (!(widest > 0)) dim = widest_dimension(1, widest);
    if (!(widest > 0)) return id;  // all points equal: a leaf
    const size_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + std::ptrdiff_t(begin), order_.begin() + std::ptrdiff_t(mid),
                     order_.begin() + std::ptrdiff_t(end),
                     [&](uint32_t a, uint32_t b) { return points_.of(a)[dim] < points_.of(b)[dim]; });
    nodes_[id].dim = dim;
    nodes_[id].split = points_.of(order_[mid])[dim];
    const size_t left = build(begin, mid);
    const size_t right = build(mid, end);
    nodes_[id].left = int64_t(left);
    nodes_[id].right = int64_t(right);
    return id;
  }

  void search(size_t id, const float* q, Best& best) const {
    const Node& node = nodes_[id];
    if (node.left < 0) {
      for (size_t i = node.begin; i < node.end; ++i) {
        const uint32_t p = order_[i];
        const double d = distance_sq(q, points_.of(p), points_.dims, best.distance);
        if (d < best.distance || (d == best.distance && p < best.index)) best = {d, p};
      }
      return;
    }
    // Points left of the split are <= it, points right are >= it.
    const double gap = double(q[node.dim]) - double(node.split);
    const size_t near = size_t(gap <= 0 ? node.left : node.right), far = size_t(gap <= 0 ? node.right : node.left);
    search(near, q, best);
    if (gap * gap <= best.distance) search(far, q, best);
  }

  const Trajectories& points_;
  std::vector<uint32_t> order_;
  std::vector<Node> nodes_;
};

// Per vertex, the lowest index of a vertex with exactly its trajectory.
std::vector<uint32_t> first_identical(const Trajectories& t) {
  const size_t count = t.data.size() / t.dims;
  std::vector<uint32_t> order(count);
  std::iota(order.begin(), order.end(), uint32_t(0));
  auto less = [&](uint32_t a, uint32_t b) {
    const int c = std::memcmp(t.of(a), t.of(b), t.dims * sizeof(float));
    return c != 0 ? c < 0 : a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<uint32_t> first(count);
  for (size_t i = 0; i < count; ++i)
    first[order[i]] = i > 0 && std::memcmp(t.of(order[i]), t.of(order[i - 1]), t.dims * sizeof(float)) == 0
                          ? first[order[i - 1]]
                          : order[i];
  return first;
}

}  // namespace

VertexMatch match_vertices_by_trajectory(const MeshSequence& reference, const MeshSequence& test) {
  require(reference.frame_count() == test.frame_count(), "frame counts differ (" + std::to_string(reference.frame_count()) +
                                                             " vs " + std::to_string(test.frame_count()) + ")");
  require(reference.vertex_count > 0 && test.vertex_count > 0, "no vertices to match");
  const Trajectories ref = trajectories(reference), tst = trajectories(test);
  const std::vector<uint32_t> group = first_identical(ref);
  // A reference vertex is present when some test vertex has its trajectory as its nearest.
  std::vector<bool> present(reference.vertex_count, false);
  {
    const KdTree tree(ref);
    for (uint32_t t = 0; t < test.vertex_count; ++t) present[group[tree.nearest(tst.of(t))]] = true;
  }
  VertexMatch match;
  match.test_of_reference.assign(reference.vertex_count, -1);
  const KdTree tree(tst);
  for (uint32_t r = 0; r < reference.vertex_count; ++r) {
    if (!present[group[r]]) continue;
    match.test_of_reference[r] = tree.nearest(ref.of(r));
    ++match.matched;
  }
  return match;
}

void matched_positions(const MeshSequence& reference, const MeshSequence& test, const VertexMatch& match,
                       std::vector<float>& reference_out, std::vector<float>& test_out) {
  reference_out.clear();
  test_out.clear();
  reference_out.reserve(reference.frame_count() * match.matched * 3);
  test_out.reserve(reference.frame_count() * match.matched * 3);
  for (size_t f = 0; f < reference.frame_count(); ++f)
    for (uint32_t r = 0; r < reference.vertex_count; ++r) {
      const int64_t t = match.test_of_reference[r];
      if (t < 0) continue;
      reference_out.insert(reference_out.end(), reference.frame(f) + size_t(r) * 3, reference.frame(f) + size_t(r) * 3 + 3);
      test_out.insert(test_out.end(), test.frame(f) + size_t(t) * 3, test.frame(f) + size_t(t) * 3 + 3);
    }
}

}  // namespace strata
