file(GLOB strata_cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/strata/*.cpp)
add_executable(strata_cli ${strata_cli_srcs})
set_target_properties(strata_cli PROPERTIES OUTPUT_NAME strata RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(strata_cli PRIVATE strata CLI11::CLI11 nlohmann_json::nlohmann_json)
