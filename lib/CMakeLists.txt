# The library, in two parts an application links (and `cmake --install` installs):
#
#   strata::decoder  libstrata-decoder.a  the loader (include/strata/strata.h, strata_c.h) and what
#                    it calls: the glTF reader, the container's extension parser, the layer
#                    decomposition, the stream decoder. Links libdraco (connectivity) and
#                    libmeshoptimizer (EXT_meshopt_compression buffer views, which the glTF reader
#                    decodes before anything else), nothing more.
#   strata::strata   libstrata.a          the rest on top of it: encoder and RDO search, metrics,
#                    the glTF writer and container encode/decode, OBJ/OFF, synthetic sequences.
#
# Each module is compiled once, as object libraries split into a decoder part and the rest, and
# archived twice: into the two libraries above, and per module (strata_<module>, static), which
# the tests link, so that a module's tests build while an unrelated module is broken. Modules
# depend on each other only in the order listed (lower ones know nothing of higher ones).

set(STRATA_LIB_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(STRATA_DECODER_OBJECTS "")
set(STRATA_REST_OBJECTS "")

# strata_part(<name> <folder> DECODER|REST [FILES a.cpp ...] [LINK deps...])
# Object library <name>_objects from the listed .cpp files of lib/<folder> (all of them when no
# FILES are given), compiled against LINK's usage requirements, and counted into the decoder or
# into the rest.
function(strata_part name dir part)
  cmake_parse_arguments(ARG "" "" "FILES;LINK" ${ARGN})
  if(ARG_FILES)
    list(TRANSFORM ARG_FILES PREPEND ${STRATA_LIB_DIR}/${dir}/ OUTPUT_VARIABLE srcs)
  else()
    file(GLOB srcs CONFIGURE_DEPENDS ${STRATA_LIB_DIR}/${dir}/*.cpp)
  endif()
  add_library(${name}_objects OBJECT ${srcs})
  target_include_directories(${name}_objects PRIVATE ${STRATA_LIB_DIR} ${STRATA_LIB_DIR}/include)
  target_link_libraries(${name}_objects PRIVATE ${ARG_LINK})
  if(part STREQUAL "DECODER")
    set(STRATA_DECODER_OBJECTS ${STRATA_DECODER_OBJECTS} ${name}_objects PARENT_SCOPE)
  else()
    set(STRATA_REST_OBJECTS ${STRATA_REST_OBJECTS} ${name}_objects PARENT_SCOPE)
  endif()
endfunction()

# strata_module(<name> PARTS <object libraries...> [PUBLIC deps...] [PRIVATE deps...])
# The per-module static library of the tests: the module's object files, its dependencies.
function(strata_module name)
  cmake_parse_arguments(ARG "" "" "PARTS;PUBLIC;PRIVATE" ${ARGN})
  set(objects "")
  foreach(part ${ARG_PARTS})
    list(APPEND objects $<TARGET_OBJECTS:${part}_objects>)
  endforeach()
  add_library(${name} STATIC ${objects})
  target_include_directories(${name} PUBLIC ${STRATA_LIB_DIR} ${STRATA_LIB_DIR}/include)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()

set(json nlohmann_json::nlohmann_json)

# The decoder's parts.
strata_part(strata_common common DECODER)
strata_part(strata_mesh mesh DECODER)
strata_part(strata_layers layers DECODER)
strata_part(strata_entropy entropy DECODER)
strata_part(strata_codec_decoder codec DECODER FILES decoder.cpp stream.cpp predictors.cpp quantizer.cpp frame_order.cpp)
strata_part(strata_gltf_reader gltf DECODER FILES parse.cpp accessor.cpp base64.cpp draco.cpp meshopt_decode.cpp sequence.cpp
  LINK ${json} draco::draco meshoptimizer::meshoptimizer)
strata_part(strata_container_reader container DECODER FILES extension.cpp normals.cpp util.cpp weld.cpp LINK ${json})
strata_part(strata_loader loader DECODER LINK ${json})

# The rest.
strata_part(strata_metrics metrics REST)
strata_part(strata_synth synth REST)
strata_part(strata_codec_encoder codec REST FILES encoder.cpp)
strata_part(strata_io io REST)
strata_part(strata_gltf_writer gltf REST FILES compact.cpp make.cpp meshopt_encode.cpp nodes.cpp prune.cpp replace.cpp stored.cpp write.cpp
  LINK ${json} draco::draco meshoptimizer::meshoptimizer)
strata_part(strata_container_coder container REST FILES decode.cpp draco_mesh.cpp encode.cpp normal_targets.cpp weld_build.cpp
  LINK ${json} draco::draco meshoptimizer::meshoptimizer)

# Every .cpp of lib/ belongs to exactly one part: a new file must be placed (decoder or rest).
file(GLOB_RECURSE all_sources CONFIGURE_DEPENDS ${STRATA_LIB_DIR}/*.cpp)
set(placed "")
foreach(part ${STRATA_DECODER_OBJECTS} ${STRATA_REST_OBJECTS})
  get_target_property(srcs ${part} SOURCES)
  list(APPEND placed ${srcs})
endforeach()
list(REMOVE_ITEM all_sources ${placed})
if(all_sources)
  message(FATAL_ERROR "lib/CMakeLists.txt: put these sources in a part (decoder or rest): ${all_sources}")
endif()

# Per-module static libraries (what tests and tools inside this tree link).
strata_module(strata_common PARTS strata_common)
strata_module(strata_mesh PARTS strata_mesh PUBLIC strata_common)
strata_module(strata_metrics PARTS strata_metrics PUBLIC strata_common)
strata_module(strata_synth PARTS strata_synth PUBLIC strata_common)
strata_module(strata_layers PARTS strata_layers PUBLIC strata_mesh)
strata_module(strata_entropy PARTS strata_entropy PUBLIC strata_common)
strata_module(strata_codec PARTS strata_codec_decoder strata_codec_encoder PUBLIC strata_layers strata_entropy)
strata_module(strata_io PARTS strata_io PUBLIC strata_mesh)
strata_module(strata_gltf PARTS strata_gltf_reader strata_gltf_writer PUBLIC strata_mesh strata_codec ${json}
  PRIVATE draco::draco meshoptimizer::meshoptimizer)
strata_module(strata_container PARTS strata_container_reader strata_container_coder
  PUBLIC strata_gltf strata_codec strata_layers strata_metrics PRIVATE draco::draco meshoptimizer::meshoptimizer)
strata_module(strata_loader PARTS strata_loader PUBLIC strata_container)

# The two libraries an application links. Only lib/include is the decoder's interface; the full
# library also exposes the module headers (installed under include/strata/internal: not a stable
# API), which include nlohmann/json.hpp.
list(TRANSFORM STRATA_DECODER_OBJECTS REPLACE "(.+)" "$<TARGET_OBJECTS:\\1>" OUTPUT_VARIABLE decoder_objects)
list(TRANSFORM STRATA_REST_OBJECTS REPLACE "(.+)" "$<TARGET_OBJECTS:\\1>" OUTPUT_VARIABLE rest_objects)

add_library(strata_decoder STATIC ${decoder_objects})
add_library(strata::decoder ALIAS strata_decoder)
set_target_properties(strata_decoder PROPERTIES OUTPUT_NAME strata-decoder EXPORT_NAME decoder)
target_include_directories(strata_decoder PUBLIC $<BUILD_INTERFACE:${STRATA_LIB_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(strata_decoder PRIVATE draco::draco meshoptimizer::meshoptimizer)

add_library(strata STATIC ${rest_objects})
add_library(strata::strata ALIAS strata)
set_target_properties(strata PROPERTIES EXPORT_NAME strata)
target_include_directories(strata PUBLIC $<BUILD_INTERFACE:${STRATA_LIB_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/strata/internal>)
target_link_libraries(strata PUBLIC strata_decoder ${json} PRIVATE draco::draco meshoptimizer::meshoptimizer)
