# What the loader costs an engine (scripts/results.py --only loader): opening a file (time and
# heap, bench_open.cpp) and how many 10k-vertex streams one core plays at 30 fps (bench_streams.cpp).
add_executable(strata_open_bench bench_open.cpp)
target_link_libraries(strata_open_bench PRIVATE strata::decoder)
set_target_properties(strata_open_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(strata_streams_bench bench_streams.cpp)
target_link_libraries(strata_streams_bench PRIVATE strata strata_synth)
set_target_properties(strata_streams_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(STRATA_TESTS)
  # Both run to the end and print their JSON (results.py reads it): the open bench on a compressed
  # sample (the encoded_cloth fixture of tests/), the streams bench with the shortest timing.
  add_test(NAME bench.open COMMAND strata_open_bench ${CMAKE_BINARY_DIR}/test-scratch/encoded/cloth-k16.glb 2)
  set_tests_properties(bench.open PROPERTIES LABELS bench FIXTURES_REQUIRED encoded_cloth
                       PASS_REGULAR_EXPRESSION "\"open_held_bytes\": [1-9]")
  add_test(NAME bench.streams COMMAND strata_streams_bench ${CMAKE_BINARY_DIR}/test-scratch 0.01)
  set_tests_properties(bench.streams PROPERTIES LABELS bench TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "\"summary\": true, \"vertex_frames_per_second\": [1-9]")
endif()
