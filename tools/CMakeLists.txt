file(GLOB strata_cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/strata/*.cpp)
add_executable(strata_cli ${strata_cli_srcs})
set_target_properties(strata_cli PROPERTIES OUTPUT_NAME strata RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(strata_cli PRIVATE strata CLI11::CLI11 nlohmann_json::nlohmann_json)

# Generator of the procedural animations in samples/ (not installed; see samples/README.md).
add_executable(make_samples make_samples/make_samples.cpp)
set_target_properties(make_samples PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(make_samples PRIVATE strata_synth strata_gltf)

# The loader example (samples/example_loader): uses only the public header lib/include/strata/strata.h.
add_executable(example_loader ${PROJECT_SOURCE_DIR}/samples/example_loader/example_loader.cpp)
set_target_properties(example_loader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(example_loader PRIVATE strata::decoder)

# The engine-loop sample (samples/player): public header only, run by ctest (samples.player).
add_executable(player ${PROJECT_SOURCE_DIR}/samples/player/player.cpp)
set_target_properties(player PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(player PRIVATE strata::decoder)
