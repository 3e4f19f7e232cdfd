// OFF reading: "OFF" header, then "V F E" counts, V vertex lines and F face lines.
#include "common/error.h"
#include "io/io.h"
#include "io/text.h"

namespace strata::io {

using detail::next_token;
using detail::where;

MeshFrame parse_off(std::string_view text, const std::string& what) {
  detail::LineReader lines(text);
  std::string_view line, rest;
  // Next line with content (comments and blank lines skipped); false at the end of the text.
  auto next_content = [&]() {
    while (lines.next(line)) {
      rest = detail::strip_comment(line);
      std::string_view probe = rest;
      if (!next_token(probe).empty()) return true;
    }
    return false;
  };
  if (!next_content()) throw Error(what + ": empty file (expected an OFF header)");
  const std::string_view keyword = next_token(rest);
  // Variants with per-vertex extras (COFF, NOFF, STOFF, ...) carry x y z first; 4D and binary do not.
  const bool is_off = keyword.size() >= 3 && keyword.substr(keyword.size() - 3) == "OFF";
  if (!is_off) throw Error(where(what, lines.line_number()) + "not an OFF file (header is '" + std::string(keyword) + "')");
  if (keyword.find('4') != std::string_view::npos || keyword.find('n') != std::string_view::npos)
    throw Error(where(what, lines.line_number()) + "OFF variant '" + std::string(keyword) + "' is not supported");
  std::string_view probe = rest;
  const std::string_view after_keyword = next_token(probe);
  if (after_keyword == "BINARY")
    throw Error(where(what, lines.line_number()) + "binary OFF is not supported");
  // The counts may follow the keyword on the same line or come on the next content line.
  if (after_keyword.empty() && !next_content())
    throw Error(what + ": truncated: no vertex and face counts after the header");
  int64_t counts[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const std::string_view token = next_token(rest);
    if (token.empty() && k == 2) break;  // the edge count is optional in practice
    if (!detail::parse_int(token, counts[k]) || counts[k] < 0)
      throw Error(where(what, lines.line_number()) + "bad count '" + std::string(token) + "' in the OFF header");
  }
  const int64_t vertex_count = counts[0], face_count = counts[1];
  if (vertex_count == 0) throw Error(where(what, lines.line_number()) + "no vertices");
  // Every vertex line needs at least 6 bytes ("0 0 0\n") and every face line 8: counts the file
  // cannot hold are rejected before anything is allocated.
  if (vertex_count > int64_t(text.size() / 6) || face_count > int64_t(text.size() / 8) || vertex_count > UINT32_MAX)
    throw Error(where(what, lines.line_number()) + "header declares " + std::to_string(vertex_count) +
                " vertices and " + std::to_string(face_count) + " faces, more than the file can hold");
  MeshFrame frame;
  frame.positions.reserve(size_t(vertex_count) * 3);
  for (int64_t v = 0; v < vertex_count; ++v) {
    if (!next_content())
      throw Error(what + ": truncated: header declares " + std::to_string(vertex_count) + " vertices, file ends after " +
                  std::to_string(v));
    for (int k = 0; k < 3; ++k) {
      const std::string_view token = next_token(rest);
      float value = 0;
      const char* problem = "";
      if (token.empty()) throw Error(where(what, lines.line_number()) + "vertex has fewer than 3 coordinates");
      if (!detail::parse_float(token, value, problem))
        throw Error(where(what, lines.line_number()) + "vertex coordinate '" + std::string(token) + "' " + problem);
      frame.positions.push_back(value);
    }
  }
  for (int64_t f = 0; f < face_count; ++f) {
    if (!next_content())
      throw Error(what + ": truncated: header declares " + std::to_string(face_count) + " faces, file ends after " +
                  std::to_string(f));
    int64_t size = 0;
    const std::string_view size_token = next_token(rest);
    if (!detail::parse_int(size_token, size) || size < 3)
      throw Error(where(what, lines.line_number()) + "bad face size '" + std::string(size_token) + "' (need >= 3)");
    int64_t first = 0, previous = 0;
    for (int64_t k = 0; k < size; ++k) {
      const std::string_view token = next_token(rest);
      int64_t index = 0;
      if (token.empty())
        throw Error(where(what, lines.line_number()) + "face declares " + std::to_string(size) + " vertices but lists " +
                    std::to_string(k));
      if (!detail::parse_int(token, index)) throw Error(where(what, lines.line_number()) + "bad face index '" + std::string(token) + "'");
      if (index < 0 || index >= vertex_count)
        throw Error(where(what, lines.line_number()) + "face index " + std::to_string(index) + " is out of range (" +
                    std::to_string(vertex_count) + " vertices)");
      // Fan triangulation from the first corner; anything after the indices is a colour.
      if (k == 0) first = index;
      if (k >= 2) {
        frame.indices.push_back(uint32_t(first));
        frame.indices.push_back(uint32_t(previous));
        frame.indices.push_back(uint32_t(index));
      }
      previous = index;
    }
  }
  if (next_content())
    throw Error(where(what, lines.line_number()) + "more data than the header declares (" + std::to_string(vertex_count) +
                " vertices, " + std::to_string(face_count) + " faces)");
  return frame;
}

}  // namespace strata::io
