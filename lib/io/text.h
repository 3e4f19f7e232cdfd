// Internal helpers of the io module: line splitting, tokens and locale-independent numbers.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace strata::io::detail {

// Walks text line by line (LF or CRLF), counting lines from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  // Next line without its terminator; false at the end.
  bool next(std::string_view& line);
  size_t line_number() const { return line_number_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t line_number_ = 0;
};

// Removes a '#' comment and leading whitespace.
std::string_view strip_comment(std::string_view line);

// Splits off the next whitespace-separated token; empty when none is left.
std::string_view next_token(std::string_view& rest);

// Parses a whole token as a finite float ("C" syntax, std::from_chars; a leading '+' is allowed).
// Returns false on anything else; `problem` then says why (not a number, NaN/Inf, out of range).
bool parse_float(std::string_view token, float& value, const char*& problem);

// Parses a whole token as a decimal integer (optional sign). False on anything else or overflow.
bool parse_int(std::string_view token, int64_t& value);

// "what:line: " prefix for error messages.
std::string where(const std::string& what, size_t line);

}  // namespace strata::io::detail
