facetrack_add_idl(TARGET facetrack_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/facetrack.idl)
