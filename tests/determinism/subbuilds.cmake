# Extra builds of tools/stream_tool for tests/determinism and tests/fuzz, each in a build tree of
# its own inside this one, built with the main build (ExternalProject, rebuilt when sources change):
#
#   determinism-O0      g++ -O0                          } the determinism test compares the
#   determinism-O3      g++ -O3 -march=native            } stream and decoded bytes of these
#   determinism-clang   clang++ -O2 -march=native        } (clang only when installed)
#   fuzz-asan           g++ -O1 ASan + UBSan, no recovery: the corrupt-stream loop
#
# All keep -ffp-contract=off (the codec's arithmetic must not be fused, spec/bitstream.md 1).
# Plus the main build's own stream_tool (bin/stream_tool), which also links the gltf module to dump
# the real .glb sequences into the raw format every build reads.
include(ExternalProject)

add_executable(stream_tool ${PROJECT_SOURCE_DIR}/tools/stream_tool/stream_tool.cpp)
set_target_properties(stream_tool PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(stream_tool PRIVATE strata_codec strata_synth strata_gltf)
target_compile_definitions(stream_tool PRIVATE STRATA_STREAM_TOOL_GLTF=1)

function(strata_stream_tool_build target dir compiler flags)
  ExternalProject_Add(${target}
    SOURCE_DIR ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/standalone
    BINARY_DIR ${CMAKE_BINARY_DIR}/${dir}
    PREFIX ${CMAKE_BINARY_DIR}/${dir}-ep
    CMAKE_CACHE_ARGS
      -DCMAKE_CXX_COMPILER:FILEPATH=${compiler}
      -DCMAKE_BUILD_TYPE:STRING=
      -DCMAKE_CXX_FLAGS:STRING=${flags}
      -DCMAKE_EXE_LINKER_FLAGS:STRING=${flags}
      -DSTRATA_ROOT:PATH=${PROJECT_SOURCE_DIR}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON)
endfunction()

# Without STRATA_SUBBUILDS (the sanitizer build, scripts/test-sanitize.sh, whose own build is
# ASan + UBSan already) only the main stream_tool is built: tests/fuzz drives that one, and the
# cross-build tests skip (the script compares its decoded bytes with the release build's instead).
if(NOT STRATA_SUBBUILDS)
  if(TARGET test_fuzz)
    target_compile_definitions(test_fuzz PRIVATE STRATA_FUZZ_STREAM_TOOL="bin/stream_tool")
    add_dependencies(test_fuzz stream_tool)
  endif()
  if(TARGET test_determinism)
    add_dependencies(test_determinism stream_tool)
  endif()
  return()
endif()

set(_strata_fp "-ffp-contract=off")
strata_stream_tool_build(determinism_O0 determinism-O0 ${CMAKE_CXX_COMPILER} "-O0 ${_strata_fp}")
strata_stream_tool_build(determinism_O3 determinism-O3 ${CMAKE_CXX_COMPILER} "-O3 -march=native ${_strata_fp}")
set(_strata_subbuilds determinism_O0 determinism_O3)
find_program(STRATA_CLANGXX NAMES clang++)
if(STRATA_CLANGXX)
  strata_stream_tool_build(determinism_clang determinism-clang ${STRATA_CLANGXX} "-O2 -march=native ${_strata_fp}")
  list(APPEND _strata_subbuilds determinism_clang)
endif()
# GCC's -fsanitize=undefined leaves out float-cast-overflow; a float -> int conversion out of range
# is undefined and differs between CPUs, so it is a determinism bug too.
strata_stream_tool_build(fuzz_asan fuzz-asan ${CMAKE_CXX_COMPILER}
  "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all ${_strata_fp}")

if(TARGET test_determinism)
  add_dependencies(test_determinism stream_tool ${_strata_subbuilds})
endif()
if(TARGET test_fuzz)
  add_dependencies(test_fuzz stream_tool fuzz_asan)
endif()
