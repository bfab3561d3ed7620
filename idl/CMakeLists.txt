facetrack_add_idl(TARGET facetrack_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/facetrack.idl)

# The IDL text itself, for recordings that carry their schema (MCAP's omgidl encoding): built
# into the build tree from the one source file, idl/facetrack.idl.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/facetrack.idl" FACETRACK_IDL_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/facetrack.idl")
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/idl_text.cpp"
  CONTENT "// Generated from idl/facetrack.idl: never edit, never commit.\nextern const char* const kFacetrackIdl;\nconst char* const kFacetrackIdl = R\"facetrack_idl(\${FACETRACK_IDL_TEXT})facetrack_idl\";\n")
add_library(facetrack_idl_text STATIC "${CMAKE_CURRENT_BINARY_DIR}/generated/idl_text.cpp")
set_target_properties(facetrack_idl_text PROPERTIES POSITION_INDEPENDENT_CODE ON)
