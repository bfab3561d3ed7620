add_library(facetrack_app src/deployment.cpp src/runner.cpp src/report.cpp)
target_include_directories(facetrack_app PUBLIC include)
target_link_libraries(facetrack_app PUBLIC
  facetrack_camera_face_detector facetrack_tracking_controller
  facetrack_quantizer_robust_law facetrack_base_tilt_driver facetrack_config)
target_compile_options(facetrack_app PRIVATE ${FACETRACK_WARNINGS})

add_executable(facetrack src/main.cpp)
target_link_libraries(facetrack PRIVATE facetrack_app facetrack_emulators)
target_compile_options(facetrack PRIVATE ${FACETRACK_WARNINGS})
