// OBJ reading (v and f statements) and writing.
#include <charconv>
#include <cstdio>

#include "common/error.h"
#include "io/io.h"
#include "io/text.h"

namespace strata::io {

using detail::next_token;
using detail::where;

MeshFrame parse_obj(std::string_view text, const std::string& what) {
  MeshFrame frame;
  // Face corners as written (1-based, or negative = relative); resolved once all `v` are known,
  // because positive indices may name vertices defined further down.
  struct Corner {
    int64_t index;
    size_t line;
  };
  std::vector<Corner> corners;
  std::vector<uint32_t> polygon_sizes;
  {
    // Counting the statements first saves the repeated growth of the big arrays (most of the
    // time on large files). The counts are bounded by the text size.
    size_t v = 0, f = 0;
    for (size_t start = 0; start < text.size();) {
      if (start + 1 < text.size() && text[start + 1] == ' ') {
        if (text[start] == 'v') ++v;
        if (text[start] == 'f') ++f;
      }
      const size_t end = text.find('\n', start);
      if (end == std::string_view::npos) break;
      start = end + 1;
    }
    frame.positions.reserve(v * 3);
    polygon_sizes.reserve(f);
    corners.reserve(f * 3);
    frame.indices.reserve(f * 3);
  }
  detail::LineReader lines(text);
  std::string_view line;
  while (lines.next(line)) {
    std::string_view rest = detail::strip_comment(line);
    const std::string_view keyword = next_token(rest);
    if (keyword == "v") {
      // x y z, then optional w or vertex colour, which are ignored.
      for (int k = 0; k < 3; ++k) {
        const std::string_view token = next_token(rest);
        float value = 0;
        const char* problem = "";
        if (token.empty())
          throw Error(where(what, lines.line_number()) + "vertex has fewer than 3 coordinates");
        if (!detail::parse_float(token, value, problem))
          throw Error(where(what, lines.line_number()) + "vertex coordinate '" + std::string(token) + "' " + problem);
        frame.positions.push_back(value);
      }
    } else if (keyword == "f") {
      uint32_t count = 0;
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        // v, v/vt, v/vt/vn or v//vn: only the vertex index matters.
        const std::string_view vertex = token.substr(0, token.find('/'));
        int64_t index = 0;
        if (!detail::parse_int(vertex, index) || index == 0)
          throw Error(where(what, lines.line_number()) + "bad face index '" + std::string(token) + "'");
        if (index < 0) {
          // Relative: -1 is the last vertex defined so far.
          const int64_t defined = int64_t(frame.positions.size() / 3);
          if (-index > defined)
            throw Error(where(what, lines.line_number()) + "face index " + std::to_string(index) +
                        " is out of range (" + std::to_string(defined) + " vertices defined so far)");
          index = defined + index + 1;
        }
        corners.push_back({index, lines.line_number()});
        ++count;
      }
      if (count < 3) throw Error(where(what, lines.line_number()) + "face has fewer than 3 vertices");
      polygon_sizes.push_back(count);
    } else if (keyword == "o" && frame.object_name.empty()) {
      // The rest of the line, without surrounding blanks (names may contain spaces).
      std::string_view name = rest;
      while (!name.empty() && (name.front() == ' ' || name.front() == '\t')) name.remove_prefix(1);
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t' || name.back() == '\r')) name.remove_suffix(1);
      frame.object_name = std::string(name);
    }
  }
  const size_t vertex_count = frame.positions.size() / 3;
  if (vertex_count == 0) throw Error(what + ": no vertices");
  if (vertex_count > UINT32_MAX) throw Error(what + ": too many vertices");
  size_t c = 0;
  for (uint32_t size : polygon_sizes) {
    for (uint32_t k = 0; k < size; ++k) {
      const Corner& corner = corners[c + k];
      if (corner.index > int64_t(vertex_count))
        throw Error(where(what, corner.line) + "face index " + std::to_string(corner.index) +
                    " is out of range (" + std::to_string(vertex_count) + " vertices)");
    }
    // Fan triangulation from the first corner.
    for (uint32_t k = 1; k + 1 < size; ++k) {
      frame.indices.push_back(uint32_t(corners[c].index - 1));
      frame.indices.push_back(uint32_t(corners[c + k].index - 1));
      frame.indices.push_back(uint32_t(corners[c + k + 1].index - 1));
    }
    c += size;
  }
  return frame;
}

std::string format_obj(const MeshSequence& sequence, size_t frame) {
  require(frame < sequence.frame_count(), "format_obj: frame " + std::to_string(frame) + " out of range");
  std::string out;
  out.reserve(size_t(sequence.vertex_count) * 40 + sequence.indices.size() * 8 + 64);
  out += "# strata OBJ: frame " + std::to_string(frame) + " of " + std::to_string(sequence.frame_count()) +
         ", " + std::to_string(sequence.vertex_count) + " vertices, " +
         std::to_string(sequence.triangle_count()) + " triangles\n";
  // A name on one line (no line breaks; '#' would start a comment).
  std::string name = sequence.name;
  for (char& ch : name)
    if (ch == '\n' || ch == '\r' || ch == '#') ch = ' ';
  while (!name.empty() && name.back() == ' ') name.pop_back();
  if (!name.empty()) out += "o " + name + "\n";
  // std::to_chars without precision prints the shortest text that parses back to the same float.
  char buffer[64];
  const float* p = sequence.frame(frame);
  for (uint32_t v = 0; v < sequence.vertex_count; ++v) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      const auto result = std::to_chars(buffer, buffer + sizeof(buffer), p[size_t(v) * 3 + k]);
      out.append(buffer, result.ptr);
    }
    out += '\n';
  }
  for (size_t i = 0; i < sequence.indices.size(); i += 3) {
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      const auto result = std::to_chars(buffer, buffer + sizeof(buffer), uint64_t(sequence.indices[i + k]) + 1);
      out.append(buffer, result.ptr);
    }
    out += '\n';
  }
  return out;
}

}  // namespace strata::io
