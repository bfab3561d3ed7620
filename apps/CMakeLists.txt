add_subdirectory(facetrack)
