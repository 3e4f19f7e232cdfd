#include "synth/synth.h"

#include <cmath>
#include <map>
#include <string>

#include "common/error.h"

namespace strata::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFps = 30.0;

struct Vec3 {
  double x, y, z;
};

Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec3 normalize(Vec3 a) { return a * (1.0 / std::sqrt(dot(a, a))); }

// Rodrigues' rotation of v about the unit axis k by angle (given as its cosine and sine).
Vec3 rotate(Vec3 v, Vec3 k, double angle) {
  const double c = cosine(angle), s = sine(angle);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1.0 - c));
}

void require_range(int value, int lo, int hi, const char* what) {
  require(value >= lo && value <= hi, std::string("synth: ") + what + " must be in " + std::to_string(lo) +
                                          ".." + std::to_string(hi) + ", got " + std::to_string(value));
}

// Allocates positions and times for `frames` frames of the sequence's vertices.
void allocate_frames(MeshSequence& s, int frames) {
  s.positions.assign(size_t(frames) * s.vertex_count * 3, 0.0f);
  s.times.resize(size_t(frames));
  for (int f = 0; f < frames; ++f) s.times[size_t(f)] = float(f / kFps);
}

void store(MeshSequence& s, int frame, uint32_t v, Vec3 p) {
  float* out = s.frame(size_t(frame)) + size_t(v) * 3;
  out[0] = float(p.x);
  out[1] = float(p.y);
  out[2] = float(p.z);
}

// Unit icosphere: the icosahedron with every triangle split in four `subdivisions` times, new
// vertices pushed onto the sphere. Triangles are counter-clockwise seen from outside.
struct Icosphere {
  std::vector<Vec3> vertices;
  std::vector<uint32_t> indices;
};

Icosphere make_icosphere(int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Icosphere m;
  const Vec3 base[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const Vec3& v : base) m.vertices.push_back(normalize(v));
  m.indices = {0, 11, 5, 0, 5, 1,  0, 1, 7,  0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11, 4,  11, 10, 2,  10, 7, 6,
               7, 1,  8, 3, 9, 4,  3, 4, 2,  3, 2,  6,  3, 6,  8,  3, 8, 9, 4, 9,  5,  2,  4,  11, 6,  2, 10,
               8, 6,  7, 9, 8, 1};
  for (int level = 0; level < subdivisions; ++level) {
    // Midpoint of each edge, created once; the map is only looked up, never iterated.
    std::map<uint64_t, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const uint64_t key = a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      const uint32_t index = uint32_t(m.vertices.size());
      m.vertices.push_back(normalize((m.vertices[a] + m.vertices[b]) * 0.5));
      midpoints.emplace(key, index);
      return index;
    };
    std::vector<uint32_t> next;
    next.reserve(m.indices.size() * 4);
    for (size_t i = 0; i < m.indices.size(); i += 3) {
      const uint32_t a = m.indices[i], b = m.indices[i + 1], c = m.indices[i + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      const uint32_t tris[12] = {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca};
      next.insert(next.end(), tris, tris + 12);
    }
    m.indices.swap(next);
  }
  return m;
}

// Appends the icosphere's triangles to `indices`, offset by `first`.
void append_indices(std::vector<uint32_t>& indices, const std::vector<uint32_t>& add, uint32_t first) {
  for (uint32_t i : add) indices.push_back(first + i);
}

// Smooth bulging of a unit-sphere point at time t: a travelling wave on the radius plus
// squash and stretch along y.
Vec3 bulge(Vec3 p, double t, double phase) {
  const double wave = 0.12 * sine(3.0 * p.x + 2.0 * p.z + 4.0 * t + phase) * cosine(2.0 * p.y - 3.0 * t);
  const double stretch = 1.0 + 0.2 * sine(2.5 * t + phase);
  const double squeeze = 1.0 / std::sqrt(stretch);
  const double r = 1.0 + wave;
  return {p.x * r * squeeze, p.y * r * stretch, p.z * r * squeeze};
}

}  // namespace

double sine(double x) {
  // Reduce to [-pi, pi] (floor is exact), then to [-pi/2, pi/2] with sin(pi - x) = sin(x).
  const double two_pi = 2.0 * kPi;
  x -= two_pi * std::floor(x / two_pi + 0.5);
  if (x > kPi / 2) x = kPi - x;
  if (x < -kPi / 2) x = -kPi - x;
  // Taylor series to x^15: the remainder is below (pi/2)^17 / 17! < 1e-11 on that interval.
  const double x2 = x * x;
  double r = 1.0 / 1307674368000.0;  // 1/15!
  r = 1.0 / 6227020800.0 - x2 * r;   // 1/13!
  r = 1.0 / 39916800.0 - x2 * r;     // 1/11!
  r = 1.0 / 362880.0 - x2 * r;       // 1/9!
  r = 1.0 / 5040.0 - x2 * r;         // 1/7!
  r = 1.0 / 120.0 - x2 * r;          // 1/5!
  r = 1.0 / 6.0 - x2 * r;            // 1/3!
  r = 1.0 - x2 * r;
  return x * r;
}

double cosine(double x) { return sine(x + kPi / 2); }

MeshSequence closed_surface(int subdivisions, int frames) {
  require_range(subdivisions, 0, 8, "closed_surface subdivisions");
  require_range(frames, 1, 100000, "frame count");
  const Icosphere sphere = make_icosphere(subdivisions);
  MeshSequence s;
  s.name = "synth-closed-surface";
  s.vertex_count = uint32_t(sphere.vertices.size());
  s.indices = sphere.indices;
  allocate_frames(s, frames);
  const Vec3 axis = normalize({0.3, 1.0, 0.2});
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    // About 1.5 turns and 6 radii of travel over 4 seconds: far larger than the deformation.
    const double angle = 2.4 * t;
    const Vec3 move = {1.5 * t, 0.8 * sine(1.7 * t), -0.6 * t};
    for (uint32_t v = 0; v < s.vertex_count; ++v)
      store(s, f, v, rotate(bulge(sphere.vertices[v], t, 0.0), axis, angle) + move);
  }
  return s;
}

MeshSequence torus(int major, int minor, int frames) {
  require_range(major, 3, 1 << 14, "torus major segments");
  require_range(minor, 3, 1 << 14, "torus minor segments");
  require_range(frames, 1, 100000, "frame count");
  require(uint64_t(major) * uint64_t(minor) <= (uint64_t(1) << 26), "synth: torus is too large");
  MeshSequence s;
  s.name = "synth-torus";
  s.vertex_count = uint32_t(major) * uint32_t(minor);
  s.indices.reserve(size_t(s.vertex_count) * 6);
  auto index = [&](int i, int j) { return uint32_t((i % major) * minor + (j % minor)); };
  for (int i = 0; i < major; ++i)
    for (int j = 0; j < minor; ++j) {
      const uint32_t a = index(i, j), b = index(i + 1, j), c = index(i, j + 1), d = index(i + 1, j + 1);
      const uint32_t tris[6] = {a, c, b, b, c, d};
      s.indices.insert(s.indices.end(), tris, tris + 6);
    }
  allocate_frames(s, frames);
  const double big_r = 1.0, small_r = 0.35;
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    const Vec3 move = {0.5 * t, 0.2 * sine(2.0 * t), 0.0};
    for (int i = 0; i < major; ++i) {
      const double u = 2.0 * kPi * i / major;
      const double cu = cosine(u), su = sine(u);
      for (int j = 0; j < minor; ++j) {
        // The tube twists around its core and breathes, varying along the ring.
        const double v = 2.0 * kPi * j / minor + 0.8 * sine(u + 2.0 * t);
        const double r = small_r * (1.0 + 0.25 * sine(3.0 * u - 3.0 * t));
        const double ring = big_r + r * cosine(v);
        store(s, f, index(i, j), Vec3{ring * cu, r * sine(v), ring * su} + move);
      }
    }
  }
  return s;
}

MeshSequence cloth_sheet(int resolution, int frames) {
  require_range(resolution, 1, 4096, "cloth_sheet resolution");
  require_range(frames, 1, 100000, "frame count");
  const int n = resolution;
  MeshSequence s;
  s.name = "synth-cloth-sheet";
  s.vertex_count = uint32_t(n + 1) * uint32_t(n + 1);
  auto index = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = index(i, j), b = index(i + 1, j), c = index(i, j + 1), d = index(i + 1, j + 1);
      const uint32_t tris[6] = {a, b, d, a, d, c};
      s.indices.insert(s.indices.end(), tris, tris + 6);
    }
  allocate_frames(s, frames);
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const double x = 2.0 * i / n, y = 2.0 * j / n;
        // Pinned along x = 0 (like a flag on its pole); the wave grows towards the free edge.
        const double free = x / 2.0;
        const double z = free * (0.3 * sine(2.5 * x - 5.0 * t) + 0.08 * sine(4.0 * y + 3.0 * t));
        const double sag = -0.1 * free * free * (1.0 + 0.5 * sine(1.3 * t));
        store(s, f, index(i, j), Vec3{x - 0.05 * free * (1.0 + sine(5.0 * t)), y + sag, z} + Vec3{0.1 * t, 0, 0});
      }
  }
  return s;
}

MeshSequence components(int subdivisions, int frames, bool isolated_vertex) {
  require_range(subdivisions, 0, 6, "components subdivisions");
  require_range(frames, 1, 100000, "frame count");
  const Icosphere sphere = make_icosphere(subdivisions);
  const uint32_t sphere_vertices = uint32_t(sphere.vertices.size());
  struct Part {
    double radius;
    Vec3 centre, axis, velocity;
    double spin;
  };
  const Part spheres[3] = {{0.5, {0, 0, 0}, normalize({0, 1, 0}), {0.3, 0, 0}, 1.5},
                           {0.3, {1.5, 0.5, 0}, normalize({1, 0, 1}), {0, 0.4, -0.2}, -2.5},
                           {0.4, {-1.2, -0.3, 0.8}, normalize({1, 1, 0}), {-0.2, 0.1, 0.5}, 3.0}};
  // Cube corners: bit 0 = x, bit 1 = y, bit 2 = z. Each face is a quad of two triangles; the
  // winding is fixed below so that every normal points outwards.
  Vec3 cube[8];
  for (int c = 0; c < 8; ++c) cube[c] = {c & 1 ? 0.3 : -0.3, c & 2 ? 0.3 : -0.3, c & 4 ? 0.3 : -0.3};
  const uint32_t quads[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};

  MeshSequence s;
  s.name = "synth-components";
  s.vertex_count = 3 * sphere_vertices + 8 + (isolated_vertex ? 1 : 0);
  for (uint32_t p = 0; p < 3; ++p) append_indices(s.indices, sphere.indices, p * sphere_vertices);
  const uint32_t cube_first = 3 * sphere_vertices;
  for (const auto& q : quads) {
    const uint32_t tris[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
    for (const auto& tri : tris) {
      const Vec3 n = cross(cube[tri[1]] - cube[tri[0]], cube[tri[2]] - cube[tri[0]]);
      const bool outward = dot(n, cube[tri[0]] + cube[tri[1]] + cube[tri[2]]) > 0;
      s.indices.push_back(cube_first + tri[0]);
      s.indices.push_back(cube_first + (outward ? tri[1] : tri[2]));
      s.indices.push_back(cube_first + (outward ? tri[2] : tri[1]));
    }
  }
  allocate_frames(s, frames);
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    for (uint32_t p = 0; p < 3; ++p) {
      const Part& part = spheres[p];
      for (uint32_t v = 0; v < sphere_vertices; ++v) {
        const Vec3 rest = bulge(sphere.vertices[v], t, 1.7 * p) * part.radius;
        store(s, f, p * sphere_vertices + v, rotate(rest, part.axis, part.spin * t) + part.centre + part.velocity * t);
      }
    }
    // The cube tumbles on an orbit around the first sphere.
    const Vec3 orbit = {1.8 * cosine(1.1 * t), 0.3 * sine(2.2 * t), 1.8 * sine(1.1 * t)};
    for (uint32_t c = 0; c < 8; ++c)
      store(s, f, cube_first + c, rotate(cube[c], normalize({1, 2, 3}), 2.0 * t) + orbit);
    if (isolated_vertex) store(s, f, cube_first + 8, Vec3{0.0, 2.0 + 0.1 * sine(3.0 * t), 0.1 * t});
  }
  return s;
}

MeshSequence uv_seam_cylinder(int segments, int rings, int frames) {
  require_range(segments, 3, 1 << 14, "uv_seam_cylinder segments");
  require_range(rings, 2, 1 << 14, "uv_seam_cylinder rings");
  require_range(frames, 1, 100000, "frame count");
  require(uint64_t(segments + 1) * uint64_t(rings) <= (uint64_t(1) << 26), "synth: cylinder is too large");
  const uint32_t columns = uint32_t(segments) + 1;
  MeshSequence s;
  s.name = "synth-uv-seam";
  s.vertex_count = columns * uint32_t(rings);
  auto index = [&](int row, int column) { return uint32_t(row) * columns + uint32_t(column); };
  for (int row = 0; row + 1 < rings; ++row)
    for (int column = 0; column < segments; ++column) {
      // The last quad of each row uses the duplicated seam column, not column 0: that is the seam.
      const uint32_t a = index(row, column), b = index(row, column + 1);
      const uint32_t c = index(row + 1, column), d = index(row + 1, column + 1);
      const uint32_t tris[6] = {a, c, b, b, c, d};
      s.indices.insert(s.indices.end(), tris, tris + 6);
    }
  allocate_frames(s, frames);
  const double height = 2.0, radius = 0.4;
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    const double bend = 0.6 * sine(1.8 * t), twist = 1.2 * sine(1.1 * t);
    for (int row = 0; row < rings; ++row) {
      const double h = height * row / (rings - 1);
      const double r = radius * (1.0 + 0.15 * sine(3.0 * h - 4.0 * t));
      for (int column = 0; column < int(columns); ++column) {
        // Positions depend on column mod segments only, so the seam copy is bit-identical.
        const double a = 2.0 * kPi * (column % segments) / segments + twist * h / height;
        const Vec3 p = {r * cosine(a), h, r * sine(a)};
        // Bend about the z axis through the base, more towards the top.
        store(s, f, index(row, column), rotate(p, {0, 0, 1}, bend * h / height) + Vec3{0.2 * t, 0, 0});
      }
    }
  }
  return s;
}

MeshSequence large(int frames) { return torus(1024, 512, frames); }

}  // namespace strata::synth
