# A standalone build of stream_tool from the codec's sources only (no gltf, no CLI11, no tests),
# configured several times by ../subbuilds.cmake with different compilers and flags. The flags
# come in whole through CMAKE_CXX_FLAGS (CMAKE_BUILD_TYPE is empty), so nothing is added to them.
cmake_minimum_required(VERSION 3.20)
project(strata_stream_tool LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT STRATA_ROOT)
  message(FATAL_ERROR "set STRATA_ROOT to the strata source tree")
endif()
set(srcs ${STRATA_ROOT}/tools/stream_tool/stream_tool.cpp)
foreach(module common mesh layers entropy codec synth)
  file(GLOB module_srcs CONFIGURE_DEPENDS ${STRATA_ROOT}/lib/${module}/*.cpp)
  list(APPEND srcs ${module_srcs})
endforeach()

find_package(Threads REQUIRED)
add_executable(stream_tool ${srcs})
target_include_directories(stream_tool PRIVATE ${STRATA_ROOT}/lib)
target_link_libraries(stream_tool PRIVATE Threads::Threads)
