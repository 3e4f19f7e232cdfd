// The message of the strata::Error a call throws ("" when it throws none), for tests that check
// what a refusal says.
#pragma once

#include <functional>
#include <string>

#include "common/error.h"

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const strata::Error& e) {
    return e.what();
  }
  return "";
}
