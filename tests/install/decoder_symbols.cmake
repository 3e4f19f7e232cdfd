# cmake -DNM=<nm> -DARCHIVE=<libstrata-decoder.a> -P decoder_symbols.cmake
# The decoder library holds decoding only: no object of it defines or calls an encoder (the
# codec's or the container's, meshoptimizer's, Draco's) or builds a weld. Fails naming each
# symbol and the object it is in; prints SKIPPED (ctest: skip) when there is no nm.
if(NOT NM OR NOT EXISTS "${NM}")
  message("SKIPPED: no nm to list ${ARCHIVE}")
  return()
endif()
execute_process(COMMAND "${NM}" -A -C "${ARCHIVE}" OUTPUT_VARIABLE symbols ERROR_VARIABLE errors RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} ${ARCHIVE} failed (${rc}): ${errors}")
endif()
set(encoders
  "meshopt_encode"                                             # meshoptimizer's encoders and filters
  "strata::gltf::detail::encode_meshopt"                       # EXT_meshopt_compression output
  "strata::container::detail::weld_(trajectories|map_bytes|sequence)"  # building a weld
  "strata::encode_sequence"                                    # the codec's encoder
  "strata::container::encode"                                  # the container's encoder
  "draco::[A-Za-z]*Encoder[^B]"                                # Draco's encoders (not EncoderBuffer)
)
string(REPLACE "\n" ";" lines "${symbols}")
set(found "")
foreach(line IN LISTS lines)
  foreach(pattern IN LISTS encoders)
    if(line MATCHES "${pattern}")
      string(APPEND found "\n  ${line}")
      break()
    endif()
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "${ARCHIVE} holds encoder code (archive:object:[address] type symbol):${found}")
endif()
message("${ARCHIVE}: no encoder symbol")
