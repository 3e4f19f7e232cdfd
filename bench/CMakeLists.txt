file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(bench_srcs)
  add_executable(strata_bench ${bench_srcs})
  target_link_libraries(strata_bench PRIVATE strata benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(strata_bench PRIVATE STRATA_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  set_target_properties(strata_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
add_subdirectory(peers)  # strata beside Draco and meshopt (strata_peers_bench, test_peers)
add_subdirectory(loader)  # strata_open_bench, strata_streams_bench
