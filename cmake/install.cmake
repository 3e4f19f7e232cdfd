# cmake --install [--prefix P]: the public headers (include/strata), the module headers of the full
# library (include/strata/internal: not a stable API), libstrata-decoder.a and libstrata.a, the
# CMake package (find_package(strata CONFIG): strata::decoder, strata::strata) and pkg-config
# files (strata-decoder.pc, strata.pc). Everything is relative to the prefix, so --prefix at
# install time works.
include(CMakePackageConfigHelpers)

set(STRATA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/strata)

install(TARGETS strata_decoder strata EXPORT strataTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/strata DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/strata/internal
  FILES_MATCHING PATTERN "*.h" PATTERN "include" EXCLUDE)
install(EXPORT strataTargets NAMESPACE strata:: DESTINATION ${STRATA_CMAKE_DIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/strataConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/strataConfig.cmake INSTALL_DESTINATION ${STRATA_CMAKE_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/strataConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/strataConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/strataConfigVersion.cmake
  DESTINATION ${STRATA_CMAKE_DIR})

# pkg-config: the prefix is found from the .pc file's own place (${pcfiledir}).
file(RELATIVE_PATH STRATA_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
# The libraries are C++: a C program links the C++ runtime too, the libraries the C++ compiler
# links implicitly and the C compiler does not (GCC: -lstdc++ -lm; clang with libc++: -lc++;
# MSVC: none, its runtime comes with the objects).
set(STRATA_PC_CXX_RUNTIME "")
foreach(lib IN LISTS CMAKE_CXX_IMPLICIT_LINK_LIBRARIES)
  if(NOT lib IN_LIST CMAKE_C_IMPLICIT_LINK_LIBRARIES AND NOT "${lib}" IN_LIST _strata_pc_seen)
    list(APPEND _strata_pc_seen "${lib}")
    if(lib MATCHES "^(-|/)")
      string(APPEND STRATA_PC_CXX_RUNTIME " ${lib}")
    else()
      string(APPEND STRATA_PC_CXX_RUNTIME " -l${lib}")
    endif()
  endif()
endforeach()
foreach(pc strata-decoder strata)
  configure_file(${CMAKE_CURRENT_LIST_DIR}/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
