cmake_minimum_required(VERSION 3.20)
# The version lives in the public header (STRATA_VERSION_MAJOR/MINOR/PATCH).
file(STRINGS lib/include/strata/version.h _strata_version REGEX "^#define STRATA_VERSION_(MAJOR|MINOR|PATCH) ")
string(REGEX REPLACE ".*MAJOR ([0-9]+).*MINOR ([0-9]+).*PATCH ([0-9]+).*" "\\1.\\2.\\3" _strata_version "${_strata_version}")
project(strata VERSION ${_strata_version} LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(STRATA_WERROR "Treat warnings as errors" OFF)
option(STRATA_TESTS "Build the tests" ON)
option(STRATA_BENCH "Build the benchmarks" ON)
option(STRATA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STRATA_FUZZ "clang: instrument every module for libFuzzer + ASan + UBSan (scripts/fuzz.sh)" OFF)
option(STRATA_SUBBUILDS "Build the extra stream_tool builds of tests/determinism and tests/fuzz" ON)

# Warnings everywhere; -Werror in CI. Bit-exact decoding: never contract a*b+c into an FMA, on any
# module (MSVC: /fp:precise, which contracts only under /fp:contract or /fp:fast; untested here).
if(MSVC)
  add_compile_options(/W4 /permissive- /utf-8 /fp:precise)
  if(STRATA_WERROR)
    add_compile_options(/WX)
  endif()
else()
  add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
  if(STRATA_WERROR)
    add_compile_options(-Werror)
  endif()
  add_compile_options(-ffp-contract=off)
endif()
if(STRATA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(STRATA_FUZZ)
  # Coverage for libFuzzer in every module; the harnesses add the libFuzzer main
  # (tests/fuzz/harness). clang's "undefined" includes float-cast-overflow.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(draco REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(meshoptimizer REQUIRED)

include(GNUInstallDirs)
add_subdirectory(lib)
include(cmake/install.cmake)  # cmake --install: headers, the two libraries, CMake package, pkg-config
add_subdirectory(tools)
add_subdirectory(web)  # the WebAssembly decoder (when emcc is installed) and its C ABI as a native library
if(STRATA_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# The libFuzzer harnesses, whenever the compiler can link them (a clang with libclang-rt).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer)
  check_cxx_source_compiles("#include <cstddef>
#include <cstdint>
extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }" STRATA_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(STRATA_HAVE_LIBFUZZER)
    add_subdirectory(tests/fuzz/harness)
  endif()
endif()
if(STRATA_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
