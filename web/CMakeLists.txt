# The browser side: the WebAssembly decoder (web/build.sh, when emcc is installed), and the same
# C ABI compiled natively as strata_web, which tests/web links (test_web gets strata_web, like a
# module's tests get their module) to compare the two builds entry point for entry point.
add_library(strata_web STATIC ${CMAKE_CURRENT_SOURCE_DIR}/wasm/strata_wasm.cpp)
target_include_directories(strata_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# gltf: the test reads the real .glb sequences.
target_link_libraries(strata_web PUBLIC strata_codec strata_gltf)

find_program(STRATA_EMCC NAMES emcc)
if(STRATA_EMCC)
  # Rebuilt when a source it is made from changes (the decoder modules, the C ABI, the script).
  set(_strata_wasm_sources)
  foreach(module common mesh layers entropy codec)
    file(GLOB _module_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/${module}/*.cpp ${PROJECT_SOURCE_DIR}/lib/${module}/*.h)
    list(APPEND _strata_wasm_sources ${_module_sources})
  endforeach()
  set(_strata_wasm_out ${CMAKE_CURRENT_SOURCE_DIR}/dist/strata_wasm.mjs)
  add_custom_command(OUTPUT ${_strata_wasm_out}
    COMMAND ${CMAKE_COMMAND} -E env EMCC=${STRATA_EMCC} ${CMAKE_CURRENT_SOURCE_DIR}/build.sh ${CMAKE_CURRENT_SOURCE_DIR}/dist
    DEPENDS ${_strata_wasm_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.sh ${CMAKE_CURRENT_SOURCE_DIR}/wasm/strata_wasm.cpp
      ${CMAKE_CURRENT_SOURCE_DIR}/wasm/strata_wasm.h
    COMMENT "Building the WebAssembly decoder (web/build.sh)"
    VERBATIM)
  add_custom_target(strata_wasm ALL DEPENDS ${_strata_wasm_out})
  add_dependencies(strata_web strata_wasm)  # so that building test_web builds the module too
else()
  message(STATUS "emcc not found: the WebAssembly decoder is not built and tests/web skip (apt-get install emscripten)")
endif()

