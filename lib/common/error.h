// strata::Error: the one exception type the library throws internally.
//
// Library code reports every problem with bad input by throwing Error with a message that
// names the problem (and, where the caller knows it, the file). The CLI catches it and prints one
// line on stderr; the public C/C++ loader API (lib/include/strata) catches it and returns it as a
// value, so no exception ever crosses that API.
#pragma once

#include <stdexcept>
#include <string>

namespace strata {

// What kind of problem an Error is, for applications that act on it (the public API returns it
// as strata::ErrorCode / strata_status_code). Almost every check is on the bytes of a file, so
// corrupt is the default; the few other kinds are named where they are thrown.
enum class ErrorKind {
  corrupt,           // corrupt or truncated data
  unsupported,       // a valid file using a feature, extension or version this code does not implement
  memory_limit,      // the memory cap (max_memory) would be exceeded, or an allocation failed
  invalid_argument,  // the caller passed a bad index, range or pointer
  io,                // a file or external buffer could not be read or written
};

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, ErrorKind kind = ErrorKind::corrupt)
      : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }
  // The same error with `context` (where it happened) before its message.
  Error prefixed(const std::string& context) const { return Error(context + what(), kind_); }

 private:
  ErrorKind kind_;
};

// Throws Error(message) unless condition holds. For checks on untrusted input.
inline void require(bool condition, const char* message) {
  if (!condition) throw Error(message);
}
inline void require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}
// Throws Error(message, kind) unless condition holds: for checks that are not about corrupt data.
inline void require(bool condition, const std::string& message, ErrorKind kind) {
  if (!condition) throw Error(message, kind);
}

}  // namespace strata
