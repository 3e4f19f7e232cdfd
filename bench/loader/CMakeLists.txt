# What the loader costs an engine (scripts/results.py --only loader): opening a file (time and
# heap, bench_open.cpp) and how many 10k-vertex streams one core plays at 30 fps (bench_streams.cpp).
add_executable(strata_open_bench bench_open.cpp)
target_link_libraries(strata_open_bench PRIVATE strata::decoder)
set_target_properties(strata_open_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(strata_streams_bench bench_streams.cpp)
target_link_libraries(strata_streams_bench PRIVATE strata strata_synth)
set_target_properties(strata_streams_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
