# facetrack_add_idl(TARGET <name> FILES <a.idl> ...)
#
# Runs fastddsgen -typeobject on each IDL file at build time, into the build tree (generated code is
# never committed), and builds the result into a static library TARGET that links Fast DDS.
find_program(FASTDDSGEN fastddsgen REQUIRED)

function(facetrack_add_idl)
  cmake_parse_arguments(ARG "" "TARGET" "FILES" ${ARGN})
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
  file(MAKE_DIRECTORY "${out_dir}")
  set(sources)
  foreach(idl IN LISTS ARG_FILES)
    get_filename_component(abs "${idl}" ABSOLUTE)
    get_filename_component(stem "${idl}" NAME_WE)
    set(outs
      "${out_dir}/${stem}.cxx" "${out_dir}/${stem}.h"
      "${out_dir}/${stem}PubSubTypes.cxx" "${out_dir}/${stem}PubSubTypes.h"
      "${out_dir}/${stem}TypeObject.cxx" "${out_dir}/${stem}TypeObject.h")
    add_custom_command(
      OUTPUT ${outs}
      COMMAND "${FASTDDSGEN}" -typeobject -cs -replace -d "${out_dir}" "${abs}"
      DEPENDS "${abs}"
      COMMENT "fastddsgen ${stem}.idl"
      VERBATIM)
    list(APPEND sources ${outs})
  endforeach()
  add_library(${ARG_TARGET} STATIC ${sources})
  set_target_properties(${ARG_TARGET} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # Generated headers are included as system headers so their style does not trip our warnings.
  target_include_directories(${ARG_TARGET} SYSTEM PUBLIC "${out_dir}")
  target_link_libraries(${ARG_TARGET} PUBLIC fastrtps fastcdr)
  target_compile_options(${ARG_TARGET} PRIVATE -w)
endfunction()
