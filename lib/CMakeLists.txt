# One static library per module; each module's sources are the .cpp files in its folder.
# Modules depend on each other only in the order listed (lower ones know nothing of higher ones).
function(strata_module name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/include)
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
endfunction()

# Links a module to its dependencies whether it has sources yet (STATIC) or not (INTERFACE).
function(strata_link name)
  get_target_property(type ${name} TYPE)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC} ${ARG_PRIVATE})
  else()
    target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  endif()
endfunction()

strata_module(strata_common common)
strata_module(strata_mesh mesh)
strata_link(strata_mesh PUBLIC strata_common)
strata_module(strata_metrics metrics)
strata_link(strata_metrics PUBLIC strata_common)
strata_module(strata_synth synth)
strata_link(strata_synth PUBLIC strata_common)
strata_module(strata_layers layers)
strata_link(strata_layers PUBLIC strata_mesh)
strata_module(strata_entropy entropy)
strata_link(strata_entropy PUBLIC strata_common)
strata_module(strata_codec codec)
strata_link(strata_codec PUBLIC strata_layers strata_entropy)
strata_module(strata_io io)
strata_link(strata_io PUBLIC strata_mesh)
strata_module(strata_gltf gltf)
# Link order matters: libdraco carries its own tinygltf copy; we pin TinyGLTF first (see docs).
strata_link(strata_gltf PUBLIC strata_mesh strata_codec nlohmann_json::nlohmann_json PRIVATE TinyGLTF::TinyGLTF
  draco::draco Eigen3::Eigen meshoptimizer::meshoptimizer)

# The glTF container STRATA_morph_compression (Draco + the layered stream) and the public loader.
strata_module(strata_container container)
strata_link(strata_container PUBLIC strata_gltf strata_codec strata_layers strata_metrics PRIVATE draco::draco Eigen3::Eigen
  meshoptimizer::meshoptimizer)
strata_module(strata_loader loader)
strata_link(strata_loader PUBLIC strata_container)

add_library(strata INTERFACE)
target_link_libraries(strata INTERFACE strata_loader strata_container strata_gltf strata_io strata_codec strata_layers
  strata_metrics strata_synth)
