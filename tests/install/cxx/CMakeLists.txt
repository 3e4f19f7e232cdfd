# The C++ consumer of an installed strata (scripts/test-install.sh): only find_package.
cmake_minimum_required(VERSION 3.20)
project(strata_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(strata 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE strata::decoder)
# The full library resolves too (its target and its dependencies).
if(NOT TARGET strata::strata)
  message(FATAL_ERROR "strata::strata is missing from the package")
endif()
