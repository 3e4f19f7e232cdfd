#include "io/text.h"

#include <charconv>
#include <cmath>

namespace strata::io::detail {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

}  // namespace

bool LineReader::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  size_t end = text_.find('\n', pos_);
  if (end == std::string_view::npos) end = text_.size();
  line = text_.substr(pos_, end - pos_);
  pos_ = end + 1;
  ++line_number_;
  return true;
}

std::string_view strip_comment(std::string_view line) {
  const size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  size_t start = 0;
  while (start < line.size() && is_space(line[start])) ++start;
  return line.substr(start);
}

std::string_view next_token(std::string_view& rest) {
  size_t start = 0;
  while (start < rest.size() && is_space(rest[start])) ++start;
  size_t end = start;
  while (end < rest.size() && !is_space(rest[end])) ++end;
  const std::string_view token = rest.substr(start, end - start);
  rest = rest.substr(end);
  return token;
}

bool parse_float(std::string_view token, float& value, const char*& problem) {
  problem = "is not a number";
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty() || token[0] == '+') return false;
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, value);
  if (result.ec == std::errc::result_out_of_range) {
    problem = "is out of float range";
    return false;
  }
  if (result.ec != std::errc() || result.ptr != end) return false;
  if (!std::isfinite(value)) {
    problem = "is not finite (NaN or Inf)";
    return false;
  }
  return true;
}

bool parse_int(std::string_view token, int64_t& value) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  if (token.empty() || token[0] == '+') return false;
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

std::string where(const std::string& what, size_t line) { return what + ":" + std::to_string(line) + ": "; }

}  // namespace strata::io::detail
