// OBJ and OFF mesh sequences: one file per frame, same connectivity in every frame.
//
// Reading: positions and faces only (OBJ `v` and `f`; every other statement such as vt, vn, g, o,
// usemtl is skipped). Polygons are fan-triangulated (v0 v1 v2, v0 v2 v3, ...). Every problem is
// reported as one Error line that starts with the file name (and line number where there is one).
// Writing: OBJ, positions printed in the shortest form that reads back to the same float, so
// write -> read is bit-identical.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/files.h"
#include "common/mesh_sequence.h"

namespace strata::io {

// Frames per second when a sequence's files say nothing about time (OBJ/OFF frames, PC2).
constexpr double kDefaultFps = 30.0;

// Called after each frame file is read or written with (frames done, total frames).
using Progress = std::function<void(size_t done, size_t total)>;

// One frame read from a file.
struct MeshFrame {
  std::vector<float> positions;   // xyz per vertex
  std::vector<uint32_t> indices;  // triangles, 3 per triangle, 0-based
  std::string object_name;        // OBJ: the first `o` statement's name, if any
  uint32_t vertex_count() const { return uint32_t(positions.size() / 3); }
};

// Parses OBJ / OFF text. `what` (usually the file name) starts every error message.
MeshFrame parse_obj(std::string_view text, const std::string& what);
MeshFrame parse_off(std::string_view text, const std::string& what);

// Reads one .obj or .off file (chosen by extension, case-insensitive) through read_regular_file:
// a directory, FIFO or device, a file larger than `max_bytes` or one that cannot be opened is an
// Error naming it. `source` (if given) receives the file read.
MeshFrame read_mesh_file(const std::string& path, uint64_t max_bytes = UINT64_MAX, SourceFile* source = nullptr);

// True for names ending in .obj or .off (any case).
bool is_mesh_file_name(const std::string& path);

// The frame files of `inputs` in frame order. Each input is a file, or a directory whose .obj/.off
// files (not recursive) are taken. All files together are then ordered by the number in their
// name: the LAST run of digits in the file name without extension ("frame_2.obj" = 2,
// "cow10.obj" = 10, "take3_0007.obj" = 7), compared as a number, so 2.obj comes before 10.obj.
// Files whose names hold no digits come after all numbered ones. Ties (equal numbers, or no
// number) are ordered by the full path, byte by byte. Throws Error if there is no file at all.
std::vector<std::string> list_frame_files(const std::vector<std::string>& inputs);

// Reads the frames listed by list_frame_files(inputs) into one sequence; frame k gets time k/fps.
// Throws Error naming the file whose vertex count or connectivity differs from the first frame,
// or that read_mesh_file refuses (`max_bytes` per file).
// The sequence name is the first frame's OBJ object name (`o NAME`, as format_obj writes it); without
// one, the directory name when one directory is given, else the first file's name without
// extension and trailing frame number.
MeshSequence read_sequence(const std::vector<std::string>& inputs, double fps = kDefaultFps, const Progress& progress = {},
                           uint64_t max_bytes = UINT64_MAX);

// OBJ text of one frame: a comment line, `o NAME` (the sequence name, if not empty), `v x y z` per
// vertex, `f a b c` per triangle (1-based).
std::string format_obj(const MeshSequence& sequence, size_t frame);

// Name of frame k's file in an exported sequence of `frame_count` frames: "frame_" + k
// zero-padded to max(4, digits of frame_count-1) + ".obj", e.g. frame_0007.obj. Zero padding
// keeps plain `ls` and shell globs in frame order too; list_frame_files reads the number.
std::string obj_frame_file_name(size_t frame, size_t frame_count);

// Writes every frame to directory/obj_frame_file_name(k, F), creating the directory if needed.
// Refuses (throws Error) if the directory already holds .obj/.off files it would not overwrite,
// so that reading the directory back gives exactly this sequence, or if a frame file would be one
// of `sources` (the files the sequence was read from, by identity). Each frame is written to a
// temporary beside it and renamed when complete (OutputFiles). Returns the paths written.
std::vector<std::string> write_obj_sequence(const MeshSequence& sequence, const std::string& directory,
                                            const Progress& progress = {}, const std::vector<SourceFile>& sources = {});

// Point caches (PC2, MDD; layouts in point_cache.cpp): F frames of V positions without
// connectivity, the vertices being a base mesh's in its vertex order.
enum class PointCacheFormat { pc2, mdd };

struct PointCache {
  uint32_t point_count = 0;
  std::vector<float> positions;  // frame-major xyz, as MeshSequence::positions
  std::vector<float> times;      // seconds, one per frame
};

// The format named by a file's extension (.pc2 / .mdd, any case), or nullopt.
std::optional<PointCacheFormat> point_cache_format(const std::string& path);

// Parse a whole file's bytes. Throws Error (starting with `what`) on a bad signature or version,
// a count below 1, a size that disagrees with the counts (truncated or trailing bytes), or a
// non-finite value. PC2: sample k is at time k * sampleRate / fps (the animation starts at 0).
// MDD: the file's times (not checked for order here).
PointCache parse_pc2(const std::vector<uint8_t>& bytes, const std::string& what, double fps);
PointCache parse_mdd(const std::vector<uint8_t>& bytes, const std::string& what);

// Reads a .pc2 or .mdd file (by extension) through read_regular_file (at most `max_bytes`). `fps`:
// PC2's scene frame rate (default kDefaultFps); for MDD, when given, replaces the file's times by k / fps.
PointCache read_point_cache(const std::string& path, std::optional<double> fps, SourceFile* source = nullptr,
                            uint64_t max_bytes = UINT64_MAX);

// The animation of `base`'s triangles moved by the cache. Throws Error when the point count is
// not the base's vertex count or the times do not increase. Named after the base's OBJ object,
// else the cache file's stem.
MeshSequence apply_point_cache(PointCache cache, const MeshFrame& base, const std::string& cache_name,
                               const std::string& base_name);

// The file bytes of a sequence as a point cache (positions bit-exact). PC2 gets one sample per
// frame (sampleRate 1, startFrame = first time / frame step) and needs evenly spaced times; MDD
// stores every time. Throws Error otherwise.
std::vector<uint8_t> format_point_cache(const MeshSequence& sequence, PointCacheFormat format);

}  // namespace strata::io
