add_library(facetrack_app src/deployment.cpp src/runner.cpp src/supervisor.cpp src/report.cpp src/cli.cpp src/commands.cpp
  src/commands/run.cpp src/commands/config.cpp src/commands/report.cpp src/commands/emulate.cpp
  src/commands/detect.cpp src/commands/tools.cpp src/commands/record.cpp src/commands/info.cpp src/commands/keystore.cpp src/mcap.cpp
  src/bridge.cpp src/commands/bridge.cpp)
target_include_directories(facetrack_app PUBLIC include)

# The live page (page/live.html), served by facetrack bridge: built into the program, so the page
# needs nothing but facetrack (no CDN, no build step).
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/page/live.html" FACETRACK_LIVE_PAGE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/page/live.html")
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/live_page.cpp"
  CONTENT "// Generated from apps/facetrack/page/live.html: never edit, never commit.\nextern const char* const kLivePage;\nconst char* const kLivePage = R\"facetrack_page(\${FACETRACK_LIVE_PAGE})facetrack_page\";\n")
target_sources(facetrack_app PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated/live_page.cpp")
find_package(nlohmann_json 3 REQUIRED)
target_compile_definitions(facetrack_app PRIVATE
  FACETRACK_DEFAULT_PROFILE="${PROJECT_SOURCE_DIR}/config/fastdds_loopback.xml")
target_link_libraries(facetrack_app PUBLIC
  facetrack_camera_face_detector facetrack_tracking_controller
  facetrack_quantizer_robust_law facetrack_base_tilt_driver facetrack::emulators facetrack_config
  facetrack_idl_text)
# MCAP chunks: Debian's libzstd and liblz4 (the frame format).
find_library(FACETRACK_ZSTD zstd REQUIRED)
find_library(FACETRACK_LZ4 lz4 REQUIRED)
target_link_libraries(facetrack_app PRIVATE facetrack_warnings nlohmann_json::nlohmann_json ${FACETRACK_ZSTD}
  ${FACETRACK_LZ4})

add_executable(facetrack src/main.cpp)
target_link_libraries(facetrack PRIVATE facetrack_app)
target_link_libraries(facetrack PRIVATE facetrack_warnings)
