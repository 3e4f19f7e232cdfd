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

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Throws Error(message) unless condition holds. For checks on untrusted input.
inline void require(bool condition, const char* message) {
  if (!condition) throw Error(message);
}
inline void require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

}  // namespace strata
