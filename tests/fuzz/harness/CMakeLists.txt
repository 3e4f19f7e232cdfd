# libFuzzer harnesses, one per entry point of entry_points.h (fuzz_gltf, fuzz_mesh_text,
# fuzz_point_cache, fuzz_stream, fuzz_container, fuzz_c_api, fuzz_cli), and make_seeds, the generator of their seed
# inputs. Added by the top-level CMakeLists.txt when the compiler is a clang that links
# -fsanitize=fuzzer; scripts/fuzz.sh configures such a build (clang-14, STRATA_FUZZ=ON: every
# module instrumented for coverage, ASan and UBSan).
set(_harness_dir ${CMAKE_CURRENT_SOURCE_DIR})
add_library(strata_fuzz_entry STATIC ${_harness_dir}/entry_points.cpp ${_harness_dir}/glb.cpp)
target_include_directories(strata_fuzz_entry PUBLIC ${_harness_dir})
target_link_libraries(strata_fuzz_entry PUBLIC strata)

foreach(entry gltf mesh_text point_cache stream container c_api cli)
  add_executable(fuzz_${entry} ${_harness_dir}/fuzz_main.cpp)
  target_compile_definitions(fuzz_${entry} PRIVATE STRATA_FUZZ_ENTRY=${entry})
  target_link_libraries(fuzz_${entry} PRIVATE strata_fuzz_entry)
  target_link_options(fuzz_${entry} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${entry} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  list(APPEND _fuzz_targets fuzz_${entry})
endforeach()
# The harnesses that read glTF mutate it as JSON too (gltf_mutator.cpp: LLVMFuzzerCustomMutator).
foreach(entry gltf container c_api cli)
  target_sources(fuzz_${entry} PRIVATE ${_harness_dir}/gltf_mutator.cpp)
endforeach()
# The CLI path, and the counting operator new its memory watch needs (only here: the other
# harnesses keep AddressSanitizer's operator new and its new/delete mismatch checks).
target_sources(fuzz_cli PRIVATE ${_harness_dir}/cli_path.cpp ${_harness_dir}/../allocation_limit.cpp)

add_executable(make_seeds_fuzz ${_harness_dir}/make_seeds.cpp)
set_target_properties(make_seeds_fuzz PROPERTIES OUTPUT_NAME make_seeds RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
target_link_libraries(make_seeds_fuzz PRIVATE strata_fuzz_entry)

add_custom_target(fuzz_all DEPENDS ${_fuzz_targets} make_seeds_fuzz strata_cli)
