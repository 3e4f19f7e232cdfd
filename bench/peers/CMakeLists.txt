# The peer coders (Draco keyframe animation, Draco mesh per frame, meshopt as gltfpack -cc writes
# it), the benchmark that runs them beside strata, and the test that keeps both working. Draco and
# meshoptimizer are required dependencies of the library (top-level CMakeLists.txt).
add_library(strata_peers STATIC peers.cpp)
target_include_directories(strata_peers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strata_peers PUBLIC strata_common PRIVATE strata_metrics draco::draco meshoptimizer::meshoptimizer)

add_executable(strata_peers_bench bench_peers.cpp)
target_include_directories(strata_peers_bench PRIVATE ${PROJECT_SOURCE_DIR}/tools/strata)  # codec_options.h: bench's defaults
target_link_libraries(strata_peers_bench PRIVATE strata strata_peers CLI11::CLI11 benchmark::benchmark)
target_compile_definitions(strata_peers_bench PRIVATE STRATA_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
set_target_properties(strata_peers_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(STRATA_TESTS)
  add_executable(test_peers peers_test.cpp)
  target_link_libraries(test_peers PRIVATE strata_peers strata_synth strata_metrics GTest::gtest_main)
  gtest_discover_tests(test_peers DISCOVERY_TIMEOUT 60 PROPERTIES LABELS peers)
  # The benchmark itself, on a generated sequence, with the shortest timing: it must run to the end
  # (its setup exits non-zero before any row on an error) with every peer matched to strata's bound.
  add_test(NAME PeersBench.RunsOnASyntheticSequence
           COMMAND strata_peers_bench --synthetic --benchmark_min_time=0.001 --benchmark_format=json)
  set_tests_properties(PeersBench.RunsOnASyntheticSequence PROPERTIES LABELS peers TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "synthetic/kg0.02/meshopt/decode" FAIL_REGULAR_EXPRESSION "cannot reach")
endif()
