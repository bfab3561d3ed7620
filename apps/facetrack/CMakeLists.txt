add_library(facetrack_app src/deployment.cpp src/runner.cpp src/supervisor.cpp src/report.cpp src/cli.cpp src/commands.cpp
  src/commands/run.cpp src/commands/config.cpp src/commands/report.cpp src/commands/emulate.cpp
  src/commands/detect.cpp src/commands/tools.cpp src/commands/record.cpp src/commands/info.cpp src/commands/keystore.cpp src/mcap.cpp)
target_include_directories(facetrack_app PUBLIC include)
target_compile_definitions(facetrack_app PRIVATE
  FACETRACK_DEFAULT_PROFILE="${PROJECT_SOURCE_DIR}/config/fastdds_loopback.xml")
target_link_libraries(facetrack_app PUBLIC
  facetrack_camera_face_detector facetrack_tracking_controller
  facetrack_quantizer_robust_law facetrack_base_tilt_driver facetrack::emulators facetrack_config
  facetrack_idl_text)
target_link_libraries(facetrack_app PRIVATE facetrack_warnings)

add_executable(facetrack src/main.cpp)
target_link_libraries(facetrack PRIVATE facetrack_app)
target_link_libraries(facetrack PRIVATE facetrack_warnings)
