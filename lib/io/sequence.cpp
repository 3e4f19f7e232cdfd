// OBJ/OFF sequences: finding and ordering the frame files, assembling and writing sequences.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <system_error>

#include "common/error.h"
#include "io/io.h"
#include "io/text.h"

namespace strata::io {
namespace fs = std::filesystem;
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return ext;
}

// Frame order key: the last run of digits in the stem, without leading zeros (compared by length,
// then digit by digit, so any number of digits works), or none.
struct FrameKey {
  bool has_number = false;
  std::string digits;
  std::string path;
};

FrameKey frame_key(const std::string& path) {
  FrameKey key;
  key.path = path;
  const std::string stem = fs::path(path).stem().string();
  size_t end = stem.size();
  while (end > 0 && !(stem[end - 1] >= '0' && stem[end - 1] <= '9')) --end;
  size_t begin = end;
  while (begin > 0 && stem[begin - 1] >= '0' && stem[begin - 1] <= '9') --begin;
  if (begin == end) return key;
  key.has_number = true;
  while (begin + 1 < end && stem[begin] == '0') ++begin;
  key.digits = stem.substr(begin, end - begin);
  return key;
}

bool frame_order(const FrameKey& a, const FrameKey& b) {
  if (a.has_number != b.has_number) return a.has_number;
  if (a.digits.size() != b.digits.size()) return a.digits.size() < b.digits.size();
  if (a.digits != b.digits) return a.digits < b.digits;
  return a.path < b.path;
}

// Sequence name from a file: its stem without the trailing frame number and separators.
std::string name_from_file(const std::string& path) {
  std::string stem = fs::path(path).stem().string();
  while (!stem.empty() && ((stem.back() >= '0' && stem.back() <= '9') || stem.back() == '_' || stem.back() == '-' ||
                           stem.back() == '.' || stem.back() == ' '))
    stem.pop_back();
  return stem.empty() ? "sequence" : stem;
}

std::string describe_triangle(const std::vector<uint32_t>& indices, size_t t) {
  return "(" + std::to_string(indices[t * 3]) + ", " + std::to_string(indices[t * 3 + 1]) + ", " +
         std::to_string(indices[t * 3 + 2]) + ")";
}

}  // namespace

bool is_mesh_file_name(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".obj" || ext == ".off";
}

MeshFrame read_mesh_file(const std::string& path, uint64_t max_bytes, SourceFile* source) {
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".off") throw Error(path + ": unknown file type (expected .obj or .off)");
  const std::vector<uint8_t> bytes = read_regular_file(path, path, source, false, max_bytes);
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  return ext == ".obj" ? parse_obj(text, path) : parse_off(text, path);
}

std::vector<std::string> list_frame_files(const std::vector<std::string>& inputs) {
  std::vector<FrameKey> keys;
  for (const std::string& input : inputs) {
    std::error_code ec;
    const fs::file_status status = fs::status(input, ec);
    if (!fs::exists(status)) throw Error(input + ": no such file or directory");
    if (fs::is_directory(status)) {
      size_t found = 0;
      fs::directory_iterator it(input, ec);
      if (ec) throw Error(input + ": cannot list directory: " + ec.message());
      for (const fs::directory_entry& entry : it) {
        if (!is_mesh_file_name(entry.path().string()) || entry.is_directory(ec)) continue;
        keys.push_back(frame_key(entry.path().string()));
        ++found;
      }
      if (found == 0) throw Error(input + ": no .obj or .off files in this directory");
    } else {
      keys.push_back(frame_key(input));
    }
  }
  if (keys.empty()) throw Error("no input files (zero frames)");
  // frame_order is a total order on distinct paths, so plain sort is deterministic.
  std::sort(keys.begin(), keys.end(), frame_order);
  std::vector<std::string> paths;
  paths.reserve(keys.size());
  for (const FrameKey& key : keys) paths.push_back(key.path);
  return paths;
}

MeshSequence read_sequence(const std::vector<std::string>& inputs, double fps, const Progress& progress,
                           uint64_t max_bytes) {
  require(std::isfinite(fps) && fps > 0 && fps <= 1e6, "frame rate must be positive and finite, got " + std::to_string(fps));
  const std::vector<std::string> paths = list_frame_files(inputs);
  MeshSequence s;
  std::error_code ec;
  s.name = inputs.size() == 1 && fs::is_directory(inputs[0], ec)
               ? fs::path(inputs[0]).lexically_normal().filename().string()
               : name_from_file(paths[0]);
  if (s.name.empty() || s.name == ".") s.name = "sequence";
  for (size_t f = 0; f < paths.size(); ++f) {
    MeshFrame frame = read_mesh_file(paths[f], max_bytes);
    if (f == 0) {
      if (!frame.object_name.empty()) s.name = frame.object_name;
      s.vertex_count = frame.vertex_count();
      s.indices = std::move(frame.indices);
      // Room for all frames, but never more than the files can hold (a coordinate takes at least
      // 2 bytes of text), so a long list of tiny bad files cannot make us allocate much.
      uintmax_t text_bytes = 0;
      for (const std::string& p : paths) {
        const uintmax_t size = fs::file_size(p, ec);
        if (!ec) text_bytes += size;
      }
      s.positions.reserve(size_t(std::min<uintmax_t>(uintmax_t(frame.positions.size()) * paths.size(), text_bytes / 2)));
    } else {
      if (frame.vertex_count() != s.vertex_count)
        throw Error(paths[f] + ": " + std::to_string(frame.vertex_count()) + " vertices, but the first frame (" +
                    paths[0] + ") has " + std::to_string(s.vertex_count));
      if (frame.indices != s.indices) {
        if (frame.indices.size() != s.indices.size())
          throw Error(paths[f] + ": connectivity differs from the first frame (" + paths[0] + "): " +
                      std::to_string(frame.indices.size() / 3) + " triangles instead of " +
                      std::to_string(s.indices.size() / 3));
        const size_t t = size_t(std::mismatch(s.indices.begin(), s.indices.end(), frame.indices.begin()).first -
                                s.indices.begin()) / 3;
        throw Error(paths[f] + ": connectivity differs from the first frame (" + paths[0] + "): triangle " +
                    std::to_string(t) + " is " + describe_triangle(frame.indices, t) + " instead of " +
                    describe_triangle(s.indices, t));
      }
    }
    s.positions.insert(s.positions.end(), frame.positions.begin(), frame.positions.end());
    s.times.push_back(float(double(f) / fps));
    if (progress) progress(f + 1, paths.size());
  }
  validate(s, paths[0]);
  return s;
}

std::string obj_frame_file_name(size_t frame, size_t frame_count) {
  size_t width = 1;
  for (size_t last = frame_count > 0 ? frame_count - 1 : 0; last >= 10; last /= 10) ++width;
  std::string number = std::to_string(frame);
  if (number.size() < std::max<size_t>(width, 4)) number.insert(0, std::max<size_t>(width, 4) - number.size(), '0');
  return "frame_" + number + ".obj";
}

std::vector<std::string> write_obj_sequence(const MeshSequence& sequence, const std::string& directory,
                                            const Progress& progress, const std::vector<SourceFile>& sources) {
  validate(sequence, sequence.name);
  const size_t frames = sequence.frame_count();
  std::error_code ec;
  if (fs::exists(directory, ec) && !fs::is_directory(directory, ec))
    throw Error(directory + ": exists and is not a directory");
  fs::create_directories(directory, ec);
  if (ec) throw Error(directory + ": cannot create directory: " + ec.message());
  std::set<std::string> names;
  for (size_t f = 0; f < frames; ++f) names.insert(obj_frame_file_name(f, frames));
  // Stale frames of another sequence would be read back as extra frames: refuse to mix.
  for (const fs::directory_entry& entry : fs::directory_iterator(directory, ec)) {
    const std::string name = entry.path().filename().string();
    if (is_mesh_file_name(name) && !names.count(name))
      throw Error(directory + ": already holds " + name + ", which is not part of this sequence; use an empty directory");
  }
  if (ec) throw Error(directory + ": cannot list directory: " + ec.message());
  std::vector<std::string> written;
  for (size_t f = 0; f < frames; ++f) {
    const std::string path = (fs::path(directory) / obj_frame_file_name(f, frames)).string();
    // One frame at a time (a sequence may have thousands): each is complete once renamed.
    OutputFiles out(sources);
    out.write(path, {format_obj(sequence, f)});
    out.commit();
    written.push_back(path);
    if (progress) progress(f + 1, frames);
  }
  return written;
}

}  // namespace strata::io
