# One test executable per folder (tests/<module>/*.cpp), so a module's tests build on their own.
include(GoogleTest)
set(STRATA_SOURCE_DIR ${PROJECT_SOURCE_DIR})
set(STRATA_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Optional real sequences; tests skip when absent")
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
# Folders that only drive separately built tools link just what they use, so that they build while
# an unrelated module is broken.
set(STRATA_TEST_LINK_determinism strata_codec strata_synth)
# tests/fuzz replays the libFuzzer regression inputs through every entry point: it links everything.
set(STRATA_TEST_LINK_fuzz strata)
# tests/tinygltf: strata/tinygltf.h over Debian's tinygltf, which must come before libdraco on the
# link line (libdraco exports a tinygltf of its own).
set(STRATA_TEST_LINK_tinygltf TinyGLTF::TinyGLTF strata strata_synth)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(mod ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(srcs)
      add_executable(test_${mod} ${srcs})
      # A module's tests link that module (plus the test-data helpers), so they build even while
      # another module is broken; folders that are not a module (cli, ...) link everything.
      if(DEFINED STRATA_TEST_LINK_${mod})
        target_link_libraries(test_${mod} PRIVATE ${STRATA_TEST_LINK_${mod}})
        if(mod STREQUAL "tinygltf")
          add_dependencies(test_${mod} strata_cli)  # compares with `strata decode`
        endif()
      elseif(TARGET strata_${mod})
        target_link_libraries(test_${mod} PRIVATE strata_${mod} strata_synth strata_metrics)
      else()
        target_link_libraries(test_${mod} PRIVATE strata)
        add_dependencies(test_${mod} strata_cli)  # these tests run the CLI
      endif()
      target_link_libraries(test_${mod} PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
      target_compile_definitions(test_${mod} PRIVATE
        STRATA_SOURCE_DIR="${STRATA_SOURCE_DIR}" STRATA_DATA_DIR="${STRATA_DATA_DIR}"
        STRATA_BINARY_DIR="${CMAKE_BINARY_DIR}")
      gtest_discover_tests(test_${mod} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${mod})
    endif()
  endif()
endforeach()

# GLB framing (split into JSON and BIN, and back) for the tests that edit a file's JSON.
foreach(t test_loader test_tinygltf)
  target_sources(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/harness/glb.cpp)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/harness)
endforeach()

# strata_c.h is C99: a C program compiled -std=c99 -pedantic-errors against the decoder (tests/c99).
add_executable(test_c99 ${CMAKE_CURRENT_SOURCE_DIR}/c99/strata_c99.c)
set_target_properties(test_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
if(NOT MSVC)
  target_compile_options(test_c99 PRIVATE -pedantic-errors)
endif()
target_link_libraries(test_c99 PRIVATE strata::decoder)
# samples/cloth.glb compressed with key frames every 7 and 16 frames and without, for the tests
# below that run on a compressed file (c99 seeks in each, samples/player plays one).
add_dependencies(test_c99 strata_cli)
set(encoded_cloth)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-scratch/encoded)
foreach(k 0 7 16)
  set(cloth_file ${CMAKE_BINARY_DIR}/test-scratch/encoded/cloth-k${k}.glb)
  add_test(NAME encode.cloth_k${k}
    COMMAND $<TARGET_FILE:strata_cli> encode ${PROJECT_SOURCE_DIR}/samples/cloth.glb -o ${cloth_file} --keyframe ${k})
  set_tests_properties(encode.cloth_k${k} PROPERTIES LABELS "c99;samples" FIXTURES_SETUP encoded_cloth)
  list(APPEND encoded_cloth ${cloth_file})
endforeach()
add_test(NAME c99.strata_c_h COMMAND test_c99 ${encoded_cloth})
set_tests_properties(c99.strata_c_h PROPERTIES LABELS c99 FIXTURES_REQUIRED encoded_cloth)
# The engine-loop sample plays, seeks and checks every frame index it gets (exits non-zero otherwise).
add_test(NAME samples.player COMMAND player ${CMAKE_BINARY_DIR}/test-scratch/encoded/cloth-k16.glb)
set_tests_properties(samples.player PROPERTIES LABELS samples FIXTURES_REQUIRED encoded_cloth
                     PASS_REGULAR_EXPRESSION "ticks \\(([2-9]|[1-9][0-9]+) seeks\\)" FAIL_REGULAR_EXPRESSION "player: ")

# The decoder library holds no encoder symbol (nm over libstrata-decoder.a; skipped without nm).
add_test(NAME install.decoder_has_no_encoder
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DARCHIVE=$<TARGET_FILE:strata_decoder>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/decoder_symbols.cmake)
set_tests_properties(install.decoder_has_no_encoder PROPERTIES LABELS install SKIP_REGULAR_EXPRESSION "SKIPPED:")

# The fuzz entry points (tests/fuzz/harness), replayed by tests/fuzz.
target_sources(test_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/harness/entry_points.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/harness/cli_path.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/harness/glb.cpp)
target_include_directories(test_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/harness)
add_dependencies(test_fuzz strata_cli)  # the memory-cap test runs `strata decode --max-memory`

# Extra builds of tools/stream_tool (-O0, -O3, clang, ASan) for tests/determinism and tests/fuzz.
include(${CMAKE_CURRENT_SOURCE_DIR}/determinism/subbuilds.cmake)
